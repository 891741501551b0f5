//! The `observe` and `collapse` stages' artifacts: what each reads from its inputs'
//! directories and writes into its own.

use super::networks::{read_networks, read_steps, write_networks, write_steps};
use super::networks::{NetworkRows, RunStep};
use super::{
    ensemble, g0_over_affine_max, g0_stats, observe, read_observations, write_observations,
    write_series, RunConstants, SeriesMeta, TableError,
};
use crate::hash::{read_toml, write_toml, FileError};
use crate::shear::run_files::{read_run, RunFileError};
use crate::stage::{Built, Stage};
use serde::Serialize;
use std::path::Path;

/// An observe or collapse artifact that could not be built: the file and what went wrong.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Run(#[from] RunFileError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    File(#[from] crate::hash::FileError),
    #[error("{0}")]
    Ensemble(String),
}

fn io_err(path: &Path, e: std::io::Error) -> BuildError {
    BuildError::File(FileError {
        path: path.to_path_buf(),
        line: None,
        msg: e.to_string(),
    })
}

/// Parameters of a collapse artifact: a point of a scene over its networks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointSpec {
    pub width: f64,
    pub length: f64,
    pub density: f64,
    pub kappa: f64,
    /// Midpoints between consecutive crosslinks (the networks' discretization).
    pub midpoints: u32,
    /// The series' strains: the first `points` of the profile's grid.
    pub points: usize,
    pub seeds: Vec<u64>,
    /// Sheared by -gamma (left out of the key when false, so keys of +gamma points stay).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub negative: bool,
    /// Each network sheared both ways, symmetrized (left out of the key when false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub pair: bool,
}

/// Parameters of an observe artifact: a run's first `points` strains (`pair`: of a +gamma and
/// a -gamma run of one network, symmetrized), its network's `seed` in the tables.
#[derive(Clone, Debug, PartialEq)]
pub struct ObserveSpec {
    pub points: usize,
    pub pair: bool,
    pub seed: u64,
}

/// The `observe` stage: one network's observables.
pub struct ObserveStage;

