//! Whole shear runs, minimizer against minimizer: `mikado bench --only shear`.
//!
//! One seeded network, one kappa, the paper profile's schedule (40 strains log-spaced from
//! 1e-3 to 2, halvings and iteration caps as in `mikado shear`), sheared once per solver in
//! the same process, so that their times compare on the same machine state. `--steps N`
//! runs only the first N strains of the schedule (for the scaling table).

use super::{peak_rss_bytes, reset_peak_rss};
use crate::minimize::newton::Ordering;
use crate::minimize::Solver;
use crate::network::Network;
use crate::shear::{Shear, ShearParams};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What to run.
#[derive(Clone, Debug)]
pub struct ShearBenchParams {
    pub kappa: f64,
    pub solvers: Vec<Solver>,
    /// The protocol (kappa and solver are set per run).
    pub shear: ShearParams,
    /// Strains of the schedule to run (None: all).
    pub steps: Option<usize>,
    /// Orderings of the factorization; every solver runs with each.
    pub orderings: Vec<Ordering>,
}

/// One row of `bench --only shear` (one solver's run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearBenchRow {
    pub solver: Solver,
    pub ordering: Ordering,
    pub width: f64,
    pub length: f64,
    /// L/l_c as measured on the network.
    pub density: f64,
    pub dof: usize,
    pub kappa: f64,
    pub steps: usize,
    pub converged_steps: usize,
    /// Minimizer iterations, halvings included.
    pub iterations: u64,
    /// Numerical Cholesky factorizations (0 for the gradient methods).
    pub factorizations: u64,
    pub seconds: f64,
    /// Peak resident memory during this run (MiB); empty where the OS does not tell.
    pub peak_rss_mib: Option<f64>,
}

/// Shear `net` once per solver; `progress` is told about each finished run.
pub fn run_shear_bench(
    net: &Network,
    length: f64,
    density: f64,
    p: &ShearBenchParams,
    mut progress: impl FnMut(&ShearBenchRow),
) -> Vec<ShearBenchRow> {
    let mut rows = Vec::new();
    for (&solver, &ordering) in p
        .solvers
        .iter()
        .flat_map(|s| p.orderings.iter().map(move |o| (s, o)))
    {
        let params = ShearParams {
            kappa: p.kappa,
            solver,
            ..p.shear.clone()
        };
        let mut schedule = params.schedule();
        if let Some(n) = p.steps {
            schedule.truncate(n);
        }
        let peak_known = reset_peak_rss();
        let start = Instant::now();
        let mut shear = Shear::new(net, params);
        shear.set_ordering(ordering);
        let (mut iterations, mut converged) = (0u64, 0usize);
        for &gamma in &schedule {
            let step = shear.step_to(gamma);
            iterations += step.iterations;
            converged += usize::from(step.converged);
        }
        let row = ShearBenchRow {
            solver,
            ordering,
            width: net.width,
            length,
            density,
            dof: shear.energy.n_dof(),
            kappa: p.kappa,
            steps: schedule.len(),
            converged_steps: converged,
            iterations,
            factorizations: shear.factorizations(),
            seconds: start.elapsed().as_secs_f64(),
            peak_rss_mib: peak_rss_bytes()
                .filter(|_| peak_known)
                .map(|b| b as f64 / (1024.0 * 1024.0)),
        };
        progress(&row);
        rows.push(row);
    }
    rows
}
