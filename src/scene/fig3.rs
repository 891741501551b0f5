//! Fig. 3: (a) K/G_AFF, (b) -sigma_N/sigma_S, (c) B against sigma_S at one density, several
//! kappa; inset of (a) G0/G_AFF against kappa for several densities; (d) B at one kappa for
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
    name: "fig3",
    parse,
    resolved: true,
    reads: &[Source::Response, Source::G0, Source::Buckling],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig3 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
    pub g0_densities: Vec<f64>,
    pub g0_kappas: Vec<f64>,
    pub buckling_kappa: f64,
    pub buckling_densities: Vec<f64>,
    pub buckling_length: Option<f64>,
    /// Panel (d) to this strain only (default: the profile's `shear.gamma_max`): the
    /// buckling transition, not the stretching regime beyond it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buckling_gamma_max: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig3 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    length(format!("{at}.length"), x.length)?;
    densities(format!("{at}.g0_densities"), &x.g0_densities)?;
    kappas(format!("{at}.g0_kappas"), &x.g0_kappas, ctx)?;
    kappa(format!("{at}.buckling_kappa"), x.buckling_kappa, ctx)?;
    densities(format!("{at}.buckling_densities"), &x.buckling_densities)?;
    length(format!("{at}.buckling_length"), x.buckling_length)?;
    if let Some(g) = x.buckling_gamma_max {
        window_end(format!("{at}.buckling_gamma_max"), g, ctx.grid)?;
    }
    Ok(Box::new(x))
}

impl Fig3 {
    /// The sizes of the three groups of needs: (a)-(c), the inset of (a), (d).
    fn sizes(&self) -> [usize; 3] {
        [
            self.kappas.len(),
            self.g0_densities.len() * self.g0_kappas.len(),
            self.buckling_densities.len(),
        ]
    }
}

impl Scene for Fig3 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        let mut v: Vec<Need> = self
            .kappas
            .iter()
            .map(|&k| {
                Need::series("main", length, self.density, k, Window::Full)
                    .judged_as(Source::Response)
            })
            .collect();
        for &d in &self.g0_densities {
            for &k in &self.g0_kappas {
                v.push(Need::series("g0", length, d, k, Window::Small).judged_as(Source::G0));
            }
        }
        let bl = self.buckling_length.unwrap_or(length);
        let w = self.buckling_gamma_max.map_or(Window::Full, Window::Until);
        for &d in &self.buckling_densities {
            let k = self.buckling_kappa;
            v.push(Need::series("buckling", bl, d, k, w).judged_as(Source::Buckling));
        }
        v
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let points = load::points(&loaded);
        let [a, b, _] = self.sizes();
        let (main, rest) = points.split_at(a);
        let (g0, buckling) = rest.split_at(b);
        let d = figures::fig3(main, g0, buckling).map_err(err)?;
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
