//! Newton's methods with the exact sparse Hessian and a sparse Cholesky factorization
//! (faer, supernodal, AMD ordering), and the workspace they share across minimizations.
//!
//! - `trust_region`: `--solver newton`, the default. Steihaug-Toint conjugate gradients on
//!   the exact Hessian, preconditioned by the Cholesky factor of its per-term projection,
//!   inside a trust region in the norm of that projection.
//! - `line_search`: `--solver newton-ls`. The exact Hessian where it is positive definite,
//!   else the projected one, with a backtracking line search.
//!
//! Both reuse one symbolic factorization per sparsity pattern (kept in `Newton`, across
//! iterations and strain steps), and both check at convergence that the Hessian is positive
//! definite, escaping a saddle along its negative-curvature direction (`Factor::check_minimum`).

mod factor;
pub mod line_search;
pub mod ordering;
pub mod trust_region;

use super::{dot, Counted, HessianPattern, Objective, SparseHessian, State, Termination, Verdict};
use factor::{inverse_permutation, Symbolic};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};
use serde::{Deserialize, Serialize};

/// Newton's workspace, reusable across minimizations of objectives with one pattern (what
/// a shear run keeps from step to step), and its counters.
#[derive(Default)]
pub struct Newton {
    /// The fill-reducing ordering of the sparse Cholesky factor.
    pub ordering: Ordering,
    pub(crate) factor: Factor,
    /// Symbolic factorizations computed so far (one per distinct pattern).
    pub symbolic_factorizations: u64,
    /// Line search: steps taken with the exact Hessian and with the projected one, so far.
    pub exact_steps: u64,
    pub projected_steps: u64,
    /// Trust region: conjugate-gradient iterations of the last model step (decides whether
    /// the factor is still a good enough preconditioner).
    last_cg: u64,
}

/// How the unknowns are ordered for the Cholesky factorization.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Ordering {
    /// Whichever of the two below gives the factor with fewer nonzeros (AMD on a tie or
    /// without positions): a function of the pattern and the reference geometry alone.
    /// Measured (`mikado bench --only ordering`): AMD on every network up to W = 7, L = 2,
    /// L/l_c = 20 (nested dissection fills 15-70% more there), nested dissection from
    /// L/l_c = 30 on (8-20% fewer nonzeros, 1.2-1.5x faster factorizations; a 16-step run
    /// at L/l_c = 40 took 68 s against 97 s).
    #[default]
    Auto,
    /// faer's approximate minimum degree.
    Amd,
    /// Nested dissection by coordinate bisection (`ordering.rs`), where the objective knows
    /// the positions of its unknowns; AMD otherwise.
    Nd,
}

impl crate::choice::Choice for Ordering {
    const ALL: &'static [Ordering] = &[Ordering::Auto, Ordering::Amd, Ordering::Nd];
    fn name(self) -> &'static str {
        match self {
            Ordering::Auto => "auto",
            Ordering::Amd => "amd",
            Ordering::Nd => "nd",
        }
    }
    fn help(self) -> &'static str {
        match self {
            Ordering::Auto => "whichever of amd and nd gives the sparser factor",
            Ordering::Amd => "faer's approximate minimum degree",
            Ordering::Nd => "nested dissection by coordinate bisection of the unknowns' positions",
        }
    }
}

/// The Hessian values of the current iterate and the Cholesky factor of the last matrix
/// factorized.
#[derive(Default)]
pub(crate) struct Factor {
    symbolic: Option<Symbolic>,
    /// Lower-triangle values in the objective's pattern (exact or projected Hessian).
    pub h: Vec<f64>,
    /// The last numerical factorization succeeded: `solve` applies the inverse of an SPD
    /// matrix (a preconditioner even after the iterate has moved on).
    pub valid: bool,
    /// Numerical factorizations attempted so far, failed ones included.
    pub numeric: u64,
}

/// Inverse iterations of `Factor::lowest_mode`.
const LOWEST_MODE_SOLVES: u64 = 50;

/// Escapes from saddles allowed per minimization before `Saddle` is reported.
pub(crate) const MAX_ESCAPES: u32 = 20;

impl Newton {
    /// Nonzeros of the Cholesky factor of the pattern prepared last (None before any).
    pub fn factor_nonzeros(&self) -> Option<usize> {
        self.factor.symbolic.as_ref().map(|s| s.chol.len_val())
    }

    /// Numerical factorizations attempted so far with this workspace, failed ones included.
    pub fn factorizations(&self) -> u64 {
        self.factor.numeric
    }

