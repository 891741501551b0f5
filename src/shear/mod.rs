//! Stepwise simple shear (the paper's protocol): log-spaced strains, each step started from
//! the previous relaxed state moved affinely, then minimized; halving of the increment on
//! failure or on a stress jump; the observables of one run.

pub mod observe;
pub mod run_files;

use crate::energy::NetworkEnergy;
use crate::minimize::newton::Newton;
use crate::minimize::{run_with, Heartbeat, Options, Solver, Termination, DEFAULT_FTOL};
use crate::network::Network;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// How often a minimization that runs long says so ([`Shear::step_to_with`]).
pub const HEARTBEAT: Duration = Duration::from_secs(60);

/// The most strains a run may have (`ShearParams::steps`).
pub const MAX_STEPS: usize = 100_000;

/// The most halvings of a step's increment (`ShearParams::max_halvings`): 2^-52 of an
/// increment is below double precision's resolution of the strain it is added to.
pub const MAX_HALVINGS: u32 = 52;

/// The longest time limit a step may be given: a year.
pub const MAX_STEP_SECONDS: f64 = 3.2e7;

/// Parameters of one shear run (the binary's `mikado shear` flags set them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearParams {
    /// Bending stiffness kappa (paper Eq. 2), in units of mu times length squared.
    pub kappa: f64,
    /// Stretching stiffness mu (paper Eq. 1).
    pub mu: f64,
    /// The first (smallest) strain of the schedule.
    pub gamma_min: f64,
    /// The last (largest) strain of the schedule.
    pub gamma_max: f64,
    /// Number of strains, log-spaced from gamma-min to gamma-max, both included.
    pub steps: usize,
    /// The minimizer of each strain step.
    pub solver: Solver,
    /// Relative residual tolerance: the largest gradient component beyond its round-off
    /// floor, over the mean force on a plate node.
    pub ftol: f64,
    /// Shear towards -x.
    pub negative: bool,
    /// Halvings of the increment allowed per step before a step is written as failed.
    pub max_halvings: u32,
    /// Cap on one minimization, in seconds (0: none).
    pub step_time_limit: f64,
    /// Iteration cap on one minimization (0: 500 for Newton, 1,000,000 for the others). A
    /// cap, unlike a time limit, gives the same result on every machine.
    pub max_iter: u64,
    /// Initial guess of each step.
    pub predictor: Predictor,
    /// Run only the first N strains of the schedule (the grid stays that of --steps, so a
    /// shorter window is the beginning of a longer one and can be continued). Default: all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<usize>,
}

/// The initial guess of a strain step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Predictor {
    /// The previous relaxed state moved affinely.
    Affine,
    /// Also extrapolate the non-affine displacement linearly in gamma from the last two
    /// relaxed states (affine on the first step).
    Secant,
    /// The tangent of the equilibrium path: u + dgamma du/dgamma, with
    /// H du/dgamma = -dg/dgamma at the relaxed state (one factorization of its Hessian).
    Tangent,
}

impl crate::choice::Choice for Predictor {
    const ALL: &'static [Predictor] = &[Predictor::Affine, Predictor::Secant, Predictor::Tangent];
    fn name(self) -> &'static str {
        match self {
            Predictor::Affine => "affine",
            Predictor::Secant => "secant",
            Predictor::Tangent => "tangent",
        }
    }
    fn help(self) -> &'static str {
        match self {
            Predictor::Affine => "the previous relaxed state moved affinely",
            Predictor::Secant => {
                "also the non-affine displacement extrapolated from the last two states"
            }
            Predictor::Tangent => {
                "the tangent of the equilibrium path (one factorization per step)"
            }
        }
    }
}

impl Default for ShearParams {
    fn default() -> Self {
        ShearParams {
            kappa: 1e-5,
            mu: 1.0,
            gamma_min: 1e-3,
            gamma_max: 2.0,
            steps: 40,
            solver: Solver::Newton,
            ftol: DEFAULT_FTOL,
            negative: false,
            max_halvings: 4,
            step_time_limit: 0.0,
            max_iter: 0,
            predictor: Predictor::Affine,
            window: None,
        }
    }
}

