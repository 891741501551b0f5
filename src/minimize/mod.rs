//! Minimizers of a smooth objective, behind one interface, with one driver loop that owns
//! the stopping test.
//!
//! Convergence is judged on the residual: the largest component of the gradient over the
//! unknowns (the free nodes; plate nodes are not unknowns) divided by the objective's force
//! scale (for the network: the mean force on a plate node). Not converging is a value
//! (`Termination`), never a silent "done"; `Err` is for invalid input.

pub mod cg;
pub mod curvature;
pub mod driver;
pub mod fire;
pub mod lbfgs;
pub mod linesearch;
pub mod newton;
pub mod work;

pub use curvature::{curvature, Curvature};
pub use driver::{
    minimize, minimize_with, Counted, Counts, Heartbeat, Mark, Milestone, Minimized, Options,
    State, DEFAULT_FTOL,
};
use serde::{Deserialize, Serialize};

/// The value of the objective and the force scale against which residuals are judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Value {
    pub energy: f64,
    pub force_scale: f64,
}

/// A smooth objective.
pub trait Objective {
    fn dim(&self) -> usize;
    fn value(&self, x: &[f64]) -> f64;
    /// Energy and force scale; fills `g` with the gradient.
    fn value_grad(&self, x: &[f64], g: &mut [f64]) -> Value;
    /// The round-off floor of each gradient component at `x`: the part of |g_i| that double
    /// precision in the state cannot resolve. Returns false if the objective has no estimate.
    fn gradient_floor(&self, _x: &[f64], _floor: &mut [f64]) -> bool {
        false
    }
    /// True when `x` is heading into a singularity of the objective, where no minimum can
    /// be approached and the gradient grows without bound (for the network: a segment
    /// compressed to zero length, see `energy::COLLAPSE_RATIO`). Checked by the driver at
    /// every unconverged iterate.
    fn collapsed(&self, _x: &[f64]) -> bool {
        false
    }
}

/// Relative size of the round-off in a stored coordinate, times a safety factor: the
/// gradient floor is ROUND_OFF * sum_j |H_ij| |x_j| (see `HessianPattern::abs_mul`).
///
/// Measured on the W = 7, L/l_c = 15 benchmark network relaxed by Newton at kappa = 1e-3 and
/// 1e-5: max_i |g_i| / (eps sum_j |H_ij| (l_j + |x_j|)) = 0.5, so the factor 16 leaves a
/// margin of 32; the displacement error it allows, ~eps l, is far below anything a stress
/// can resolve.
pub const ROUND_OFF: f64 = 16.0 * f64::EPSILON;

/// Lower triangle of a symmetric sparse matrix in compressed sparse columns.
#[derive(Clone, Debug, PartialEq)]
pub struct HessianPattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column, all >= the column.
    pub row_idx: Vec<usize>,
}

impl HessianPattern {
    /// Index into the values of entry (row, col), row >= col; panics if absent.
    pub fn slot(&self, row: usize, col: usize) -> u32 {
        let rows = &self.row_idx[self.col_ptr[col]..self.col_ptr[col + 1]];
        let k = rows.binary_search(&row).expect("entry in the pattern");
        (self.col_ptr[col] + k) as u32
    }

    /// y = H x for the symmetric matrix with these lower-triangle values.
    pub fn mul(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let xj = x[j];
            // y[j] gathers its column's terms in a register, in the order of the column's
            // entries (the diagonal's among them), as it would in memory: the same sums.
            let mut yj = y[j];
            for (&i, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                if i == j {
                    yj += v * xj;
                } else {
                    y[i] += v * xj;
                    yj += v * x[i];
                }
            }
            y[j] = yj;
        }
    }

    /// y = |H| x, with |H| the entrywise absolute value of the symmetric matrix.
    pub fn abs_mul(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                let a = values[k].abs();
                y[i] += a * x[j];
                if i != j {
                    y[j] += a * x[i];
                }
            }
        }
    }

    /// Positions of the diagonal entries.
    pub fn diagonal_slots(&self) -> Vec<usize> {
        (0..self.n).map(|j| self.slot(j, j) as usize).collect()
    }
}

/// An objective with an exact sparse Hessian (for Newton).
pub trait SparseHessian: Objective {
    fn pattern(&self) -> &HessianPattern;
    /// Fill the lower-triangle values of the Hessian at `x`, in `pattern()`'s order.
    fn hessian(&self, x: &[f64], values: &mut [f64]);
    /// A positive semidefinite approximation of the Hessian in the same pattern, for where
    /// the exact one is indefinite; false if the objective has none.
    fn hessian_projected(&self, _x: &[f64], _values: &mut [f64]) -> bool {
        false
    }
    /// The position of each unknown, for a geometric (nested-dissection) ordering of the
    /// factorization; None if the objective has no geometry.
    fn dof_positions(&self) -> Option<Vec<[f64; 2]>> {
        None
    }
}

/// Why a minimization stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The residual reached the tolerance (and no negative curvature was found where it was
    /// looked for).
    Converged,
    /// The iteration cap was reached first.
    MaxIter,
    /// The time limit was reached first.
    TimeLimit,
    /// The work budget (`Options::work`) was spent first.
    WorkLimit,
    /// Neither the energy nor the residual improved for many iterations.
    Stalled,
    /// The line search found no acceptable step.
    LineSearchFailed,
    /// The trust region rejected every trial step of one iteration, shrinking to nothing.
    TrustRegionCollapsed,
    /// The search direction was not a descent direction even after a restart.
    NotDescent,
    /// The residual is small but the state is a saddle (negative curvature found).
    Saddle,
    /// The energy or the gradient became NaN or infinite.
    NonFinite,
    /// The Hessian could not be factorized even after regularization.
    FactorizationFailed,
    /// The iterate ran into a singularity of the objective (`Objective::collapsed`): a
    /// segment compressed to zero length, where Eq. 1 has no equilibrium.
    Collapsed,
}

