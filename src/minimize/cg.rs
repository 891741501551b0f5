//! Nonlinear conjugate gradient, Polak-Ribiere+ (beta = max(0, PR)), with a strong Wolfe line
//! search and restarts to steepest descent: the paper's method and our speed baseline.

use super::linesearch::{wolfe, Trial, WolfeParams};
use super::{dot, max_abs, Counted, Method, Objective, State, Termination};

pub struct ConjugateGradient {
    /// Restart to steepest descent every this many iterations (0: dimension).
    pub restart_every: usize,
    p: Vec<f64>,
    g_prev: Vec<f64>,
    alpha_prev: f64,
    slope_prev: f64,
    since_restart: usize,
    trial: Trial,
    spare: Trial,
}

impl Default for ConjugateGradient {
    fn default() -> Self {
        ConjugateGradient {
            restart_every: 0,
            p: Vec::new(),
            g_prev: Vec::new(),
            alpha_prev: 0.0,
            slope_prev: 0.0,
            since_restart: 0,
            trial: Trial::default(),
            spare: Trial::default(),
        }
    }
}

const LS: WolfeParams = WolfeParams {
    c1: 1e-4,
    c2: 0.1,
    max_evals: 40,
};

impl<O: Objective + ?Sized> Method<O> for ConjugateGradient {
    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
        let n = st.x.len();
        let period = if self.restart_every == 0 {
            n.max(1)
        } else {
            self.restart_every
        };
        let first = self.p.len() != n;
        if first || self.since_restart >= period {
            self.p = st.g.iter().map(|v| -v).collect();
            self.since_restart = 0;
        } else {
            // Polak-Ribiere+.
            let num: f64 =
                st.g.iter()
                    .zip(&self.g_prev)
                    .map(|(g, gp)| g * (g - gp))
                    .sum();
            let beta = (num / dot(&self.g_prev, &self.g_prev)).max(0.0);
            for (p, g) in self.p.iter_mut().zip(&st.g) {
                *p = -g + beta * *p;
            }
            if dot(&self.p, &st.g) >= 0.0 {
                self.p = st.g.iter().map(|v| -v).collect();
                self.since_restart = 0;
            }
        }
        let slope = dot(&self.p, &st.g);
        // First step moves the largest coordinate by 1e-3; later ones reuse the last step's
        // slope ratio (Nocedal & Wright 3.60).
        let alpha0 = if first || self.alpha_prev == 0.0 {
            1e-3 / max_abs(&self.p).max(1e-300)
        } else {
            (self.alpha_prev * self.slope_prev / slope).min(1e6 * self.alpha_prev)
        };
        let result = wolfe(
            obj,
            st,
            &self.p,
            alpha0,
            &LS,
            &mut self.trial,
            &mut self.spare,
        );
        if let Err(t) = result {
            if self.since_restart == 0 {
                return Err(t);
            }
            // Retry once along steepest descent before giving up.
            self.p = st.g.iter().map(|v| -v).collect();
            self.since_restart = 0;
            let a = 1e-3 / max_abs(&self.p).max(1e-300);
            wolfe(obj, st, &self.p, a, &LS, &mut self.trial, &mut self.spare)?;
        }
        self.alpha_prev = self.trial.alpha;
        self.slope_prev = dot(&self.p, &st.g);
        // The gradient before the step, for the next Polak-Ribiere coefficient.
        self.g_prev.clone_from(&st.g);
        self.trial.accept(st);
        self.since_restart += 1;
        Ok(())
    }
}