/// Default iteration cap of a Newton minimization in a shear step. On W = 7, L/l_c = 15 the
/// converged steps took 4 to 300 iterations (the most, 297, at gamma ~ 0.5 over two halves); a step
/// at gamma = 2 ran for over 5 minutes without one.
pub const NEWTON_MAX_ITER: u64 = 500;

/// Default iteration cap of the other minimizers (CG, L-BFGS, FIRE) in a shear step.
pub const OTHER_MAX_ITER: u64 = 1_000_000;

/// A parameter refused before any work: names the key and what was expected.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{key}: expected {expected}, got {got}")]
pub struct InvalidParam {
    pub key: &'static str,
    pub expected: &'static str,
    pub got: String,
}

impl ShearParams {
    /// A bending stiffness double precision can minimize against the stretching one `mu`
    /// (checked by `validate`, and by the profile for every kappa its figures name).
    pub fn check_kappa(kappa: f64, mu: f64) -> Result<(), InvalidParam> {
        const KAPPA_OVER_MU: (f64, f64) = (1e-12, 1e2);
        let bad = |key, expected, got: String| Err(InvalidParam { key, expected, got });
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(mu) {
            return bad("mu", "a finite number > 0", format!("{mu:e}"));
        }
        if !pos(kappa) {
            return bad("kappa", "a finite number > 0", format!("{kappa:e}"));
        }
        // Double precision resolves the softer of the two energies (paper Eqs. 1-2) only while
        // it stays far above the round-off (1e-16) of the stiffer: kappa/mu within
        // KAPPA_OVER_MU (segments of 1e-4 to 1 filament length). At 1e300 the energies
        // overflow; at 1e-300 bending is below the round-off of stretching.
        if !(KAPPA_OVER_MU.0..=KAPPA_OVER_MU.1).contains(&(kappa / mu)) {
            return bad(
                "kappa_over_mu",
                "kappa/mu from 1e-12 to 1e2 (beyond, one of the two energies is below the round-off of the other and the minimization cannot converge)",
                format!("kappa = {kappa:e} with mu = {mu:e} (kappa/mu = {:e})", kappa / mu),
            );
        }
        Ok(())
    }

