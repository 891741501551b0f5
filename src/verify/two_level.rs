//! The two-level estimate of an ensemble mean at a finer resolution (docs/claims.md, "The
//! claims at a converged resolution: the two-level reading", registered 2026-12-23): the
//! coarse model's mean over all of a series' networks, plus the mean paired correction
//! (fine minus coarse, network by network) over a subset of them,
//!
//!   Y = mean_{S0} y1 + mean_{S1} (y4 - y1),   S1 inside S0,
//!
//! unbiased for the fine ensemble's mean, E[y1] + E[y4 - y1] = E[y4] (Giles' multilevel
//! Monte Carlo with two levels). Its variance, with S1 inside S0 so that the two terms
//! share networks, is s1^2/n0 + sd^2/n1 + 2 c/n0 (s1^2 the variance of y1, sd^2 that of
//! the correction, c their covariance), estimated as the sum over two disjoint samples
//! (`estimate`), which cannot go negative.

use crate::collapse::networks::NetworkRows;
use crate::collapse::{ObsRow, SeriesMeta, SeriesRow};

/// One network of a series: its coarse value, and its fine value where it is a correction
/// network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paired {
    pub coarse: f64,
    pub fine: Option<f64>,
}

/// The two-level estimate of a mean.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoLevel {
    pub mean: f64,
    /// Its standard error (NaN with fewer than 2 correction networks).
    pub se: f64,
    /// Networks of the coarse level and of the correction.
    pub n0: usize,
    pub n1: usize,
    /// The mean correction, fine minus coarse, over the correction networks.
    pub correction: f64,
    /// Each network's value as the judges read it: its fine value where it has one, else its
    /// coarse value plus the mean correction; their mean is `mean`.
    pub imputed: Vec<f64>,
}

/// The sample mean and the sample (co)variance of paired values, in a fixed order.
fn mean(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, b| a + b) / x.len() as f64
}

fn covariance(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    x.iter()
        .zip(y)
        .fold(0.0, |a, (p, q)| a + (p - mx) * (q - my))
        / (x.len() as f64 - 1.0)
}

/// The two-level estimate over `networks` (S0, in the series' order); None without a
/// correction network.
pub fn estimate(networks: &[Paired]) -> Option<TwoLevel> {
    let coarse: Vec<f64> = networks.iter().map(|p| p.coarse).collect();
    let (c1, d): (Vec<f64>, Vec<f64>) = networks
        .iter()
        .filter_map(|p| Some((p.coarse, p.fine? - p.coarse)))
        .unzip();
    if d.is_empty() {
        return None;
    }
    let (n0, n1) = (coarse.len(), d.len());
    let correction = mean(&d);
    let mean0 = mean(&coarse);
    // Y = (1/n0) sum over R of y1 + (1/n1) sum over S1 of z, z = (n1/n0) y1 + d, with R the
    // networks of S0 outside S1: two disjoint samples, so Var Y = (n0 - n1) s1^2 / n0^2 +
    // s_z^2 / n1 (s1 over all of S0, s_z over S1). It is s1^2/n0 + sd^2/n1 + 2c/n0 in
    // expectation, but never negative, as that sum of three estimates can be.
    let se = if n1 < 2 {
        f64::NAN
    } else {
        let s1 = covariance(&coarse, &coarse);
        let w = n1 as f64 / n0 as f64;
        let z: Vec<f64> = c1.iter().zip(&d).map(|(y, d)| w * y + d).collect();
        let rest = (n0 - n1) as f64 / (n0 * n0) as f64;
        (rest * s1 + covariance(&z, &z) / n1 as f64).sqrt()
    };
    let imputed = networks
        .iter()
        .map(|p| p.fine.unwrap_or(p.coarse + correction))
        .collect();
    Some(TwoLevel {
        mean: mean0 + correction,
        se,
        n0,
        n1,
        correction,
        imputed,
    })
}

/// One point's networks at both resolutions: the coarse level on every network of the
/// point (S0), the fine level on its correction networks (S1, by seed).
#[derive(Clone, Debug, PartialEq)]
pub struct Levels {
    pub coarse: Vec<NetworkRows>,
    pub fine: Vec<NetworkRows>,
}