impl Stage for ObserveStage {
    const NAME: &'static str = "observe";
    const VERSION: u32 = 6;
    type Params = ObserveSpec;
    type Error = BuildError;
    /// Its inputs: the network, then its run (or its +gamma and -gamma runs).
    fn build(
        spec: &ObserveSpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, BuildError> {
        let runs: Vec<&Path> = inputs[1..].iter().map(|b| b.dir).collect();
        build_observe(&runs, spec.points, spec.seed, out)
    }
}

/// The `collapse` stage: a point's ensemble series and per-network tables.
pub struct CollapseStage;

impl Stage for CollapseStage {
    const NAME: &'static str = "collapse";
    const VERSION: u32 = 9;
    type Params = PointSpec;
    type Error = BuildError;
    /// Its inputs: the observe artifacts of its networks, in seed order.
    fn build(
        spec: &PointSpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, BuildError> {
        let dirs: Vec<&Path> = inputs.iter().map(|b| b.dir).collect();
        build_point(spec, &dirs, out)
    }
}

/// The observe artifact of the first `points` strains of one network's run in `runs[0]`,
/// or of its +gamma and -gamma runs in `runs[0]` and `runs[1]` symmetrized
/// (`shear::observe::symmetrize`): `observe.csv` and `constants.toml` in `out`, and the
/// runs' own steps in `steps.csv` (under the network's `seed`). The derived columns (K and B, finite differences) are
/// computed from those strains alone, so that they are what a run of exactly that window
/// has, whatever the run's own length.
fn build_observe(
    runs: &[&Path],
    points: usize,
    seed: u64,
    out: &Path,
) -> Result<String, BuildError> {
    let mut read = Vec::new();
    for dir in runs {
        let (meta, rows) = read_run(&dir.join("run.csv"))?;
        let steps: Vec<_> = rows.iter().take(points).map(|r| r.step()).collect();
        read.push((meta, steps));
    }
    let raw: Vec<RunStep> = read
        .iter()
        .flat_map(|(meta, steps)| steps.iter().map(move |s| RunStep::of(seed, meta, s)))
        .collect();
    write_steps(&out.join("steps.csv"), &raw)?;
    let (meta, steps) = match read.as_slice() {
        [one] => (&one.0, one.1.clone()),
        [plus, minus] => {
            if plus.0.network_sha256 != minus.0.network_sha256 {
                return Err(BuildError::Ensemble(format!(
                    "{} and {}: a +/-gamma pair must be one network",
                    runs[0].display(),
                    runs[1].display()
                )));
            }
            let s = crate::shear::observe::symmetrize(&plus.1, &minus.1).map_err(|e| {
                BuildError::Ensemble(format!(
                    "{} and {}: {e}",
                    runs[0].display(),
                    runs[1].display()
                ))
            })?;
            (&plus.0, s)
        }
        _ => {
            return Err(BuildError::Ensemble(format!(
                "{} runs: expected 1 or 2",
                runs.len()
            )))
        }
    };
    let rows = crate::shear::observe::rows(&steps);
    let c = RunConstants {
        kappa: meta.params.kappa,
        mu: meta.params.mu,
        length: meta.length,
        width: meta.width,
        l_c: meta.l_c,
        measured_density: meta.measured_density,
        g_aff: meta.g_aff,
        g_affine_measured: meta.g_affine_measured,
        g_affine_stretch: meta.g_affine_stretch,
        g0: rows.first().filter(|r| r.converged).map(|r| r.g),
        steps: rows.len(),
        converged_steps: rows.iter().filter(|r| r.converged).count(),
    };
    let obs = observe(&rows, &c);
    let path = out.join("observe.csv");
    write_observations(&path, &obs).map_err(|e| io_err(&path, e))?;
    write_toml(&out.join("constants.toml"), &c)?;
    let pair = if read.len() == 2 {
        " of the +/-gamma pair"
    } else {
        ""
    };
    Ok(format!(
        "{} of {} steps{pair} converged",
        c.converged_steps, c.steps
    ))
}

/// The collapse artifact of a point over the observe artifacts in `observed` (one per
/// network, in seed order, each observed to the point's strains): `series.csv` and
/// `series.toml` in `out`, and the per-network tables (`collapse::networks`):
/// `network_observables.csv` and `runs.csv`.
fn build_point(spec: &PointSpec, observed: &[&Path], out: &Path) -> Result<String, BuildError> {
    let mut runs = Vec::new();
    let mut consts = Vec::new();
    let mut steps = Vec::new();
    for dir in observed {
        let mut obs = read_observations(&dir.join("observe.csv"))?;
        // Observed to the point's strains already; a longer table would be a planner bug.
        obs.truncate(spec.points);
        runs.push(obs);
        consts.push(read_toml::<RunConstants>(&dir.join("constants.toml"))?);
        steps.extend(read_steps(&dir.join("steps.csv"))?);
    }
    let nets: Vec<NetworkRows> = spec
        .seeds
        .iter()
        .zip(&runs)
        .map(|(&seed, rows)| NetworkRows {
            seed,
            rows: rows.clone(),
        })
        .collect();
    write_networks(&out.join("network_observables.csv"), &nets)?;
    write_steps(&out.join("runs.csv"), &steps)?;
    let series = ensemble(&runs).map_err(|e| BuildError::Ensemble(e.to_string()))?;
    let avg = |f: fn(&RunConstants) -> f64| consts.iter().map(f).sum::<f64>() / consts.len() as f64;
    let (g0_mean, g0_std, g0_count) = g0_stats(&consts);
    let meta = SeriesMeta {
        kappa: spec.kappa,
        mu: consts.first().map_or(1.0, |c| c.mu),
        length: spec.length,
        width: spec.width,
        target_density: spec.density,
        midpoints: spec.midpoints,
        pair: spec.pair,
        seeds: spec.seeds.clone(),
        measured_density: avg(|c| c.measured_density),
        l_c: avg(|c| c.l_c),
        g_aff: avg(|c| c.g_aff),
        g_affine_measured: avg(|c| c.g_affine_measured),
        g_affine_stretch: avg(|c| c.g_affine_stretch),
        g0_mean,
        g0_std,
        g0_count,
        g0_over_affine_max: g0_over_affine_max(&consts),
    };
    let path = out.join("series.csv");
    write_series(&path, &series).map_err(|e| io_err(&path, e))?;
    write_toml(&out.join("series.toml"), &meta)?;
    let full = series.iter().filter(|r| r.n == r.n_runs).count();
    Ok(format!(
        "{} networks, {full} of {} strains converged in every run",
        spec.seeds.len(),
        series.len()
    ))
}

/// The point a collapse artifact holds: its `series.toml` and `series.csv`.
pub fn read_point(dir: &Path) -> Result<(SeriesMeta, Vec<super::SeriesRow>), BuildError> {
    let meta = read_toml(&dir.join("series.toml"))?;
    let rows = super::read_series(&dir.join("series.csv"))?;
    Ok((meta, rows))
}

/// A collapse artifact's per-network tables: each network's observables
/// (`network_observables.csv`) and its runs' steps (`runs.csv`).
pub fn read_point_networks(dir: &Path) -> Result<(Vec<NetworkRows>, Vec<RunStep>), BuildError> {
    Ok((
        read_networks(&dir.join("network_observables.csv"))?,
        read_steps(&dir.join("runs.csv"))?,
    ))
}
