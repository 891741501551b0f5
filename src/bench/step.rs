//! Speed against accuracy of the minimizers on one strain step (Fig. 6).
//!
//! Protocol: relax the network at gamma_0 with Newton, step to gamma_1 with the affine
//! guess, and minimize with each solver once under a work budget (`WorkBudget`, in
//! gradient-evaluation equivalents: deterministic, so the table is the same on every
//! machine). Along the run the state is recorded at geometrically spaced amounts of work,
//! at the first crossing of each residual tolerance of the ladder, and where the
//! Numerical Recipes stopping rule of the paper's minimizer (`frprmn`) would have stopped;
//! the errors of sigma_S and sigma_N at each are measured against a Newton run at 1e-4 of
//! the default tolerance. A last row per run says where and why it stopped.

use crate::energy::{NetworkEnergy, Stresses};
use crate::minimize::newton::Newton;
use crate::minimize::work::{geometric_marks, WorkBudget, WorkCosts};
use crate::minimize::{run, Mark, Minimized, Options, Solver, Termination, DEFAULT_FTOL};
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
    /// Work budget of each run, in gradient evaluations.
    pub work_limit: f64,
    pub costs: WorkCosts,
    /// Work marks per decade, from one gradient evaluation to `work_limit`.
    pub marks_per_decade: usize,
    /// A wall-clock cap besides the work budget (None for audited runs: a run it stops
    /// would not be reproducible).
    pub time_limit: Option<Duration>,
    /// Tolerances recorded, loosest first; the last is the one each run aims at.
    pub ladder: Vec<f64>,
    /// Tolerances of the Numerical Recipes energy rule recorded (`Options::energy_rule`).
    pub energy_rule: Vec<f64>,
}

/// The parameters of the pipeline's benchmark artifact (Fig. 6): the rest of
/// [`BenchParams`] keeps its defaults.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchSpec {
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each run, in gradient evaluations.
    pub work_limit: f64,
    pub costs: WorkCosts,
}

impl BenchSpec {
    pub fn params(&self) -> BenchParams {
        BenchParams {
            kappas: self.kappas.clone(),
            solvers: self.solvers.clone(),
            work_limit: self.work_limit,
            costs: self.costs,
            ..BenchParams::default()
        }
    }
}

impl Default for BenchParams {
    fn default() -> Self {
        BenchParams {
            kappas: vec![1e-3, 1e-5, 1e-7],
            solvers: Solver::ALL.to_vec(),
            gamma_from: 0.0100,
            gamma_to: 0.0125,
            work_limit: 1e5,
            costs: WorkCosts::BENCHMARK,
            marks_per_decade: 4,
            time_limit: None,
            ladder: vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, DEFAULT_FTOL],
            energy_rule: vec![1e-6, 1e-8, 1e-10],
        }
    }
}

/// What a row of the table records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RowMark {
    /// The first iterate at or beyond `mark_value` gradient evaluations of work.
    Work,
    /// The first iterate whose residual fell to `mark_value`.
    Residual,
    /// Where the Numerical Recipes rule (`frprmn`) of tolerance `mark_value` would stop.
    NrRule,
    /// The last iterate (`termination` says why the run stopped).
    End,
}

