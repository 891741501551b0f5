//! Convergence in the discretization (Fig. 9): one point's observables on the same networks
//! at several resolutions m (midpoints per inter-crosslink segment), the measured order of
//! convergence, a Richardson estimate of the continuous filament's value, and the error of
//! each m against it.
//!
//! A segment between two crosslinks refined by m midpoints is m + 1 straight pieces of
//! length h = l/(m + 1); the bending energy of Eq. 2 at the joints approximates that of a
//! continuous rod with an error that falls as a power of h once the pieces resolve the
//! segment's bent shape, so with f(h) = f_0 + C h^p the three finest resolutions give p and
//! f_0. Networks are the same at every m (the same seed gives the same filaments and
//! crosslinks), so every difference between resolutions is taken network by network.

use super::networks::NetworkRows;
use super::{Obs, SeriesRow};

/// The regimes at which Fig. 9 compares resolutions, each a strain of the point's grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    /// The first strain: linear response (G0).
    Linear,
    /// The first strain where the mean -sigma_N/sigma_S reaches [`ONSET_RATIO`].
    Onset,
    /// The strain of the largest mean -sigma_N/sigma_S.
    Peak,
    /// The last strain where K and B are central differences: the one before the window's
    /// last (there the stencil is one-sided, and K and B of a nonlinear curve are off by
    /// several per cent).
    Large,
}

impl Regime {
    pub const ALL: [Regime; 4] = [Regime::Linear, Regime::Onset, Regime::Peak, Regime::Large];
    pub fn name(self) -> &'static str {
        match self {
            Regime::Linear => "linear",
            Regime::Onset => "onset",
            Regime::Peak => "peak",
            Regime::Large => "large strain",
        }
    }
}

/// The level of -sigma_N/sigma_S that marks the onset of negative normal stress (claim 10's).
pub const ONSET_RATIO: f64 = 0.1;

/// A resolution is converged where its ensemble mean is within this many standard errors of
/// the ensemble mean (at the profile's number of networks) of the continuum estimate: then
/// the discretization moves a number by less than half the noise it is read with.
pub const TOLERANCE_SE: f64 = 0.5;

/// The strain index of each regime on the mean curve `rows` (the paper's model, m = 1),
/// in [`Regime::ALL`] order; a regime the curve does not reach is left out.
pub fn regime_strains(rows: &[SeriesRow]) -> Vec<(Regime, usize)> {
    let ratio = Obs::NegRatio.index();
    let mut out = Vec::new();
    if rows.is_empty() {
        return out;
    }
    out.push((Regime::Linear, 0));
    if let Some(j) = rows
        .iter()
        .position(|r| r.mean[ratio].is_some_and(|x| x >= ONSET_RATIO))
    {
        out.push((Regime::Onset, j));
    }
    let peak = rows
        .iter()
        .enumerate()
        .filter_map(|(j, r)| Some((j, r.mean[ratio]?)))
        .fold(None, |best: Option<(usize, f64)>, (j, x)| match best {
            Some((_, b)) if b >= x => best,
            _ => Some((j, x)),
        });
    if let Some((j, _)) = peak {
        out.push((Regime::Peak, j));
    }
    let last = if rows.len() >= 3 {
        rows.len() - 2
    } else {
        rows.len() - 1
    };
    out.push((Regime::Large, last));
    out
}

/// The order p and weight w of a Richardson extrapolation from three resolutions of piece
/// lengths h1 > h2 > h3 with values f: f(h) = f_0 + C h^p gives
/// (f1 - f2)/(f2 - f3) = (h1^p - h2^p)/(h2^p - h3^p), solved for p by bisection on
/// [0.05, 12], and f_0 = f3 + w (f3 - f2) with w = h3^p/(h2^p - h3^p). None where the
/// differences change sign or are zero (not in the asymptotic range) or p is outside the
/// bracket.
pub fn richardson(h: [f64; 3], f: [f64; 3]) -> Option<(f64, f64)> {
    let (d1, d2) = (f[0] - f[1], f[1] - f[2]);
    if d1 == 0.0 || d2 == 0.0 || (d1 > 0.0) != (d2 > 0.0) {
        return None;
    }
    let target = d1 / d2;
    let ratio = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p));
    // The ratio increases with p (h1 > h2 > h3).
    let (mut lo, mut hi) = (0.05, 12.0);
    if !(ratio(lo)..=ratio(hi)).contains(&target) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    Some((p, h[2].powf(p) / (h[1].powf(p) - h[2].powf(p))))
}