    pub fn validate(&self) -> Result<(), InvalidParam> {
        const GAMMA_LIMIT: f64 = 10.0;
        let bad = |key, expected, got: String| Err(InvalidParam { key, expected, got });
        let pos = |x: f64| x.is_finite() && x > 0.0;
        Self::check_kappa(self.kappa, self.mu)?;
        // The strain moves segment vectors of order 1 by gamma: below GAMMA_FLOOR the move is
        // within a million round-offs (1e-16) of them. Measured on W = 2, L/l_c = 8, kappa =
        // 1e-5: G0 at 1e-10 is within 2e-5 of its value at 1e-8, at 1e-12 the step fails
        // (line search) and at 1e-20 it "converges" to zero stress.
        const GAMMA_FLOOR: f64 = 1e-10;
        if !(self.gamma_min.is_finite() && self.gamma_min >= GAMMA_FLOOR) {
            return bad(
                "gamma_min",
                "a strain of at least 1e-10 (below, the affine move of a segment is within round-off of its length and the stresses are noise)",
                format!("{:e}", self.gamma_min),
            );
        }
        if self.gamma_min > GAMMA_LIMIT {
            return bad(
                "gamma_min",
                "a strain of at most 10, the same bound as gamma_max (beyond, every filament is stretched far past the harmonic regime of paper Eq. 1)",
                format!("{:e}", self.gamma_min),
            );
        }
        if self.gamma_max > GAMMA_LIMIT {
            return bad(
                "gamma_max",
                "at most 10 (the plate displaced by 10 W: every filament stretched far beyond the harmonic regime of paper Eq. 1, where the model means nothing; the paper goes to 2)",
                format!("{:e}", self.gamma_max),
            );
        }
        if !(pos(self.gamma_max) && self.gamma_max >= self.gamma_min) {
            return bad(
                "gamma_max",
                "a finite number >= gamma_min",
                format!("{:e}", self.gamma_max),
            );
        }
        if self.steps == 0 || (self.steps == 1 && self.gamma_max != self.gamma_min) {
            return bad(
                "steps",
                "at least 2 (1 only when gamma_min = gamma_max)",
                self.steps.to_string(),
            );
        }
        if self.steps > MAX_STEPS {
            return bad(
                "steps",
                "at most 100000 (the paper's grid has 64 strains from 1e-5 to 2; finer steps add rounding, not resolution)",
                self.steps.to_string(),
            );
        }
        if self.max_halvings > MAX_HALVINGS {
            return bad(
                "max_halvings",
                "at most 52 (an increment halved 52 times is below double precision's resolution of the strain)",
                self.max_halvings.to_string(),
            );
        }
        if self.steps > 1 && self.gamma_max == self.gamma_min {
            return bad(
                "gamma_max",
                "a number > gamma_min when steps > 1 (the strains must differ)",
                format!("{:e}", self.gamma_max),
            );
        }
        if let Some(w) = self.window {
            if w == 0 || w > self.steps {
                return bad(
                    "window",
                    "a number of strains from 1 to steps",
                    w.to_string(),
                );
            }
        }
        if !(pos(self.ftol) && self.ftol < 1.0) {
            return bad("ftol", "a number in (0, 1)", format!("{:e}", self.ftol));
        }
        // A year bounds any step (and stays a Duration: 1e300 s overflowed it, a panic).
        if !(self.step_time_limit.is_finite()
            && (0.0..=MAX_STEP_SECONDS).contains(&self.step_time_limit))
        {
            return bad(
                "step_time_limit",
                "seconds from 0 (no limit) to 3.2e7 (a year)",
                format!("{:e}", self.step_time_limit),
            );
        }
        Ok(())
    }

    /// The strains of the run: the first `window` strains of the grid.
    pub fn schedule(&self) -> Vec<f64> {
        let mut g = self.grid();
        g.truncate(self.window.unwrap_or(self.steps));
        g
    }

    /// The grid: `steps` values log-spaced from gamma_min to gamma_max, both included,
    /// negated with `negative`. Each value depends only on (gamma_min, gamma_max, steps) and
    /// its index.
    pub fn grid(&self) -> Vec<f64> {
        let sign = if self.negative { -1.0 } else { 1.0 };
        if self.steps == 1 {
            return vec![sign * self.gamma_min];
        }
        let (a, b) = (self.gamma_min.ln(), self.gamma_max.ln());
        (0..self.steps)
            .map(|i| {
                let g = if i == 0 {
                    self.gamma_min
                } else if i == self.steps - 1 {
                    self.gamma_max
                } else {
                    (a + (b - a) * i as f64 / (self.steps - 1) as f64).exp()
                };
                sign * g
            })
            .collect()
    }
}

/// The measured quantities of one relaxed step (the first columns of the run CSV).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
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
    pub termination: Termination,
    /// Halvings of the increment this step needed.
    pub retries: u32,
    /// The stress still jumped after the last halving (a snap-through).
    pub snap: bool,
}

/// A shear run in progress: the network's energy, the relaxed state, the solver's memory.
pub struct Shear<'a> {
    pub energy: NetworkEnergy<'a>,
    pub params: ShearParams,
    /// Non-affine displacement of the free nodes at `gamma`.
    pub u: Vec<f64>,
    pub gamma: f64,
    last_sigma: Option<f64>,
    /// The relaxed state before the current one (for the secant predictor).
    previous: Option<(f64, Vec<f64>)>,
    /// du/dgamma at the relaxed state, once computed (tangent predictor).
    tangent: Option<Vec<f64>>,
    newton: Newton,
}

