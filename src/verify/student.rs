//! Small-sample statistics: Student's t distribution, for the readings that judge a mean of a
//! few networks "beyond N standard errors".
//!
//! The registered readings compare a difference with [`RESOLVE_SE`] standard errors, the
//! normal law's two-sided 95.45 %. With n networks the standard error is itself estimated
//! from n values, and the same coverage needs Student's critical value with the actual
//! degrees of freedom (n - 1 for a mean or a paired difference, Welch-Satterthwaite's for
//! two independent means, points - 2 for a fitted slope). [`critical`] gives it: the t
//! quantile at the normal law's probability of `z` standard errors, so it tends to `z` as
//! the networks grow. Everything here is deterministic (fixed iteration counts, no tables).

/// The regularized incomplete beta function I_x(a, b), by its continued fraction (modified
/// Lentz), on the side where it converges fast.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(x, a, b) / a
    } else {
        1.0 - front * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of I_x(a, b) (each term d_m as in Abramowitz & Stegun 26.5.8).
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    // Lentz's floor: a denominator that vanishes is replaced by this, so that the fraction
    // steps over it (a numerical device of the algorithm, near the smallest double; no claim
    // reads it, and no verdict depends on its value).
    const LENTZ_FLOOR: f64 = 1e-300;
    let floored = |v: f64| {
        if v.abs() < LENTZ_FLOOR {
            LENTZ_FLOOR
        } else {
            v
        }
    };
    let mut c = 1.0;
    let mut d = 1.0 / floored(1.0 - (a + b) * x / (a + 1.0));
    let mut h = d;
    // One step of the fraction with numerator `num`: the factor it multiplies h by.
    let mut step = |num: f64| {
        d = 1.0 / floored(1.0 + num * d);
        c = floored(1.0 + num / c);
        d * c
    };
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        // The even step, then the odd one.
        h *= step(m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)));
        let last = step(-(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)));
        h *= last;
        if (last - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, nine coefficients: about 1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut s = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        s += c / (x + i as f64);
    }
    let t = x + 7.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
}

/// P(T <= t) for Student's t with `dof` degrees of freedom (any positive real).
pub fn t_cdf(t: f64, dof: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(dof / (dof + t * t), 0.5 * dof, 0.5);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// Phi(z), the standard normal law, from erf's Taylor series (|z| <= 8 here: the thresholds
/// are a few standard errors).
pub fn normal_cdf(z: f64) -> f64 {
    let x = (z / std::f64::consts::SQRT_2).clamp(-8.0, 8.0);
    if x.abs() > 5.0 {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    // erf(x) = 2/sqrt(pi) sum_n (-1)^n x^(2n+1) / (n! (2n + 1))
    let mut term = x;
    let mut sum = x;
    for n in 1..200 {
        term *= -x * x / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    0.5 * (1.0 + 2.0 / std::f64::consts::PI.sqrt() * sum)
}

/// The t quantile: the t with P(T <= t) = p, for 0.5 <= p < 1 (bisection to the last bit).
pub fn t_quantile(p: f64, dof: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while t_cdf(hi, dof) < p && hi < 1e12 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if t_cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The critical value that stands for `z` normal standard errors when the standard error
/// is estimated with `dof` degrees of freedom: Student's t at the normal law's coverage of
/// `z` (`z` itself for infinitely many). None below one degree of freedom.
pub fn critical(z: f64, dof: f64) -> Option<f64> {
    if !(dof >= 1.0) {
        return None;
    }
    if dof > 1e7 {
        return Some(z);
    }
    Some(t_quantile(normal_cdf(z), dof))
}

/// Welch-Satterthwaite's degrees of freedom of the difference of two independent means with
/// per-network variances `va`, `vb` over `na`, `nb` networks.
pub fn welch_dof(va: f64, na: usize, vb: f64, nb: usize) -> f64 {
    let (a, b) = (va / na as f64, vb / nb as f64);
    let num = (a + b).powi(2);
    let den = a * a / (na as f64 - 1.0) + b * b / (nb as f64 - 1.0);
    if den > 0.0 {
        num / den
    } else {
        (na + nb) as f64 - 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Two-sided 95 % critical values (any statistics table).
        for (dof, t) in [
            (1.0, 12.7062),
            (2.0, 4.3027),
            (3.0, 3.1824),
            (7.0, 2.3646),
            (31.0, 2.0395),
            (120.0, 1.9799),
        ] {
            let q = t_quantile(0.975, dof);
            assert!((q - t).abs() < 1e-4, "dof {dof}: {q} against {t}");
        }
        // dof = 1 is the Cauchy law: P(T <= t) = 1/2 + atan(t)/pi, exactly.
        for t in [0.3f64, 1.0, 4.0, 40.0] {
            let exact = 0.5 + t.atan() / std::f64::consts::PI;
            assert!((t_cdf(t, 1.0) - exact).abs() < 1e-13);
        }
        // dof = 2: P(T <= t) = 1/2 + t / (2 sqrt(2 + t^2)).
        for t in [0.5f64, 2.0, 9.0] {
            let exact = 0.5 + t / (2.0 * (2.0 + t * t).sqrt());
            assert!((t_cdf(t, 2.0) - exact).abs() < 1e-13);
        }
    }

    #[test]
    fn the_critical_value_tends_to_the_normal_one() {
        assert!((normal_cdf(2.0) - 0.977_249_868_051_820_8).abs() < 1e-15);
        assert!((normal_cdf(-1.0) - 0.158_655_253_931_457_05).abs() < 1e-15);
        let c = |dof: f64| critical(2.0, dof).unwrap();
        assert!(c(3.0) > c(7.0) && c(7.0) > c(31.0) && c(31.0) > 2.0);
        assert!((c(1e6) - 2.0).abs() < 1e-5);
        assert_eq!(critical(2.0, 0.5), None);
    }

    #[test]
    fn welch_dof_between_the_smaller_sample_and_the_pooled() {
        // Equal variances and sizes: the pooled 2n - 2.
        assert!((welch_dof(1.0, 8, 1.0, 8) - 14.0).abs() < 1e-12);
        // One side's variance dominating: that side's n - 1.
        let v = welch_dof(1e6, 4, 1e-6, 32);
        assert!((v - 3.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn ln_gamma_at_known_points() {
        assert!(ln_gamma(1.0).abs() < 1e-14);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
        assert!((ln_gamma(10.0) - 362_880f64.ln()).abs() < 1e-12);
    }
}
