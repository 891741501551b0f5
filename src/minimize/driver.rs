//! The one minimization loop: stopping test, counters, time limit, tolerance milestones.

use super::curvature::curvature;
use super::work::WorkBudget;
use super::{
    max_abs, HessianPattern, Method, MinimizeError, Objective, SparseHessian, Termination, Value,
    Verdict,
};
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Work done by a minimization.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Energy evaluations, with or without the gradient.
    pub energy_evals: u64,
    pub gradient_evals: u64,
    pub hessian_evals: u64,
    pub factorizations: u64,
    /// Solves with a Cholesky factor (one forward and one back substitution each).
    pub solves: u64,
    /// Products of an assembled sparse Hessian with a vector.
    pub products: u64,
}

/// An objective wrapped so that every evaluation is counted, whatever the method.
pub struct Counted<'o, O: ?Sized> {
    pub inner: &'o O,
    counts: Cell<Counts>,
}

impl<'o, O: ?Sized> Counted<'o, O> {
    pub fn new(inner: &'o O) -> Self {
        Counted {
            inner,
            counts: Cell::new(Counts::default()),
        }
    }
    pub fn counts(&self) -> Counts {
        self.counts.get()
    }
    fn bump(&self, f: impl FnOnce(&mut Counts)) {
        let mut c = self.counts.get();
        f(&mut c);
        self.counts.set(c);
    }
    /// Record one numerical factorization (called by Newton).
    pub fn add_factorization(&self) {
        self.bump(|c| c.factorizations += 1);
    }
    /// Record `n` solves with a factor (called by Newton).
    pub fn add_solves(&self, n: u64) {
        self.bump(|c| c.solves += n);
    }
    /// Record `n` sparse Hessian-vector products (called by Newton).
    pub fn add_products(&self, n: u64) {
        self.bump(|c| c.products += n);
    }
}

impl<O: Objective + ?Sized> Objective for Counted<'_, O> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.bump(|c| c.energy_evals += 1);
        self.inner.value(x)
    }
    fn value_grad(&self, x: &[f64], g: &mut [f64]) -> Value {
        self.bump(|c| {
            c.energy_evals += 1;
            c.gradient_evals += 1
        });
        self.inner.value_grad(x, g)
    }
    fn gradient_floor(&self, x: &[f64], floor: &mut [f64]) -> bool {
        self.bump(|c| c.hessian_evals += 1);
        self.inner.gradient_floor(x, floor)
    }
    fn collapsed(&self, x: &[f64]) -> bool {
        self.inner.collapsed(x)
    }
}

impl<O: SparseHessian + ?Sized> SparseHessian for Counted<'_, O> {
    fn pattern(&self) -> &HessianPattern {
        self.inner.pattern()
    }
    fn hessian(&self, x: &[f64], values: &mut [f64]) {
        self.bump(|c| c.hessian_evals += 1);
        self.inner.hessian(x, values)
    }
    fn hessian_projected(&self, x: &[f64], values: &mut [f64]) -> bool {
        self.bump(|c| c.hessian_evals += 1);
        self.inner.hessian_projected(x, values)
    }
    fn dof_positions(&self) -> Option<Vec<[f64; 2]>> {
        self.inner.dof_positions()
    }
}

/// The iterate a method works on.
#[derive(Clone, Debug)]
pub struct State {
    pub x: Vec<f64>,
    pub g: Vec<f64>,
    pub energy: f64,
    pub force_scale: f64,
    /// Round-off floor of each gradient component (empty: none), set by the driver.
    pub floor: Vec<f64>,
}

impl State {
    /// The residual: max over dofs of the gradient beyond its round-off floor,
    /// max_i (|g_i| - floor_i)+, over the force scale.
    pub fn residual(&self) -> f64 {
        if self.floor.is_empty() {
            return self.raw_residual();
        }
        let m = self
            .g
            .iter()
            .zip(&self.floor)
            .fold(0.0f64, |m, (g, f)| m.max(g.abs() - f));
        m / self.force_scale
    }
    /// max |g| / force scale, with no allowance for round-off.
    pub fn raw_residual(&self) -> f64 {
        max_abs(&self.g) / self.force_scale
    }
    /// Move an evaluated trial point (`x`, its gradient `g` and value `v`) into the state;
    /// the buffers get the old point, for reuse.
    pub fn take(&mut self, x: &mut Vec<f64>, g: &mut Vec<f64>, v: Value) {
        std::mem::swap(&mut self.x, x);
        std::mem::swap(&mut self.g, g);
        self.energy = v.energy;
        self.force_scale = v.force_scale;
    }
}

