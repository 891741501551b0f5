//! The cost model: the core-seconds a shear run takes, from its network's degrees of freedom,
//! kappa/mu and its strains. A run's cost is its Newton iterations times the seconds of one
//! iteration; both are measured, not assumed:
//!
//! - the seconds of one iteration (a Hessian assembly, its sparse Cholesky factorization and
//!   solve, the line search) grow as a power of the degrees of freedom of the network at the
//!   paper's m = 1, `s0 (dof_1/1e4)^p`, fitted over m = 1 runs by least squares in logs, each
//!   run weighted by its iterations (the fit is of where the seconds go): the
//!   crosslinks' graph sets the factor's fill; the midpoints of a finer network are chains
//!   between crosslinks, eliminated without fill, whose work grows with their number, not as
//!   the fill does: an iteration at m midpoints takes `((m + 1) / 2)^u` times that at m = 1
//!   (u fitted where the calibration has runs at m > 1; 1 where it has none, the chains'
//!   work in proportion to the sub-segments of a stretch between crosslinks);
//! - the iterations of one strain step depend on kappa/mu and on the strain (3-4 a step in
//!   linear response, tens to a hundred where filaments buckle and realign): a table of the
//!   mean iterations per step by decade of kappa/mu and half-decade of |gamma|, interpolated
//!   in log kappa, and scaled by the step's size against the calibration's as
//!   `(dln gamma / dln gamma_cal)^q`, with q fitted to the calibration's grids;
//! - a finer discretization takes more iterations per step: the table is of the paper's
//!   model (m = 1 midpoint per inter-crosslink segment), and a run at m midpoints takes
//!   `((m + 1) / 2)^r` times as many, with r fitted where the calibration has runs at m > 1
//!   (the ratio of the segments per inter-crosslink stretch to the paper's).
//!
//! The calibration is `assets/cost.toml`, fitted from the shear runs of a cache by
//! `mikado cost --fit` (which also prints how well it predicts each run it was fitted on).

use crate::network::generate::{estimated_size, GenerateParams};
use crate::shear::run_files::read_run;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod saved;

/// The calibration the tool ships with.
const BUILTIN: &str = include_str!("../../assets/cost.toml");

/// How `fitted` names the calibration whose seconds of an iteration a model took.
const SECONDS_FROM: &str = "; the seconds of an iteration from ";

/// Degrees of freedom the iteration time is quoted at.
const DOF_UNIT: f64 = 1e4;

/// The exponents the fit tries for how a step's iterations grow with its size in ln gamma,
/// `(d / step)^q`: q from 0 to 1.5 in steps of 0.05 (q = 0: a step costs the same
/// iterations however large; q = 1: the iterations follow the strain traversed). A larger
/// step never takes fewer iterations: where the calibration's grids belong to different
/// networks, a fit below 0 would be theirs, not the step's.
const STEP_EXPONENTS: std::ops::RangeInclusive<i32> = 0..=30;

/// The exponents the fit tries for the midpoints factor `((m + 1) / 2)^r`: r from 0 to 2
/// in steps of 0.05 (r = 0: the iterations do not depend on the discretization).
const MIDPOINT_EXPONENTS: std::ops::RangeInclusive<i32> = 0..=40;

/// The first half-decade bin of |gamma|: its lower edge, log10.
const GAMMA_FROM: f64 = -6.0;
/// Bins per decade of |gamma|.
const GAMMA_BINS_PER_DECADE: f64 = 2.0;
/// Number of bins: |gamma| from 1e-6 to 10.
const GAMMA_BINS: usize = 14;

/// The fitted model (`assets/cost.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostModel {
    /// What it was fitted on: the date, the cache's runs and their iterations.
    pub fitted: String,
    pub runs: usize,
    pub iterations: u64,
    /// Seconds of one Newton iteration at 1e4 degrees of freedom, and the exponent of the
    /// degrees of freedom.
    pub seconds_per_iteration: f64,
    pub dof_exponent: f64,
    /// The calibration runs' median step in ln gamma, and the exponent of a step's size in
    /// its iterations (fitted where the calibration has several grids).
    pub step: f64,
    pub step_exponent: f64,
    /// The exponent r of the midpoints factor `((m + 1) / 2)^r` of a run's iterations (0 in
    /// a calibration fitted on m = 1 runs alone, or written before it was modelled).
    #[serde(default)]
    pub midpoints_exponent: f64,
    /// The exponent u of the midpoints factor `((m + 1) / 2)^u` of an iteration's seconds,
    /// beside the seconds at the m = 1 network's degrees of freedom (1 where nothing measured
    /// it: a chain's work in proportion to its sub-segments).
    #[serde(default = "one")]
    pub midpoints_seconds_exponent: f64,
    /// Mean iterations per step at m = 1, by decade of kappa/mu.
    pub kappa: Vec<KappaRow>,
}

