//! The paper's claims judged on the profile's data (`claims.md`, `claims.csv`, `mirror.csv`):
//! the series the figures draw (their needs with a `source`), and the +/- gamma runs of the
//! profile's `verify` section.

use super::check::{density, has_repeats, kappas, length, refuse, unjudged_seeds};
use super::{
    canonical, load_series, Context, Direction, Input, Need, Point, Refusal, Rendered, Scene,
    SceneError, Seeds, What, Window,
};
use crate::verify::{self, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const NAME: &str = "claims";

/// The profile's `verify` section: the networks also sheared by -gamma (claims 5 and 11:
/// the part of sigma_N even in gamma), at one density and several kappa.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VerifySection {
    pub mirror_density: f64,
    pub mirror_kappas: Vec<f64>,
    pub mirror_length: Option<f64>,
    /// Seeds of the small-strain +/- gamma pairs that measure the seed-to-seed spread of the
    /// odd part of sigma_N (the finite-size scale of claims 1 and 11); none: an estimate.
    #[serde(default)]
    pub spread_seeds: Vec<u64>,
    /// Seeds of the same small-strain pairs, disjoint from the profile's seeds: the
    /// finite-size scale measured on networks that are not judged (claims 1 and 11, the
    /// readings of 2026-12-21).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scale_seeds: Vec<u64>,
    /// Judge every claim again on networks of this many midpoints per inter-crosslink
    /// segment, where the judged quantities have converged (Fig. 9 says where): the same
    /// networks, the same points, a finer model. None: the profile's model alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub converged_midpoints: Option<u32>,
    /// Judge every claim again at a finer resolution by the two-level estimate: the
    /// profile's networks at its own resolution, plus the paired correction (finer minus
    /// coarser, network by network) on the last few seeds of each judged point. Beside
    /// `converged_midpoints` (every network at the finer resolution) it is not planned:
    /// with every network corrected the estimate is the finer mean itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correction: Option<Correction>,
}

impl VerifySection {
    /// The two-level correction where it is planned (not beside `converged_midpoints`).
    pub fn two_level(&self) -> Option<&Correction> {
        self.correction
            .as_ref()
            .filter(|_| self.converged_midpoints.is_none())
    }
}

/// The two-level reading of the claims at a converged resolution (docs/claims.md, "The
/// claims at a converged resolution: the two-level reading", registered on 2026-12-23):
/// `verify::two_level` estimates each judged mean at `midpoints` as the profile-resolution
/// mean over all of a point's networks plus the mean correction over its last `networks`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Correction {
    /// The finer resolution: midpoints per inter-crosslink segment.
    pub midpoints: u32,
    /// The correction networks: the last this many seeds of each judged point.
    pub networks: usize,
    /// Points beyond linear response are corrected up to this density (L/l_c); the
    /// small-strain points (G0, Figs. 3 (a) inset and 7) at every density.
    pub max_density: f64,
}

impl Correction {
    /// The correction of a judged series whose networks are `seeds`: the same point at the
    /// finer resolution on the last `networks` of them; None where the point is not
    /// corrected (beyond `max_density` and beyond linear response).
    pub fn of(&self, need: &Need, seeds: &[u64]) -> Option<Need> {
        let What::Series(pt) = &need.what else {
            return None;
        };
        let small = pt.window == Window::Small;
        if !small && pt.density > self.max_density * (1.0 + 1e-12) {
            return None;
        }
        let last = seeds[seeds.len().saturating_sub(self.networks)..].to_vec();
        let mut n = need.clone().at_midpoints(self.midpoints);
        if let What::Series(pt) = &mut n.what {
            pt.seeds = Seeds::These(last);
        }
        Some(n)
    }