    /// Make sure the symbolic factorization matches the objective's pattern.
    fn prepare<O: SparseHessian + ?Sized>(&mut self, obj: &Counted<'_, O>) {
        let pat = obj.pattern();
        let same = self
            .factor
            .symbolic
            .as_ref()
            .is_some_and(|s| s.col_ptr == pat.col_ptr && s.row_idx == pat.row_idx);
        if !same {
            self.factor.valid = false;
            let nd = || {
                obj.inner
                    .dof_positions()
                    .map(|c| ordering::nested_dissection(pat, &c))
            };
            let symbolic = match self.ordering {
                Ordering::Amd => Symbolic::new(pat, None),
                Ordering::Nd => Symbolic::new(pat, nd().as_deref()),
                Ordering::Auto => {
                    let amd = Symbolic::new(pat, None);
                    match nd() {
                        Some(order) => {
                            let nested = Symbolic::new(pat, Some(&order));
                            if nested.chol.len_val() < amd.chol.len_val() {
                                nested
                            } else {
                                amd
                            }
                        }
                        None => amd,
                    }
                }
            };
            self.factor.symbolic = Some(symbolic);
            self.symbolic_factorizations += 1;
        }
        self.factor.h.resize(pat.row_idx.len(), 0.0);
    }

    /// Evaluate the exact Hessian at `x` into `factor.h`.
    fn load<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        x: &[f64],
    ) -> Result<(), Termination> {
        self.prepare(obj);
        obj.hessian(x, &mut self.factor.h);
        finite(&self.factor.h)
    }
}

/// What an ordering gives on one matrix: the nonzeros of the Cholesky factor, and the
/// seconds of the symbolic and of one numerical factorization (fastest of `repeats`).
#[derive(Clone, Copy, Debug)]
pub struct OrderingStats {
    pub factor_nonzeros: usize,
    pub symbolic_seconds: f64,
    pub numeric_seconds: f64,
}

/// Factorize the positive definite matrix with lower-triangle `values` in `pat` with faer,
/// ordered by AMD (`order` None) or by `order` (`order[k]`: the unknown eliminated k-th).
pub fn ordering_stats(
    pat: &HessianPattern,
    values: &[f64],
    order: Option<&[usize]>,
    repeats: usize,
) -> Option<OrderingStats> {
    use faer::perm::PermRef;
    use std::time::Instant;
    let n = pat.n;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
    let inverse = order.map(inverse_permutation).unwrap_or_default();
    let ordering = match order {
        None => SymmetricOrdering::Amd,
        Some(o) => SymmetricOrdering::Custom(PermRef::new_checked(o, &inverse, n)),
    };
    let t = Instant::now();
    let chol = factorize_symbolic_cholesky(
        sym,
        Side::Lower,
        ordering,
        CholeskySymbolicParams::default(),
    )
    .ok()?;
    let symbolic_seconds = t.elapsed().as_secs_f64();
    let mut l_values = vec![0.0; chol.len_val()];
    let mut mem =
        MemBuffer::new(chol.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
    let a = SparseColMatRef::new(sym, values);
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        chol.factorize_numeric_llt(
            &mut l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .ok()?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Some(OrderingStats {
        factor_nonzeros: chol.len_val(),
        symbolic_seconds,
        numeric_seconds: best,
    })
}

impl Newton {
    /// Solve H(x) v = rhs in place with a fresh factorization of the exact Hessian at `x`
    /// (shifted by the ladder where it is not positive definite): a function of `x` alone,
    /// so that a resumed run predicts what an uninterrupted one does. For the tangent
    /// predictor of a shear run.
    pub fn solve_exact<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &O,
        x: &[f64],
        rhs: &mut [f64],
    ) -> Result<(), Termination> {
        self.factorize_exact(obj, x)?;
        self.solve_factored(rhs);
        finite(rhs)
    }

    /// Factorize the exact Hessian at `x`, shifted by the ladder where it is not positive
    /// definite; returns the shift.
    pub fn factorize_exact<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &O,
        x: &[f64],
    ) -> Result<f64, Termination> {
        let counted = Counted::new(obj);
        self.load(&counted, x)?;
        self.factor.factorize(&counted, 0.0, 80)
    }

    /// Solve in place with the last factorization (`factorize_exact` or a minimization's).
    pub fn solve_factored(&mut self, rhs: &mut [f64]) {
        self.factor.solve(rhs);
    }
}

fn finite(v: &[f64]) -> Result<(), Termination> {
    if v.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Termination::NonFinite)
    }
}