impl Levels {
    /// A per-network quantity `f` at both levels, network by network in S0's order, with
    /// its seed: its coarse value and, on S1, its fine value. Networks without a coarse value
    /// are left out; a correction network without a fine value counts as coarse alone.
    pub fn paired(&self, f: &dyn Fn(&NetworkRows) -> Option<f64>) -> Vec<(u64, Paired)> {
        self.coarse
            .iter()
            .filter_map(|n| {
                let fine = self.fine.iter().find(|m| m.seed == n.seed).and_then(f);
                Some((
                    n.seed,
                    Paired {
                        coarse: f(n)?,
                        fine,
                    },
                ))
            })
            .collect()
    }
}

/// A point judged at the fine resolution by the two-level estimate, owned: the rows and the
/// small-strain modulus of the estimate (mean; standard deviation the standard error times
/// sqrt(n1), and count n1, so that the standard error a judge takes, std/sqrt(count), is
/// the two-level one with the degrees of freedom of the correction), the networks as the
/// judges read them (`TwoLevel::imputed`, strain by strain and observable by observable),
/// and both levels for the per-network judges.
#[derive(Clone, Debug)]
pub struct Corrected {
    pub meta: SeriesMeta,
    pub rows: Vec<SeriesRow>,
    pub networks: Vec<NetworkRows>,
    pub levels: Levels,
}

impl Corrected {
    /// The corrected point as a series the claims judge, read as `source`.
    pub fn series<'a>(&'a self, source: super::Source, key: &'a str) -> super::Series<'a> {
        super::Series {
            source,
            key,
            meta: &self.meta,
            rows: &self.rows,
            networks: &self.networks,
            levels: Some(&self.levels),
        }
    }
}

/// Why a correction could not be paired with the point it corrects.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CorrectionError {
    #[error("the correction at {fine_m} midpoints (L/l_c = {fine_density}, kappa = {fine_kappa:e}) is not of the point at {coarse_m} midpoints (L/l_c = {coarse_density}, kappa = {coarse_kappa:e})")]
    OtherPoint {
        fine_m: u32,
        fine_density: f64,
        fine_kappa: f64,
        coarse_m: u32,
        coarse_density: f64,
        coarse_kappa: f64,
    },
    #[error("correction network {seed} at {m} midpoints is not among the point's seeds {seeds:?}")]
    NotAmongSeeds { seed: u64, m: u32, seeds: Vec<u64> },
    #[error("correction network {0} has no coarse run")]
    NoCoarseRun(u64),
    #[error("correction network {0}: its strains are not those of its coarse run")]
    OtherStrains(u64),
    #[error("the correction at {m} midpoints of L/l_c = {density}, kappa = {kappa:e} (seeds {seeds:?}) has no point at the profile's resolution to correct")]
    NoPoint {
        m: u32,
        density: f64,
        kappa: f64,
        seeds: Vec<u64>,
    },
}

