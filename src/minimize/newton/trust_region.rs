//! `--solver newton`: a trust-region Newton method (Steihaug-Toint).
//!
//! Each iteration evaluates the exact Hessian H and factorizes a positive definite matrix
//! M: H itself where it is positive definite, else its per-term projection P (positive
//! semidefinite; `SparseHessian::hessian_projected`). The step minimizes the quadratic
//! model g^T p + p^T H p / 2 by conjugate gradients on H preconditioned by M, inside the
//! trust region ||p||_M <= Delta:
//! - with M = H the first iteration is the Newton step (quadratic convergence near a
//!   minimum, as for the line search);
//! - where H is indefinite (a filament buckling, a snap-through), P differs from it only by
//!   the negative transverse stiffness of compressed segments and the curvature part of the
//!   bends, so P^-1 H is the identity but for a few modes: the iteration converges in a few
//!   products, or finds the negative curvature and follows it to the region's edge, where
//!   the line search steps with P alone and crawls;
//! - a rejected trial step shrinks Delta and is solved again with the same H and factor, at
//!   no new factorization; the factor of an earlier iterate of the minimization also serves
//!   as M while it keeps the iteration short (`LAGGED_CG`);
//! - a step is judged by the energy it achieves against the model's prediction, and, where
//!   the energy rejects a predicted decrease below its own round-off (`ENERGY_ROUND_OFF`),
//!   by the decrease its gradients give if the residual falls (`gradient_decrease`); a
//!   region that rejects every trial ends the minimization `TrustRegionCollapsed`.
//! The M-norm makes the region scale-free: it measures a step by the energy the positive
//! part of the model assigns to it, so the stiff short segments and the soft bending modes
//! are treated alike.
//!
//! Steihaug, SIAM J. Numer. Anal. 20 (1983); Conn, Gould & Toint, Trust-Region Methods
//! (2000), Algorithm 7.5.1 (the M-norm recurrences).

use super::Newton;
use crate::minimize::{
    dot, max_abs, Counted, Method, Objective, SparseHessian, State, Termination, Verdict,
};

/// One trust-region Newton minimization on the shared workspace.
pub struct TrustRegion<'w> {
    w: &'w mut Newton,
    /// The exact Hessian's values at the iterate (the factor holds M's).
    hx: Vec<f64>,
    /// Trust radius in the M-norm (None: not set yet in this minimization).
    radius: Option<f64>,
    /// sqrt(g^T M^-1 g) at the first iterate (for the forcing term).
    g_start: f64,
    escapes: u32,
    /// The factor in hand may serve as this iteration's preconditioner: false on the first
    /// iteration of a minimization, so that its result depends on its start alone (a
    /// resumed shear run gives the same bytes as an uninterrupted one).
    lag_ok: bool,
    trial_x: Vec<f64>,
    trial_g: Vec<f64>,
    cg: CgWork,
}

/// The vectors of the conjugate-gradient iteration, kept across model steps: the step p,
/// the model's gradient r = g + H p, z = M^-1 r, the direction d and H d.
#[derive(Default)]
struct CgWork {
    p: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    hd: Vec<f64>,
}

/// Conjugate-gradient iterations per step at most.
const MAX_CG: usize = 60;
/// Trial steps per iteration at most (each shrinks the region by at least 4x).
const MAX_TRIALS: usize = 40;
/// The factor of an earlier iterate of this minimization is kept as the preconditioner
/// while the model steps it serves end inside the region within this many iterations: one
/// factorization costs 7 to 9 iterations.
const LAGGED_CG: u64 = 8;
/// Accept a trial step when it achieves this fraction of the predicted decrease.
const ETA_ACCEPT: f64 = 1e-4;
/// A predicted decrease below this fraction of the energy is under the energy's round-off,
/// and a step the energy rejects there is judged by its gradients (`gradient_decrease`).
/// At small strain the energy's relative round-off is about eps / gamma, the round-off of a
/// segment's stretch |r| - l0 against its size: 5e-12 measured at gamma = 1e-5 (W = 7,
/// L = 2, L/l_c = 7, the energy 6.7e-10 moving by up to 4e-21 on steps predicted to lower
/// it by 2e-22). 1e-8 holds it down to gamma ~ 1e-8.
const ENERGY_ROUND_OFF: f64 = 1e-8;

/// The truncated conjugate-gradient solution of the model (the step itself is `CgWork::p`).
struct ModelStep {
    /// ||p||_M.
    norm: f64,
    /// The model's decrease -(g^T p + p^T H p / 2), >= 0.
    decrease: f64,
    /// The step ended on the region's edge (negative curvature or the radius reached).
    on_edge: bool,
}

impl<'w> TrustRegion<'w> {
    pub fn new(w: &'w mut Newton) -> Self {
        TrustRegion {
            w,
            hx: Vec::new(),
            radius: None,
            g_start: 0.0,
            escapes: 0,
            lag_ok: false,
            trial_x: Vec::new(),
            trial_g: Vec::new(),
            cg: CgWork::default(),
        }
    }