/// The mean iterations per step at one decade of kappa/mu, by half-decade of |gamma| from
/// 1e-6 (NaN: no step of the calibration there).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KappaRow {
    pub log10_kappa: i32,
    pub per_step: Vec<f64>,
}

/// One measured run: what the model reads, and what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredRun {
    pub label: String,
    /// The network's box width W and filament length L.
    pub size: (f64, f64),
    pub dof: f64,
    /// The degrees of freedom of the same network at m = 1, the paper's model (`paper_dof`):
    /// what an iteration's seconds are fitted against.
    pub dof_paper: f64,
    /// Midpoints per inter-crosslink segment (the discretization; 1 is the paper's model).
    pub midpoints: u32,
    pub kappa_over_mu: f64,
    pub gammas: Vec<f64>,
    pub iterations: Vec<u64>,
    pub seconds: Vec<f64>,
}

/// The degrees of freedom the model reads for a network: two per node of its estimated
/// size (the planner's, before the network exists).
pub fn dof(g: &GenerateParams) -> f64 {
    2.0 * estimated_size(g).1
}

/// The degrees of freedom the model prices an iteration by: those of the network `g` at
/// m = 1 (the crosslinks and one midpoint per segment), whose factorization's fill grows with
/// the crosslinks' graph; the midpoints of a finer network enter by their own factor.
pub fn paper_dof(g: &GenerateParams) -> f64 {
    dof(&GenerateParams {
        midpoints: 1,
        ..g.clone()
    })
}

fn one() -> f64 {
    1.0
}

/// How many times the iterations at `midpoints` are those at m = 1, for exponent `r`.
fn midpoints_factor(midpoints: u32, r: f64) -> f64 {
    ((f64::from(midpoints) + 1.0) / 2.0).powf(r)
}

fn gamma_bin(g: f64) -> Option<usize> {
    let x = (g.abs().log10() - GAMMA_FROM) * GAMMA_BINS_PER_DECADE;
    (x.is_finite()).then(|| (x.max(0.0) as usize).min(GAMMA_BINS - 1))
}

/// The size in ln |gamma| of each step of `gammas` (the first: that of the second).
fn steps_of(gammas: &[f64]) -> Vec<f64> {
    let mut d: Vec<f64> = gammas
        .windows(2)
        .map(|w| (w[1].abs() / w[0].abs()).ln().abs())
        .collect();
    if let Some(&first) = d.first() {
        d.insert(0, first);
    } else if !gammas.is_empty() {
        d.push(0.0);
    }
    d
}

/// Too few network sizes to fit the cost of an iteration against the degrees of freedom.
#[derive(Debug, thiserror::Error)]
#[error("{runs} runs at m = 1 with iterations, on {sizes} network size(s): the fit needs m = 1 runs on at least two sizes")]
pub struct FitError {
    pub runs: usize,
    pub sizes: &'static str,
}

impl CostModel {
    /// The calibration the tool ships with.
    pub fn builtin() -> CostModel {
        toml::from_str(BUILTIN).expect("assets/cost.toml is a cost model")
    }

    /// Seconds of one Newton iteration on a network of `midpoints` whose m = 1 network has
    /// `dof_paper` degrees of freedom.
    pub fn iteration_seconds(&self, dof_paper: f64, midpoints: u32) -> f64 {
        self.seconds_per_iteration
            * (dof_paper / DOF_UNIT).powf(self.dof_exponent)
            * midpoints_factor(midpoints, self.midpoints_seconds_exponent)
    }

