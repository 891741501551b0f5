//! `mikado status`: each artifact's state, and what each scene costs (estimated cold, and
//! measured on what is cached). Every artifact is looked up (and its hashes verified) once.

use super::audit::AuditManifest;
use super::config::Profile;
use super::cost::CostModel;
use super::plan::{Plan, SceneCost, StageId, Task};
use super::store::{Lookup, Store};
use std::collections::BTreeMap;

/// The state of every artifact of a plan in a cache.
pub struct Status {
    pub lookups: Vec<Lookup>,
    /// The minimization seconds of each strain of every cached shear run (by task): what
    /// the run cost, across resumes and continuations.
    steps: BTreeMap<usize, Vec<f64>>,
    /// Cached artifacts whose record could not be read for their seconds.
    pub unreadable: usize,
}

/// One scene's cost: the estimate, and the measured core-seconds of what is cached for it.
pub struct SceneSeconds {
    pub cost: SceneCost,
    /// Its benchmark and stability-map tasks (Figs. 6 and 8), priced by their work budgets.
    pub budgeted: usize,
    /// The cost model's core-seconds of its runs, cold, each as far as this scene needs it,
    /// plus the price of its budgeted tasks (`Plan::budget_seconds`).
    pub estimated: f64,
    /// Of its cached runs and budgeted tasks: the estimated (or priced) and the measured
    /// core-seconds (their ratio is the model's error on them).
    pub cached_estimated: f64,
    pub cached_measured: f64,
    /// Its runs' minimization seconds up to its own strains (a run may go further for
    /// another scene), and the build seconds of its other artifacts; an artifact two scenes
    /// share counts for each.
    pub seconds: f64,
}

