//! Where each minimizer fails (Fig. 8): every strain step of a shear run, at every kappa,
//! minimized by every method from the same start under the same work budget.
//!
//! Protocol per kappa: a reference shear run with Newton (the tool's default protocol,
//! halvings included) gives the relaxed state at each strain. Cell (method, kappa, step i)
//! starts from the reference state at strain i-1 (the reference state itself at step 1,
//! gamma = 0), moved affinely to strain i, and minimizes with the method under the budget:
//! the cells are independent and every method faces the same problem. A cell records how
//! the minimization ended and the work it took (deterministic, `WorkCosts`).

use crate::energy::NetworkEnergy;
use crate::minimize::newton::Newton;
use crate::minimize::work::{WorkBudget, WorkCosts};
use crate::minimize::{run, Options, Solver, Termination};
use crate::network::Network;
use crate::shear::{Shear, ShearParams};
use serde::{Deserialize, Serialize};

/// What to map (also the parameters of the pipeline's stability artifact: Fig. 8).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilityParams {
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// The strain protocol (its kappa and solver are replaced per run).
    pub shear: ShearParams,
    /// Work budget of each cell, in gradient evaluations.
    pub work_limit: f64,
    pub costs: WorkCosts,
}

/// One cell of the map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilityCell {
    pub solver: Solver,
    pub kappa: f64,
    /// Strain step, counted from 1.
    pub step: usize,
    pub gamma: f64,
    pub termination: Termination,
    /// Work the cell took, in gradient evaluations.
    pub work: f64,
    pub iterations: u64,
    /// Final residual (max gradient beyond round-off, over the force scale).
    pub residual: f64,
    /// The reference (Newton) step at this strain converged: where it did not, no method
    /// is expected to.
    pub reference_converged: bool,
    /// Wall time of the cell (a timing field).
    pub seconds: f64,
}

/// Map `net`; `progress` is told about each finished (solver, kappa) row.
pub fn run_stability(
    net: &Network,
    p: &StabilityParams,
    mut progress: impl FnMut(&str),
) -> Vec<StabilityCell> {
    let mut cells = Vec::new();
    let schedule = p.shear.schedule();
    for &kappa in &p.kappas {
        // The reference path: the relaxed state before each step, and whether the step
        // itself converged.
        let params = ShearParams {
            kappa,
            solver: Solver::Newton,
            ..p.shear.clone()
        };
        let mut shear = Shear::new(net, params);
        let mut starts = Vec::with_capacity(schedule.len());
        for &gamma in &schedule {
            let before = (shear.gamma, shear.u.clone());
            let step = shear.step_to(gamma);
            starts.push((before, step.converged));
        }
        let energy = NetworkEnergy::new(net, p.shear.mu, kappa);
        for &solver in &p.solvers {
            // One workspace per row: a minimization's result depends on its start alone.
            let mut newton = Newton::default();
            let mut failed = 0;
            for (i, ((g0, u0), reference_converged)) in starts.iter().enumerate() {
                let gamma = schedule[i];
                let guess = energy.affine_predict(u0, gamma - g0);
                let opts = Options {
                    ftol: p.shear.ftol,
                    work: Some(WorkBudget {
                        costs: p.costs,
                        limit: p.work_limit,
                        marks: Vec::new(),
                    }),
                    ..Options::default()
                };
                let m = run(solver, &mut newton, &energy.at(gamma), guess, &opts)
                    .expect("the reference states are finite");
                if !m.termination.converged() {
                    failed += 1;
                }
                cells.push(StabilityCell {
                    solver,
                    kappa,
                    step: i + 1,
                    gamma,
                    termination: m.termination,
                    work: p.costs.work(&m.counts),
                    iterations: m.iterations,
                    residual: m.residual,
                    reference_converged: *reference_converged,
                    seconds: m.seconds,
                });
            }
            progress(&format!(
                "kappa {kappa:e} {}: {failed} of {} steps not converged",
                solver.as_str(),
                schedule.len()
            ));
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(solvers: Vec<Solver>) -> StabilityParams {
        StabilityParams {
            kappas: vec![1e-3],
            solvers,
            shear: ShearParams {
                gamma_min: 1e-3,
                gamma_max: 0.1,
                steps: 4,
                ..ShearParams::default()
            },
            work_limit: 400.0,
            costs: WorkCosts::BENCHMARK,
        }
    }

    #[test]
    fn cells_are_independent_of_the_other_methods_and_respect_the_budget() {
        let net = crate::network::generate::test_network();
        let both = run_stability(&net, &params(vec![Solver::Newton, Solver::Cg]), |_| {});
        let alone = run_stability(&net, &params(vec![Solver::Cg]), |_| {});
        let strip = |c: &StabilityCell| StabilityCell {
            seconds: 0.0,
            ..c.clone()
        };
        let cg: Vec<StabilityCell> = both
            .iter()
            .filter(|c| c.solver == Solver::Cg)
            .map(strip)
            .collect();
        assert_eq!(cg, alone.iter().map(strip).collect::<Vec<_>>());
        assert_eq!(both.len(), 8);
        let one_iteration = 400.0;
        for c in &both {
            assert!(c.work <= 400.0 + one_iteration, "{c:?}");
            if c.termination == Termination::WorkLimit {
                assert!(c.work >= 400.0, "{c:?}");
            }
        }
        // A map of each kappa alone is that kappa's part of the map of both (the
        // pipeline's tasks, one per kappa, drawn as one figure).
        let two = |kappas: Vec<f64>| StabilityParams {
            kappas,
            ..params(vec![Solver::Newton, Solver::Cg])
        };
        let joint: Vec<StabilityCell> = run_stability(&net, &two(vec![1e-3, 1e-5]), |_| {})
            .iter()
            .map(strip)
            .collect();
        let mut split: Vec<StabilityCell> = Vec::new();
        for k in [1e-3, 1e-5] {
            split.extend(run_stability(&net, &two(vec![k]), |_| {}).iter().map(strip));
        }
        assert_eq!(joint, split);
        // From the relaxed state at small strain Newton converges within the budget
        // wherever its reference run did.
        for c in both.iter().filter(|c| c.solver == Solver::Newton) {
            assert_eq!(c.termination.converged(), c.reference_converged, "{c:?}");
        }
    }
}

/// The pipeline's name for the parameters of a stability artifact.
pub type StabilitySpec = StabilityParams;
