//! Fig. 5: -sigma_N/sigma_S against gamma, one density, several kappa; inset at one kappa for
//! several densities.

use super::check::{densities, density, kappa, kappas, length, window_end};
use super::{
    load, typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError, Window,
};
use crate::plot::figures;
use crate::verify::Source;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig5",
    parse,
    resolved: true,
    reads: &[Source::Ratio, Source::RatioDensity],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig5 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
    pub inset_kappa: f64,
    pub inset_densities: Vec<f64>,
    pub inset_length: Option<f64>,
    /// The inset to this strain only (default: the profile's `shear.gamma_max`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inset_gamma_max: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig5 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    length(format!("{at}.length"), x.length)?;
    kappa(format!("{at}.inset_kappa"), x.inset_kappa, ctx)?;
    densities(format!("{at}.inset_densities"), &x.inset_densities)?;
    length(format!("{at}.inset_length"), x.inset_length)?;
    if let Some(g) = x.inset_gamma_max {
        window_end(format!("{at}.inset_gamma_max"), g, ctx.grid)?;
    }
    Ok(Box::new(x))
}

impl Scene for Fig5 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        let mut v: Vec<Need> = self
            .kappas
            .iter()
            .map(|&k| {
                Need::series("main", length, self.density, k, Window::Full).judged_as(Source::Ratio)
            })
            .collect();
        let il = self.inset_length.unwrap_or(length);
        let w = self.inset_gamma_max.map_or(Window::Full, Window::Until);
        for &d in &self.inset_densities {
            let k = self.inset_kappa;
            v.push(Need::series("inset", il, d, k, w).judged_as(Source::RatioDensity));
        }
        v
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let points = load::points(&loaded);
        let (main, inset) = points.split_at(self.kappas.len());
        let d = figures::fig5(main, inset).map_err(err)?;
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