/// One observable at one strain of one point, across resolutions.
#[derive(Clone, Debug, PartialEq)]
pub struct Convergence {
    /// The resolutions, ascending, and the mean and standard error (of the mean over the
    /// networks every resolution has) at each.
    pub midpoints: Vec<u32>,
    pub means: Vec<f64>,
    pub standard_errors: Vec<Option<f64>>,
    /// The networks compared (those with a value at every resolution).
    pub networks: usize,
    /// The measured order in h = 1/(m + 1), from the three finest resolutions (reported
    /// also where it is outside [`MIN_ORDER`, `MAX_ORDER`] and not extrapolated from).
    pub order: Option<f64>,
    /// The continuum estimate and its standard error (the jackknife over networks, with the
    /// order refitted each time; the per-network spread where that fails).
    pub continuum: Option<(f64, Option<f64>)>,
    /// Each resolution's relative error against the continuum estimate (or, without one,
    /// against the finest resolution), with its standard error from the per-network values.
    pub errors: Vec<(f64, Option<f64>)>,
    /// Whether `errors` are against the continuum estimate (else against the finest m).
    pub against_continuum: bool,
    /// The smallest resolution whose error is within [`TOLERANCE_SE`] standard errors of
    /// the ensemble mean at `profile_networks` networks (None: none of them, or no
    /// continuum estimate to judge against).
    pub converged: Option<u32>,
    /// Where none is: the smallest m the fitted law f_0 + C h^p puts within that tolerance
    /// (None without an extrapolation or with an order below [`MIN_ORDER`]; capped at
    /// [`MAX_NEEDED`]).
    pub needed: Option<u32>,
}

/// The range of measured orders from which the continuum is extrapolated (and a needed m
/// read off the fitted law): around the h^2 of a smooth bent piece.
pub const MIN_ORDER: f64 = 1.0;
pub const MAX_ORDER: f64 = 4.0;

/// The largest resolution [`Convergence::needed`] reports.
pub const MAX_NEEDED: u32 = 1000;

/// Mean and standard error of the mean (two values or more), in the given order.
fn mean_se(xs: &[f64]) -> (f64, Option<f64>) {
    let (m, sd) = super::mean_std(xs);
    (m, sd.map(|s| s / (xs.len() as f64).sqrt()))
}