/// Iterations between refreshes of the round-off floor once the residual is near the
/// tolerance.
const FLOOR_REFRESH: u64 = 20;

/// Raw residual below which the round-off floor is estimated.
const FLOOR_FROM: f64 = 1e-2;

/// Stopping rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Relative residual tolerance (max |g| over the force scale).
    pub ftol: f64,
    pub max_iter: u64,
    pub time_limit: Option<Duration>,
    /// Iterations without improvement of energy or residual before `Stalled` (None: the
    /// method's own default, 2000 for the gradient methods and 10 for Newton).
    pub stall_window: Option<u64>,
    /// Tolerances whose first crossing is recorded (with a copy of the state).
    pub milestones: Vec<f64>,
    /// A cap on the work (in gradient-evaluation equivalents) and the amounts of work at
    /// which the state is recorded: a deterministic budget, unlike `time_limit`.
    pub work: Option<WorkBudget>,
    /// Tolerances of the Numerical Recipes stopping rule of `frprmn` (the paper's
    /// minimizer): the first iterate whose energy change from the previous one satisfies
    /// 2 |E_k - E_k-1| <= tol (|E_k| + |E_k-1| + 1e-10) is recorded (`Mark::EnergyRule`);
    /// the minimization goes on.
    pub energy_rule: Vec<f64>,
    /// For methods without a Hessian: at convergence, probe the lowest curvature with
    /// Lanczos on finite-difference Hessian products and report `Saddle` if negative. The
    /// probe (80 gradient evaluations) can miss a saddle in a large system, but does not
    /// report one at a minimum.
    pub check_saddle: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            ftol: DEFAULT_FTOL,
            max_iter: 1_000_000,
            time_limit: None,
            stall_window: None,
            milestones: Vec::new(),
            work: None,
            energy_rule: Vec::new(),
            check_saddle: true,
        }
    }
}

/// The default relative residual tolerance; see `tests/mechanics.rs` for the check that
/// tightening it 100x moves the plate stresses by less than 1e-6 relative.
pub const DEFAULT_FTOL: f64 = 1e-8;

/// What a milestone marks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// The first iterate whose residual fell to this tolerance.
    Residual(f64),
    /// The first iterate whose work reached this amount.
    Work(f64),
    /// The first iterate where the Numerical Recipes rule of this tolerance would stop.
    EnergyRule(f64),
}

/// The NR absolute floor of `frprmn` (its EPS), for energies near zero.
const ENERGY_RULE_FLOOR: f64 = 1e-10;

/// A recorded iterate of a minimization.
#[derive(Clone, Debug)]
pub struct Milestone {
    pub mark: Mark,
    pub seconds: f64,
    pub counts: Counts,
    pub residual: f64,
    pub x: Vec<f64>,
}

/// What a minimization returns: the state and how it got there.
#[derive(Clone, Debug)]
pub struct Minimized {
    pub x: Vec<f64>,
    pub energy: f64,
    /// Final residual beyond the round-off floor (what convergence is judged on).
    pub residual: f64,
    /// Final max |g| / force scale, round-off included.
    pub raw_residual: f64,
    pub iterations: u64,
    pub counts: Counts,
    pub seconds: f64,
    pub termination: Termination,
    pub milestones: Vec<Milestone>,
}

/// A sign of life during a long minimization: `beat` hears the iterations so far and the
/// current residual at most once every `period` of wall time, counted from `last` (the
/// last beat, shared by the minimizations of one strain step and its halvings, so that a
/// step that halves more often than once a period still beats). It reads the state and
/// never changes what is computed.
pub struct Heartbeat<'a> {
    pub period: Duration,
    pub beat: &'a dyn Fn(u64, f64),
    pub last: &'a std::cell::Cell<Instant>,
}

