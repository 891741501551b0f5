//! Newton's method with the exact sparse Hessian, a sparse Cholesky factorization (faer,
//! supernodal, AMD ordering) and a backtracking line search.
//!
//! - The symbolic factorization is computed once per sparsity pattern and kept in the
//!   `Newton` value, so it is reused across iterations and across strain steps.
//! - Modification when the Hessian is not positive definite (filaments buckling): factorize
//!   H + tau I, tau growing 4x from 1e-10 of the largest diagonal entry until the LL^T
//!   factorization succeeds (Nocedal & Wright, Algorithm 3.3). The direction is then a descent
//!   direction.
//! - At a point where the residual is small, Newton checks that the Hessian is positive
//!   definite. If it is not, the point is a saddle: inverse iteration on the shifted factor
//!   gives the most negative curvature direction, and a search along it moves off the saddle
//!   (the buckling of a straight, compressed filament).

use super::{
    dot, max_abs, Counted, HessianPattern, Method, Objective, SparseHessian, State, Termination,
    Verdict,
};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Newton's solver state, reusable across minimizations of objectives with one pattern.
#[derive(Default)]
pub struct Newton {
    symbolic: Option<Symbolic>,
    h: Vec<f64>,
    shifted: Vec<f64>,
    /// Last shift that made H + tau I positive definite (0 if none was needed).
    tau_prev: f64,
    /// Saddle escapes in the current minimization.
    escapes: u32,
    /// Consecutive steps taken with the projected Hessian.
    projected_run: u32,
    trial_x: Vec<f64>,
    trial_g: Vec<f64>,
    /// Symbolic factorizations computed so far (one per distinct pattern).
    pub symbolic_factorizations: u64,
    /// Steps taken with the exact Hessian and with the projected one, so far.
    pub exact_steps: u64,
    pub projected_steps: u64,
}

struct Symbolic {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    chol: SymbolicCholesky<usize>,
    /// Positions of the diagonal entries among the values.
    diag: Vec<usize>,
    l_values: Vec<f64>,
    mem: MemBuffer,
}

/// Escapes from saddles allowed per minimization before `Saddle` is reported.
const MAX_ESCAPES: u32 = 20;

impl Symbolic {
    fn new(pat: &HessianPattern) -> Self {
        let sym =
            SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
        let chol = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .expect("symbolic Cholesky factorization (out of memory?)");
        let req = StackReq::any_of(&[
            chol.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            chol.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let l_values = vec![0.0; chol.len_val()];
        Symbolic {
            col_ptr: pat.col_ptr.clone(),
            row_idx: pat.row_idx.clone(),
            chol,
            diag: pat.diagonal_slots(),
            l_values,
            mem: MemBuffer::new(req),
        }
    }

    /// Numerical LL^T of the matrix with lower-triangle `values`; false if not positive
    /// definite.
    fn factorize(&mut self, values: &[f64]) -> bool {
        let n = self.col_ptr.len() - 1;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut self.mem);
        self.chol
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .is_ok()
    }

    /// Solve with the last successful factorization, in place.
    fn solve(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        let llt = LltRef::new(&self.chol, &self.l_values);
        let stack = MemStack::new(&mut self.mem);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            stack,
        );
    }
}