    fn validate(&self, at: &str, ctx: &Context) -> Result<(), Refusal> {
        let max = crate::scene::fig9::MAX_MIDPOINTS;
        if !(2..=max).contains(&self.midpoints) {
            return Err(refuse(
                format!("{at}.midpoints"),
                &format!("an integer from 2 to {max}: the finer midpoints per segment"),
                self.midpoints,
            ));
        }
        if self.networks < 2 || self.networks > ctx.seeds.len() {
            return Err(refuse(
                format!("{at}.networks"),
                &format!(
                    "from 2 (a correction's spread needs two networks) to the profile's {} seeds",
                    ctx.seeds.len()
                ),
                self.networks,
            ));
        }
        density(format!("{at}.max_density"), self.max_density)
    }
}

impl VerifySection {
    /// Check every value; `at` is the section's key.
    pub fn validate(&self, at: &str, ctx: &super::Context) -> Result<(), Refusal> {
        density(format!("{at}.mirror_density"), self.mirror_density)?;
        kappas(format!("{at}.mirror_kappas"), &self.mirror_kappas, ctx)?;
        length(format!("{at}.mirror_length"), self.mirror_length)?;
        if has_repeats(&self.spread_seeds) {
            return Err(refuse(
                format!("{at}.spread_seeds"),
                "distinct seeds (a repeated seed is the same network counted twice)",
                &self.spread_seeds,
            ));
        }
        unjudged_seeds(
            format!("{at}.scale_seeds"),
            &self.scale_seeds,
            3,
            true,
            ctx,
            "the finite-size scale from networks that are not judged",
        )?;
        if let Some(m) = self.converged_midpoints {
            if !(1..=crate::scene::fig9::MAX_MIDPOINTS).contains(&m) {
                return Err(refuse(
                    format!("{at}.converged_midpoints"),
                    &format!(
                        "an integer from 1 to {}, other than the profile's midpoints: the midpoints per segment of the converged model",
                        crate::scene::fig9::MAX_MIDPOINTS
                    ),
                    m,
                ));
            }
        }
        if let Some(c) = &self.correction {
            c.validate(&format!("{at}.correction"), ctx)?;
            if self.converged_midpoints.is_some_and(|m| m != c.midpoints) {
                return Err(refuse(
                    format!("{at}.correction.midpoints"),
                    "the resolution of converged_midpoints beside it (the claims are judged at one finer resolution)",
                    c.midpoints,
                ));
            }
        }
        if !self.spread_seeds.is_empty() && self.spread_seeds.len() < 3 {
            return Err(refuse(
                format!("{at}.spread_seeds"),
                "at least 3 seeds (a spread from fewer means little), or none",
                &self.spread_seeds,
            ));
        }
        Ok(())
    }
}

/// The claims table; without a `verify` section it judges the figures' series alone.
#[derive(Clone, Debug, PartialEq)]
pub struct Claims(
    pub Option<VerifySection>,
    /// The profile's midpoints per segment: the model the registered verdicts are of.
    pub u32,
);