/// Minimize `obj` from `x0` with `method`.
pub fn minimize<O: Objective + ?Sized, M: Method<O>>(
    method: &mut M,
    obj: &O,
    x0: Vec<f64>,
    opts: &Options,
) -> Result<Minimized, MinimizeError> {
    minimize_with(method, obj, x0, opts, None)
}

/// [`minimize`], with a heartbeat.
pub fn minimize_with<O: Objective + ?Sized, M: Method<O>>(
    method: &mut M,
    obj: &O,
    x0: Vec<f64>,
    opts: &Options,
    heartbeat: Option<&Heartbeat>,
) -> Result<Minimized, MinimizeError> {
    if x0.len() != obj.dim() {
        return Err(MinimizeError::WrongDimension {
            got: x0.len(),
            expected: obj.dim(),
        });
    }
    if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MinimizeError::NonFiniteInput { index, value });
    }
    let start = Instant::now();
    method.start();
    let stall_window = opts.stall_window.unwrap_or_else(|| method.stall_window());
    let counted = Counted::new(obj);
    let mut g = vec![0.0; x0.len()];
    let v = counted.value_grad(&x0, &mut g);
    if !v.energy.is_finite() || g.iter().any(|x| !x.is_finite()) {
        return Err(MinimizeError::NonFiniteEnergy { energy: v.energy });
    }
    let mut st = State {
        x: x0,
        g,
        energy: v.energy,
        force_scale: v.force_scale,
        floor: Vec::new(),
    };
    let mut floor_at: Option<u64> = None;
    let mut milestones: Vec<Milestone> = Vec::new();
    let mut pending: Vec<f64> = opts.milestones.clone();
    pending.sort_by(|a, b| b.total_cmp(a));
    let mut work_marks: Vec<f64> = opts.work.as_ref().map_or(Vec::new(), |b| b.marks.clone());
    work_marks.sort_by(f64::total_cmp);
    // Loosest first: a looser rule fires no later than a tighter one.
    let mut rule_pending: Vec<f64> = opts.energy_rule.clone();
    rule_pending.sort_by(|a, b| b.total_cmp(a));
    let mut previous_energy: Option<f64> = None;
    let (mut best_e, mut best_r, mut since_best) = (st.energy, st.residual(), 0u64);
    let mut iterations = 0u64;
    let termination = loop {
        // The floor matters only once the residual is small; refresh it from there on (one
        // Hessian evaluation each time). Not tied to ftol: the floor can sit far above it.
        let near = st.raw_residual() <= FLOOR_FROM;
        if near && floor_at.is_none_or(|k| iterations >= k + FLOOR_REFRESH) {
            let mut floor = vec![0.0; st.x.len()];
            if counted.gradient_floor(&st.x, &mut floor) {
                st.floor = floor;
            }
            floor_at = Some(iterations);
        }
        let r = st.residual();
        let record = |mark: Mark, milestones: &mut Vec<Milestone>| {
            milestones.push(Milestone {
                mark,
                seconds: start.elapsed().as_secs_f64(),
                counts: counted.counts(),
                residual: r,
                x: st.x.clone(),
            })
        };
        while pending.first().is_some_and(|&t| r <= t) {
            let t = pending.remove(0);
            record(Mark::Residual(t), &mut milestones);
        }
        let work = opts.work.as_ref().map(|b| b.costs.work(&counted.counts()));
        if let Some(w) = work {
            while work_marks.first().is_some_and(|&m| w >= m) {
                let m = work_marks.remove(0);
                record(Mark::Work(m), &mut milestones);
            }
        }
        if let Some(e_prev) = previous_energy {
            let change = 2.0 * (st.energy - e_prev).abs();
            let scale = st.energy.abs() + e_prev.abs() + ENERGY_RULE_FLOOR;
            while rule_pending.first().is_some_and(|&t| change <= t * scale) {
                let t = rule_pending.remove(0);
                record(Mark::EnergyRule(t), &mut milestones);
            }
        }
        if !(st.energy.is_finite() && r.is_finite()) {
            break Termination::NonFinite;
        }
        if r <= opts.ftol {
            match method.at_convergence(&counted, &mut st) {
                Ok(Verdict::Moved) => {}
                Ok(Verdict::Minimum) => break Termination::Converged,
                Ok(Verdict::Unchecked) => {
                    if opts.check_saddle && curvature(&counted, &st.x).is_saddle() {
                        break Termination::Saddle;
                    }
                    break Termination::Converged;
                }
                Err(t) => break t,
            }
        }
        if counted.collapsed(&st.x) {
            break Termination::Collapsed;
        }
        if iterations >= opts.max_iter {
            break Termination::MaxIter;
        }
        if opts.time_limit.is_some_and(|t| start.elapsed() >= t) {
            break Termination::TimeLimit;
        }
        if let Some(h) = heartbeat {
            if h.last.get().elapsed() >= h.period {
                h.last.set(Instant::now());
                (h.beat)(iterations, r);
            }
        }
        if let (Some(w), Some(b)) = (work, &opts.work) {
            if w >= b.limit {
                break Termination::WorkLimit;
            }
        }
        let e_before = st.energy;
        if let Err(t) = method.step(&counted, &mut st) {
            break t;
        }
        previous_energy = Some(e_before);
        iterations += 1;
        let r = st.residual();
        let improved_e = st.energy < best_e - 1e-15 * best_e.abs();
        if improved_e || r < 0.999 * best_r {
            since_best = 0;
            best_e = best_e.min(st.energy);
            best_r = best_r.min(r);
        } else {
            since_best += 1;
            if since_best >= stall_window {
                break Termination::Stalled;
            }
        }
    };
    Ok(Minimized {
        residual: st.residual(),
        raw_residual: st.raw_residual(),
        energy: st.energy,
        x: st.x,
        iterations,
        counts: counted.counts(),
        seconds: start.elapsed().as_secs_f64(),
        termination,
        milestones,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x) = 1 + x^2 / 2 in one dimension.
    struct Bowl;
    impl Objective for Bowl {
        fn dim(&self) -> usize {
            1
        }
        fn value(&self, x: &[f64]) -> f64 {
            1.0 + 0.5 * x[0] * x[0]
        }
        fn value_grad(&self, x: &[f64], g: &mut [f64]) -> Value {
            g[0] = x[0];
            Value {
                energy: self.value(x),
                force_scale: 1.0,
            }
        }
    }

    /// Scales x by 1/sqrt(2) each step, so that E_k = 1 + 2^-k from x_0 = sqrt(2).
    struct Shrink;
    impl<O: Objective + ?Sized> Method<O> for Shrink {
        fn step(&mut self, obj: &Counted<'_, O>, st: &mut State) -> Result<(), Termination> {
            let mut x = vec![st.x[0] / 2f64.sqrt()];
            let mut g = vec![0.0];
            let v = obj.value_grad(&x, &mut g);
            st.take(&mut x, &mut g, v);
            Ok(())
        }
    }

    fn shrink(opts: &Options) -> Minimized {
        let opts = Options {
            ftol: 1e-30,
            max_iter: 60,
            check_saddle: false,
            ..opts.clone()
        };
        minimize(&mut Shrink, &Bowl, vec![2f64.sqrt()], &opts).unwrap()
    }

    #[test]
    fn a_work_budget_stops_the_run_and_records_the_first_iterate_past_each_mark() {
        use crate::minimize::work::{WorkBudget, WorkCosts};
        let costs = WorkCosts {
            energy: 0.0,
            hessian: 0.0,
            factorization: 0.0,
            solve: 0.0,
            product: 0.0,
        };
        // One gradient evaluation per step plus the start: work = iterations + 1.
        let budget = WorkBudget {
            costs,
            limit: 10.5,
            marks: vec![5.0, 2.5],
        };
        let m = shrink(&Options {
            work: Some(budget),
            ..Options::default()
        });
        assert_eq!(m.termination, Termination::WorkLimit);
        assert_eq!(m.counts.gradient_evals, 11);
        assert_eq!(m.iterations, 10);
        let marks: Vec<(Mark, u64)> = m
            .milestones
            .iter()
            .map(|ms| (ms.mark, ms.counts.gradient_evals))
            .collect();
        assert_eq!(marks, vec![(Mark::Work(2.5), 3), (Mark::Work(5.0), 5)]);
        // The energies recorded are those of the iterates: E = 1 + 2^-k after k steps.
        let e = |ms: &Milestone| 1.0 + 0.5 * ms.x[0] * ms.x[0];
        assert!((e(&m.milestones[0]) - 1.25).abs() < 1e-15);
    }

    #[test]
    fn the_energy_rule_fires_at_the_first_step_numerical_recipes_would_stop_at() {
        let tols = [1e-2, 1e-4, 1e-6];
        let m = shrink(&Options {
            energy_rule: tols.to_vec(),
            ..Options::default()
        });
        for t in tols {
            // frprmn's test on E_k = 1 + 2^-k, evaluated independently.
            let energy = |k: i32| 1.0 + 2f64.powi(-k);
            let expected = (1..60)
                .find(|&k| {
                    let (a, b) = (energy(k), energy(k - 1));
                    2.0 * (a - b).abs() <= t * (a.abs() + b.abs() + 1e-10)
                })
                .unwrap();
            let ms = m
                .milestones
                .iter()
                .find(|ms| ms.mark == Mark::EnergyRule(t))
                .unwrap();
            // The start is one evaluation, each step one more.
            assert_eq!(ms.counts.gradient_evals, expected as u64 + 1, "ftol {t}");
        }
        // The rule only records: the run goes on to its own end.
        assert_eq!(m.termination, Termination::MaxIter);
    }

    #[test]
    fn a_heartbeat_hears_each_due_iteration_and_changes_nothing() {
        let opts = Options {
            ftol: 1e-30,
            max_iter: 60,
            check_saddle: false,
            ..Options::default()
        };
        let heard = std::cell::RefCell::new(Vec::new());
        let beat = |it: u64, r: f64| heard.borrow_mut().push((it, r));
        // Due at every iteration: it hears each one, in order, with its residual.
        let since = std::cell::Cell::new(Instant::now());
        let every = Heartbeat {
            period: Duration::ZERO,
            beat: &beat,
            last: &since,
        };
        let with =
            minimize_with(&mut Shrink, &Bowl, vec![2f64.sqrt()], &opts, Some(&every)).unwrap();
        let without = shrink(&opts);
        assert_eq!(with.x, without.x);
        assert_eq!(with.iterations, without.iterations);
        let heard = heard.into_inner();
        assert_eq!(heard.len() as u64, with.iterations);
        assert!(heard.iter().enumerate().all(|(k, &(it, _))| it == k as u64));
        // The residual of x_k = sqrt(2) 2^(-k/2) is |x_k| (force scale 1).
        for &(it, r) in &heard {
            let x = 2f64.sqrt() * 2f64.powf(-(it as f64) / 2.0);
            assert!(
                (r - x).abs() <= 1e-12 * x,
                "iteration {it}: {r} against {x}"
            );
        }
        // Never due within the run: silent.
        let quiet = std::cell::Cell::new(0);
        let count = |_: u64, _: f64| quiet.set(quiet.get() + 1);
        let hour = Heartbeat {
            period: Duration::from_secs(3600),
            beat: &count,
            last: &since,
        };
        minimize_with(&mut Shrink, &Bowl, vec![2f64.sqrt()], &opts, Some(&hour)).unwrap();
        assert_eq!(quiet.get(), 0);
        // The clock is the shared last beat, not the minimization's start: a step whose
        // halvings each restart the minimizer still beats once a period. Two periods since
        // the last beat (of 1 s; the run takes microseconds): it beats at once, and once only.
        let two_periods_ago = Instant::now()
            .checked_sub(Duration::from_secs(2))
            .expect("a clock two seconds old");
        let stale = std::cell::Cell::new(two_periods_ago);
        let due = Heartbeat {
            period: Duration::from_secs(1),
            beat: &count,
            last: &stale,
        };
        minimize_with(&mut Shrink, &Bowl, vec![2f64.sqrt()], &opts, Some(&due)).unwrap();
        assert_eq!(quiet.get(), 1);
    }
}
