//! SVG figures. No physics here: every number drawn is computed elsewhere.

pub mod chart;
pub mod fig6;
pub mod fig7;
pub mod fig8;
pub mod figures;
pub mod network;
pub mod table;

/// An error writing a figure.
#[derive(Debug, thiserror::Error)]
#[error("drawing {path}: {msg}")]
pub struct PlotError {
    pub path: std::path::PathBuf,
    pub msg: String,
}
