//! The revised readings judged out of sample: networks of seeds the profile's other scenes
//! never run, declared in `pipeline.toml` before they were computed, at one kappa and the
//! densities the onset claims read (claims 8 and 10), each network sheared by +gamma and by
//! -gamma to the strains those onsets need. Every reading of claims 8 and 10, registered and
//! revised, is judged on these networks alone (`out_of_sample.md`, `out_of_sample.csv`), with
//! each network's own steps (`out_of_sample_networks.csv`) for a referee.

use super::check::{densities, kappa, length, refuse, unjudged_seeds, window_end};
use super::claims::networks_csv;
use super::{
    canonical, load_series, typed, Context, Direction, Input, Kind, Need, Point, Refusal, Rendered,
    Scene, SceneError, Seeds, What, Window,
};
use crate::verify::{self, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "out_of_sample",
    parse,
    resolved: false,
};

/// The claims judged here: those whose revised readings read onsets at one kappa.
pub const CLAIMS: [u32; 2] = [8, 10];

/// The fewest networks per density: a standard error from fewer means little.
pub const MIN_SEEDS: usize = 3;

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
    if x.declared.trim().is_empty() {
        return Err(refuse(
            format!("{at}.declared"),
            "the date the set was declared, before it was computed (YYYY-MM-DD)",
            &x.declared,
        ));
    }
    Ok(Box::new(x))
}

impl OutOfSample {
    /// Every point: (density, kappa, window end, seeds, where the claims read it).
    fn points(&self) -> Vec<(f64, f64, f64, Vec<u64>, Vec<Source>)> {
        let mut v: Vec<_> = self
            .densities
            .iter()
            .map(|&d| {
                let mut sources = vec![Source::RatioDensity];
                if d == self.response_density {
                    sources.push(Source::Response);
                }
                (d, self.kappa, self.gamma_max, self.seeds.clone(), sources)
            })
            .collect();
        let few = self.seeds[..self.response_seeds.min(self.seeds.len())].to_vec();
        for r in &self.response_kappas {
            let d = self.response_density;
            v.push((d, r.kappa, r.gamma_max, few.clone(), vec![Source::Response]));
        }
        v
    }
}

impl Scene for OutOfSample {
    fn name(&self) -> &'static str {
        KIND.name
    }
    fn section(&self) -> String {
        canonical(self)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        // No `source`: the profile's claims table never reads these networks.
        self.points()
            .into_iter()
            .map(|(density, kappa, until, seeds, _)| Need {
                role: "out_of_sample",
                density,
                kappa,
                source: None,
                what: What::Series(Point {
                    length,
                    density,
                    kappa,
                    window: Window::Until(until),
                    direction: Direction::Pair,
                    seeds: Seeds::These(seeds),
                    midpoints: None,
                }),
            })
            .collect()
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let mut loaded = Vec::new();
        for (i, (.., sources)) in inputs.iter().zip(self.points()) {
            let l = load_series(i.dir).map_err(err)?;
            loaded.push((sources, i.key, l));
        }
        let series: Vec<verify::Series> = loaded
            .iter()
            .flat_map(|(sources, key, l)| {
                sources.iter().map(move |&source| verify::Series {
                    source,
                    key,
                    meta: &l.meta,
                    rows: &l.rows,
                    networks: &l.networks,
                })
            })
            .collect();
        let mut claims: Vec<verify::Claim> = verify::evaluate(&series)
            .into_iter()
            .filter(|c| CLAIMS.contains(&c.id))
            .collect();
        let sources = format!("{}_networks.csv", KIND.name);
        for c in &mut claims {
            c.sources = sources.clone();
        }
        let networks = networks_csv(loaded.iter().map(|(_, _, l)| l))?;
        let intro = format!(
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
        );
        let files = vec![
            (
                format!("{}.md", KIND.name),
                verify::table_md(&intro, &claims),
            ),
            (
                format!("{}.csv", KIND.name),
                verify::claims_csv(&claims).map_err(err)?,
            ),
            (sources, networks),
        ];
        let count = |v: verify::Verdict| claims.iter().filter(|c| c.verdict == v).count();
        Ok(Rendered {
            files,
            summary: format!(
                "{} readings out of sample: {} pass, {} fail, {} not resolved, {} not tested",
                claims.len(),
                count(verify::Verdict::Pass),
                count(verify::Verdict::Fail),
                count(verify::Verdict::NotResolved),
                count(verify::Verdict::NotTested)
            ),
        })
    }
}

/// "101 to 164" for consecutive seeds, else the list.
fn seed_range(seeds: &[u64]) -> String {
    let consecutive = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if consecutive && seeds.len() > 2 => format!("{a} to {b}"),
        _ => format!("{seeds:?}"),
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
