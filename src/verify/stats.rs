//! The claims' shared statistics: series as points, crossings, local exponents, power-law
//! ranges, interpolation in ln(gamma), the spread between curves, number formatting.

use super::*;

/// (gamma, mean) of one observable where any network of the ensemble has it (the mean over
/// those that converged there).
pub(crate) fn points(s: &Series, o: Obs) -> Vec<(f64, f64)> {
    let c = o.index();
    s.rows
        .iter()
        .filter_map(|r| r.mean[c].map(|v| (r.gamma, v)))
        .collect()
}

/// (x, y) of two observables at the strains where both are known.
pub(crate) fn xy(s: &Series, x: Obs, y: Obs) -> Vec<(f64, f64)> {
    let (cx, cy) = (x.index(), y.index());
    s.rows
        .iter()
        .filter_map(|r| Some((r.mean[cx]?, r.mean[cy]?)))
        .collect()
}

/// The strain at which `y` first reaches `level`, from below when `upward`, else from above
/// (interpolated in ln gamma; the first strain if it starts there).
pub(crate) fn first_crossing(p: &[(f64, f64)], level: f64, upward: bool) -> Option<f64> {
    let reached = |y: f64| if upward { y >= level } else { y <= level };
    let i = p.iter().position(|&(_, y)| reached(y))?;
    if i == 0 {
        return Some(p[0].0);
    }
    let ((g0, y0), (g1, y1)) = (p[i - 1], p[i]);
    let t = if y1 == y0 {
        1.0
    } else {
        (level - y0) / (y1 - y0)
    };
    Some((g0.ln() + t * (g1.ln() - g0.ln())).exp())
}

/// The strain from which sigma_N stays negative to the end of the run (None if it ends >= 0).
pub fn negative_onset(s: &Series) -> Option<f64> {
    let p = points(s, Obs::SigmaN);
    match p.iter().rposition(|&(_, y)| y >= 0.0) {
        None => p.first().map(|q| q.0),
        Some(i) => p.get(i + 1).map(|q| q.0),
    }
}

/// Local exponents d ln|y| / d ln x between consecutive points.
pub(crate) fn exponents(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    p.windows(2)
        .map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            (x1, (y1.abs().ln() - y0.abs().ln()) / (x1.ln() - x0.ln()))
        })
        .collect()
}

/// The largest strain up to which every local exponent from the start is within
/// `tolerance * expected` of `expected` (None if the first one is not).
pub(crate) fn power_law_range(p: &[(f64, f64)], expected: f64, tolerance: f64) -> Option<f64> {
    let mut end = None;
    for (x, e) in exponents(p) {
        if (e - expected).abs() > tolerance * expected {
            break;
        }
        end = Some(x);
    }
    end
}

pub(crate) fn interp(p: &[(f64, f64)], x: f64) -> Option<f64> {
    p.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (x0 <= x && x <= x1).then(|| {
            if x1 == x0 {
                y0
            } else {
                y0 + (y1 - y0) * (x.ln() - x0.ln()) / (x1.ln() - x0.ln())
            }
        })
    })
}

/// The mean relative spread between curves y_i(x): on 40 log-spaced x over the range every
/// curve covers, the standard deviation of y over the curves divided by the mean |y|,
/// averaged. None when the ranges do not overlap.
pub fn spread(curves: &[Vec<(f64, f64)>]) -> Option<f64> {
    let mut cs: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            let mut c: Vec<(f64, f64)> = c
                .iter()
                .copied()
                .filter(|(x, y)| *x > 0.0 && x.is_finite() && y.is_finite())
                .collect();
            c.sort_by(|a, b| a.0.total_cmp(&b.0));
            c
        })
        .collect();
    cs.retain(|c| c.len() >= 2);
    if cs.len() < 2 {
        return None;
    }
    let lo = cs.iter().map(|c| c[0].0).fold(f64::MIN, f64::max);
    let hi = cs.iter().map(|c| c[c.len() - 1].0).fold(f64::MAX, f64::min);
    if !(lo < hi) {
        return None;
    }
    // Grid strictly inside the common range, so that every curve is interpolated at every x.
    let (a, b) = (lo.ln() + 1e-9, hi.ln() - 1e-9);
    if !(a < b) {
        return None;
    }
    let n = 40;
    let mut total = 0.0;
    for k in 0..n {
        let x = (a + (b - a) * k as f64 / (n - 1) as f64).exp();
        let ys: Vec<f64> = cs.iter().filter_map(|c| interp(c, x)).collect();
        debug_assert_eq!(ys.len(), cs.len());
        let m = ys.iter().sum::<f64>() / ys.len() as f64;
        let ma = ys.iter().map(|y| y.abs()).sum::<f64>() / ys.len() as f64;
        let var = ys.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / (ys.len() - 1) as f64;
        total += if ma > 0.0 { var.sqrt() / ma } else { 0.0 };
    }
    Some(total / n as f64)
}

/// The spread between curves that need not share one range: the mean of `spread` over
/// every pair of curves whose ranges overlap (curves of different densities against
/// lambda/L overlap only with their neighbours). None when no pair overlaps.
pub fn pairwise_spread(curves: &[Vec<(f64, f64)>]) -> Option<f64> {
    let mut values = Vec::new();
    for i in 0..curves.len() {
        for j in i + 1..curves.len() {
            if let Some(s) = spread(&[curves[i].clone(), curves[j].clone()]) {
                values.push(s);
            }
        }
    }
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Number of filaments of a W x W box at the series' measured l_c: l_c = pi / (2 rho L) for
/// random straight filaments of length L at number density rho.
pub fn filaments(m: &SeriesMeta) -> f64 {
    std::f64::consts::PI * m.width * m.width / (2.0 * m.length * m.l_c)
}

/// Root mean square.
pub(crate) fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

pub(crate) fn g(x: f64) -> String {
    format!("{x:.3e}")
}

pub(crate) fn k(x: f64) -> String {
    format!("{x:e}")
}

/// The least-squares slope of y on x over every point, with its standard error from the
/// residuals (None below three points or without spread in x).
pub(crate) fn ols_slope(p: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = p.len();
    if n < 3 {
        return None;
    }
    let xm = p.iter().map(|q| q.0).sum::<f64>() / n as f64;
    let ym = p.iter().map(|q| q.1).sum::<f64>() / n as f64;
    let sxx: f64 = p.iter().map(|q| (q.0 - xm).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = p.iter().map(|q| (q.0 - xm) * (q.1 - ym)).sum::<f64>() / sxx;
    let ssr: f64 = p
        .iter()
        .map(|q| (q.1 - ym - slope * (q.0 - xm)).powi(2))
        .sum();
    Some((slope, (ssr / (n - 2) as f64 / sxx).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ols_slope_of_a_line_and_of_noise() {
        let line: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, 1.5 * i as f64 - 2.0)).collect();
        let (s, se) = ols_slope(&line).unwrap();
        assert!((s - 1.5).abs() < 1e-12 && se < 1e-12);
        // Symmetric residuals about a flat line: slope 0, se from the residuals.
        let p = [(0.0, 1.0), (0.0, -1.0), (1.0, 1.0), (1.0, -1.0)];
        let (s, se) = ols_slope(&p).unwrap();
        assert!(s.abs() < 1e-15);
        // SSR = 4, N - 2 = 2, Sxx = 1: se = sqrt(2).
        assert!((se - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(ols_slope(&p[..2]), None);
    }
}
