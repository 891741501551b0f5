//! Reading a scene's inputs from their artifact directories.

use super::{Input, SceneError};
use crate::collapse::build::{read_point, read_point_networks, BuildError};
use crate::collapse::networks::{NetworkRows, RunStep};
use crate::collapse::{SeriesMeta, SeriesRow};
use std::path::Path;

/// An ensemble point as the collapse stage wrote it.
pub struct Loaded {
    pub meta: SeriesMeta,
    pub rows: Vec<SeriesRow>,
    /// Each network's observables and its runs' steps.
    pub networks: Vec<NetworkRows>,
    pub runs: Vec<RunStep>,
}

/// The point of a collapse artifact's directory.
pub fn load_series(dir: &Path) -> Result<Loaded, BuildError> {
    let (meta, rows) = read_point(dir)?;
    let (networks, runs) = read_point_networks(dir)?;
    Ok(Loaded {
        meta,
        rows,
        networks,
        runs,
    })
}

/// The points of `inputs`, in order.
pub(crate) fn all(scene: &'static str, inputs: &[Input]) -> Result<Vec<Loaded>, SceneError> {
    inputs
        .iter()
        .map(|i| load_series(i.dir).map_err(|e| SceneError::new(scene, e)))
        .collect()
}

/// The points as the drawing takes them.
pub(crate) fn points(loaded: &[Loaded]) -> Vec<crate::plot::builder::Point<'_>> {
    loaded
        .iter()
        .map(|l| crate::plot::builder::Point {
            meta: &l.meta,
            rows: &l.rows,
            networks: &l.networks,
            runs: &l.runs,
        })
        .collect()
}

/// Every network's own steps, each run once (`collapse::networks::tidy_csv`).
pub(super) fn networks_csv<'a>(
    loaded: impl IntoIterator<Item = &'a crate::scene::Loaded>,
) -> Result<String, csv::Error> {
    let points: Vec<_> = loaded
        .into_iter()
        .map(|l| {
            let m = &l.meta;
            let at = (m.width, m.length, m.target_density, m.kappa, m.midpoints);
            (at, l.runs.as_slice())
        })
        .collect();
    crate::collapse::networks::tidy_csv(&points)
}