/// The +gamma and -gamma points of one network over `seeds`, with the claims' roles.
fn pair(
    roles: [(&'static str, Source); 2],
    length: f64,
    density: f64,
    kappa: f64,
    w: Window,
    seeds: &[u64],
) -> [Need; 2] {
    [false, true].map(|negative| Need {
        role: roles[usize::from(negative)].0,
        density,
        kappa,
        source: Some(roles[usize::from(negative)].1),
        what: What::Series(Point {
            length,
            density,
            kappa,
            window: w,
            direction: if negative {
                Direction::Minus
            } else {
                Direction::Plus
            },
            seeds: Seeds::These(seeds.to_vec()),
            midpoints: None,
        }),
    })
}

/// The roles of the claims' own needs and where the claims read them.
const MIRROR: [(&str, Source); 2] = [("plus", Source::Plus), ("minus", Source::Minus)];
const SPREAD: [(&str, Source); 2] = [
    ("spread_plus", Source::SpreadPlus),
    ("spread_minus", Source::SpreadMinus),
];
const SCALE: [(&str, Source); 2] = [
    ("scale_plus", Source::ScalePlus),
    ("scale_minus", Source::ScaleMinus),
];

impl Scene for Claims {
    fn name(&self) -> &'static str {
        NAME
    }
    fn section(&self) -> String {
        canonical(&self.0)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let Some(v) = &self.0 else { return Vec::new() };
        let length = v.mirror_length.unwrap_or(ctx.length);
        let d = v.mirror_density;
        let mut out = Vec::new();
        let mut corrections = Vec::new();
        for &k in &v.mirror_kappas {
            let mirror = pair(MIRROR, length, d, k, Window::Full, &ctx.seeds);
            // The two-level correction of the judged +/- gamma runs; the spread and scale
            // pairs measure the finite-size scale of the profile's model and are not means
            // the claims take.
            if let Some(c) = v.two_level() {
                corrections.extend(mirror.iter().filter_map(|n| c.of(n, &ctx.seeds)));
            }
            out.extend(mirror);
            // The seed-to-seed spread of the odd part in linear response: one +/- gamma
            // pair of small-strain runs per seed.
            for &seed in &v.spread_seeds {
                out.extend(pair(SPREAD, length, d, k, Window::Small, &[seed]));
            }
            for &seed in &v.scale_seeds {
                out.extend(pair(SCALE, length, d, k, Window::Small, &[seed]));
            }
        }
        if let Some(m) = v.converged_midpoints {
            let finer: Vec<Need> = out.iter().map(|n| n.clone().at_midpoints(m)).collect();
            out.extend(finer);
        }
        out.extend(corrections);
        out
    }
    fn judges(&self) -> bool {
        true
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let mut loaded = Vec::new();
        for i in inputs {
            let source = i
                .need
                .source
                .ok_or_else(|| err(format!("{}: not a series the claims read", i.label)))?;
            loaded.push((source, i.key, load_series(i.dir).map_err(err)?));
        }
        let series: Vec<verify::Series> = loaded
            .iter()
            .map(|(source, key, l)| verify::Series {
                source: *source,
                key,
                meta: &l.meta,
                rows: &l.rows,
                networks: &l.networks,
                levels: None,
            })
            .collect();
        // The inputs at the profile's resolution come first (the judged series of the other
        // scenes lead); with `converged_midpoints`, the same series at that resolution follow,
        // or with a two-level `correction`, the corrections on the last seeds.
        let model = self.1;
        let correction = self.0.as_ref().and_then(|v| v.two_level());
        let converged = self
            .0
            .as_ref()
            .and_then(|v| v.converged_midpoints)
            .or(correction.map(|c| c.midpoints));
        if let Some(s) = series
            .iter()
            .find(|s| s.meta.midpoints != model && Some(s.meta.midpoints) != converged)
        {
            return Err(err(format!(
                "a judged series is at {} midpoints per segment (a figure at its own `midpoints`), neither the profile's {model} nor verify.converged_midpoints: the claims judge one model and, beside it, one converged resolution",
                s.meta.midpoints
            )));
        }
        let (at_model, finer): (Vec<verify::Series>, Vec<verify::Series>) = series
            .iter()
            .cloned()
            .partition(|s| s.meta.midpoints == model);
        let corrected = match correction {
            Some(_) => two_level_series(&at_model, &finer).map_err(err)?,
            None => Vec::new(),
        };
        let claims = if let Some(c) = correction {
            judge_two_levels(&at_model, &corrected, c)
        } else if finer.is_empty() {
            verify::evaluate(&at_model, super::figure_of)
        } else {
            verify::at_two_resolutions(
                verify::evaluate(&at_model, super::figure_of),
                verify::evaluate(&finer, super::figure_of),
            )
        };
        let files = vec![
            ("claims.md".to_string(), verify::claims_md(&claims)),
            (
                "claims.csv".to_string(),
                verify::claims_csv(&claims).map_err(err)?,
            ),
            ("mirror.csv".to_string(), verify::mirror_csv(&at_model)),
            (
                "networks.csv".to_string(),
                super::load::networks_csv(loaded.iter().map(|(_, _, l)| l)).map_err(err)?,
            ),
        ];
        Ok(Rendered {
            files,
            summary: summary(&claims),
        })
    }
}

/// "N claims: P pass, F fail, R not resolved, T not tested".
fn summary(claims: &[verify::Claim]) -> String {
    let count = |v: verify::Verdict| claims.iter().filter(|c| c.verdict == v).count();
    format!(
        "{} claims: {} pass, {} fail, {} not resolved, {} not tested",
        claims.len(),
        count(verify::Verdict::Pass),
        count(verify::Verdict::Fail),
        count(verify::Verdict::NotResolved),
        count(verify::Verdict::NotTested)
    )
}

/// The claims at the profile's model and, beside each, on the converged set of a two-level
/// correction `c`: each corrected point, and the finite-size scale's pairs of the profile's
/// model (a spread, not a mean the claims take); the points beyond the correction's
/// densities are left out, and counted.
fn judge_two_levels(
    at_model: &[verify::Series],
    corrected: &[(Source, &str, verify::two_level::Corrected)],
    c: &Correction,
) -> Vec<verify::Claim> {
    let mut set: Vec<verify::Series> = corrected
        .iter()
        .map(|(source, key, k)| k.series(*source, key))
        .collect();
    set.extend(at_model.iter().filter(|s| scale_source(s.source)).cloned());
    let uncorrected = at_model
        .iter()
        .filter(|s| !scale_source(s.source))
        .filter(|s| {
            !corrected
                .iter()
                .any(|(source, key, _)| *source == s.source && *key == s.key)
        })
        .count();
    let left_out = if uncorrected == 0 {
        String::new()
    } else {
        format!(
            "{uncorrected} judged series beyond L/l_c = {} past linear response left out",
            c.max_density
        )
    };
    verify::at_two_levels(
        verify::evaluate(at_model, super::figure_of),
        verify::evaluate(&set, super::figure_of),
        c.networks,
        &left_out,
    )
}

/// The sources of the finite-size scale's small-strain pairs.
fn scale_source(s: Source) -> bool {
    matches!(
        s,
        Source::SpreadPlus | Source::SpreadMinus | Source::ScalePlus | Source::ScaleMinus
    )
}

/// Each correction series (`finer`) with the point it corrects (the same source and point at
/// the profile's resolution, on seeds that include its own), as the two-level estimate.
pub(crate) fn two_level_series<'a>(
    at_model: &[verify::Series<'a>],
    finer: &[verify::Series<'a>],
) -> Result<Vec<(Source, &'a str, verify::two_level::Corrected)>, verify::two_level::CorrectionError>
{
    // One strain grid: the same window of the profile's grid.
    let grid = |s: &verify::Series| s.rows.iter().map(|r| r.gamma.to_bits()).collect::<Vec<_>>();
    let mut out = Vec::new();
    for f in finer {
        let fm = f.meta;
        let found = at_model.iter().find(|s| {
            let m = s.meta;
            s.source == f.source
                && m.length == fm.length
                && m.width == fm.width
                && m.target_density == fm.target_density
                && m.kappa == fm.kappa
                && m.pair == fm.pair
                && grid(s) == grid(f)
                && fm.seeds.iter().all(|x| m.seeds.contains(x))
        });
        let Some(c) = found else {
            return Err(verify::two_level::CorrectionError::NoPoint {
                m: fm.midpoints,
                density: fm.target_density,
                kappa: fm.kappa,
                seeds: fm.seeds.clone(),
            });
        };
        let k = verify::two_level::correct((c.meta, c.rows, c.networks), (fm, f.networks))?;
        out.push((c.source, c.key, k));
    }
    Ok(out)
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(NAME, e)
}
