//! SVG figures. No physics here: every number drawn is computed elsewhere.

pub mod builder;
pub mod caption;
pub mod chart;
pub mod fig10;
pub mod fig6;
pub mod fig7;
pub mod fig8;
pub mod fig9;
pub mod figures;
pub mod network;
pub mod pdf;
pub mod table;

/// An error writing a figure.
#[derive(Debug, thiserror::Error)]
#[error("drawing {path}: {msg}")]
pub struct PlotError {
    pub path: std::path::PathBuf,
    pub msg: String,
}

/// A figure that could not be drawn: the drawing backend's or the table writer's complaint,
/// with what was being drawn.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub String);

impl From<String> for DrawError {
    fn from(s: String) -> Self {
        DrawError(s)
    }
}
