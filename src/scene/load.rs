//! Reading a scene's inputs from their artifact directories.

use super::{Input, SceneError};
use crate::collapse::{read_series, SeriesMeta, SeriesRow};
use std::path::Path;

/// An ensemble point as the collapse stage wrote it.
pub struct Loaded {
    pub meta: SeriesMeta,
    pub rows: Vec<SeriesRow>,
}

/// The point of a collapse artifact's directory (`series.toml`, `series.csv`).
pub fn load_series(dir: &Path) -> Result<Loaded, String> {
    let path = dir.join("series.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let meta = toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), e.message()))?;
    let rows = read_series(&dir.join("series.csv")).map_err(|e| e.to_string())?;
    Ok(Loaded { meta, rows })
}

/// The points of `inputs`, in order.
pub(crate) fn all(scene: &'static str, inputs: &[Input]) -> Result<Vec<Loaded>, SceneError> {
    inputs
        .iter()
        .map(|i| load_series(i.dir).map_err(|e| SceneError::new(scene, e)))
        .collect()
}

/// The points as the drawing takes them.
pub(crate) fn points(loaded: &[Loaded]) -> Vec<crate::plot::figures::Point<'_>> {
    loaded
        .iter()
        .map(|l| crate::plot::figures::Point {
            meta: &l.meta,
            rows: &l.rows,
        })
        .collect()
}
