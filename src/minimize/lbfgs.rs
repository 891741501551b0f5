//! Limited-memory BFGS (Nocedal & Wright, Algorithm 7.4) with a strong Wolfe line search.

use super::linesearch::{wolfe, Trial, WolfeParams};
use super::{dot, max_abs, Counted, Method, Objective, State, Termination};
use std::collections::VecDeque;

pub struct Lbfgs {
    /// Number of correction pairs kept.
    pub memory: usize,
    pairs: VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    trial: Trial,
    spare: Trial,
}

impl Default for Lbfgs {
    fn default() -> Self {
        Lbfgs {
            memory: 10,
            pairs: VecDeque::new(),
            trial: Trial::default(),
            spare: Trial::default(),
        }
    }
}

const LS: WolfeParams = WolfeParams {
    c1: 1e-4,
    c2: 0.9,
    max_evals: 40,
};

impl Lbfgs {
    /// p = -H g by the two-loop recursion.
    fn direction(&self, g: &[f64]) -> Vec<f64> {
        let mut q: Vec<f64> = g.to_vec();
        let mut a = Vec::with_capacity(self.pairs.len());
        for (s, y, rho) in self.pairs.iter().rev() {
            let ai = rho * dot(s, &q);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= ai * yi);
            a.push(ai);
        }
        if let Some((s, y, _)) = self.pairs.back() {
            let h0 = dot(s, y) / dot(y, y);
            q.iter_mut().for_each(|v| *v *= h0);
        }
        for ((s, y, rho), ai) in self.pairs.iter().zip(a.iter().rev()) {
            let b = rho * dot(y, &q);
            q.iter_mut()
                .zip(s)
                .for_each(|(qi, si)| *qi += (ai - b) * si);
        }
        q.iter_mut().for_each(|v| *v = -*v);
        q
    }
}

impl<O: Objective + ?Sized> Method<O> for Lbfgs {
    fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
        let mut p = self.direction(&st.g);
        let mut alpha0 = 1.0;
        if self.pairs.is_empty() || dot(&p, &st.g) >= 0.0 {
            self.pairs.clear();
            p = st.g.iter().map(|v| -v).collect();
            alpha0 = 1e-3 / max_abs(&p).max(1e-300);
        }
        if let Err(t) = wolfe(obj, st, &p, alpha0, &LS, &mut self.trial, &mut self.spare) {
            if self.pairs.is_empty() {
                return Err(t);
            }
            // Forget the curvature pairs and retry along steepest descent.
            self.pairs.clear();
            p = st.g.iter().map(|v| -v).collect();
            let a = 1e-3 / max_abs(&p).max(1e-300);
            wolfe(obj, st, &p, a, &LS, &mut self.trial, &mut self.spare)?;
        }
        let s: Vec<f64> = self.trial.x.iter().zip(&st.x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = self.trial.g.iter().zip(&st.g).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &y);
        self.trial.accept(st);
        if sy > 1e-300 {
            if self.pairs.len() == self.memory {
                self.pairs.pop_front();
            }
            self.pairs.push_back((s, y, 1.0 / sy));
        }
        Ok(())
    }
}