    /// Mean iterations of a step at strain `gamma` and kappa/mu `k`, at the calibration's step:
    /// the table's bin, interpolated linearly in log10 kappa between the nearest decades that
    /// have it (the nearest one beyond the table's range); a bin no decade has takes the
    /// nearest bin one has.
    pub fn step_iterations(&self, k: f64, gamma: f64) -> f64 {
        let Some(bin) = gamma_bin(gamma) else {
            return 0.0;
        };
        let lk = k.log10();
        let at = |b: usize| -> Option<f64> {
            let rows: Vec<(f64, f64)> = self
                .kappa
                .iter()
                .filter_map(|r| {
                    let v = *r.per_step.get(b)?;
                    v.is_finite().then_some((f64::from(r.log10_kappa), v))
                })
                .collect();
            let below = rows.iter().filter(|r| r.0 <= lk).last();
            let above = rows.iter().find(|r| r.0 >= lk);
            match (below, above) {
                (Some(a), Some(b)) if b.0 > a.0 => {
                    Some(a.1 + (b.1 - a.1) * (lk - a.0) / (b.0 - a.0))
                }
                (Some(a), _) => Some(a.1),
                (None, Some(b)) => Some(b.1),
                (None, None) => None,
            }
        };
        (0..GAMMA_BINS)
            .flat_map(|d| [bin.checked_sub(d), Some(bin + d)])
            .flatten()
            .filter(|&b| b < GAMMA_BINS)
            .find_map(at)
            .unwrap_or(0.0)
    }

    /// The estimated Newton iterations of a run at kappa/mu `k` on a network of `midpoints`
    /// over the strains `gammas`.
    pub fn run_iterations(&self, k: f64, midpoints: u32, gammas: &[f64]) -> f64 {
        let finer = midpoints_factor(midpoints, self.midpoints_exponent);
        gammas
            .iter()
            .zip(steps_of(gammas))
            .map(|(&g, d)| {
                let scale = if self.step > 0.0 && d > 0.0 {
                    (d / self.step).powf(self.step_exponent)
                } else {
                    1.0
                };
                // Every step takes at least one iteration (a gradient and a factorization).
                (self.step_iterations(k, g) * scale * finer).max(1.0)
            })
            .fold(0.0, |a, b| a + b)
    }

    /// The estimated core-seconds of a run on a network of `midpoints` whose m = 1 network
    /// has `dof_paper` degrees of freedom (`paper_dof`), at kappa/mu `k` over the strains
    /// `gammas`.
    pub fn run_seconds(&self, dof_paper: f64, midpoints: u32, k: f64, gammas: &[f64]) -> f64 {
        self.run_iterations(k, midpoints, gammas) * self.iteration_seconds(dof_paper, midpoints)
    }

    /// This model with the iteration time (seconds at 1e4 degrees of freedom and their
    /// exponent) of `other`, whose provenance is added to `fitted`: the iterations of these
    /// runs, priced at another calibration's seconds.
    pub fn with_iteration_time_of(self, other: &CostModel) -> CostModel {
        // An earlier replacement of the seconds is replaced with them.
        let own = self.fitted.split(SECONDS_FROM).next().unwrap_or_default();
        CostModel {
            fitted: format!("{own}{SECONDS_FROM}{}", other.fitted),
            seconds_per_iteration: other.seconds_per_iteration,
            dof_exponent: other.dof_exponent,
            midpoints_seconds_exponent: other.midpoints_seconds_exponent,
            ..self
        }
    }

