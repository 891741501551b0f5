//! Speed against accuracy of the minimizers on one strain step.
//!
//! Protocol: relax the network at gamma_0 with Newton, step to gamma_1 with the
//! affine guess, and minimize with each solver once, recording when each tolerance of the
//! ladder is first reached (time, evaluations, factorizations, the state). The error of
//! sigma_s at each milestone is measured against a Newton run at 1e-4 of the default
//! tolerance. A run is capped in time; tolerances it did not reach are rows with
//! `converged = false`.

use crate::energy::NetworkEnergy;
use crate::minimize::newton::Newton;
use crate::minimize::{run, Options, Solver, DEFAULT_FTOL};
use crate::network::Network;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchParams {
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    pub gamma_from: f64,
    pub gamma_to: f64,
    pub time_limit: Duration,
    /// Tolerances recorded, loosest first; the last is the one each run aims at.
    pub ladder: Vec<f64>,
}

impl Default for BenchParams {
    fn default() -> Self {
        BenchParams {
            kappas: vec![1e-3, 1e-5, 1e-7],
            solvers: Solver::ALL.to_vec(),
            gamma_from: 0.0100,
            gamma_to: 0.0125,
            time_limit: Duration::from_secs(30),
            ladder: vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, DEFAULT_FTOL],
        }
    }
}

/// One row of the benchmark table (the CSV columns of issue 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchRow {
    pub solver: Solver,
    pub kappa: f64,
    pub tolerance: f64,
    pub seconds: f64,
    pub energy_evals: u64,
    pub gradient_evals: u64,
    pub factorizations: u64,
    pub residual: f64,
    pub sigma_s_error: f64,
    /// |sigma_n - reference| / |reference sigma_s|: relative to the shear stress, since
    /// sigma_n passes through zero at small strain.
    pub sigma_n_error: f64,
    pub converged: bool,
}

/// The reference of one kappa: what the rows are measured against.
#[derive(Clone, Debug)]
pub struct Reference {
    pub kappa: f64,
    pub sigma_s: f64,
    pub seconds: f64,
    pub residual: f64,
    pub converged: bool,
}

/// Run the benchmark on `net`; `progress` is told about each finished run.
pub fn run_bench(
    net: &Network,
    p: &BenchParams,
    mut progress: impl FnMut(&str),
) -> (Vec<BenchRow>, Vec<Reference>) {
    let mut rows = Vec::new();
    let mut refs = Vec::new();
    for &kappa in &p.kappas {
        let e = NetworkEnergy::new(net, 1.0, kappa);
        let mut newton = Newton::default();
        let opts0 = Options::default();
        let relaxed = run(
            Solver::Newton,
            &mut newton,
            &e.at(p.gamma_from),
            vec![0.0; e.n_dof()],
            &opts0,
        )
        .expect("finite start");
        progress(&format!(
            "kappa {kappa:e}: relaxed at gamma {} ({}, {:.2} s)",
            p.gamma_from,
            relaxed.termination.as_str(),
            relaxed.seconds
        ));
        let guess = e.affine_predict(&relaxed.x, p.gamma_to - p.gamma_from);
        let obj = e.at(p.gamma_to);
        let tight = Options {
            ftol: 1e-4 * DEFAULT_FTOL,
            ..Options::default()
        };
        let reference =
            run(Solver::Newton, &mut newton, &obj, guess.clone(), &tight).expect("finite start");
        let stress_ref = e.stresses(p.gamma_to, &reference.x);
        let sigma_ref = stress_ref.sigma_s;
        refs.push(Reference {
            kappa,
            sigma_s: sigma_ref,
            seconds: reference.seconds,
            residual: reference.residual,
            converged: reference.termination.converged(),
        });
        for &solver in &p.solvers {
            let opts = Options {
                ftol: *p.ladder.last().expect("non-empty ladder"),
                time_limit: Some(p.time_limit),
                milestones: p.ladder.clone(),
                ..Options::default()
            };
            let mut fresh = Newton::default();
            let m = run(solver, &mut fresh, &obj, guess.clone(), &opts).expect("finite start");
            progress(&format!(
                "kappa {kappa:e}: {} {} after {:.2} s, residual {:.2e}",
                solver.as_str(),
                m.termination.as_str(),
                m.seconds,
                m.residual
            ));
            for &tol in &p.ladder {
                // The first time the run reached `tol`, or its end if it never did.
                let reached = m.milestones.iter().find(|ms| ms.tolerance == tol);
                let (seconds, counts, residual, x) = match reached {
                    Some(ms) => (ms.seconds, ms.counts, ms.residual, &ms.x),
                    None => (m.seconds, m.counts, m.residual, &m.x),
                };
                let st = e.stresses(p.gamma_to, x);
                let s = st.sigma_s;
                rows.push(BenchRow {
                    solver,
                    kappa,
                    tolerance: tol,
                    seconds,
                    energy_evals: counts.energy_evals,
                    gradient_evals: counts.gradient_evals,
                    factorizations: counts.factorizations,
                    residual,
                    sigma_s_error: ((s - sigma_ref) / sigma_ref).abs(),
                    sigma_n_error: ((st.sigma_n - stress_ref.sigma_n) / sigma_ref).abs(),
                    // The final tolerance also needs the run's own verdict (a saddle reached
                    // at the tolerance is not converged).
                    converged: reached.is_some() && (tol > opts.ftol || m.termination.converged()),
                });
            }
        }
    }
    (rows, refs)
}
