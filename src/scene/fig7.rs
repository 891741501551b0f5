//! Fig. 7 (beyond the paper): G0/G_AFF against lambda/L (Head, Levine & MacKintosh 2003)
//! for several densities and kappa, from the small-strain runs.

use super::check::{densities, kappas, length};
use super::{
    load, typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError, Window,
};
use crate::plot::fig7;
use crate::verify::Source;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig7",
    parse,
    resolved: true,
    reads: &[Source::Hlm],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig7 {
    pub densities: Vec<f64>,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig7 = typed(v, at)?;
    densities(format!("{at}.densities"), &x.densities)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    length(format!("{at}.length"), x.length)?;
    Ok(Box::new(x))
}

impl Scene for Fig7 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        let mut v = Vec::new();
        for &d in &self.densities {
            for &k in &self.kappas {
                v.push(Need::series("hlm", length, d, k, Window::Small).judged_as(Source::Hlm));
            }
        }
        v
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let d = fig7::fig7(&load::points(&loaded)).map_err(err)?;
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