/// One row of the benchmark table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchRow {
    pub solver: Solver,
    pub kappa: f64,
    pub mark: RowMark,
    /// The work, tolerance or rule tolerance of the mark (empty for `end`).
    pub mark_value: Option<f64>,
    /// Work done to this iterate, in gradient evaluations (`WorkCosts`).
    pub work: f64,
    /// Wall time to this iterate (a timing field: differs from run to run).
    pub seconds: f64,
    pub energy_evals: u64,
    pub gradient_evals: u64,
    pub hessian_evals: u64,
    pub factorizations: u64,
    pub solves: u64,
    pub products: u64,
    pub residual: f64,
    pub sigma_s_error: f64,
    /// |sigma_n - reference| / |reference sigma_s|: relative to the shear stress, since
    /// sigma_n passes through zero at small strain.
    pub sigma_n_error: f64,
    /// How the whole run ended (the same on every row of the run).
    pub termination: Termination,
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
    let decades = p.work_limit.max(1.0).log10();
    let count = (decades * p.marks_per_decade as f64).round() as usize + 1;
    let marks = geometric_marks(1.0, p.work_limit, count);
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
                time_limit: p.time_limit,
                milestones: p.ladder.clone(),
                work: Some(WorkBudget {
                    costs: p.costs,
                    limit: p.work_limit,
                    marks: marks.clone(),
                }),
                energy_rule: p.energy_rule.clone(),
                ..Options::default()
            };
            let mut fresh = Newton::default();
            let m = run(solver, &mut fresh, &obj, guess.clone(), &opts).expect("finite start");
            progress(&format!(
                "kappa {kappa:e}: {} {} after {:.0} gradient evaluations ({:.2} s), residual {:.2e}",
                solver.as_str(),
                m.termination.as_str(),
                p.costs.work(&m.counts),
                m.seconds,
                m.residual
            ));
            rows.extend(solver_rows(&e, p, solver, kappa, &m, stress_ref));
        }
    }
    (rows, refs)
}

/// The rows of one solver's minimization `m` at `kappa`: one per milestone it passed, then
/// its end, each with its work, counts and stress errors against the reference stresses.
fn solver_rows(
    e: &NetworkEnergy,
    p: &BenchParams,
    solver: Solver,
    kappa: f64,
    m: &Minimized,
    stress_ref: Stresses,
) -> Vec<BenchRow> {
    let sigma_ref = stress_ref.sigma_s;
    let ends = std::iter::once((RowMark::End, None, m.seconds, m.counts, m.residual, &m.x));
    let marked = m.milestones.iter().map(|ms| {
        let (kind, value) = match ms.mark {
            Mark::Work(w) => (RowMark::Work, w),
            Mark::Residual(t) => (RowMark::Residual, t),
            Mark::EnergyRule(t) => (RowMark::NrRule, t),
        };
        (kind, Some(value), ms.seconds, ms.counts, ms.residual, &ms.x)
    });
    marked
        .chain(ends)
        .map(|(mark, mark_value, seconds, counts, residual, x)| {
            let st = e.stresses(p.gamma_to, x);
            BenchRow {
                solver,
                kappa,
                mark,
                mark_value,
                work: p.costs.work(&counts),
                seconds,
                energy_evals: counts.energy_evals,
                gradient_evals: counts.gradient_evals,
                hessian_evals: counts.hessian_evals,
                factorizations: counts.factorizations,
                solves: counts.solves,
                products: counts.products,
                residual,
                sigma_s_error: ((st.sigma_s - sigma_ref) / sigma_ref).abs(),
                sigma_n_error: ((st.sigma_n - stress_ref.sigma_n) / sigma_ref).abs(),
                termination: m.termination,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The benchmark of each kappa alone is that kappa's part of the benchmark of both (the
    /// pipeline's tasks, one per kappa, drawn as one Fig. 6): nothing carries over from one
    /// kappa to the next.
    #[test]
    fn a_benchmark_of_each_kappa_alone_is_its_part_of_the_joint_one() {
        let net = crate::network::generate::test_network();
        let of = |kappas: Vec<f64>| BenchParams {
            kappas,
            solvers: vec![Solver::Newton, Solver::Cg],
            work_limit: 300.0,
            ..BenchParams::default()
        };
        let timeless = |rows: Vec<BenchRow>| -> Vec<BenchRow> {
            rows.into_iter()
                .map(|r| BenchRow { seconds: 0.0, ..r })
                .collect()
        };
        let joint = timeless(run_bench(&net, &of(vec![1e-3, 1e-5]), |_| {}).0);
        let mut split = Vec::new();
        for k in [1e-3, 1e-5] {
            split.extend(timeless(run_bench(&net, &of(vec![k]), |_| {}).0));
        }
        assert!(joint.iter().any(|r| r.kappa == 1e-5) && joint.len() > 4);
        assert_eq!(joint, split);
    }
}