impl Termination {
    pub fn converged(self) -> bool {
        self == Termination::Converged
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::MaxIter => "max_iter",
            Termination::TimeLimit => "time_limit",
            Termination::WorkLimit => "work_limit",
            Termination::Stalled => "stalled",
            Termination::LineSearchFailed => "line_search_failed",
            Termination::TrustRegionCollapsed => "trust_region_collapsed",
            Termination::NotDescent => "not_descent",
            Termination::Saddle => "saddle",
            Termination::NonFinite => "non_finite",
            Termination::FactorizationFailed => "factorization_failed",
            Termination::Collapsed => "collapsed",
        }
    }
}

/// The minimizer to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Nonlinear conjugate gradient (Polak-Ribiere+), the paper's method.
    Cg,
    /// FIRE 2.0.
    Fire,
    /// Limited-memory BFGS.
    Lbfgs,
    /// Trust-region Newton: conjugate gradients on the exact sparse Hessian, preconditioned
    /// by the sparse Cholesky factor of its positive semidefinite projection.
    Newton,
    /// Newton with a line search: the exact Hessian where positive definite, else the
    /// projected one, each factorized by sparse Cholesky.
    #[serde(rename = "newton-ls")]
    NewtonLs,
}

impl Solver {
    pub const ALL: [Solver; 5] = [
        Solver::Newton,
        Solver::NewtonLs,
        Solver::Lbfgs,
        Solver::Cg,
        Solver::Fire,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            Solver::Cg => "cg",
            Solver::Fire => "fire",
            Solver::Lbfgs => "lbfgs",
            Solver::Newton => "newton",
            Solver::NewtonLs => "newton-ls",
        }
    }
    /// Newton's methods (the exact Hessian and a factorization per iteration).
    pub fn is_newton(self) -> bool {
        matches!(self, Solver::Newton | Solver::NewtonLs)
    }
}

impl crate::choice::Choice for Solver {
    const ALL: &'static [Solver] = &Solver::ALL;
    fn name(self) -> &'static str {
        self.as_str()
    }
    fn help(self) -> &'static str {
        match self {
            Solver::Cg => "Nonlinear conjugate gradient (Polak-Ribiere+), the paper's method",
            Solver::Fire => "FIRE 2.0",
            Solver::Lbfgs => "Limited-memory BFGS",
            Solver::Newton => {
                "Trust-region Newton on the exact sparse Hessian (sparse Cholesky preconditioner)"
            }
            Solver::NewtonLs => {
                "Newton with a line search (exact Hessian where positive definite, else projected)"
            }
        }
    }
}

impl std::fmt::Display for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Error for input a minimizer refuses.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MinimizeError {
    #[error("initial state has a non-finite coordinate at index {index} ({value})")]
    NonFiniteInput { index: usize, value: f64 },
    #[error("initial state has {got} coordinates, the objective has {expected}")]
    WrongDimension { got: usize, expected: usize },
    #[error("the objective is not finite at the initial state (energy {energy})")]
    NonFiniteEnergy { energy: f64 },
}

/// What a method found at a point whose residual reached the tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The Hessian is positive definite there.
    Minimum,
    /// It was a saddle and the method moved off it; minimization goes on.
    Moved,
    /// The method cannot tell.
    Unchecked,
}

/// One minimizer's step, driven by `driver::minimize`.
pub trait Method<O: Objective + ?Sized> {
    /// Called once before the first step of a minimization (reset per-run state).
    fn start(&mut self) {}
    /// Iterations without improvement before `Stalled`, unless `Options` overrides it.
    fn stall_window(&self) -> u64 {
        2000
    }
    /// Take one step from `st`, updating it in place (x, g, energy, scale).
    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination>;
    /// Called when the residual has reached the tolerance. A method that can tell a minimum
    /// from a saddle (Newton, from its Hessian) says which, moving off a saddle if it can;
    /// the default leaves it to the driver's finite-difference probe.
    fn at_convergence(
        &mut self,
        _obj: &Counted<'_, O>,
        _st: &mut State,
    ) -> Result<Verdict, Termination> {
        Ok(Verdict::Unchecked)
    }
}

/// Run `solver` on `obj` from `x0` (the one dispatch point for the enum).
pub fn run<O: SparseHessian + ?Sized>(
    solver: Solver,
    newton: &mut newton::Newton,
    obj: &O,
    x0: Vec<f64>,
    opts: &Options,
) -> Result<Minimized, MinimizeError> {
    run_with(solver, newton, obj, x0, opts, None)
}

/// [`run`], with a heartbeat during the minimization.
pub fn run_with<O: SparseHessian + ?Sized>(
    solver: Solver,
    newton: &mut newton::Newton,
    obj: &O,
    x0: Vec<f64>,
    opts: &Options,
    beat: Option<&Heartbeat>,
) -> Result<Minimized, MinimizeError> {
    match solver {
        Solver::Cg => minimize_with(&mut cg::ConjugateGradient::default(), obj, x0, opts, beat),
        Solver::Lbfgs => minimize_with(&mut lbfgs::Lbfgs::default(), obj, x0, opts, beat),
        Solver::Fire => minimize_with(&mut fire::Fire::default(), obj, x0, opts, beat),
        Solver::Newton => minimize_with(
            &mut newton::trust_region::TrustRegion::new(newton),
            obj,
            x0,
            opts,
            beat,
        ),
        Solver::NewtonLs => minimize_with(
            &mut newton::line_search::LineSearch::new(newton),
            obj,
            x0,
            opts,
            beat,
        ),
    }
}

/// Largest absolute component.
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