/// The two-level estimate of a point at `fine`'s resolution from its `coarse` series over
/// every network and `fine`, the same point on some of them. The two must be one point (its
/// length, density, kappa and direction) on one grid, with the fine networks among the
/// coarse ones.
pub fn correct(
    coarse: (&SeriesMeta, &[SeriesRow], &[NetworkRows]),
    fine: (&SeriesMeta, &[NetworkRows]),
) -> Result<Corrected, CorrectionError> {
    let ((cm, crows, cnets), (fm, fnets)) = (coarse, fine);
    let same = cm.length == fm.length
        && cm.target_density == fm.target_density
        && cm.kappa == fm.kappa
        && cm.pair == fm.pair
        && cm.width == fm.width;
    if !same {
        return Err(CorrectionError::OtherPoint {
            fine_m: fm.midpoints,
            fine_density: fm.target_density,
            fine_kappa: fm.kappa,
            coarse_m: cm.midpoints,
            coarse_density: cm.target_density,
            coarse_kappa: cm.kappa,
        });
    }
    if let Some(s) = fm.seeds.iter().find(|s| !cm.seeds.contains(s)) {
        return Err(CorrectionError::NotAmongSeeds {
            seed: *s,
            m: fm.midpoints,
            seeds: cm.seeds.clone(),
        });
    }
    let levels = Levels {
        coarse: cnets.to_vec(),
        fine: fnets.to_vec(),
    };
    for n in &levels.fine {
        let grid = |r: &[ObsRow]| r.iter().map(|r| r.gamma.to_bits()).collect::<Vec<_>>();
        let Some(c) = levels.coarse.iter().find(|c| c.seed == n.seed) else {
            return Err(CorrectionError::NoCoarseRun(n.seed));
        };
        if grid(&n.rows) != grid(&c.rows) {
            return Err(CorrectionError::OtherStrains(n.seed));
        }
    }
    let mut rows = crows.to_vec();
    let mut networks = levels.coarse.clone();
    for (i, row) in rows.iter_mut().enumerate() {
        for c in 0..row.mean.len() {
            let paired = levels.paired(&|n| n.rows.get(i)?.values[c]);
            let pairs: Vec<Paired> = paired.iter().map(|p| p.1).collect();
            let t = estimate(&pairs).filter(|t| t.se.is_finite());
            row.mean[c] = t.as_ref().map(|t| t.mean);
            row.std[c] = t.as_ref().map(|t| t.se * (t.n1 as f64).sqrt());
            row.count[c] = t.as_ref().map_or(0, |t| t.n1);
            // The networks as the judges read them: the fine value on a correction network,
            // the coarse value plus the mean correction on any other; none without an estimate.
            for n in &mut networks {
                let Some(r) = n.rows.get_mut(i) else { continue };
                r.values[c] = t.as_ref().and_then(|t| {
                    let k = paired.iter().position(|p| p.0 == n.seed)?;
                    Some(t.imputed[k])
                });
            }
        }
    }
    let mut meta = cm.clone();
    meta.midpoints = fm.midpoints;
    let g = crate::collapse::Obs::G.index();
    let g0 = estimate(
        &levels
            .paired(&|n| n.rows.first()?.values[g])
            .into_iter()
            .map(|p| p.1)
            .collect::<Vec<_>>(),
    )
    .filter(|t| t.se.is_finite());
    meta.g0_mean = g0.as_ref().map(|t| t.mean);
    meta.g0_std = g0.as_ref().map(|t| t.se * (t.n1 as f64).sqrt());
    meta.g0_count = g0.as_ref().map_or(0, |t| t.n1);
    // The network-by-network bound G0 <= G_affine: the largest over every run, each at its
    // own resolution.
    meta.g0_over_affine_max = match (cm.g0_over_affine_max, fm.g0_over_affine_max) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    Ok(Corrected {
        meta,
        rows,
        networks,
        levels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    /// Uniform in (0, 1]: 53 random bits.
    fn uniform(r: &mut rand_chacha::ChaCha8Rng) -> f64 {
        ((r.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The fine values of the last `n1` networks as `f` of their coarse ones, none on the others.
    fn last(c: &[f64], n1: usize, f: impl Fn(f64) -> f64) -> Vec<Option<f64>> {
        let from = c.len() - n1;
        c.iter()
            .enumerate()
            .map(|(i, &x)| (i >= from).then(|| f(x)))
            .collect()
    }

    fn pairs(coarse: &[f64], fine: &[Option<f64>]) -> Vec<Paired> {
        coarse
            .iter()
            .zip(fine)
            .map(|(&coarse, &fine)| Paired { coarse, fine })
            .collect()
    }

    #[test]
    fn every_network_corrected_is_the_fine_mean_and_none_is_no_estimate() {
        let c = [1.0, 2.0, 4.0, 7.0];
        let f = [Some(1.5), Some(2.1), Some(4.9), Some(6.0)];
        let t = estimate(&pairs(&c, &f)).unwrap();
        assert!((t.mean - (1.5 + 2.1 + 4.9 + 6.0) / 4.0).abs() < 1e-15);
        assert_eq!(t.imputed, vec![1.5, 2.1, 4.9, 6.0]);
        // Then the variance formula is that of the fine values' mean:
        // s1^2 + sd^2 + 2c = var(y1 + d) = var(y4).
        let fine: Vec<f64> = f.iter().map(|x| x.unwrap()).collect();
        let var4 = covariance(&fine, &fine);
        assert!(
            (t.se - (var4 / 4.0).sqrt()).abs() < 1e-14,
            "{} {}",
            t.se,
            var4
        );
        assert!(estimate(&pairs(&c, &[None; 4])).is_none());
    }

    #[test]
    fn the_imputed_values_average_to_the_estimate_and_a_constant_shift_is_exact() {
        let c = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        // The fine model is the coarse one shifted by 0.25 on every network: the correction is
        // exact from any subset.
        let f = last(&c, 4, |x| x + 0.25);
        let t = estimate(&pairs(&c, &f)).unwrap();
        assert!((t.mean - (mean(&c) + 0.25)).abs() < 1e-14);
        assert!((mean(&t.imputed) - t.mean).abs() < 1e-14);
        assert!((t.correction - 0.25).abs() < 1e-15);
        // Its error is the coarse mean's (z = y1/2 + 0.25 on the corrected networks: the
        // variance of y1 over the two disjoint samples).
        let half: Vec<f64> = c[4..].iter().map(|y| 0.5 * y).collect();
        let var = 4.0 * covariance(&c, &c) / 64.0 + covariance(&half, &half) / 4.0;
        assert!((t.se - var.sqrt()).abs() < 1e-14, "{} {}", t.se, var.sqrt());
        assert_eq!((t.n0, t.n1), (8, 4));
        // A constant correction carries no noise: the error does not depend on its size.
        for shift in [0.0, 7.0, -3.0] {
            let g = last(&c, 4, |x| x + shift);
            let u = estimate(&pairs(&c, &g)).unwrap();
            assert!(
                (u.se - t.se).abs() < 1e-13,
                "shift {shift}: {} {}",
                u.se,
                t.se
            );
        }
    }

    /// The reviewer's case: the correction anticorrelated with y1 on the corrected networks
    /// (y4 = y1/2 there), the others alike. The plain sum s1^2/n0 + sd^2/n1 + 2c/n0 is
    /// negative here (-0.012); the error is the coarse part's alone, z being constant.
    /// A correction that is not of its point is refused, naming what differs: another
    /// point, a network the point does not have, or other strains than its coarse run's.
    #[test]
    fn a_correction_not_of_its_point_is_refused_by_what_differs() {
        use crate::collapse::OBSERVABLES;
        let meta = |m: u32, density: f64, seeds: Vec<u64>| SeriesMeta {
            kappa: 1e-5,
            mu: 1.0,
            length: 2.0,
            width: 7.0,
            target_density: density,
            midpoints: m,
            pair: true,
            seeds,
            measured_density: density,
            l_c: 2.0 / density,
            g_aff: 1.0,
            g_affine_measured: 1.0,
            g_affine_stretch: 1.0,
            g0_mean: None,
            g0_std: None,
            g0_count: 0,
            g0_over_affine_max: None,
        };
        let run = |seed: u64, gammas: &[f64]| NetworkRows {
            seed,
            rows: gammas
                .iter()
                .map(|&gamma| ObsRow {
                    gamma,
                    converged: true,
                    values: [Some(1.0); OBSERVABLES.len()],
                })
                .collect(),
        };
        let grid = [1e-3, 1e-2];
        let rows: Vec<SeriesRow> = grid
            .iter()
            .map(|&gamma| SeriesRow {
                gamma,
                n: 2,
                n_runs: 2,
                mean: [Some(1.0); OBSERVABLES.len()],
                std: [Some(0.0); OBSERVABLES.len()],
                count: [2; OBSERVABLES.len()],
            })
            .collect();
        let coarse_meta = meta(1, 13.0, vec![1, 2]);
        let coarse_nets = vec![run(1, &grid), run(2, &grid)];
        let coarse = (&coarse_meta, &rows[..], &coarse_nets[..]);
        let ok = meta(4, 13.0, vec![2]);
        assert!(correct(coarse, (&ok, &[run(2, &grid)])).is_ok());
        let other = meta(4, 15.0, vec![2]);
        assert!(matches!(
            correct(coarse, (&other, &[run(2, &grid)])),
            Err(CorrectionError::OtherPoint { .. })
        ));
        let stranger = meta(4, 13.0, vec![3]);
        assert_eq!(
            correct(coarse, (&stranger, &[run(3, &grid)])).err(),
            Some(CorrectionError::NotAmongSeeds {
                seed: 3,
                m: 4,
                seeds: vec![1, 2]
            })
        );
        assert_eq!(
            correct(coarse, (&ok, &[run(2, &[1e-3, 2e-2])])).err(),
            Some(CorrectionError::OtherStrains(2))
        );
        // Its seeds list one network, its rows another, which the point has no run of.
        let (lone_meta, lone_nets) = (meta(1, 13.0, vec![1, 2]), vec![run(1, &grid)]);
        assert_eq!(
            correct(
                (&lone_meta, &rows[..], &lone_nets[..]),
                (&ok, &[run(2, &grid)])
            )
            .err(),
            Some(CorrectionError::NoCoarseRun(2))
        );
    }

    #[test]
    fn the_standard_error_is_never_negative_where_the_plain_sum_of_estimates_is() {
        let c = [1.0, 1.0, 1.0, 1.0, 0.0, 2.0, 0.0, 2.0];
        let f = last(&c, 4, |y| 0.5 * y);
        let t = estimate(&pairs(&c, &f)).unwrap();
        let (s1, d, y1) = (
            covariance(&c, &c),
            [0.0, -1.0, 0.0, -1.0],
            [0.0, 2.0, 0.0, 2.0],
        );
        let plain = s1 / 8.0 + covariance(&d, &d) / 4.0 + 2.0 * covariance(&y1, &d) / 8.0;
        assert!(plain < 0.0, "{plain}");
        assert!((t.se - (4.0 * s1 / 64.0).sqrt()).abs() < 1e-15, "{}", t.se);
    }

    /// Unbiased, and its standard error the spread of the estimate: on 20,000 synthetic
    /// ensembles whose fine values are a noisy, network-correlated map of the coarse ones.
    #[test]
    fn unbiased_with_the_spread_its_standard_error_says() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (trials, n0, n1) = (20_000, 8, 4);
        let (mut sum, mut sum2, mut se2) = (0.0, 0.0, 0.0);
        let gauss = |r: &mut rand_chacha::ChaCha8Rng| -> f64 {
            // Box-Muller.
            let (u, v) = (uniform(r), uniform(r));
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        // y1 ~ 1 + 0.3 g, y4 = 1.2 y1 + 0.05 h: E[y4] = 1.2.
        for _ in 0..trials {
            let mut net = Vec::with_capacity(n0);
            for i in 0..n0 {
                let y1 = 1.0 + 0.3 * gauss(&mut rng);
                let y4 = 1.2 * y1 + 0.05 * gauss(&mut rng);
                net.push(Paired {
                    coarse: y1,
                    fine: (i >= n0 - n1).then_some(y4),
                });
            }
            let t = estimate(&net).unwrap();
            sum += t.mean;
            sum2 += t.mean * t.mean;
            se2 += t.se * t.se;
        }
        let m = sum / trials as f64;
        let var = sum2 / trials as f64 - m * m;
        // The mean within 4 standard errors of the trials' mean (sd about 0.13 / sqrt(2e4)).
        assert!((m - 1.2).abs() < 4.0 * (var / trials as f64).sqrt(), "{m}");
        // The mean squared standard error is the estimate's variance, within 5 %.
        assert!(
            (se2 / trials as f64 / var - 1.0).abs() < 0.05,
            "{} {var}",
            se2 / trials as f64
        );
    }
}
