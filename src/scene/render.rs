//! The `plot` and `verify` stages: a scene rendered into its artifact (a figure with its
//! data, caption and PDF, or the claims table), from the artifacts of its needs.

use super::{Input, Need, Scene, SceneError};
use crate::hash::write_atomic;
use crate::stage::{Built, Stage};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The version of what the `plot` stage writes (every figure's files).
const PLOT_VERSION: u32 = 35;
/// The version of what the `verify` stage writes (the claims table).
const VERIFY_VERSION: u32 = 17;

/// One input of a scene: what it needs, and the plan's task that holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInput {
    /// The scene that declared the need.
    pub scene: &'static str,
    pub need: Need,
    pub task: usize,
}

/// Parameters of a plot or verify artifact: the scene and its inputs in the order of its
/// needs (for the claims: the judged needs of the other scenes first).
#[derive(Clone, Debug)]
pub struct SceneSpec {
    pub scene: Arc<dyn Scene>,
    pub inputs: Vec<SceneInput>,
}

impl PartialEq for SceneSpec {
    fn eq(&self, o: &Self) -> bool {
        self.scene.name() == o.scene.name()
            && self.scene.section() == o.scene.section()
            && self.inputs == o.inputs
    }
}

/// A scene that could not be rendered into its artifact.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A file of the artifact that could not be read or written.
    #[error("{path}: {err}")]
    File { path: String, err: std::io::Error },
    /// A figure's SVG that could not be converted to PDF.
    #[error("{svg}: {msg}")]
    Pdf { svg: String, msg: String },
}

/// The `plot` stage: a figure.
pub struct PlotStage;

/// The `verify` stage: the claims table.
pub struct VerifyStage;

impl Stage for PlotStage {
    const NAME: &'static str = "plot";
    const VERSION: u32 = PLOT_VERSION;
    type Params = SceneSpec;
    type Error = RenderError;
    fn build(
        spec: &SceneSpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, RenderError> {
        render(spec, inputs, out)
    }
}

impl Stage for VerifyStage {
    const NAME: &'static str = "verify";
    const VERSION: u32 = VERIFY_VERSION;
    type Params = SceneSpec;
    type Error = RenderError;
    fn build(
        spec: &SceneSpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, RenderError> {
        render(spec, inputs, out)
    }
}

/// The scene's files in `out`, and every SVG among them as PDF beside it.
fn render(spec: &SceneSpec, inputs: &[Built], out: &Path) -> Result<String, RenderError> {
    let file = |path: &Path| {
        let path = path.display().to_string();
        move |err| RenderError::File { path, err }
    };
    let given: Vec<Input> = spec
        .inputs
        .iter()
        .zip(inputs)
        .map(|(i, b)| Input {
            need: &i.need,
            dir: b.dir,
            key: b.key,
            label: b.label,
        })
        .collect();
    let r = spec.scene.render(&given, out)?;
    for (name, text) in &r.files {
        let p = out.join(name);
        write_atomic(&p, text.as_bytes()).map_err(file(&p))?;
    }
    // Every figure as PDF beside its SVG (published and audited with it), those the scene
    // drew into the directory itself included, in name order.
    let mut svgs: Vec<PathBuf> = std::fs::read_dir(out)
        .map_err(file(out))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    svgs.sort();
    for svg in svgs {
        let text = std::fs::read_to_string(&svg).map_err(file(&svg))?;
        let pdf = crate::plot::pdf::pdf(&text).map_err(|e| RenderError::Pdf {
            svg: svg.display().to_string(),
            msg: e.to_string(),
        })?;
        let p = svg.with_extension("pdf");
        write_atomic(&p, &pdf).map_err(file(&p))?;
    }
    Ok(r.summary)
}