    /// Fit the model to `runs` (at m = 1, at least two network sizes).
    pub fn fit(runs: &[MeasuredRun], fitted: &str) -> Result<CostModel, FitError> {
        // ln of the seconds of a run's iteration, and its iterations, for the runs that took
        // any.
        let per_iteration = |r: &MeasuredRun| {
            let it: u64 = r.iterations.iter().sum();
            let s: f64 = r.seconds.iter().fold(0.0, |a, b| a + b);
            (it > 0 && s > 0.0).then(|| ((s / it as f64).ln(), it as f64))
        };
        // The iteration time: ln(seconds / iterations) on ln(dof / 1e4) over the m = 1 runs,
        // each weighted by its iterations: the fit is of where the seconds go, not of the
        // many short runs (3 strains, a few iterations) whose setup (the ordering, the
        // symbolic factorization) weighs on each of their few iterations.
        let pts: Vec<(f64, f64, f64)> = runs
            .iter()
            .filter(|r| r.midpoints == 1)
            .filter_map(|r| {
                let (y, w) = per_iteration(r)?;
                Some(((r.dof_paper / DOF_UNIT).ln(), y, w))
            })
            .collect();
        let w: f64 = pts.iter().map(|p| p.2).sum();
        let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / w;
        let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / w;
        let sxx = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum::<f64>() / w;
        if pts.len() < 2 || !(sxx > 1e-6) {
            return Err(FitError {
                runs: pts.len(),
                sizes: if sxx > 1e-6 { "several" } else { "one" },
            });
        }
        let p = pts
            .iter()
            .map(|q| q.2 * (q.0 - mx) * (q.1 - my))
            .sum::<f64>()
            / w
            / sxx;
        let s0 = (my - p * mx).exp();
        // The midpoints' factor of an iteration: ln of a finer run's iteration over the m = 1
        // law at its network's dof, on ln((m + 1) / 2), a line through the origin weighted
        // by the iterations too (1 where no run is finer).
        let finer_pts: Vec<(f64, f64, f64)> = runs
            .iter()
            .filter(|r| r.midpoints > 1)
            .filter_map(|r| {
                let law = s0.ln() + p * (r.dof_paper / DOF_UNIT).ln();
                let (y, w) = per_iteration(r)?;
                Some((midpoints_factor(r.midpoints, 1.0).ln(), y - law, w))
            })
            .collect();
        let u = if finer_pts.is_empty() {
            1.0
        } else {
            finer_pts.iter().map(|q| q.2 * q.0 * q.1).sum::<f64>()
                / finer_pts.iter().map(|q| q.2 * q.0 * q.0).sum::<f64>()
        };
        let mut steps: Vec<f64> = runs
            .iter()
            .flat_map(|r| steps_of(&r.gammas).into_iter().skip(1))
            .collect();
        steps.sort_by(f64::total_cmp);
        let step = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
        // The table at each trial pair of exponents (each step's iterations brought to the
        // median step and to m = 1), and the pair whose model best predicts the runs'
        // iterations (least squares in logs); ties to the smallest q, then r. Without runs at
        // m > 1 nothing measures r: it stays 0.
        let finer = runs.iter().any(|r| r.midpoints != 1);
        let rs: Vec<f64> = if finer {
            MIDPOINT_EXPONENTS.map(|i| f64::from(i) * 0.05).collect()
        } else {
            vec![0.0]
        };
        let pairs = STEP_EXPONENTS.flat_map(|i| rs.iter().map(move |&r| (f64::from(i) * 0.05, r)));
        let mut best: Option<(f64, CostModel)> = None;
        for (q, r) in pairs {
            let m = CostModel {
                fitted: fitted.to_string(),
                runs: runs.len(),
                iterations: runs.iter().flat_map(|r| &r.iterations).sum(),
                seconds_per_iteration: s0,
                dof_exponent: p,
                midpoints_seconds_exponent: u,
                step,
                step_exponent: q,
                midpoints_exponent: r,
                kappa: table(runs, step, q, r),
            };
            let err: f64 = runs
                .iter()
                .filter_map(|run| {
                    let it: u64 = run.iterations.iter().sum();
                    let est = m.run_iterations(run.kappa_over_mu, run.midpoints, &run.gammas);
                    (it > 0 && est > 0.0).then(|| (est / it as f64).ln().powi(2))
                })
                .fold(0.0, |a, b| a + b);
            // Ties to the smallest q, then the smallest r (both tried from 0 upwards).
            let better = best.as_ref().is_none_or(|(e, _)| err < *e - 1e-12);
            if better {
                best = Some((err, m));
            }
        }
        Ok(best.expect("at least one exponent").1)
    }
}

