//! A figure of one density's series at several kappa (Figs. 2 and 4): its settings, needs and
//! drawing, shared; each figure's file names it, its source for the claims and its drawing.

use super::check::{density, kappas, length};
use super::{
    canonical, load, typed, Context, Input, Need, Refusal, Rendered, Scene, SceneError, Window,
};
use crate::plot::builder::{Drawn, Point};
use crate::plot::DrawError;
use crate::verify::Source;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The section: one density, several kappa.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ByKappaSettings {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

/// Draws the series, in the order of `kappas`.
pub type Draw = fn(&[Point]) -> Result<Drawn, DrawError>;

#[derive(Debug)]
pub struct ByKappa {
    pub name: &'static str,
    pub source: Source,
    pub draw: Draw,
    pub settings: ByKappaSettings,
}

/// Parse and check the section `at` of a figure called `name`.
pub fn parse(
    v: &toml::Value,
    ctx: &super::Context,
    at: &str,
    (name, source, draw): (&'static str, Source, Draw),
) -> Result<Box<dyn Scene>, Refusal> {
    let x: ByKappaSettings = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    length(format!("{at}.length"), x.length)?;
    Ok(Box::new(ByKappa {
        name,
        source,
        draw,
        settings: x,
    }))
}

impl Scene for ByKappa {
    fn name(&self) -> &'static str {
        self.name
    }
    fn section(&self) -> String {
        canonical(&self.settings)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let s = &self.settings;
        let length = s.length.unwrap_or(ctx.length);
        s.kappas
            .iter()
            .map(|&k| {
                Need::series("main", length, s.density, k, Window::Full).judged_as(self.source)
            })
            .collect()
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let err = |e: String| SceneError::new(self.name, e);
        let loaded = load::all(self.name, inputs)?;
        let d = (self.draw)(&load::points(&loaded)).map_err(|e| err(e.to_string()))?;
        Ok(Rendered::figure(
            self.name,
            d,
            format!("{} series", loaded.len()),
        ))
    }
}
