//! Observables of a run (paper p. 3): G = sigma_s / gamma, K = d sigma_s / d gamma, the
//! ratio -sigma_N / sigma_S, the buckling order parameter B, and the moduli of the metadata.

use super::Step;
use crate::energy::NetworkEnergy;
use serde::{Deserialize, Serialize};

/// One row of the run CSV: the step and what is derived from its neighbours.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub gamma: f64,
    pub sigma_s: f64,
    pub sigma_n: f64,
    pub energy: f64,
    pub e_stretch: f64,
    pub e_bend: f64,
    pub e_compress: f64,
    pub residual: f64,
    pub iterations: u64,
    pub seconds: f64,
    pub converged: bool,
    pub g: f64,
    /// Empty where a point of the stencil did not converge.
    pub k: Option<f64>,
    pub neg_ratio: f64,
    pub b: Option<f64>,
    pub termination: crate::minimize::Termination,
    pub retries: u32,
    pub snap: bool,
}

impl Row {
    pub fn step(&self) -> Step {
        Step {
            gamma: self.gamma,
            sigma_s: self.sigma_s,
            sigma_n: self.sigma_n,
            energy: self.energy,
            e_stretch: self.e_stretch,
            e_bend: self.e_bend,
            e_compress: self.e_compress,
            residual: self.residual,
            iterations: self.iterations,
            seconds: self.seconds,
            converged: self.converged,
            termination: self.termination,
            retries: self.retries,
            snap: self.snap,
        }
    }
}

/// d f / d gamma at point i of a non-uniform grid: the three-point (second-order) central
/// stencil inside, the two-point one-sided stencil at the ends. None if any point used did
/// not converge.
pub fn derivative(steps: &[Step], i: usize, f: impl Fn(&Step) -> f64) -> Option<f64> {
    let n = steps.len();
    if n < 2 {
        return None;
    }
    let ok = |j: usize| steps[j].converged;
    let x = |j: usize| steps[j].gamma;
    if i == 0 || i == n - 1 {
        let (a, b) = if i == 0 { (0, 1) } else { (n - 2, n - 1) };
        return (ok(a) && ok(b)).then(|| (f(&steps[b]) - f(&steps[a])) / (x(b) - x(a)));
    }
    if !(ok(i - 1) && ok(i) && ok(i + 1)) {
        return None;
    }
    let h1 = x(i) - x(i - 1);
    let h2 = x(i + 1) - x(i);
    Some(
        -h2 / (h1 * (h1 + h2)) * f(&steps[i - 1])
            + (h2 - h1) / (h1 * h2) * f(&steps[i])
            + h1 / (h2 * (h1 + h2)) * f(&steps[i + 1]),
    )
}

/// The CSV rows of a run: k = d sigma_s / d gamma; b = (dE_C/dgamma)/(dE/dgamma) normalized by
/// its value at the smallest strain (paper p. 3).
pub fn rows(steps: &[Step]) -> Vec<Row> {
    let ratio = |i: usize| {
        let dc = derivative(steps, i, |s| s.e_compress)?;
        let de = derivative(steps, i, |s| s.energy)?;
        Some(dc / de)
    };
    let b0 = ratio(0);
    steps
        .iter()
        .enumerate()
        .map(|(i, s)| Row {
            gamma: s.gamma,
            sigma_s: s.sigma_s,
            sigma_n: s.sigma_n,
            energy: s.energy,
            e_stretch: s.e_stretch,
            e_bend: s.e_bend,
            e_compress: s.e_compress,
            residual: s.residual,
            iterations: s.iterations,
            seconds: s.seconds,
            converged: s.converged,
            g: s.sigma_s / s.gamma,
            k: derivative(steps, i, |s| s.sigma_s),
            neg_ratio: -s.sigma_n / s.sigma_s,
            b: match (ratio(i), b0) {
                (Some(r), Some(r0)) => Some(r / r0),
                _ => None,
            },
            termination: s.termination,
            retries: s.retries,
            snap: s.snap,
        })
        .collect()
}

/// The paper's affine modulus (p. 3, after Head et al. 2003):
/// G_AFF = (pi/16) (mu/L) (L/l_c + 2 l_c/L - 3).
pub fn g_aff(mu: f64, length: f64, l_c: f64) -> f64 {
    std::f64::consts::PI / 16.0 * mu / length * (length / l_c + 2.0 * l_c / length - 3.0)
}

/// The measured affine modulus of this network: d^2E/dgamma^2 / W^2 of the purely affine
/// shear (every node x += gamma y, u = 0) at gamma = 0, by the central difference
/// (E(h) + E(-h)) / (h^2 W^2) with E(0) = 0 and h = 1e-4. Since relaxation can only lower the
/// energy, this is an exact upper bound on G0.
pub fn g_affine_measured(e: &NetworkEnergy) -> f64 {
    affine_second_difference(e, |p| p.total())
}

/// The stretch part of `g_affine_measured`. Not a bound: the kinks that merged crosslinks
/// leave (rest angles up to ~0.6 rad next to segments of ~4e-5) bend under the affine shear at
/// a cost ~kappa/l', which dominates the affine energy for stiff filaments although the kinks
/// relax locally at no cost to G0. For straight filaments this equals `g_affine_measured`.
pub fn g_affine_stretch(e: &NetworkEnergy) -> f64 {
    affine_second_difference(e, |p| p.stretch)
}

fn affine_second_difference(
    e: &NetworkEnergy,
    f: impl Fn(&crate::energy::EnergyParts) -> f64,
) -> f64 {
    let h = 1e-4;
    let u = vec![0.0; e.n_dof()];
    let w = e.net.width;
    (f(&e.parts(h, &u)) + f(&e.parts(-h, &u))) / (h * h * w * w)
}