impl Status {
    pub fn of(plan: &Plan, store: &Store) -> Status {
        let mut steps = BTreeMap::new();
        let mut unreadable = 0;
        let lookups: Vec<Lookup> = plan
            .tasks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let l = store.lookup(t.stage.name(), &t.key);
                if let (StageId::Shear, Lookup::Cached(m)) = (t.stage, &l) {
                    let csv = store.dir(t.stage.name(), &m.key).join("run.csv");
                    match crate::shear::run_files::read_run(&csv) {
                        Ok((_, rows)) => {
                            steps.insert(i, rows.iter().map(|r| r.seconds).collect());
                        }
                        Err(_) => unreadable += 1,
                    }
                }
                l
            })
            .collect();
        Status {
            lookups,
            steps,
            unreadable,
        }
    }

    /// The cold cost of artifact `i` if it is cached: a shear run's minimization seconds, any
    /// other artifact's build.
    fn seconds(&self, i: usize) -> Option<f64> {
        match &self.lookups[i] {
            Lookup::Cached(m) => Some(match self.steps.get(&i) {
                Some(s) => s.iter().fold(0.0, |a, b| a + b),
                None => m.seconds,
            }),
            _ => None,
        }
    }

    /// The measured core-seconds of everything cached, each artifact once.
    pub fn total_seconds(&self) -> f64 {
        (0..self.lookups.len())
            .filter_map(|i| self.seconds(i))
            .fold(0.0, |a, b| a + b)
    }

    /// Each selected scene's estimated and measured cost.
    pub fn scenes(&self, plan: &Plan, p: &Profile, model: &CostModel) -> Vec<SceneSeconds> {
        plan.scene_costs(p)
            .into_iter()
            .map(|cost| {
                let est = |&(i, points): &(usize, usize)| plan.run_seconds(model, i, points);
                let estimated = cost.runs.iter().filter_map(est).fold(0.0, |a, b| a + b);
                let (mut cached_estimated, mut cached_measured) = (0.0, 0.0);
                for r in &cost.runs {
                    if let (Some(steps), Some(e)) = (self.steps.get(&r.0), est(r)) {
                        cached_estimated += e;
                        cached_measured += steps.iter().take(r.1).fold(0.0, |a, b| a + b);
                    }
                }
                let runs: f64 = cost
                    .runs
                    .iter()
                    .filter_map(|&(i, points)| {
                        Some(
                            self.steps
                                .get(&i)?
                                .iter()
                                .take(points)
                                .fold(0.0, |a, b| a + b),
                        )
                    })
                    .fold(0.0, |a, b| a + b);
                let others: f64 = plan
                    .tasks
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| t.stage != StageId::Shear && t.figures.contains(&cost.scene))
                    .filter_map(|(i, _)| self.seconds(i))
                    .fold(0.0, |a, b| a + b);
                // Figs. 6 and 8: their benchmarks' price beside their runs' estimate, and,
                // once built, their measured seconds beside it.
                let budgeted: Vec<usize> = plan
                    .budgeted()
                    .into_iter()
                    .filter(|&i| plan.tasks[i].figures.contains(&cost.scene))
                    .collect();
                let (priced, e, m) = self.priced(plan, model, &budgeted);
                cached_estimated += e;
                cached_measured += m;
                SceneSeconds {
                    seconds: runs + others,
                    budgeted: budgeted.len(),
                    estimated: estimated + priced,
                    cached_estimated,
                    cached_measured,
                    cost,
                }
            })
            .collect()
    }

    /// The benchmark tasks `budgeted` (Figs. 6 and 8) at their price by their work budgets,
    /// and of those cached, the price and the measured build seconds.
    fn priced(&self, plan: &Plan, model: &CostModel, budgeted: &[usize]) -> (f64, f64, f64) {
        let (mut priced, mut cached_price, mut measured) = (0.0, 0.0, 0.0);
        for &i in budgeted {
            let price = plan.budget_seconds(model, i).unwrap_or(0.0);
            priced += price;
            if let Some(m) = self.seconds(i) {
                cached_price += price;
                measured += m;
            }
        }
        (priced, cached_price, measured)
    }

    /// The cost table of `mikado status`: per scene its runs and its benchmark tasks, the
    /// cost model's estimate cold (core-hours; the benchmarks at their price), and for what
    /// is cached the measured core-seconds with the estimate's ratio to them; then the
    /// total, and the wall time at `jobs` if every job is busy to the end.
    pub fn cost_table(
        &self,
        plan: &Plan,
        p: &Profile,
        model: &CostModel,
        jobs: usize,
    ) -> Vec<String> {
        let mut out = vec![row(
            "scene",
            "runs",
            "bench",
            "cold (core-h)",
            "cached (core-s)",
            "est/meas",
        )];
        for s in self.scenes(plan, p, model) {
            out.push(row(
                &s.cost.scene,
                &s.cost.runs.len().to_string(),
                &s.budgeted.to_string(),
                &format!("{:.2}", s.estimated / 3600.0),
                &format!("{:.0}", s.seconds),
                &ratio(s.cached_estimated, s.cached_measured),
            ));
        }
        let shear: Vec<usize> = plan.stage_tasks(StageId::Shear);
        let total = plan.estimated_seconds(model);
        let (mut ce, mut cm) = (0.0, 0.0);
        let mut longest: f64 = 0.0;
        for &i in &shear {
            let e = plan.run_seconds(model, i, usize::MAX).unwrap_or(0.0);
            longest = longest.max(e);
            if let Some(steps) = self.steps.get(&i) {
                ce += e;
                cm += steps.iter().fold(0.0, |a, b| a + b);
            }
        }
        let budgeted = plan.budgeted();
        let price = |i: &usize| plan.budget_seconds(model, *i).unwrap_or(0.0);
        let (priced, e, m) = self.priced(plan, model, &budgeted);
        (ce, cm) = (ce + e, cm + m);
        out.push(row(
            "all",
            &shear.len().to_string(),
            &budgeted.len().to_string(),
            &format!("{:.2}", (total + priced) / 3600.0),
            &format!("{:.0}", self.total_seconds()),
            &ratio(ce, cm),
        ));
        let wall = (total / jobs.max(1) as f64).max(longest);
        let todo: Vec<f64> = shear
            .iter()
            .filter(|i| !self.steps.contains_key(i))
            .filter_map(|&i| plan.run_seconds(model, i, usize::MAX))
            .collect();
        let missing = todo.iter().fold(0.0, |a, b| a + b);
        let left = (missing / jobs.max(1) as f64).max(todo.iter().fold(0.0, |a: f64, &b| a.max(b)));
        out.push(format!(
            "estimated cost of the shear runs: {:.1} core-hours cold, {:.1} core-hours still to compute; wall time with -j {jobs} if every job is busy to the end: {} cold, {} for what is missing",
            total / 3600.0,
            missing / 3600.0,
            hours(wall),
            hours(left),
        ));
        if !budgeted.is_empty() {
            let shear = [total, missing, longest, left];
            out.push(self.budget_line(&budgeted, &price, shear, jobs));
        }
        out.push(format!("cost model: {}", model.fitted));
        out
    }

    /// The line of the benchmark tasks `budgeted` at their `price`: what they cost cold
    /// and still to compute, and the wall time at `jobs` with the shear runs'
    /// `[total, missing, longest, longest missing]` seconds.
    fn budget_line(
        &self,
        budgeted: &[usize],
        price: &dyn Fn(&usize) -> f64,
        [total, missing, longest, left]: [f64; 4],
        jobs: usize,
    ) -> String {
        let cold: Vec<f64> = budgeted.iter().map(price).collect();
        let todo: Vec<f64> = budgeted
            .iter()
            .filter(|&&i| !matches!(self.lookups[i], Lookup::Cached(_)))
            .map(price)
            .collect();
        let sum = |v: &[f64]| v.iter().fold(0.0, |a, b| a + b);
        let max = |v: &[f64]| v.iter().fold(0.0, |a: f64, &b| a.max(b));
        let j = jobs.max(1) as f64;
        format!(
            "the benchmarks and stability maps of Figs. 6 and 8 ({} tasks, one per kappa, beside the shear runs; {} to compute), priced by their work budgets (every budgeted minimization at its whole budget, the Newton references by the cost model): {:.1} core-hours cold, {:.1} still to compute; with them, wall time with -j {jobs} if every job is busy to the end: {} cold, {} for what is missing",
            budgeted.len(),
            todo.len(),
            sum(&cold) / 3600.0,
            sum(&todo) / 3600.0,
            hours(((total + sum(&cold)) / j).max(longest).max(max(&cold))),
            hours(((missing + sum(&todo)) / j).max(left).max(max(&todo))),
        )
    }

    /// Artifact `i`'s line and its state in one word (`cached`, `corrupt`, `stale` or
    /// `missing`) for the summary.
    pub fn line(
        &self,
        i: usize,
        t: &Task,
        locked: Option<&AuditManifest>,
    ) -> (String, &'static str) {
        let (state, word) = match &self.lookups[i] {
            Lookup::Cached(_) => ("cached".to_string(), "cached"),
            Lookup::Corrupt(why) => (format!("corrupt ({why})"), "corrupt"),
            Lookup::Missing => {
                let stale = locked.is_some_and(|l| {
                    l.artifacts
                        .iter()
                        .any(|a| a.stage == t.stage.name() && a.label == t.label && a.key != t.key)
                });
                if stale {
                    (
                        "stale (published at another key: its parameters or its stage's version changed since)".into(),
                        "stale",
                    )
                } else {
                    ("missing".into(), "missing")
                }
            }
        };
        let line = format!(
            "{:<9} {:<12} {:<70} {}",
            t.stage.name(),
            &t.key[..12],
            t.label,
            state
        );
        (line, word)
    }
}

/// One line of the cost table, its columns aligned.
fn row(scene: &str, runs: &str, bench: &str, cold: &str, cached: &str, ratio: &str) -> String {
    format!("{scene:<22} {runs:>6} {bench:>6} {cold:>14} {cached:>16} {ratio:>10}")
}

/// The estimate over the measured, "-" where nothing is measured.
fn ratio(estimated: f64, measured: f64) -> String {
    if measured > 0.0 {
        format!("{:.2}", estimated / measured)
    } else {
        "-".to_string()
    }
}

/// "3 h 12 min", "4 min", "12 s".
pub fn hours(seconds: f64) -> String {
    if seconds >= 3600.0 {
        let m = (seconds / 60.0).round() as u64;
        format!("{} h {:02} min", m / 60, m % 60)
    } else if seconds >= 60.0 {
        format!("{} min", (seconds / 60.0).round() as u64)
    } else {
        format!("{} s", seconds.round() as u64)
    }
}
