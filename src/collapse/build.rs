//! The `observe` and `collapse` stages' artifacts: what each reads from its inputs'
//! directories and writes into its own.

use super::{
    ensemble, g0_over_affine_max, g0_stats, observe, read_observations, write_observations,
    write_series, RunConstants, SeriesMeta, TableError,
};
use crate::hash::{read_toml, write_toml, FileError};
use crate::shear::run_files::{read_run, RunFileError};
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
    /// The series' strains: the first `points` of the profile's grid.
    pub points: usize,
    pub seeds: Vec<u64>,
    /// Sheared by -gamma (left out of the key when false, so keys of +gamma points stay).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub negative: bool,
}

/// The observe artifact of the first `points` strains of the run in `run_dir`:
/// `observe.csv` and `constants.toml` in `out`. The derived columns (K and B, finite
/// differences) are computed from those strains alone, so that they are what a run of
/// exactly that window has, whatever the run's own length.
pub fn build_observe(run_dir: &Path, points: usize, out: &Path) -> Result<String, BuildError> {
    let (meta, rows) = read_run(&run_dir.join("run.csv"))?;
    let steps: Vec<_> = rows.iter().take(points).map(|r| r.step()).collect();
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
        g0: meta.g0,
        steps: rows.len(),
        converged_steps: rows.iter().filter(|r| r.converged).count(),
    };
    let obs = observe(&rows, &c);
    let path = out.join("observe.csv");
    write_observations(&path, &obs).map_err(|e| io_err(&path, e))?;
    write_toml(&out.join("constants.toml"), &c)?;
    Ok(format!(
        "{} of {} steps converged",
        c.converged_steps, c.steps
    ))
}

/// The collapse artifact of a point over the observe artifacts in `observed` (one per
/// network, in seed order, each observed to the point's strains): `series.csv` and
/// `series.toml` in `out`.
pub fn build_point(spec: &PointSpec, observed: &[&Path], out: &Path) -> Result<String, BuildError> {
    let mut runs = Vec::new();
    let mut consts = Vec::new();
    for dir in observed {
        let mut obs = read_observations(&dir.join("observe.csv"))?;
        // Observed to the point's strains already; a longer table would be a planner bug.
        obs.truncate(spec.points);
        runs.push(obs);
        consts.push(read_toml::<RunConstants>(&dir.join("constants.toml"))?);
    }
    let series = ensemble(&runs).map_err(BuildError::Ensemble)?;
    let avg = |f: fn(&RunConstants) -> f64| consts.iter().map(f).sum::<f64>() / consts.len() as f64;
    let (g0_mean, g0_std, g0_count) = g0_stats(&consts);
    let meta = SeriesMeta {
        kappa: spec.kappa,
        mu: consts.first().map_or(1.0, |c| c.mu),
        length: spec.length,
        width: spec.width,
        target_density: spec.density,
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