impl Newton {
    /// Evaluate the Hessian at `x` into `self.h`, and make sure the symbolic factorization
    /// matches its pattern.
    fn load<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        x: &[f64],
    ) -> Result<(), Termination> {
        let pat = obj.pattern();
        let same = self
            .symbolic
            .as_ref()
            .is_some_and(|s| s.col_ptr == pat.col_ptr && s.row_idx == pat.row_idx);
        if !same {
            self.symbolic = Some(Symbolic::new(pat));
            self.symbolic_factorizations += 1;
        }
        self.h.resize(pat.row_idx.len(), 0.0);
        obj.hessian(x, &mut self.h);
        if self.h.iter().any(|v| !v.is_finite()) {
            return Err(Termination::NonFinite);
        }
        Ok(())
    }

    /// Factorize H + tau I for the smallest tau of the ladder that works, starting from
    /// `tau_start` (0: the plain Hessian first). Returns tau.
    fn factorize<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        tau_start: f64,
        tries: usize,
    ) -> Result<f64, Termination> {
        let sym = self.symbolic.as_mut().expect("load() first");
        let max_diag = sym
            .diag
            .iter()
            .fold(0.0f64, |m, &k| m.max(self.h[k].abs()))
            .max(1e-300);
        let tau_min = 1e-10 * max_diag;
        let mut tau = if tau_start >= tau_min { tau_start } else { 0.0 };
        for _ in 0..tries {
            obj.add_factorization();
            let ok = if tau == 0.0 {
                sym.factorize(&self.h)
            } else {
                self.shifted.clone_from(&self.h);
                for &k in &sym.diag {
                    self.shifted[k] += tau;
                }
                sym.factorize(&self.shifted)
            };
            if ok {
                return Ok(tau);
            }
            tau = (4.0 * tau).max(tau_min);
        }
        Err(Termination::FactorizationFailed)
    }

    /// From st = x0 + p (accepted), try x0 + 2p, x0 + 4p, ... up to 16p, keeping the lowest
    /// energy that also satisfies sufficient decrease.
    fn extend_step<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        st: &mut State,
        p: &[f64],
        f0: f64,
        d0: f64,
    ) {
        let mut alpha = 1.0;
        for _ in 0..4 {
            let next = 2.0 * alpha;
            self.trial_x.clear();
            // x0 + next p = st.x + (next - alpha) p
            self.trial_x
                .extend(st.x.iter().zip(p).map(|(x, p)| x + (next - alpha) * p));
            self.trial_g.resize(st.x.len(), 0.0);
            let v = obj.value_grad(&self.trial_x, &mut self.trial_g);
            let ok = v.energy.is_finite()
                && self.trial_g.iter().all(|g| g.is_finite())
                && v.energy < st.energy
                && v.energy <= f0 + 1e-4 * next * d0;
            if !ok {
                return;
            }
            std::mem::swap(&mut st.x, &mut self.trial_x);
            std::mem::swap(&mut st.g, &mut self.trial_g);
            st.energy = v.energy;
            st.force_scale = v.force_scale;
            alpha = next;
            if dot(&st.g, p) >= 0.5 * d0 {
                return;
            }
        }
    }

    /// Lowest curvature direction of H (unit vector) and its Rayleigh quotient, by inverse
    /// iteration with the current (shifted, positive definite) factorization.
    fn lowest_mode<O: SparseHessian + ?Sized>(&mut self, obj: &Counted<'_, O>) -> (Vec<f64>, f64) {
        let n = obj.pattern().n;
        let sym = self.symbolic.as_mut().expect("factorized");
        let mut v: Vec<f64> = (0..n)
            .map(|i| ((i as f64 + 1.0) * 0.618_033_988_749_895).fract() - 0.5)
            .collect();
        for _ in 0..50 {
            let norm = dot(&v, &v).sqrt();
            v.iter_mut().for_each(|x| *x /= norm);
            sym.solve(&mut v);
        }
        let norm = dot(&v, &v).sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        let mut hv = vec![0.0; n];
        obj.pattern().mul(&self.h, &v, &mut hv);
        let lambda = dot(&v, &hv);
        (v, lambda)
    }
}

impl<O: SparseHessian + ?Sized> Method<O> for Newton {
    /// Newton either converges in a few steps or is at its round-off floor: ten steps
    /// without improvement are enough to tell.
    fn stall_window(&self) -> u64 {
        10
    }

