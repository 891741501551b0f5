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

/// A +gamma and a -gamma run that are not mirror images of one schedule.
#[derive(Debug, thiserror::Error)]
pub enum MirrorError {
    #[error("the +gamma run has {0} strains and the -gamma run {1}")]
    Strains(usize, usize),
    #[error("strain {0:e} of the +gamma run has no mirror in the -gamma run ({1:e})")]
    NoMirror(f64, f64),
}

/// One network sheared by +gamma (`plus`) and by -gamma (`minus`, the same strains negated)
/// as one run at |gamma| of the parts of each observable with its parity under
/// gamma -> -gamma: sigma_S odd, (sigma_S(+) - sigma_S(-))/2; sigma_N and the energies even,
/// (f(+) + f(-))/2. The network sheared by -gamma is its mirror image (x -> -x) sheared by
/// +gamma, an equally likely network, so the pair's mean is unbiased while its odd
/// finite-size terms (sigma_N's linear term, sigma_S's quadratic one) cancel exactly. A step
/// is converged where both are; its cost is the sum of the two.
pub fn symmetrize(plus: &[Step], minus: &[Step]) -> Result<Vec<Step>, MirrorError> {
    if plus.len() != minus.len() {
        return Err(MirrorError::Strains(plus.len(), minus.len()));
    }
    plus.iter()
        .zip(minus)
        .map(|(p, m)| {
            if (p.gamma + m.gamma).abs() > 1e-12 * p.gamma.abs() || p.gamma <= 0.0 {
                return Err(MirrorError::NoMirror(p.gamma, m.gamma));
            }
            let even = |f: fn(&Step) -> f64| 0.5 * (f(p) + f(m));
            let worse = if p.converged { m } else { p };
            Ok(Step {
                gamma: p.gamma,
                sigma_s: 0.5 * (p.sigma_s - m.sigma_s),
                sigma_n: even(|s| s.sigma_n),
                energy: even(|s| s.energy),
                e_stretch: even(|s| s.e_stretch),
                e_bend: even(|s| s.e_bend),
                e_compress: even(|s| s.e_compress),
                residual: p.residual.max(m.residual),
                iterations: p.iterations + m.iterations,
                seconds: p.seconds + m.seconds,
                converged: p.converged && m.converged,
                termination: worse.termination,
                retries: p.retries + m.retries,
                snap: p.snap || m.snap,
            })
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::minimize::Termination;

    /// A step at `gamma` with sigma_S, sigma_N and the energy given as functions of it.
    fn step(gamma: f64, f: &dyn Fn(f64) -> (f64, f64, f64), converged: bool) -> Step {
        let (s, n, e) = f(gamma);
        Step {
            gamma,
            sigma_s: s,
            sigma_n: n,
            energy: e,
            e_stretch: e,
            e_bend: 0.0,
            e_compress: 0.0,
            residual: 0.0,
            iterations: 1,
            seconds: 0.5,
            converged,
            termination: if converged {
                Termination::Converged
            } else {
                Termination::MaxIter
            },
            retries: 0,
            snap: false,
        }
    }

    #[test]
    fn a_pair_keeps_the_part_of_each_observable_of_its_parity() {
        // sigma_S = 2 g + 0.3 g^2, sigma_N = 0.7 g - 5 g^2, E = g^2 + 0.1 g^3: the pair keeps
        // 2 g, -5 g^2 and g^2, whatever the odd (or even) terms of one direction.
        let f = |g: f64| {
            (
                2.0 * g + 0.3 * g * g,
                0.7 * g - 5.0 * g * g,
                g * g + 0.1 * g.powi(3),
            )
        };
        let gs = [1e-3, 1e-2, 1e-1];
        let plus: Vec<Step> = gs.iter().map(|&g| step(g, &f, true)).collect();
        let mut minus: Vec<Step> = gs.iter().map(|&g| step(-g, &f, true)).collect();
        minus[2].converged = false;
        let s = symmetrize(&plus, &minus).unwrap();
        for (p, g) in s.iter().zip(gs) {
            assert!((p.sigma_s - 2.0 * g).abs() < 1e-15, "{p:?}");
            assert!((p.sigma_n + 5.0 * g * g).abs() < 1e-15, "{p:?}");
            assert!((p.energy - g * g).abs() < 1e-15, "{p:?}");
            assert_eq!(p.gamma, g);
        }
        // A step is converged where both are; its cost is both runs'.
        assert!(s[0].converged && !s[2].converged);
        assert_eq!((s[0].iterations, s[0].seconds), (2, 1.0));
        // The derived columns follow: G = K = 2 exactly (sigma_S linear), ratio 2.5 g.
        let rows = rows(&s[..2]);
        assert!((rows[0].k.unwrap() - 2.0).abs() < 1e-12);
        assert!((rows[1].neg_ratio - 2.5e-2).abs() < 1e-15);
        // Runs that are not mirror images of each other's strains are refused.
        assert!(symmetrize(&plus, &plus).is_err());
        assert!(symmetrize(&plus, &minus[..2]).is_err());
    }
}
