//! Fig. 8 (beyond the paper): where each minimizer fails, kappa against the strain steps of
//! a shear run on the first seed's network under a work budget per step, and Newton's own
//! steps at `newton_kappa` against density (the profile's shear runs).

use super::check::{densities, density, kappa, kappas, length, methods};
use super::{
    of_all_kappas, typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError, What,
};
use crate::bench::stability::StabilityCell;
use crate::hash::read_rows;
use crate::minimize::work::WorkCosts;
use crate::minimize::Solver;
use crate::plot::fig8;
use crate::shear::run_files::read_run;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig8",
    parse,
    resolved: false,
    reads: &[],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig8 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each step, in gradient-evaluation equivalents.
    pub work_limit: f64,
    /// As for Fig. 6; none: those of the paper profile's benchmark network.
    pub costs: Option<WorkCosts>,
    pub length: Option<f64>,
    pub newton_kappa: f64,
    pub newton_densities: Vec<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig8 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    methods(at, &x.solvers, x.work_limit, &x.costs)?;
    length(format!("{at}.length"), x.length)?;
    kappa(format!("{at}.newton_kappa"), x.newton_kappa, ctx)?;
    densities(format!("{at}.newton_densities"), &x.newton_densities)?;
    Ok(Box::new(x))
}

impl Scene for Fig8 {
    named_by_kind!();
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let length = self.length.unwrap_or(ctx.length);
        // One map per kappa (a row of every panel), each its own task: a change of one
        // kappa recomputes its row alone, and the rows run side by side.
        let mut v: Vec<Need> = self
            .kappas
            .iter()
            .map(|&kappa| Need {
                role: "stability",
                density: self.density,
                kappa,
                source: None,
                what: What::Stability {
                    length,
                    density: self.density,
                    shear_kappa: self.newton_kappa,
                    kappas: vec![kappa],
                    solvers: self.solvers.clone(),
                    work_limit: self.work_limit,
                    costs: self.costs.unwrap_or(WorkCosts::BENCHMARK),
                },
            })
            .collect();
        // Newton's steps against density: the profile's own runs of the first seed.
        for &d in &self.newton_densities {
            let kappa = self.newton_kappa;
            v.push(Need {
                role: "newton",
                density: d,
                kappa,
                source: None,
                what: What::Run {
                    length,
                    density: d,
                    kappa,
                },
            });
        }
        v
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        // The kappas' cells in their order, as one map of them all.
        if inputs.len() < self.kappas.len() || self.kappas.is_empty() {
            return Err(err("fewer stability maps among the inputs than kappas"));
        }
        let (maps, runs) = inputs.split_at(self.kappas.len());
        let mut cells: Vec<StabilityCell> = Vec::new();
        for i in maps {
            cells.extend(read_rows::<StabilityCell>(&i.dir.join("stability.csv")).map_err(err)?);
        }
        let mut newton = Vec::new();
        for i in runs {
            let (_, rows) = read_run(&i.dir.join("run.csv")).map_err(err)?;
            newton.push((i.need.density, rows));
        }
        let d = fig8::fig8(
            &cells,
            &newton,
            self.work_limit,
            self.newton_kappa,
            of_all_kappas(inputs[0].label),
        )
        .map_err(err)?;
        Ok(Rendered::figure(
            KIND.name,
            d,
            format!("{} cells", cells.len()),
        ))
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