impl<'a> Shear<'a> {
    /// Start at gamma = 0 in the reference state.
    pub fn new(net: &'a Network, params: ShearParams) -> Self {
        let energy = NetworkEnergy::new(net, params.mu, params.kappa);
        let u = vec![0.0; energy.n_dof()];
        Shear {
            energy,
            params,
            u,
            gamma: 0.0,
            last_sigma: None,
            previous: None,
            tangent: None,
            newton: Newton::default(),
        }
    }

    /// Continue from a saved state (relaxed at `gamma`, last shear stress `last_sigma`, and
    /// the state before it for the secant predictor).
    pub fn resume(
        net: &'a Network,
        params: ShearParams,
        gamma: f64,
        u: Vec<f64>,
        last_sigma: Option<f64>,
        previous: Option<(f64, Vec<f64>)>,
    ) -> Self {
        let mut s = Shear::new(net, params);
        assert_eq!(u.len(), s.u.len(), "state of another network");
        s.u = u;
        s.gamma = gamma;
        s.last_sigma = last_sigma;
        s.previous = previous;
        s
    }

    /// The fill-reducing ordering of Newton's factorizations (set before the first step).
    pub fn set_ordering(&mut self, o: crate::minimize::newton::Ordering) {
        self.newton.ordering = o;
    }

    /// Numerical factorizations of Newton's methods and the tangent predictor so far.
    pub fn factorizations(&self) -> u64 {
        self.newton.factorizations()
    }

    /// Shear stress of the current relaxed state (None before the first step).
    pub fn last_sigma(&self) -> Option<f64> {
        self.last_sigma
    }

    /// The relaxed state before the current one, if any (strain and displacements).
    pub fn previous(&self) -> Option<(f64, &[f64])> {
        self.previous.as_ref().map(|(g, u)| (*g, u.as_slice()))
    }

    fn options(&self) -> Options {
        Options {
            ftol: self.params.ftol,
            time_limit: (self.params.step_time_limit > 0.0)
                .then(|| Duration::from_secs_f64(self.params.step_time_limit)),
            max_iter: match (self.params.max_iter, self.params.solver) {
                (0, s) if s.is_newton() => NEWTON_MAX_ITER,
                (0, _) => OTHER_MAX_ITER,
                (n, _) => n,
            },
            ..Options::default()
        }
    }

    /// du/dgamma at the relaxed state: H v = -dg/dgamma. None where it cannot be had (the
    /// Hessian not factorizable); the affine guess is used then.
    fn tangent(&mut self) -> Option<Vec<f64>> {
        if self.tangent.is_none() {
            let mut v = self.energy.gradient_strain_derivative(self.gamma, &self.u);
            v.iter_mut().for_each(|x| *x = -*x);
            let obj = self.energy.at(self.gamma);
            if self.newton.solve_exact(&obj, &self.u, &mut v).is_ok() {
                self.tangent = Some(v);
            }
        }
        self.tangent.clone()
    }

    /// The initial guess at strain `t` (see `Predictor`).
    pub fn predict(&mut self, t: f64) -> Vec<f64> {
        let dgamma = t - self.gamma;
        if self.params.predictor == Predictor::Tangent {
            if let Some(v) = self.tangent() {
                return self.u.iter().zip(&v).map(|(u, v)| u + dgamma * v).collect();
            }
        }
        match (&self.previous, self.params.predictor) {
            (Some((g_prev, u_prev)), Predictor::Secant) if self.gamma != *g_prev => {
                let r = dgamma / (self.gamma - g_prev);
                let u: Vec<f64> = self
                    .u
                    .iter()
                    .zip(u_prev)
                    .map(|(a, b)| a + r * (a - b))
                    .collect();
                self.energy.affine_predict(&u, dgamma)
            }
            _ => self.energy.affine_predict(&self.u, dgamma),
        }
    }

    /// A jump of the shear stress between relaxed states at g0 and g1: it changes sign, or
    /// changes by more than a power law of exponent 4 in gamma would (plus 10%).
    fn jumped(s0: f64, s1: f64, g0: f64, g1: f64) -> bool {
        if s0 == 0.0 || g0 == 0.0 {
            return false;
        }
        if s0.signum() != s1.signum() {
            return true;
        }
        (s1 / s0).ln().abs() > 4.0 * (g1 / g0).ln().abs() + 0.1
    }

