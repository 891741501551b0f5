//! Claims 3 and 9 out of sample (`out_of_sample_curves`): whole curves at several kappa, as
//! Fig. 2 (sigma_S and sigma_N against gamma at one density: claim 3) and Fig. 3 (K,
//! -sigma_N/sigma_S and B against sigma_S at another, and B by density at one kappa: claim
//! 9) draw them, on networks no other scene runs. Every reading of these claims, registered
//! and revised, is judged on them alone.

use super::super::check::{
    declared, densities, density, kappa, kappas, length, unjudged_seeds, window_end,
};
use super::super::{typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError};
use super::set::{judged_table, seed_range, set_needs, SetPoint, MIN_SEEDS};
use crate::verify::{self, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "out_of_sample_curves",
    parse,
    resolved: false,
    reads: &[],
};

/// The claims judged here: those whose revised readings read whole curves by kappa.
pub const CLAIMS: [u32; 2] = [3, 9];

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutOfSampleCurves {
    /// The date the set and the readings it judges were declared, before any of its
    /// networks was computed (the table says it).
    pub declared: String,
    /// The networks: seeds the profile's `seeds` do not hold.
    pub seeds: Vec<u64>,
    /// The kappa of both series (Fig. 2's and Fig. 3's), each to the grid's last strain.
    pub kappas: Vec<f64>,
    /// L/l_c of sigma_S and sigma_N against gamma (claim 3; Fig. 2's).
    pub stresses_density: f64,
    /// L/l_c of K, -sigma_N/sigma_S and B against sigma_S (claim 9; Fig. 3's).
    pub response_density: f64,
    /// B by density at one kappa (claim 9's collapse against sigma_S l_c^3; Fig. 3 (d)'s).
    pub buckling_kappa: f64,
    pub buckling_densities: Vec<f64>,
    /// The buckling series to this strain (default: the grid's last).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buckling_gamma_max: Option<f64>,
    pub length: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: OutOfSampleCurves = typed(v, at)?;
    declared(at, &x.declared)?;
    unjudged_seeds(
        format!("{at}.seeds"),
        &x.seeds,
        MIN_SEEDS,
        false,
        ctx,
        "networks out of sample are networks no other scene judges",
    )?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    density(format!("{at}.stresses_density"), x.stresses_density)?;
    density(format!("{at}.response_density"), x.response_density)?;
    kappa(format!("{at}.buckling_kappa"), x.buckling_kappa, ctx)?;
    densities(format!("{at}.buckling_densities"), &x.buckling_densities)?;
    if let Some(g) = x.buckling_gamma_max {
        window_end(format!("{at}.buckling_gamma_max"), g, ctx.grid)?;
    }
    length(format!("{at}.length"), x.length)?;
    Ok(Box::new(x))
}

impl OutOfSampleCurves {
    /// Every point, with where the claims read it.
    fn points(&self) -> Vec<SetPoint> {
        let at = |density, kappa, until, source| SetPoint {
            density,
            kappa,
            until,
            seeds: self.seeds.clone(),
            sources: vec![source],
        };
        let mut v = Vec::new();
        for &k in &self.kappas {
            v.push(at(self.stresses_density, k, None, Source::Stresses));
        }
        for &k in &self.kappas {
            v.push(at(self.response_density, k, None, Source::Response));
        }
        for &d in &self.buckling_densities {
            let k = self.buckling_kappa;
            v.push(at(d, k, self.buckling_gamma_max, Source::Buckling));
        }
        v
    }
}

impl Scene for OutOfSampleCurves {
    named_by_kind!();
    fn own_seeds(&self) -> &[u64] {
        &self.seeds
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        set_needs(
            &self.points(),
            KIND.name,
            self.length.unwrap_or(ctx.length),
            ctx,
        )
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let buckling_end = self
            .buckling_gamma_max
            .map_or("the last strain".to_string(), |g| format!("gamma = {g}"));
        let intro = |sources: &str| {
            format!(
                "# Claims {} judged out of sample: whole curves by kappa\n\nEvery reading of these claims, registered and revised, judged on networks that no other figure or claim of this profile uses: seeds {}, declared in `pipeline.toml` on {} before any of them was computed, with the readings revised on {} and on {}. kappa {} at L/l_c = {} (Fig. 2's series: claim 3) and at L/l_c = {} (Fig. 3's: claim 9), to the last strain; B at kappa = {:e} for L/l_c {} to {buckling_end} (Fig. 3 (d)'s: claim 9). Each network sheared by +gamma and by -gamma and symmetrized. The thresholds are those of `claims.md`. `{sources}` holds every network's own steps.",
                CLAIMS.map(|c| c.to_string()).join(" and "),
                seed_range(&self.seeds),
                self.declared,
                verify::REVISED_ON,
                verify::SMALL_SAMPLE_ON,
                list(&self.kappas),
                self.stresses_density,
                self.response_density,
                self.buckling_kappa,
                self.buckling_densities
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        };
        judged_table(KIND.name, &CLAIMS, intro, &self.points(), inputs)
    }
}
