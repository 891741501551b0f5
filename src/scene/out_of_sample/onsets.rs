//! The onset claims out of sample (`out_of_sample`): at one kappa and the densities the onset
//! claims read (claims 8 and 10), each network sheared by +gamma and by -gamma to the strains
//! those onsets need. Every reading of claims 8 and 10, registered and revised, is judged on
//! these networks alone (`out_of_sample.md`, `out_of_sample.csv`), with each network's own
//! steps (`out_of_sample_networks.csv`) for a referee.

use super::super::check::{declared, densities, kappa, length, refuse, unjudged_seeds, window_end};
use super::super::{typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError};
use super::set::{judged_table, seed_range, set_needs, SetPoint, MIN_SEEDS};
use crate::verify::{self, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "out_of_sample",
    parse,
    resolved: false,
    reads: &[],
};

/// The claims judged here: those whose revised readings read onsets at one kappa.
pub const CLAIMS: [u32; 2] = [8, 10];

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutOfSample {
    /// The date the set and the readings it judges were declared, before any of its
    /// networks was computed (the table says it).
    pub declared: String,
    /// The networks: seeds the profile's `seeds` do not hold.
    pub seeds: Vec<u64>,
    pub kappa: f64,
    /// L/l_c of each point (claim 10's trend).
    pub densities: Vec<f64>,
    /// The density that also stands for Fig. 3's response series (claim 8's onsets).
    pub response_density: f64,
    /// The last strain: the onsets' window.
    pub gamma_max: f64,
    /// Claim 8 at more kappa: the response density at each of these, on the first
    /// `response_seeds` seeds.
    #[serde(default)]
    pub response_kappas: Vec<ResponseKappa>,
    #[serde(default)]
    pub response_seeds: usize,
    pub length: Option<f64>,
}

/// One more kappa of claim 8's response series, to the strain its onsets need.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseKappa {
    pub kappa: f64,
    pub gamma_max: f64,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: OutOfSample = typed(v, at)?;
    kappa(format!("{at}.kappa"), x.kappa, ctx)?;
    densities(format!("{at}.densities"), &x.densities)?;
    length(format!("{at}.length"), x.length)?;
    window_end(format!("{at}.gamma_max"), x.gamma_max, ctx.grid)?;
    unjudged_seeds(
        format!("{at}.seeds"),
        &x.seeds,
        MIN_SEEDS,
        false,
        ctx,
        "networks out of sample are networks no other scene judges",
    )?;
    if !x.densities.contains(&x.response_density) {
        return Err(refuse(
            format!("{at}.response_density"),
            "one of its `densities`",
            x.response_density,
        ));
    }
    for (i, r) in x.response_kappas.iter().enumerate() {
        kappa(format!("{at}.response_kappas[{i}].kappa"), r.kappa, ctx)?;
        window_end(
            format!("{at}.response_kappas[{i}].gamma_max"),
            r.gamma_max,
            ctx.grid,
        )?;
        if r.kappa == x.kappa {
            return Err(refuse(
                format!("{at}.response_kappas[{i}].kappa"),
                "a kappa other than the section's `kappa` (whose response series is already run)",
                r.kappa,
            ));
        }
    }
    if !x.response_kappas.is_empty() && !(MIN_SEEDS..=x.seeds.len()).contains(&x.response_seeds) {
        return Err(refuse(
            format!("{at}.response_seeds"),
            &format!(
                "from {MIN_SEEDS} to the number of `seeds`, {}",
                x.seeds.len()
            ),
            x.response_seeds,
        ));
    }
    declared(at, &x.declared)?;
    Ok(Box::new(x))
}

impl OutOfSample {
    /// Every point, with where the claims read it.
    fn points(&self) -> Vec<SetPoint> {
        let mut v: Vec<_> = self
            .densities
            .iter()
            .map(|&d| {
                let mut sources = vec![Source::RatioDensity];
                if d == self.response_density {
                    sources.push(Source::Response);
                }
                SetPoint {
                    density: d,
                    kappa: self.kappa,
                    until: Some(self.gamma_max),
                    seeds: self.seeds.clone(),
                    sources,
                }
            })
            .collect();
        let few = self.seeds[..self.response_seeds.min(self.seeds.len())].to_vec();
        for r in &self.response_kappas {
            v.push(SetPoint {
                density: self.response_density,
                kappa: r.kappa,
                until: Some(r.gamma_max),
                seeds: few.clone(),
                sources: vec![Source::Response],
            });
        }
        v
    }
}

impl Scene for OutOfSample {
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
        let intro = |sources: &str| {
            format!(
            "# Claims {} judged out of sample\n\nEvery reading of these claims, registered and revised, judged on networks that no other figure or claim of this profile uses: seeds {}, declared in `pipeline.toml` on {} before any of them was computed, with the readings revised on {} and on {}. kappa = {:e}, L/l_c {}, each network sheared by +gamma and by -gamma to gamma = {} and symmetrized{}. The thresholds are those of `claims.md`; a reading whose data these networks do not hold (another kappa, a density not run) is judged on what they hold and says so in its row. `{sources}` holds every network's own steps.",
            CLAIMS.map(|c| c.to_string()).join(" and "),
            seed_range(&self.seeds),
            self.declared,
            verify::REVISED_ON,
            verify::PER_NETWORK_ON,
            self.kappa,
            self.densities.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", "),
            self.gamma_max,
            self.response_kappas
                .iter()
                .map(|r| format!(
                    "; claim 8 also at L/l_c = {}, kappa = {:e} to gamma = {}, on the first {} seeds",
                    self.response_density, r.kappa, r.gamma_max, self.response_seeds
                ))
                .collect::<String>(),
            )
        };
        judged_table(KIND.name, &CLAIMS, intro, &self.points(), inputs)
    }
}