    /// Relax at `target` from the current state, halving the increment when a minimization
    /// fails or the stress jumps, at most `max_halvings` times. A step that still fails is
    /// reported with `converged = false` and the state stays at the last relaxed strain; a
    /// jump that survives the halvings is accepted as a snap-through (`snap = true`).
    pub fn step_to(&mut self, target: f64) -> Step {
        self.step_to_with(target, None)
    }

    /// [`Shear::step_to`], with `beat` told of each minimization that runs long (every
    /// [`HEARTBEAT`] of wall time: the strain it relaxes at, its iterations and residual).
    pub fn step_to_with(&mut self, target: f64, beat: Option<&dyn Fn(&str)>) -> Step {
        let opts = self.options();
        let solver = self.params.solver;
        let mut pending = vec![target];
        let (mut retries, mut iterations, mut seconds) = (0u32, 0u64, 0.0f64);
        let mut snap = false;
        let mut termination = Termination::Converged;
        let mut all_converged = true;
        let mut residual = 0.0;
        let mut failed: Option<Vec<f64>> = None;
        // One heartbeat clock for the step and its halvings.
        let last_beat = std::cell::Cell::new(std::time::Instant::now());
        while let Some(&t) = pending.last() {
            let guess = self.predict(t);
            let said = |it: u64, r: f64| {
                if let Some(b) = beat {
                    b(&format!(
                        "still minimizing at gamma {t:.4e} ({}: {it} iterations, residual {r:.3e})",
                        crate::choice::Choice::name(solver)
                    ))
                }
            };
            let heartbeat = Heartbeat {
                period: HEARTBEAT,
                beat: &said,
                last: &last_beat,
            };
            let mut m = run_with(
                solver,
                &mut self.newton,
                &self.energy.at(t),
                guess.clone(),
                &opts,
                beat.map(|_| &heartbeat),
            )
            .expect("the state carried between steps is always finite");
            if m.x.iter().any(|v| !v.is_finite()) {
                // Never carry a non-finite state on: keep the (finite) guess, flagged.
                m.x = guess;
                m.termination = crate::minimize::Termination::NonFinite;
            }
            iterations += m.iterations;
            seconds += m.seconds;
            let sigma = self.energy.stresses(t, &m.x).sigma_s;
            let converged = m.termination.converged();
            let jump = self
                .last_sigma
                .is_some_and(|s0| Self::jumped(s0, sigma, self.gamma, t));
            if converged && (!jump || retries >= self.params.max_halvings) {
                // Accept: the target, or an intermediate strain on the way to it.
                snap |= jump;
                residual = m.residual;
                let old = std::mem::replace(&mut self.u, m.x);
                self.previous = Some((self.gamma, old));
                self.tangent = None;
                self.gamma = t;
                self.last_sigma = Some(sigma);
                pending.pop();
            } else if retries >= self.params.max_halvings {
                // Give up on this step. The row reports the failed attempt (moved affinely to
                // the target if it was an intermediate strain), flagged; the run goes on from
                // the last relaxed state, not from the failed one.
                all_converged = false;
                termination = m.termination;
                residual = m.residual;
                failed = Some(self.energy.affine_predict(&m.x, target - t));
                break;
            } else {
                retries += 1;
                pending.push(0.5 * (self.gamma + t));
            }
        }
        let x_row = failed.as_deref().unwrap_or(&self.u);
        let parts = self.energy.parts(target, x_row);
        let st = self.energy.stresses(target, x_row);
        Step {
            gamma: target,
            sigma_s: st.sigma_s,
            sigma_n: st.sigma_n,
            energy: parts.total(),
            e_stretch: parts.stretch,
            e_bend: parts.bend,
            e_compress: parts.compress,
            residual,
            iterations,
            seconds,
            converged: all_converged,
            termination,
            retries,
            snap,
        }
    }
}
