//! Fig. 2: sigma_S and sigma_N against gamma, one density, several kappa.

use super::check::{density, length, positives};
use super::{
    canonical, load, typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError,
    Window,
};
use crate::plot::figures;
use crate::verify::Source;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig2",
    parse,
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig2 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

fn parse(v: &toml::Value, _: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig2 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    positives(format!("{at}.kappas"), &x.kappas)?;
    length(format!("{at}.length"), x.length)?;
    Ok(Box::new(x))
}

impl Scene for Fig2 {
    fn name(&self) -> &'static str {
        KIND.name
    }
    fn section(&self) -> String {
        canonical(self)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        self.kappas
            .iter()
            .map(|&k| {
                Need::series("main", length, self.density, k, Window::Full)
                    .judged_as(Source::Stresses)
            })
            .collect()
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let d = figures::fig2(&load::points(&loaded)).map_err(err)?;
        Ok(Rendered::figure(
            KIND.name,
            d,
            format!("{} series", loaded.len()),
        ))
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
