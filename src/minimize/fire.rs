//! FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020): damped molecular
//! dynamics with unit masses, semi-implicit Euler integration, the initial delay and the
//! half-step correction on uphill motion.
//!
//! The time step is set from the stiffest mode of the starting state: dt0 = 0.1/sqrt(lambda_max),
//! with lambda_max from Lanczos on finite-difference Hessian products, so that dt_max = 10 dt0
//! is half the explicit stability limit 2/sqrt(lambda_max). (At dt0 = 0.2/sqrt(lambda_max),
//! dt_max sits on the limit and the stiff modes of short segments keep triggering restarts: on
//! a 628-dof test network at kappa = 1e-5 FIRE then did not converge in 570k steps, against 18k
//! steps with 0.1.)

use super::curvature::curvature;
use super::{dot, Counted, Method, Objective, State, Termination};

pub struct Fire {
    pub n_delay: u64,
    pub f_inc: f64,
    pub f_dec: f64,
    pub alpha0: f64,
    pub f_alpha: f64,
    /// Consecutive uphill steps before giving up (FIRE 2.0's N_neg,max).
    pub n_neg_max: u64,
    v: Vec<f64>,
    dt: f64,
    dt0: f64,
    alpha: f64,
    n_pos: u64,
    n_neg: u64,
    steps: u64,
}

impl Default for Fire {
    fn default() -> Self {
        Fire {
            n_delay: 20,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha0: 0.25,
            f_alpha: 0.99,
            n_neg_max: 2000,
            v: Vec::new(),
            dt: 0.0,
            dt0: 0.0,
            alpha: 0.25,
            n_pos: 0,
            n_neg: 0,
            steps: 0,
        }
    }
}

impl<O: Objective + ?Sized> Method<O> for Fire {
    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
        let n = st.x.len();
        if self.v.len() != n {
            let lam = curvature(obj, &st.x).highest;
            if !(lam > 0.0 && lam.is_finite()) {
                return Err(Termination::NonFinite);
            }
            self.dt0 = 0.1 / lam.sqrt();
            self.dt = self.dt0;
            self.v = vec![0.0; n];
            self.alpha = self.alpha0;
        }
        let (dt_max, dt_min) = (10.0 * self.dt0, 0.02 * self.dt0);
        // Power P = F . v with F = -g.
        let power = -dot(&st.g, &self.v);
        if power > 0.0 {
            self.n_pos += 1;
            self.n_neg = 0;
            if self.n_pos > self.n_delay {
                self.dt = (self.dt * self.f_inc).min(dt_max);
                self.alpha *= self.f_alpha;
            }
        } else {
            self.n_pos = 0;
            self.n_neg += 1;
            if self.n_neg > self.n_neg_max {
                return Err(Termination::Stalled);
            }
            // Initial delay: no time-step decrease during the first N_delay steps.
            if self.steps >= self.n_delay {
                self.dt = (self.dt * self.f_dec).max(dt_min);
                self.alpha = self.alpha0;
            }
            // Step back half a step and stop.
            for (x, v) in st.x.iter_mut().zip(&self.v) {
                *x -= 0.5 * self.dt * v;
            }
            self.v.iter_mut().for_each(|v| *v = 0.0);
        }
        // Semi-implicit Euler: v += dt F, mix v towards F, x += dt v.
        for (v, g) in self.v.iter_mut().zip(&st.g) {
            *v -= self.dt * g;
        }
        let vnorm = dot(&self.v, &self.v).sqrt();
        let fnorm = dot(&st.g, &st.g).sqrt();
        if fnorm > 0.0 {
            let mix = self.alpha * vnorm / fnorm;
            for (v, g) in self.v.iter_mut().zip(&st.g) {
                *v = (1.0 - self.alpha) * *v - mix * g;
            }
        }
        for (x, v) in st.x.iter_mut().zip(&self.v) {
            *x += self.dt * v;
        }
        let value = obj.value_grad(&st.x, &mut st.g);
        st.energy = value.energy;
        st.force_scale = value.force_scale;
        self.steps += 1;
        Ok(())
    }
}
