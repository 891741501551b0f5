//! The Lanczos probe of the Hessian's extreme curvatures at a point (finite-difference
//! Hessian-vector products; no Hessian needed): what tells a saddle from a minimum, for the
//! minimizers that do not factorize (FIRE) and for the checks of a relaxed state.

use super::{max_abs, Objective};

/// Central finite-difference Hessian-vector product: out = (g(x + h v) - g(x - h v)) / 2h.
pub fn fd_hessian_vector<O: Objective + ?Sized>(obj: &O, x: &[f64], v: &[f64], out: &mut [f64]) {
    let n = x.len();
    let h = 1e-6 * (1.0 + max_abs(x));
    let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + h * b).collect();
    let xm: Vec<f64> = x.iter().zip(v).map(|(a, b)| a - h * b).collect();
    let mut gp = vec![0.0; n];
    let mut gm = vec![0.0; n];
    obj.value_grad(&xp, &mut gp);
    obj.value_grad(&xm, &mut gm);
    for i in 0..n {
        out[i] = (gp[i] - gm[i]) / (2.0 * h);
    }
}

/// Extreme curvatures of the Hessian at `x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curvature {
    pub lowest: f64,
    pub highest: f64,
}

impl Curvature {
    /// True when the lowest curvature is negative beyond finite-difference noise
    /// (1e-6 of the highest).
    pub fn is_saddle(&self) -> bool {
        self.lowest < -1e-6 * self.highest.abs()
    }
}

/// Extreme eigenvalue estimates of the Hessian at `x`, by up to 40 Lanczos steps (full
/// reorthogonalization) on finite-difference Hessian-vector products.
pub fn curvature<O: Objective + ?Sized>(obj: &O, x: &[f64]) -> Curvature {
    let n = x.len();
    if n == 0 {
        return Curvature {
            lowest: 0.0,
            highest: 0.0,
        };
    }
    let steps = 40.min(n);
    // Deterministic start vector with components of both signs everywhere.
    let mut q: Vec<f64> = (0..n)
        .map(|i| ((i as f64 + 1.0) * 0.618_033_988_749_895).fract() - 0.5)
        .collect();
    let norm = super::dot(&q, &q).sqrt();
    q.iter_mut().for_each(|v| *v /= norm);
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let mut w = vec![0.0; n];
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for _ in 0..steps {
        fd_hessian_vector(obj, x, &q, &mut w);
        let a = super::dot(&w, &q);
        basis.push(q.clone());
        // Full reorthogonalization (twice) replaces the three-term recurrence.
        for _ in 0..2 {
            for b in &basis {
                let c = super::dot(&w, b);
                w.iter_mut().zip(b).for_each(|(wi, bi)| *wi -= c * bi);
            }
        }
        alpha.push(a);
        let b = super::dot(&w, &w).sqrt();
        if b <= 1e-12 * a.abs().max(1e-300) {
            break;
        }
        beta.push(b);
        q = w.iter().map(|v| v / b).collect();
    }
    beta.truncate(alpha.len().saturating_sub(1));
    let (lowest, highest) = tridiagonal_extreme_eigenvalues(&alpha, &beta);
    Curvature { lowest, highest }
}

/// Smallest and largest eigenvalues of the symmetric tridiagonal matrix (diagonal `a`,
/// off-diagonal `b`) by Sturm-sequence bisection.
fn tridiagonal_extreme_eigenvalues(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for i in 0..n {
        let r =
            if i > 0 { b[i - 1].abs() } else { 0.0 } + if i < b.len() { b[i].abs() } else { 0.0 };
        lo = lo.min(a[i] - r);
        hi = hi.max(a[i] + r);
    }
    // Number of eigenvalues below s.
    let below = |s: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for i in 0..n {
            let off = if i > 0 { b[i - 1] * b[i - 1] / d } else { 0.0 };
            d = a[i] - s - off;
            if d == 0.0 {
                d = -1e-300;
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    let bisect = |k: usize| {
        // The k-th smallest eigenvalue (k = 1..n).
        let (mut l, mut h) = (lo, hi);
        for _ in 0..200 {
            let mid = 0.5 * (l + h);
            if below(mid) >= k {
                h = mid;
            } else {
                l = mid;
            }
            if h - l <= 1e-14 * h.abs().max(l.abs()) {
                break;
            }
        }
        0.5 * (l + h)
    };
    (bisect(1), bisect(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_extremes_match_the_known_spectrum() {
        // The second-difference matrix tridiag(-1, 2, -1) of size n has eigenvalues
        // 2 - 2 cos(k pi / (n + 1)).
        let n = 12;
        let a = vec![2.0; n];
        let b = vec![-1.0; n - 1];
        let (lo, hi) = tridiagonal_extreme_eigenvalues(&a, &b);
        let pi = std::f64::consts::PI;
        assert!((lo - (2.0 - 2.0 * (pi / 13.0).cos())).abs() < 1e-12);
        assert!((hi - (2.0 - 2.0 * (12.0 * pi / 13.0).cos())).abs() < 1e-12);
    }
}
