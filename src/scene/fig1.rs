//! Fig. 1: the strained network of the first seed, stretched segments red, compressed blue.

use super::check::{density, kappa, length, positive, refuse};
use super::{typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError, What};
use crate::network::io::read_dir;
use crate::plot::network::draw_state;
use crate::shear::run_files::{check_saved_state, read_state, StateMeta};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const KIND: Kind = Kind {
    name: "fig1",
    parse,
    resolved: false,
    reads: &[],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig1 {
    pub density: f64,
    pub kappa: f64,
    /// The saved state nearest this strain is drawn (must be among `shear.save_states`).
    pub gamma: f64,
    pub length: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig1 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappa(format!("{at}.kappa"), x.kappa, ctx)?;
    positive(format!("{at}.gamma"), x.gamma)?;
    length(format!("{at}.length"), x.length)?;
    if !ctx
        .save_states
        .iter()
        .any(|g| (g - x.gamma).abs() <= 1e-12 * x.gamma)
    {
        let sh = at.rsplit_once(".figures.").map_or(at, |(p, _)| p);
        return Err(refuse(
            format!("{at}.gamma"),
            &format!("one of {sh}.shear.save_states {:?}", ctx.save_states),
            x.gamma,
        ));
    }
    Ok(Box::new(x))
}

impl Scene for Fig1 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        let (density, kappa) = (self.density, self.kappa);
        vec![
            Need {
                role: "network",
                density,
                kappa,
                source: None,
                what: What::Network {
                    width: None,
                    length,
                    density,
                },
            },
            Need {
                role: "state",
                density,
                kappa,
                source: None,
                what: What::Run {
                    length,
                    density,
                    kappa,
                },
            },
        ]
    }
    fn render(&self, inputs: &[Input], out: &Path) -> Result<Rendered, SceneError> {
        let stored = read_dir(inputs[0].dir).map_err(err)?;
        let states = inputs[1].dir.join("run.states");
        let mut best: Option<(f64, PathBuf)> = None;
        let entries =
            std::fs::read_dir(&states).map_err(|e| err(format!("{}: {e}", states.display())))?;
        for e in entries {
            let p = e.map_err(err)?.path();
            if p.extension().is_some_and(|x| x == "toml") {
                let text = std::fs::read_to_string(&p)
                    .map_err(|e| err(format!("{}: {e}", p.display())))?;
                let m: StateMeta = toml::from_str(&text)
                    .map_err(|e| err(format!("{}: {}", p.display(), e.message())))?;
                let d = (m.gamma.abs().ln() - self.gamma.ln()).abs();
                if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
                    best = Some((d, p.with_extension("csv")));
                }
            }
        }
        let (_, path) = best.ok_or_else(|| err(format!("{}: no saved state", states.display())))?;
        let (sm, pos) = read_state(&path, stored.net.nodes.len()).map_err(err)?;
        check_saved_state(&path, &stored, &sm, &pos).map_err(err)?;
        let strains =
            draw_state(&stored, Some((&sm, &pos)), &out.join("fig1.svg"), 700).map_err(err)?;
        let mut csv = String::from("segment,strain\n");
        for (i, s) in strains.iter().enumerate() {
            csv.push_str(&format!("{i},{s:e}\n"));
        }
        let m = &stored.meta;
        let caption = format!(
            "Fig. 1. The network at gamma = {:.4} (the saved step nearest {}), kappa = {:e}: segments stretched red, compressed blue, intensity by |strain| (saturating at its 95th percentile). W = {}, L = {}, L/l_c = {} (measured {:.2}), seed {}.",
            sm.gamma, self.gamma, sm.kappa, m.width, m.length, m.target_density, m.measured_density, m.seed
        );
        Ok(Rendered {
            files: vec![("fig1.csv".into(), csv), ("fig1.md".into(), caption)],
            summary: format!("state at gamma {:.4}", sm.gamma),
        })
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