    /// Evaluate H into `hx` and, unless the factor in hand is still a good preconditioner,
    /// factorize M: H if it is positive definite, else P (shifted only if it is singular,
    /// e.g. a floppy mode).
    fn load_and_factorize<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        x: &[f64],
    ) -> Result<(), Termination> {
        self.w.load(obj, x)?;
        self.hx.clone_from(&self.w.factor.h);
        if self.lag_ok && self.w.factor.valid && self.w.last_cg <= LAGGED_CG {
            return Ok(());
        }
        if self.w.factor.factorize(obj, 0.0, 1).is_ok() {
            return Ok(());
        }
        if !obj.hessian_projected(x, &mut self.w.factor.h) {
            // No projection: precondition with H itself, shifted until positive definite.
            self.w.factor.h.clone_from(&self.hx);
        }
        super::finite(&self.w.factor.h)?;
        self.w.factor.factorize(obj, 0.0, 80)?;
        Ok(())
    }

    /// Steihaug-Toint: minimize the model within ||p||_M <= radius, stopping when the
    /// preconditioned residual has fallen by `forcing`.
    fn model_step<O: SparseHessian + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        g: &[f64],
        radius: f64,
        forcing: f64,
    ) -> ModelStep {
        let n = g.len();
        let pat = obj.pattern();
        let CgWork { p, r, z, d, hd } = &mut self.cg;
        p.clear();
        p.resize(n, 0.0);
        r.clear();
        r.extend_from_slice(g);
        z.clone_from(r);
        self.w.factor.solve(z);
        obj.add_solves(1);
        let mut rz = dot(r, z);
        let tol = forcing * rz.max(0.0).sqrt();
        d.clear();
        d.extend(z.iter().map(|v| -v));
        hd.resize(n, 0.0);
        let (mut pmp, mut pmd, mut dmd) = (0.0f64, 0.0f64, rz);
        let mut on_edge = false;
        let mut iterations = 0u64;
        for _ in 0..MAX_CG {
            iterations += 1;
            pat.mul(&self.hx, d, hd);
            obj.add_products(1);
            let dhd = dot(d, hd);
            let alpha = rz / dhd;
            let pmp_next = pmp + 2.0 * alpha * pmd + alpha * alpha * dmd;
            if !(dhd > 0.0) || pmp_next >= radius * radius {
                // Negative curvature, or the step would leave the region: go to its edge
                // along d, ||p + t d||_M = radius.
                let disc = (pmd * pmd + dmd * (radius * radius - pmp)).max(0.0);
                let t = (-pmd + disc.sqrt()) / dmd;
                p.iter_mut().zip(d.iter()).for_each(|(p, d)| *p += t * d);
                pmp = radius * radius;
                on_edge = true;
                break;
            }
            p.iter_mut()
                .zip(d.iter())
                .for_each(|(p, d)| *p += alpha * d);
            r.iter_mut()
                .zip(hd.iter())
                .for_each(|(r, h)| *r += alpha * h);
            pmp = pmp_next;
            z.clone_from(r);
            self.w.factor.solve(z);
            obj.add_solves(1);
            let rz_next = dot(r, z);
            if rz_next.max(0.0).sqrt() <= tol {
                break;
            }
            let beta = rz_next / rz;
            pmd = beta * (pmd + alpha * dmd);
            dmd = rz_next + beta * beta * dmd;
            rz = rz_next;
            d.iter_mut()
                .zip(z.iter())
                .for_each(|(d, z)| *d = -z + beta * *d);
        }
        // A step cut off by the region's edge says nothing about the preconditioner.
        self.w.last_cg = if on_edge { u64::MAX } else { iterations };
        // The model's decrease, from one product with H (exact whatever the recurrences
        // accumulated).
        pat.mul(&self.hx, p, hd);
        obj.add_products(1);
        let decrease = -(dot(g, p) + 0.5 * dot(p, hd));
        ModelStep {
            norm: pmp.max(0.0).sqrt(),
            decrease,
            on_edge,
        }
    }
}

/// The energy decrease of the step p from x (gradient g0) to x + p (gradient g1) by the
/// trapezoid rule on the gradients, -(g0 + g1).p / 2: exact on a quadratic, its error third
/// order in p, and free of the energy's round-off (a gradient's is relative to the forces,
/// not to the energy).
fn gradient_decrease(g0: &[f64], g1: &[f64], p: &[f64]) -> f64 {
    -0.5 * g0
        .iter()
        .zip(g1)
        .zip(p)
        .map(|((a, b), p)| (a + b) * p)
        .sum::<f64>()
}