impl Factor {
    /// Largest diagonal entry of `h` in magnitude.
    fn max_diag(&self) -> f64 {
        let sym = self.symbolic.as_ref().expect("prepared");
        sym.diag.iter().fold(0.0f64, |m, &k| m.max(self.h[k].abs()))
    }

    /// Factorize h + tau I for the smallest tau of the ladder that works, starting from
    /// `tau_start` (0: h itself first), tau growing 4x from 1e-10 of the largest diagonal
    /// entry (Nocedal & Wright, Algorithm 3.3). Returns tau.
    fn factorize<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        tau_start: f64,
        tries: usize,
    ) -> Result<f64, Termination> {
        let tau_min = 1e-10 * self.max_diag().max(1e-300);
        let sym = self.symbolic.as_mut().expect("prepared");
        let mut tau = if tau_start >= tau_min { tau_start } else { 0.0 };
        for _ in 0..tries {
            obj.add_factorization();
            self.numeric += 1;
            let ok = sym.factorize(&self.h, tau);
            self.valid = ok;
            if ok {
                return Ok(tau);
            }
            tau = (4.0 * tau).max(tau_min);
        }
        Err(Termination::FactorizationFailed)
    }

    /// Solve with the last successful factorization, in place.
    fn solve(&mut self, rhs: &mut [f64]) {
        self.symbolic.as_mut().expect("factorized").solve(rhs);
    }

    /// Lowest curvature direction of h (unit vector) and its Rayleigh quotient, by inverse
    /// iteration with the current (shifted, positive definite) factorization.
    fn lowest_mode(&mut self, pat: &HessianPattern) -> (Vec<f64>, f64) {
        let n = pat.n;
        let mut v: Vec<f64> = (0..n)
            .map(|i| ((i as f64 + 1.0) * 0.618_033_988_749_895).fract() - 0.5)
            .collect();
        for _ in 0..LOWEST_MODE_SOLVES {
            let norm = dot(&v, &v).sqrt();
            v.iter_mut().for_each(|x| *x /= norm);
            self.solve(&mut v);
        }
        let norm = dot(&v, &v).sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        let mut hv = vec![0.0; n];
        pat.mul(&self.h, &v, &mut hv);
        let lambda = dot(&v, &hv);
        (v, lambda)
    }
}

impl Newton {
    /// At a point whose residual reached the tolerance: a minimum if the exact Hessian is
    /// positive definite (up to round-off); else a saddle, left along the most negative
    /// curvature direction (the buckling of a straight, compressed filament) by a search
    /// that starts where the quadratic model predicts a decrease well above round-off and
    /// doubles while the energy keeps falling.
    fn check_minimum<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        st: &mut State,
        escapes: &mut u32,
    ) -> Result<Verdict, Termination> {
        self.load(obj, &st.x)?;
        let tau = self.factor.factorize(obj, 0.0, 80)?;
        if tau == 0.0 {
            return Ok(Verdict::Minimum);
        }
        let (mut v, lambda) = self.factor.lowest_mode(obj.pattern());
        obj.add_solves(LOWEST_MODE_SOLVES);
        obj.add_products(1);
        if lambda >= -1e-10 * self.factor.max_diag() {
            // Indefinite only at round-off level: a minimum as far as double precision sees.
            return Ok(Verdict::Minimum);
        }
        if *escapes >= MAX_ESCAPES {
            return Err(Termination::Saddle);
        }
        *escapes += 1;
        if dot(&v, &st.g) > 0.0 {
            v.iter_mut().for_each(|x| *x = -*x);
        }
        let f0 = st.energy;
        let eps_f = 1e-12 * f0.abs() + 1e-300;
        let mut alpha = (2.0 * (1e-8 * f0.abs() + 1e-300) / -lambda).sqrt();
        let mut best: Option<(f64, f64)> = None;
        let mut g = vec![0.0; st.x.len()];
        for _ in 0..60 {
            let x: Vec<f64> = st.x.iter().zip(&v).map(|(x, v)| x + alpha * v).collect();
            let f = obj.value_grad(&x, &mut g).energy;
            if !f.is_finite() || best.is_some_and(|(_, fb)| f >= fb) {
                break;
            }
            best = Some((alpha, f));
            alpha *= 2.0;
        }
        match best {
            Some((alpha, f)) if f < f0 - eps_f => {
                for (x, v) in st.x.iter_mut().zip(&v) {
                    *x += alpha * v;
                }
                let value = obj.value_grad(&st.x, &mut st.g);
                st.energy = value.energy;
                st.force_scale = value.force_scale;
                Ok(Verdict::Moved)
            }
            _ => Err(Termination::Saddle),
        }
    }
}