/// The mean iterations per step by decade of kappa/mu and bin of |gamma|, each step's
/// brought to the size `step` by `(step / d)^q` and to m = 1 by the midpoints factor of `r`.
fn table(runs: &[MeasuredRun], step: f64, q: f64, r_exp: f64) -> Vec<KappaRow> {
    let mut cells: std::collections::BTreeMap<i32, Vec<(f64, usize)>> = Default::default();
    for r in runs {
        let coarser = 1.0 / midpoints_factor(r.midpoints, r_exp);
        let row = cells
            .entry(r.kappa_over_mu.log10().round() as i32)
            .or_insert_with(|| vec![(0.0, 0); GAMMA_BINS]);
        for ((&g, &it), d) in r.gammas.iter().zip(&r.iterations).zip(steps_of(&r.gammas)) {
            if let Some(b) = gamma_bin(g) {
                let scale = if step > 0.0 && d > 0.0 {
                    (step / d).powf(q)
                } else {
                    1.0
                };
                row[b].0 += it as f64 * scale * coarser;
                row[b].1 += 1;
            }
        }
    }
    cells
        .into_iter()
        .map(|(log10_kappa, row)| KappaRow {
            log10_kappa,
            per_step: row
                .into_iter()
                .map(|(it, n)| if n > 0 { it / n as f64 } else { f64::NAN })
                .collect(),
        })
        .collect()
}