/// The convergence of observable `name` at strain `j` over `points`, each a resolution and
/// its networks' observables (any order). `profile_networks`: the networks a figure of the
/// profile averages over, for the tolerance.
pub fn convergence(
    points: &[(u32, &[NetworkRows])],
    j: usize,
    o: Obs,
    profile_networks: usize,
) -> Option<Convergence> {
    let mut points: Vec<(u32, &[NetworkRows])> = points.to_vec();
    points.sort_by_key(|p| p.0);
    let (seeds, per) = paired(&points, j, o)?;
    let stats: Vec<(f64, Option<f64>)> = per.iter().map(|v| mean_se(v)).collect();
    let means: Vec<f64> = stats.iter().map(|s| s.0).collect();
    let k = points.len();
    let extrapolated = (k >= 3)
        .then(|| {
            let h = |i: usize| 1.0 / (f64::from(points[i].0) + 1.0);
            richardson(
                [h(k - 3), h(k - 2), h(k - 1)],
                [means[k - 3], means[k - 2], means[k - 1]],
            )
        })
        .flatten();
    let measured_order = extrapolated.map(|e| e.0);
    // Extrapolated only from an order a discretized bending energy can have: a smooth bent
    // piece converges as h^2, and an order outside [MIN_ORDER, MAX_ORDER] says the three
    // finest are not yet in the asymptotic range (there the weight w = h3^p/(h2^p - h3^p)
    // grows without bound and the "continuum" is mostly the last difference, magnified).
    let extrapolated = extrapolated.filter(|e| (MIN_ORDER..=MAX_ORDER).contains(&e.0));
    // The reference, network by network: the same linear combination of its values.
    let reference: Vec<f64> = match extrapolated {
        Some((_, w)) => (0..seeds.len())
            .map(|s| per[k - 1][s] + w * (per[k - 1][s] - per[k - 2][s]))
            .collect(),
        None => per[k - 1].clone(),
    };
    let (r, r_se) = mean_se(&reference);
    if r == 0.0 {
        return None;
    }
    // Relative error of resolution i: mean f_i / mean ref - 1, its standard error that of
    // the per-network f_i - (1 + e) ref (the delta method, paired).
    let errors: Vec<(f64, Option<f64>)> = per
        .iter()
        .map(|v| {
            let e = mean_se(v).0 / r - 1.0;
            let d: Vec<f64> = v
                .iter()
                .zip(&reference)
                .map(|(x, y)| x - (1.0 + e) * y)
                .collect();
            (e, mean_se(&d).1.map(|s| s / r.abs()))
        })
        .collect();
    // With an extrapolation, the standard errors by the jackknife over networks: each
    // network left out in turn, the order, weight and continuum recomputed from the others,
    // so that the noise of the fitted weight is in them (the delta method above holds the
    // weight fixed). Kept where every leave-one-out extrapolation is accepted.
    let (r_se, errors) = match extrapolated {
        Some(_) if seeds.len() >= 3 => {
            jackknife(&per, &points, k).map_or((r_se, errors.clone()), |(c_se, e_se)| {
                let errors = errors
                    .iter()
                    .zip(e_se)
                    .map(|(e, se)| (e.0, Some(se)))
                    .collect();
                (Some(c_se), errors)
            })
        }
        _ => (r_se, errors),
    };
    // The noise a figure reads this number with: the reference's spread over networks, as a
    // standard error of a mean over the profile's networks, relative to it.
    let spread = mean_se(&reference)
        .1
        .map(|se| se * (seeds.len() as f64).sqrt());
    let tolerance =
        spread.map(|sd| TOLERANCE_SE * sd / (profile_networks.max(1) as f64).sqrt() / r.abs());
    // Against the finest m alone nothing is shown converged: its own error is 0 by
    // construction and the approach is not measured.
    let tolerance = tolerance.filter(|_| extrapolated.is_some());
    let midpoints: Vec<u32> = points.iter().map(|p| p.0).collect();
    let (converged, needed) =
        converged_at(&midpoints, &errors, tolerance, extrapolated.map(|e| e.0));
    Some(Convergence {
        midpoints,
        means,
        standard_errors: stats.iter().map(|s| s.1).collect(),
        networks: seeds.len(),
        order: measured_order,
        continuum: extrapolated.map(|_| (r, r_se)),
        errors,
        against_continuum: extrapolated.is_some(),
        converged,
        needed,
    })
}

/// The networks every resolution has a value of `o` for at strain `j`, in the first
/// resolution's order, and `per[i][k]`: network k at resolution i. None without one.
fn paired(points: &[(u32, &[NetworkRows])], j: usize, o: Obs) -> Option<(Vec<u64>, Vec<Vec<f64>>)> {
    let c = o.index();
    let value = |nets: &[NetworkRows], seed: u64| -> Option<f64> {
        nets.iter().find(|n| n.seed == seed)?.rows.get(j)?.values[c]
    };
    let seeds: Vec<u64> = points
        .first()?
        .1
        .iter()
        .map(|n| n.seed)
        .filter(|&s| points.iter().all(|(_, nets)| value(nets, s).is_some()))
        .collect();
    if seeds.is_empty() {
        return None;
    }
    let per = points
        .iter()
        .map(|(_, nets)| seeds.iter().filter_map(|&s| value(nets, s)).collect())
        .collect();
    Some((seeds, per))
}