    fn start(&mut self) {
        self.tau_prev = 0.0;
        self.escapes = 0;
        self.projected_run = 0;
    }

    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
        // The exact Hessian when it is positive definite (quadratic convergence near a
        // minimum); else the per-term projected one, which stays a good model of the stiff
        // directions (a plain shift H + tau I large enough to cover the negative transverse
        // stiffness of compressed segments, ~mu eps / l, damps the soft bending modes to a
        // crawl: 80 iterations without converging on the W = 7 benchmark network); the
        // shift ladder only if the objective has no projection. After a failed exact
        // attempt, the exact Hessian is tried again only every third step: a failed
        // factorization costs as much as a successful one.
        let try_exact = self.projected_run % 3 == 0;
        let exact_ok = try_exact && {
            self.load(obj, &st.x)?;
            self.factorize(obj, 0.0, 1).is_ok()
        };
        if exact_ok {
            self.tau_prev = 0.0;
            self.exact_steps += 1;
            self.projected_run = 0;
        } else {
            if !try_exact {
                self.load(obj, &st.x)?;
            }
            if obj.hessian_projected(&st.x, &mut self.h) {
                self.factorize(obj, 0.0, 80)?;
                self.projected_steps += 1;
                self.projected_run += 1;
            } else {
                let start = if self.tau_prev > 0.0 {
                    self.tau_prev / 8.0
                } else {
                    0.0
                };
                self.tau_prev = self.factorize(obj, start, 80)?;
            }
        }
        let mut p: Vec<f64> = st.g.iter().map(|v| -v).collect();
        self.symbolic.as_mut().expect("factorized").solve(&mut p);
        let d0 = dot(&st.g, &p);
        if !(d0 < 0.0) || p.iter().any(|v| !v.is_finite()) {
            return Err(Termination::NotDescent);
        }
        // Backtracking (Armijo) from the full step, accepting a round-off-level energy
        // change when the residual still falls.
        let f0 = st.energy;
        let eps_f = 1e-12 * f0.abs() + 1e-300;
        let g0 = max_abs(&st.g);
        let mut alpha = 1.0;
        for _ in 0..40 {
            self.trial_x.clear();
            self.trial_x
                .extend(st.x.iter().zip(&p).map(|(x, p)| x + alpha * p));
            self.trial_g.resize(st.x.len(), 0.0);
            let v = obj.value_grad(&self.trial_x, &mut self.trial_g);
            let f = v.energy;
            let finite = f.is_finite() && self.trial_g.iter().all(|g| g.is_finite());
            if finite
                && (f <= f0 + 1e-4 * alpha * d0 || (f <= f0 + eps_f && max_abs(&self.trial_g) < g0))
            {
                std::mem::swap(&mut st.x, &mut self.trial_x);
                std::mem::swap(&mut st.g, &mut self.trial_g);
                st.energy = f;
                st.force_scale = v.force_scale;
                if alpha == 1.0 && dot(&st.g, &p) < 0.5 * d0 {
                    // The full step fell well short of the minimum along p (the projected
                    // model is stiffer than the energy): extend it while the energy falls.
                    // Evaluations are cheap next to a factorization.
                    self.extend_step(obj, st, &p, f0, d0);
                }
                return Ok(());
            }
            alpha = if finite {
                // Minimizer of the quadratic through f0, d0 and f, kept in [0.1, 0.5] alpha.
                let q = -d0 * alpha * alpha / (2.0 * (f - f0 - d0 * alpha));
                q.clamp(0.1 * alpha, 0.5 * alpha)
            } else {
                0.1 * alpha
            };
        }
        Err(Termination::LineSearchFailed)
    }

    fn at_convergence(
        &mut self,
        obj: &Counted<'_, O>,
        st: &mut State,
    ) -> Result<Verdict, Termination> {
        self.load(obj, &st.x)?;
        let tau = self.factorize(obj, 0.0, 80)?;
        if tau == 0.0 {
            return Ok(Verdict::Minimum);
        }
        let (mut v, lambda) = self.lowest_mode(obj);
        let diag = &self.symbolic.as_ref().expect("factorized").diag;
        let max_diag = diag.iter().fold(0.0f64, |m, &k| m.max(self.h[k].abs()));
        if lambda >= -1e-10 * max_diag {
            // Indefinite only at round-off level: a minimum as far as double precision sees.
            return Ok(Verdict::Minimum);
        }
        if self.escapes >= MAX_ESCAPES {
            return Err(Termination::Saddle);
        }
        self.escapes += 1;
        if dot(&v, &st.g) > 0.0 {
            v.iter_mut().for_each(|x| *x = -*x);
        }
        // Move along the negative-curvature direction: start where the quadratic model
        // predicts a decrease well above round-off, double while the energy keeps falling.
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
                self.tau_prev = 0.0;
                Ok(Verdict::Moved)
            }
            _ => Err(Termination::Saddle),
        }
    }
}
