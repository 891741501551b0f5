//! Fig. 6 (beyond the paper): wall time against the error of sigma_S and sigma_N per
//! minimizer, on one strain step of the first seed's network.

use super::check::{density, kappas, length, methods};
use super::{
    of_all_kappas, typed, Context, Input, Kind, Need, Refusal, Rendered, Scene, SceneError, What,
};
use crate::bench::{BenchRow, BenchSpec};
use crate::hash::read_rows;
use crate::minimize::work::WorkCosts;
use crate::minimize::Solver;
use crate::plot::fig6;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig6",
    parse,
    resolved: false,
    reads: &[],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig6 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each minimization, in gradient-evaluation equivalents (deterministic,
    /// unlike a time limit, so the figure is reproduced byte for byte).
    pub work_limit: f64,
    /// Cost of each operation in gradient evaluations (`mikado bench --only costs`); none:
    /// those measured on the paper profile's benchmark network.
    pub costs: Option<WorkCosts>,
    pub width: Option<f64>,
    pub length: Option<f64>,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let x: Fig6 = typed(v, at)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    methods(at, &x.solvers, x.work_limit, &x.costs)?;
    length(format!("{at}.length"), x.length)?;
    length(format!("{at}.width"), x.width)?;
    Ok(Box::new(x))
}

impl Fig6 {
    fn costs(&self) -> WorkCosts {
        self.costs.unwrap_or(WorkCosts::BENCHMARK)
    }
}

impl Scene for Fig6 {
    named_by_kind!();
    /// One benchmark per kappa (a column of the figure), each its own task: a change of
    /// one kappa recomputes its column alone, and the columns run side by side.
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        self.kappas
            .iter()
            .map(|&kappa| Need {
                role: "bench",
                density: self.density,
                kappa,
                source: None,
                what: What::Bench {
                    width: self.width.unwrap_or(ctx.width),
                    length: self.length.unwrap_or(ctx.length),
                    density: self.density,
                    spec: BenchSpec {
                        kappas: vec![kappa],
                        solvers: self.solvers.clone(),
                        work_limit: self.work_limit,
                        costs: self.costs(),
                    },
                },
            })
            .collect()
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        // The columns' rows in the order of the kappas, as one benchmark of them all.
        let mut rows: Vec<BenchRow> = Vec::new();
        for i in inputs {
            rows.extend(read_rows::<BenchRow>(&i.dir.join("bench.csv")).map_err(err)?);
        }
        let first = inputs
            .first()
            .ok_or_else(|| err("no benchmark among the inputs"))?;
        let d = fig6::fig6(&rows, of_all_kappas(first.label), &self.costs()).map_err(err)?;
        Ok(Rendered::figure(
            KIND.name,
            d,
            format!("{} rows", rows.len()),
        ))
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