/// The first resolution (of `midpoints`, ascending) whose relative error is within
/// `tolerance`; where none is and an order `p` was accepted, the m from which the fitted law
/// e_finest ((m_finest + 1)/(m + 1))^p would be (at most [`MAX_NEEDED`]).
fn converged_at(
    midpoints: &[u32],
    errors: &[(f64, Option<f64>)],
    tolerance: Option<f64>,
    order: Option<f64>,
) -> (Option<u32>, Option<u32>) {
    let converged = tolerance.and_then(|tol| {
        midpoints
            .iter()
            .zip(errors)
            .find(|(_, e)| e.0.abs() <= tol)
            .map(|(m, _)| *m)
    });
    let k = midpoints.len();
    let needed = match (converged, order, tolerance) {
        (None, Some(p), Some(tol)) if tol > 0.0 => {
            let e = errors[k - 1].0.abs();
            let n_finest = f64::from(midpoints[k - 1]) + 1.0;
            let n = n_finest * (e / tol).powf(1.0 / p);
            Some((n.ceil() - 1.0).clamp(1.0, f64::from(MAX_NEEDED)) as u32)
        }
        _ => None,
    };
    (converged, needed)
}

/// Jackknife standard errors of the continuum estimate and of each resolution's relative
/// error against it (`per[i][k]`: network k at resolution i); None where a leave-one-out
/// extrapolation is not accepted.
fn jackknife(
    per: &[Vec<f64>],
    points: &[(u32, &[NetworkRows])],
    k: usize,
) -> Option<(f64, Vec<f64>)> {
    let n = per[0].len();
    let h = |i: usize| 1.0 / (f64::from(points[i].0) + 1.0);
    let mut continua = Vec::with_capacity(n);
    let mut errors: Vec<Vec<f64>> = vec![Vec::with_capacity(n); per.len()];
    for out in 0..n {
        let mean = |v: &[f64]| {
            let kept: Vec<f64> = (0..n).filter(|&s| s != out).map(|s| v[s]).collect();
            kept.iter().sum::<f64>() / kept.len() as f64
        };
        let means: Vec<f64> = per.iter().map(|v| mean(v)).collect();
        let (p, w) = richardson(
            [h(k - 3), h(k - 2), h(k - 1)],
            [means[k - 3], means[k - 2], means[k - 1]],
        )?;
        if !(MIN_ORDER..=MAX_ORDER).contains(&p) {
            return None;
        }
        let f0 = means[k - 1] + w * (means[k - 1] - means[k - 2]);
        if f0 == 0.0 {
            return None;
        }
        continua.push(f0);
        for (i, m) in means.iter().enumerate() {
            errors[i].push(m / f0 - 1.0);
        }
    }
    let se = |xs: &[f64]| {
        let m = xs.iter().sum::<f64>() / n as f64;
        ((n as f64 - 1.0) / n as f64 * xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>()).sqrt()
    };
    Some((se(&continua), errors.iter().map(|e| se(e)).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collapse::{ObsRow, OBSERVABLES};

    #[test]
    fn richardson_recovers_the_order_and_limit_of_a_power_law() {
        // f = 2 + 3 h^1.5 at h = 1/2, 1/4, 1/5 (m = 1, 3, 4).
        let h = [0.5, 0.25, 0.2];
        let f = h.map(|x: f64| 2.0 + 3.0 * x.powf(1.5));
        let (p, w) = richardson(h, f).unwrap();
        assert!((p - 1.5).abs() < 1e-9, "{p}");
        let limit = f[2] + w * (f[2] - f[1]);
        assert!((limit - 2.0).abs() < 1e-9, "{limit}");
        // Differences of both signs: not in the asymptotic range.
        assert!(richardson(h, [1.0, 1.2, 1.1]).is_none());
        assert!(richardson(h, [1.0, 1.0, 1.0]).is_none());
    }

    fn nets(m: u32, values: &[f64]) -> Vec<NetworkRows> {
        let g = Obs::G.index();
        values
            .iter()
            .enumerate()
            .map(|(s, &v)| {
                let mut row = ObsRow {
                    gamma: 1e-5,
                    converged: true,
                    values: [None; OBSERVABLES.len()],
                };
                // Each network its own continuum value, the same discretization law.
                row.values[g] = Some(v * (1.0 - 0.4 / f64::from(m + 1).powi(2)));
                NetworkRows {
                    seed: s as u64 + 1,
                    rows: vec![row],
                }
            })
            .collect()
    }

    #[test]
    fn convergence_measures_order_two_and_the_error_of_one_midpoint() {
        let continuum = [1.0, 1.1, 0.9, 1.05];
        let at: Vec<(u32, Vec<NetworkRows>)> =
            [1, 2, 3, 4].map(|m| (m, nets(m, &continuum))).into();
        let points: Vec<(u32, &[NetworkRows])> =
            at.iter().map(|(m, n)| (*m, n.as_slice())).collect();
        let c = convergence(&points, 0, Obs::G, 8).unwrap();
        assert!((c.order.unwrap() - 2.0).abs() < 1e-9);
        let mean = continuum.iter().sum::<f64>() / 4.0;
        assert!((c.continuum.unwrap().0 - mean).abs() < 1e-9);
        // Every network on the same law: the jackknife of the extrapolated mean is the
        // standard error of the mean of their continuum values.
        let sd = (continuum.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
        let se = c.continuum.unwrap().1.unwrap();
        assert!((se - sd / 2.0).abs() < 1e-9, "{se} against {}", sd / 2.0);
        // m = 1: 0.4/4 = 10% too soft, exactly, network by network (no spread of the error).
        assert!((c.errors[0].0 + 0.1).abs() < 1e-9, "{:?}", c.errors);
        assert!(c.errors[0].1.unwrap() < 1e-9);
        // The spread of the networks is 8%, its standard error at 8 networks 2.8%, half of
        // it 1.4%: m = 4 (1.6%) is not within it, so no resolution of these is converged;
        // the law 0.4/(m + 1)^2 is within 1.4% from m + 1 = 5.3 on: m = 5.
        assert_eq!(c.converged, None);
        assert_eq!(c.needed, Some(5));
        let c = convergence(&points, 0, Obs::G, 2).unwrap();
        // At 2 networks the tolerance is 2.9%: m = 3 (2.5%) meets it.
        assert_eq!(c.converged, Some(3));
    }

    #[test]
    fn regimes_follow_the_mean_ratio() {
        let ratio = Obs::NegRatio.index();
        let rows: Vec<SeriesRow> = [0.01, 0.05, 0.2, 0.8, 0.5]
            .iter()
            .enumerate()
            .map(|(j, &x)| {
                let mut mean = [None; OBSERVABLES.len()];
                mean[ratio] = Some(x);
                SeriesRow {
                    gamma: j as f64,
                    n: 1,
                    n_runs: 1,
                    mean,
                    std: [None; OBSERVABLES.len()],
                    count: [1; OBSERVABLES.len()],
                }
            })
            .collect();
        let r = regime_strains(&rows);
        assert_eq!(
            r,
            vec![
                (Regime::Linear, 0),
                (Regime::Onset, 2),
                (Regime::Peak, 3),
                (Regime::Large, 3)
            ]
        );
        // Two strains have no central difference: the last.
        assert_eq!(regime_strains(&rows[..2]).last(), Some(&(Regime::Large, 1)));
    }
}