impl<O: SparseHessian + ?Sized> Method<O> for TrustRegion<'_> {
    /// As for the line search: Newton converges in a few steps or sits at its round-off
    /// floor.
    fn stall_window(&self) -> u64 {
        10
    }

    fn start(&mut self) {
        self.radius = None;
        self.g_start = 0.0;
        self.escapes = 0;
        self.lag_ok = false;
    }

    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
        self.load_and_factorize(obj, &st.x)?;
        self.lag_ok = true;
        // The preconditioned gradient norm sqrt(g^T M^-1 g): the M-norm of the step M
        // alone would take, which sets the first radius.
        let mut pg = st.g.clone();
        self.w.factor.solve(&mut pg);
        obj.add_solves(1);
        let g_norm = dot(&st.g, &pg).max(0.0).sqrt();
        if !g_norm.is_finite() {
            return Err(Termination::NonFinite);
        }
        if self.g_start == 0.0 {
            self.g_start = g_norm;
        }
        let mut radius = *self.radius.get_or_insert(2.0 * g_norm);
        // Forcing term (Eisenstat-Walker style): loose far from the solution, tightening as
        // the gradient falls, for a superlinear rate without oversolving the first steps.
        let forcing = (g_norm / self.g_start).clamp(1e-10, 0.1);
        let f0 = st.energy;
        let eps_f = 1e-12 * f0.abs() + 1e-300;
        let g0 = max_abs(&st.g);
        for _ in 0..MAX_TRIALS {
            let m = self.model_step(obj, &st.g, radius, forcing);
            if !(m.decrease > 0.0) || self.cg.p.iter().any(|v| !v.is_finite()) {
                return Err(Termination::NotDescent);
            }
            self.trial_x.clear();
            self.trial_x
                .extend(st.x.iter().zip(&self.cg.p).map(|(x, p)| x + p));
            self.trial_g.resize(st.x.len(), 0.0);
            let v = obj.value_grad(&self.trial_x, &mut self.trial_g);
            let f = v.energy;
            let finite = f.is_finite() && self.trial_g.iter().all(|g| g.is_finite());
            let rho = if finite {
                (f0 - f) / m.decrease
            } else {
                f64::NEG_INFINITY
            };
            let lowers_residual = finite && max_abs(&self.trial_g) < g0;
            // Near the solution the energy change is at round-off: accept a step that
            // lowers the residual without raising the energy beyond round-off.
            let round_off_ok = lowers_residual && f <= f0 + eps_f;
            // Where the energy rejects a step whose predicted decrease is below its
            // round-off, the gradients judge it: an energy change read off the round-off
            // says nothing about the model. Only a step that lowers the residual: at the
            // gradients' own round-off floor, (g0 + g1).p is noise too, and a step it
            // accepted there would wander without converging.
            let rho = if lowers_residual
                && !(rho > ETA_ACCEPT || round_off_ok)
                && m.decrease <= ENERGY_ROUND_OFF * f0.abs()
            {
                gradient_decrease(&st.g, &self.trial_g, &self.cg.p) / m.decrease
            } else {
                rho
            };
            if rho < 0.25 {
                radius = 0.25 * m.norm.min(radius);
            } else if rho > 0.75 && m.on_edge {
                radius *= 2.0;
            }
            if rho > ETA_ACCEPT || round_off_ok {
                st.take(&mut self.trial_x, &mut self.trial_g, v);
                // An interior step says nothing about the radius; keep it at least as
                // large as the step, so a good model is not held back.
                self.radius = Some(radius.max(m.norm));
                return Ok(());
            }
            if !(radius > 1e-300) {
                break;
            }
        }
        self.radius = Some(radius);
        Err(Termination::TrustRegionCollapsed)
    }

    fn at_convergence(
        &mut self,
        obj: &Counted<'_, O>,
        st: &mut State,
    ) -> Result<Verdict, Termination> {
        let verdict = self.w.check_minimum(obj, st, &mut self.escapes)?;
        if verdict == Verdict::Moved {
            self.radius = None;
            self.lag_ok = false;
        }
        Ok(verdict)
    }
}

#[cfg(test)]
mod tests {
    use super::gradient_decrease;

    /// On a quadratic f(x) = x^T A x / 2 + b^T x the trapezoid rule is exact: the decrease
    /// it reads off the gradients at x and x + p is f(x) - f(x + p), computed directly.
    #[test]
    fn the_gradient_decrease_is_exact_on_a_quadratic() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, -0.25], [0.5, -0.25, 2.0]];
        let b = [0.3, -1.1, 0.7];
        let f = |x: &[f64; 3]| -> f64 {
            (0..3)
                .map(|i| x[i] * (0.5 * (0..3).map(|j| a[i][j] * x[j]).sum::<f64>() + b[i]))
                .sum()
        };
        let grad = |x: &[f64; 3]| -> [f64; 3] {
            std::array::from_fn(|i| (0..3).map(|j| a[i][j] * x[j]).sum::<f64>() + b[i])
        };
        let x = [0.2, -0.4, 1.3];
        for p in [[0.1, 0.2, -0.3], [-1.0, 0.5, 0.25], [1e-3, 0.0, 2e-3]] {
            let y: [f64; 3] = std::array::from_fn(|i| x[i] + p[i]);
            let direct = f(&x) - f(&y);
            let by_gradients = gradient_decrease(&grad(&x), &grad(&y), &p);
            assert!(
                // the direct difference carries the energies' round-off
                (by_gradients - direct).abs() <= 1e-14 * (f(&x).abs() + f(&y).abs()),
                "{by_gradients} against {direct}"
            );
        }
    }
}
