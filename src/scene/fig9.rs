//! Fig. 9 (beyond the paper): how far the paper's one-midpoint model is from a continuous
//! filament. One density, a few kappa, the same networks at several resolutions.

use super::check::{density, has_repeats, kappas, length, refuse, window_end};
use super::load::networks_csv;
use super::{
    load, typed, Context, Direction, Input, Kind, Need, Point, Refusal, Rendered, Scene,
    SceneError, Seeds, What, Window,
};
use crate::plot::fig9;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig9",
    parse,
    resolved: false,
    reads: &[],
};

/// The finest resolution a profile may ask for: m = 16 has 17 pieces per segment, about 9x
/// the unknowns of m = 1.
pub const MAX_MIDPOINTS: u32 = 16;

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig9 {
    pub density: f64,
    pub kappas: Vec<f64>,
    /// The resolutions, ascending: midpoints per inter-crosslink segment.
    pub midpoints: Vec<u32>,
    pub length: Option<f64>,
    /// Its networks (default: the profile's seeds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Vec<u64>>,
    /// The runs to this strain only (default: the profile's `shear.gamma_max`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_max: Option<f64>,
    /// The networks the profile's figures average over (its seeds): the tolerance is half
    /// the standard error of such a mean. From the profile, not the section.
    #[serde(skip_deserializing, default)]
    pub profile_networks: usize,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let mut x: Fig9 = typed(v, at)?;
    x.profile_networks = ctx.seeds.len();
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    length(format!("{at}.length"), x.length)?;
    midpoints_list(format!("{at}.midpoints"), &x.midpoints)?;
    // The tolerance is a standard error: two networks at least.
    let networks = x.seeds.as_ref().map_or(ctx.seeds.len(), Vec::len);
    if networks < 2 {
        return Err(refuse(
            format!("{at}.seeds"),
            "at least 2 networks (the profile's seeds, or this key): the convergence is judged against their standard error",
            networks,
        ));
    }
    if let Some(s) = &x.seeds {
        if s.is_empty() || has_repeats(s) {
            return Err(refuse(
                format!("{at}.seeds"),
                "a non-empty list of distinct seeds",
                s,
            ));
        }
    }
    if let Some(g) = x.gamma_max {
        window_end(format!("{at}.gamma_max"), g, ctx.grid)?;
    }
    Ok(Box::new(x))
}

/// At least three resolutions (the order of convergence needs three), ascending from 1
/// (the paper's model, on whose ensemble the regimes are placed), each at most
/// [`MAX_MIDPOINTS`].
fn midpoints_list(key: String, v: &[u32]) -> Result<(), Refusal> {
    let expected = format!(
        "at least 3 resolutions in ascending order from 1 (the paper's model), each at most {MAX_MIDPOINTS} (the order of convergence needs three)"
    );
    let ok = v.len() >= 3
        && v[0] == 1
        && v.windows(2).all(|w| w[0] < w[1])
        && v.iter().all(|&m| (1..=MAX_MIDPOINTS).contains(&m));
    if ok {
        Ok(())
    } else {
        Err(refuse(key, &expected, v))
    }
}

impl Scene for Fig9 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        let seeds = match &self.seeds {
            Some(s) => Seeds::These(s.clone()),
            None => Seeds::Profile,
        };
        let window = self.gamma_max.map_or(Window::Full, Window::Until);
        let mut v = Vec::new();
        for &kappa in &self.kappas {
            for &m in &self.midpoints {
                v.push(Need {
                    role: "resolution",
                    density: self.density,
                    kappa,
                    source: None,
                    what: What::Series(Point {
                        length,
                        density: self.density,
                        kappa,
                        window,
                        direction: Direction::Pair,
                        seeds: seeds.clone(),
                        midpoints: Some(m),
                    }),
                });
            }
        }
        v
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let points = load::points(&loaded);
        let d = fig9::fig9(&points, self.midpoints[0], self.profile_networks).map_err(err)?;
        let mut r = Rendered::figure(KIND.name, d, format!("{} series", loaded.len()));
        // Every network at every m, in networks.csv's columns: what fig9_convergence.csv is
        // computed from, for a referee.
        r.files.push((
            "fig9_networks.csv".into(),
            networks_csv(&loaded).map_err(err)?,
        ));
        Ok(r)
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