/// Every complete shear run of the cache at `root` that can be read, one per lineage (the
/// longest of the runs of one network, kappa and direction: a longer run holds the steps of
/// the shorter it continued), in the order of their keys.
pub fn measured_runs(root: &Path) -> Vec<MeasuredRun> {
    let store = super::store::Store::new(root);
    let mut keys: Vec<String> = std::fs::read_dir(root.join("shear"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    keys.sort();
    let mut best: std::collections::BTreeMap<(String, u64, bool), MeasuredRun> = Default::default();
    for key in keys {
        let super::store::Lookup::Cached(m) = store.lookup("shear", &key) else {
            continue;
        };
        let Some(net) = m.inputs.first() else {
            continue;
        };
        let Ok((meta, rows)) = read_run(&store.dir("shear", &key).join("run.csv")) else {
            continue;
        };
        let Some(g) = std::fs::read_to_string(store.dir("generate", net).join("network.toml"))
            .ok()
            .and_then(|t| toml::from_str::<NetworkSize>(&t).ok())
        else {
            continue;
        };
        let params = &meta.params;
        let run = MeasuredRun {
            label: m.label.clone(),
            size: (g.width, g.length),
            midpoints: g.midpoints,
            dof: dof(&params_of(&g)),
            dof_paper: paper_dof(&params_of(&g)),
            kappa_over_mu: params.kappa / params.mu,
            gammas: rows.iter().map(|r| r.gamma).collect(),
            iterations: rows.iter().map(|r| r.iterations).collect(),
            seconds: rows.iter().map(|r| r.seconds).collect(),
        };
        let id = (net.clone(), params.kappa.to_bits(), params.negative);
        if best
            .get(&id)
            .is_none_or(|b| b.gammas.len() < run.gammas.len())
        {
            best.insert(id, run);
        }
    }
    best.into_values().collect()
}

/// What the model reads of a network's `network.toml`.
#[derive(Deserialize)]
struct NetworkSize {
    width: f64,
    length: f64,
    target_density: f64,
    midpoints: u32,
}

/// The generation parameters the model reads a network's size from (its seed and merge
/// tolerance do not enter).
fn params_of(g: &NetworkSize) -> GenerateParams {
    GenerateParams {
        width: g.width,
        length: g.length,
        density: g.target_density,
        seed: 0,
        midpoints: g.midpoints,
        merge_tolerance: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 20 strains log-spaced from 1e-5 to 1 (a step of ln(1e5)/19).
    fn strains() -> Vec<f64> {
        (0..20)
            .map(|i| 1e-5 * 1e5f64.powf(i as f64 / 19.0))
            .collect()
    }

    /// A run whose iterations per step are `it(gamma)` and whose iteration takes
    /// s0 (dof/1e4)^p seconds, exactly.
    fn run(dof: f64, k: f64, it: impl Fn(f64) -> u64, s0: f64, p: f64) -> MeasuredRun {
        let gammas = strains();
        let iterations: Vec<u64> = gammas.iter().map(|&g| it(g)).collect();
        let per = s0 * (dof / DOF_UNIT).powf(p);
        MeasuredRun {
            label: format!("dof {dof} kappa {k:e}"),
            size: (7.0, 2.0),
            dof,
            dof_paper: dof,
            midpoints: 1,
            kappa_over_mu: k,
            seconds: iterations.iter().map(|&i| i as f64 * per).collect(),
            gammas,
            iterations,
        }
    }

    fn buckling(g: f64) -> u64 {
        if g < 1e-3 {
            3
        } else {
            40
        }
    }

    #[test]
    fn the_fit_recovers_the_iteration_time_and_the_iterations_it_was_built_with() {
        let runs = [
            run(1e4, 1e-5, buckling, 0.02, 1.4),
            run(4e4, 1e-5, buckling, 0.02, 1.4),
            run(1.6e5, 1e-5, buckling, 0.02, 1.4),
            run(1e4, 1e-3, |_| 2, 0.02, 1.4),
        ];
        let m = CostModel::fit(&runs, "test").unwrap();
        assert!((m.seconds_per_iteration - 0.02).abs() < 1e-12, "{m:?}");
        assert!((m.dof_exponent - 1.4).abs() < 1e-12, "{m:?}");
        // Every run, predicted on the strains it was measured on, costs what it cost.
        for r in &runs {
            let measured: f64 = r.seconds.iter().sum();
            let est = m.run_seconds(r.dof, r.midpoints, r.kappa_over_mu, &r.gammas);
            assert!(
                (est / measured - 1.0).abs() < 1e-9,
                "{}: {est} {measured}",
                r.label
            );
        }
        // Between the two decades of kappa, in the buckling regime: the mean in log kappa.
        let mid = m.step_iterations(1e-4, 0.1);
        assert!((mid - 21.0).abs() < 1e-9, "{mid}");
        // Beyond the table's decades: the nearest.
        assert_eq!(m.step_iterations(1e-8, 0.1), 40.0);
        assert_eq!(m.step_iterations(1.0, 0.1), 2.0);
        // A strain bin no run reached takes the nearest one that has steps.
        assert_eq!(m.step_iterations(1e-5, 5.0), 40.0);
    }

    #[test]
    fn the_step_exponent_is_fitted_from_runs_on_two_grids() {
        // 40 iterations a step on the coarse grid, 40 x 0.5^0.5 on one of half the step:
        // the fit finds q = 0.5 and prices each grid as measured.
        let fine: Vec<f64> = (0..39)
            .map(|i| 1e-5 * 1e5f64.powf(i as f64 / 38.0))
            .collect();
        let on_fine = |dof: f64| {
            let mut r = run(dof, 1e-5, |_| 0, 0.02, 1.0);
            r.gammas = fine.clone();
            r.iterations = vec![28; fine.len()];
            r.seconds = vec![28.0 * 0.02 * dof / DOF_UNIT; fine.len()];
            r
        };
        let runs = [
            run(1e4, 1e-5, |_| 40, 0.02, 1.0),
            run(2e4, 1e-5, |_| 40, 0.02, 1.0),
            on_fine(1e4),
            on_fine(2e4),
        ];
        let m = CostModel::fit(&runs, "test").unwrap();
        assert!((m.step_exponent - 0.5).abs() < 0.051, "{}", m.step_exponent);
        for r in &runs {
            let it: u64 = r.iterations.iter().sum();
            let est = m.run_iterations(1e-5, 1, &r.gammas);
            assert!(
                (est / it as f64 - 1.0).abs() < 0.05,
                "{}: {est} {it}",
                r.label
            );
        }
        // No step is free: a grid a million times finer still costs an iteration a step.
        let tiny: Vec<f64> = (0..1000).map(|i| 1e-5 * (1.0 + 1e-9 * i as f64)).collect();
        assert!(m.run_iterations(1e-5, 1, &tiny) >= 1000.0);
    }

    #[test]
    fn the_midpoints_exponent_is_fitted_from_runs_at_two_resolutions() {
        // The same networks at m = 4 take 1.5 times the iterations of m = 1 at every step:
        // r = ln 1.5 / ln 2.5 = 0.4425, which the fit's grid of 0.05 brackets; each run is
        // then priced within the grid's error (2.5^0.0075 - 1 = 0.7%), and the table is of
        // m = 1.
        let at = |dof: f64, m: u32| {
            let mut r = run(dof, 1e-5, |g| if g < 1e-3 { 4 } else { 40 }, 0.02, 1.4);
            if m == 4 {
                r.midpoints = 4;
                r.iterations = r.iterations.iter().map(|&i| i * 3 / 2).collect();
                let per = 0.02 * (dof / DOF_UNIT).powf(1.4);
                r.seconds = r.iterations.iter().map(|&i| i as f64 * per).collect();
            }
            r
        };
        let runs = [at(1e4, 1), at(4e4, 1), at(1e4, 4), at(4e4, 4)];
        let m = CostModel::fit(&runs, "test").unwrap();
        let r = 1.5f64.ln() / 2.5f64.ln();
        assert!((m.midpoints_exponent - r).abs() <= 0.025 + 1e-12, "{m:?}");
        for run in &runs {
            let it: u64 = run.iterations.iter().sum();
            let est = m.run_iterations(1e-5, run.midpoints, &run.gammas);
            assert!(
                (est / it as f64 - 1.0).abs() < 0.01,
                "{}: {est} {it}",
                run.label
            );
        }
        assert!((m.step_iterations(1e-5, 0.1) - 40.0).abs() < 0.4, "{m:?}");
        // On m = 1 runs alone nothing measures it.
        let coarse = CostModel::fit(&runs[..2], "test").unwrap();
        assert_eq!(coarse.midpoints_exponent, 0.0);
    }

    #[test]
    fn the_seconds_of_a_finer_iteration_are_fitted_beside_the_m1_law() {
        // m = 1 runs on two sizes fix s0 and p; runs at m = 3 on the same networks (twice the
        // sub-segments of m = 1) whose iterations take 2^0.8 times the law at the m = 1
        // dof: the fit finds u = 0.8, and prices them as measured.
        let s0 = 0.02;
        let p = 1.5;
        let at = |dof: f64, m: u32| {
            let mut r = run(dof, 1e-5, buckling, s0, p);
            if m > 1 {
                r.midpoints = m;
                r.dof = dof * 2.2;
                let per = s0 * (dof / DOF_UNIT).powf(p) * 2f64.powf(0.8);
                r.seconds = r.iterations.iter().map(|&i| i as f64 * per).collect();
            }
            r
        };
        let runs = [at(1e4, 1), at(4e4, 1), at(1e4, 3), at(4e4, 3)];
        let m = CostModel::fit(&runs, "test").unwrap();
        assert!((m.dof_exponent - p).abs() < 1e-9, "{m:?}");
        assert!((m.midpoints_seconds_exponent - 0.8).abs() < 1e-9, "{m:?}");
        let fine = &runs[3];
        let per = m.iteration_seconds(fine.dof_paper, fine.midpoints);
        let measured = fine.seconds[0] / fine.iterations[0] as f64;
        assert!((per / measured - 1.0).abs() < 1e-9, "{per} {measured}");
        // Fitted on m = 1 alone, u is the chains' work in proportion to their sub-segments.
        let coarse = CostModel::fit(&runs[..2], "test").unwrap();
        assert_eq!(coarse.midpoints_seconds_exponent, 1.0);
        // A finer network's iterations are priced by its m = 1 network's dof, not its own.
        let g = GenerateParams {
            width: 7.0,
            length: 2.0,
            density: 13.0,
            seed: 1,
            midpoints: 4,
            merge_tolerance: 5e-5,
        };
        assert!(paper_dof(&g) < dof(&g));
        let m1 = GenerateParams { midpoints: 1, ..g };
        assert_eq!(paper_dof(&g), dof(&m1));
    }

    #[test]
    fn one_network_size_cannot_fit_the_iteration_time() {
        let runs = [
            run(1e4, 1e-5, buckling, 0.02, 1.4),
            run(1e4, 1e-3, |_| 2, 0.02, 1.4),
        ];
        let e = CostModel::fit(&runs, "test").unwrap_err();
        assert!(e.to_string().contains("at least two sizes"), "{e}");
    }

    #[test]
    fn the_shipped_calibration_is_a_model_fitted_on_runs() {
        let m = CostModel::builtin();
        assert!(m.runs > 0 && m.iterations > 0, "{m:?}");
        assert!(
            m.seconds_per_iteration > 0.0 && m.dof_exponent > 0.5,
            "{m:?}"
        );
        // Softer filaments take more iterations where they buckle (the calibration's own
        // measurement, not a number of this test).
        assert!(
            m.step_iterations(1e-7, 0.5) > m.step_iterations(1e-3, 0.5),
            "{m:?}"
        );
    }
}
