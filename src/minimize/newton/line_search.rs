//! `--solver newton-ls`: Newton's method with a backtracking line search.
//!
//! - The exact Hessian where it is positive definite (quadratic convergence near a
//!   minimum); else the per-term projected one (positive semidefinite), which stays a good
//!   model of the stiff directions; the shift ladder H + tau I only for objectives without
//!   a projection.
//! - Backtracking (Armijo) from the full step, extended up to 16x when the full step falls
//!   well short of the minimum along it.
//! - At convergence, the shared positive-definiteness check and saddle escape
//!   (`Newton::check_minimum`).

use super::Newton;
use crate::minimize::{
    dot, max_abs, Counted, Method, Objective, SparseHessian, State, Termination, Verdict,
};

/// One line-search Newton minimization on the shared workspace.
pub struct LineSearch<'w> {
    w: &'w mut Newton,
    /// Last shift that made H + tau I positive definite (0 if none was needed).
    tau_prev: f64,
    /// Saddle escapes in the current minimization.
    escapes: u32,
    /// Consecutive steps taken with the projected Hessian.
    projected_run: u32,
    trial_x: Vec<f64>,
    trial_g: Vec<f64>,
}

impl<'w> LineSearch<'w> {
    pub fn new(w: &'w mut Newton) -> Self {
        LineSearch {
            w,
            tau_prev: 0.0,
            escapes: 0,
            projected_run: 0,
            trial_x: Vec::new(),
            trial_g: Vec::new(),
        }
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
            st.take(&mut self.trial_x, &mut self.trial_g, v);
            alpha = next;
            if dot(&st.g, p) >= 0.5 * d0 {
                return;
            }
        }
    }
}

impl<O: SparseHessian + ?Sized> Method<O> for LineSearch<'_> {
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
            self.w.load(obj, &st.x)?;
            self.w.factor.factorize(obj, 0.0, 1).is_ok()
        };
        if exact_ok {
            self.tau_prev = 0.0;
            self.w.exact_steps += 1;
            self.projected_run = 0;
        } else {
            if !try_exact {
                self.w.load(obj, &st.x)?;
            }
            if obj.hessian_projected(&st.x, &mut self.w.factor.h) {
                self.w.factor.factorize(obj, 0.0, 80)?;
                self.w.projected_steps += 1;
                self.projected_run += 1;
            } else {
                let start = if self.tau_prev > 0.0 {
                    self.tau_prev / 8.0
                } else {
                    0.0
                };
                self.tau_prev = self.w.factor.factorize(obj, start, 80)?;
            }
        }
        let mut p: Vec<f64> = st.g.iter().map(|v| -v).collect();
        self.w.factor.solve(&mut p);
        obj.add_solves(1);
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
                st.take(&mut self.trial_x, &mut self.trial_g, v);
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
        let verdict = self.w.check_minimum(obj, st, &mut self.escapes)?;
        if verdict == Verdict::Moved {
            self.tau_prev = 0.0;
        }
        Ok(verdict)
    }
}
