//! The runner: a plan executed against the cache, wave by wave (`StageId::WAVES`: the stages
//! whose artifacts read only earlier waves', the benchmarks beside the shear runs). Each
//! wave's artifacts are looked up (`store`); those not cached are built longest first by
//! one work queue (`queue.rs`, with its heartbeat), each by its stage's own build under its
//! lock (`build.rs`), and reported as they finish (`progress.rs`); how each fared is its
//! `Fate` (`fate.rs`).

mod build;
mod fate;
mod progress;
mod queue;

pub use fate::{Fate, Outcome};
pub use queue::HEARTBEAT_SECONDS;

use super::plan::{Plan, StageId, Work};
use super::store::{Lookup, Manifest, Store};
use std::path::PathBuf;
use std::time::Instant;

/// Execute `plan` against `store` with `jobs` threads; `log` hears about every artifact.
pub fn execute(plan: &Plan, store: &Store, jobs: usize, log: &(dyn Fn(&str) + Sync)) -> Outcome {
    let t0 = Instant::now();
    let n = plan.tasks.len();
    let mut run = Run {
        plan,
        store,
        log,
        fates: vec![None; n],
        manifests: vec![None; n],
        replaced: vec![false; n],
    };
    for wave in StageId::WAVES {
        let mut todo = Vec::new();
        for &stage in wave {
            let ids = plan.stage_tasks(stage);
            let missing = run.look_up(stage, &ids);
            if !ids.is_empty() {
                log(&format!(
                    "{}: {} artifacts, {} cached, {} to compute",
                    stage.name(),
                    ids.len(),
                    ids.len() - missing.len(),
                    missing.len()
                ));
            }
            todo.extend(missing);
        }
        // Longest first (the largest networks, the most steps), which shortens the wave on
        // several jobs.
        todo.sort_by(|&a, &b| plan.tasks[b].cost.total_cmp(&plan.tasks[a].cost));
        run.build(&wave_name(plan, &todo), &todo, jobs);
    }
    Outcome {
        fates: run
            .fates
            .into_iter()
            .map(|f| f.expect("every task visited"))
            .collect(),
        manifests: run.manifests,
        seconds: t0.elapsed().as_secs_f64(),
        jobs,
    }
}

/// The name of a wave's work in the progress lines: the stages of its tasks `todo`, joined
/// by `+` where it has more than one (`shear+bench`).
fn wave_name(plan: &Plan, todo: &[usize]) -> String {
    let mut names: Vec<&str> = Vec::new();
    for &i in todo {
        let n = plan.tasks[i].stage.name();
        if !names.contains(&n) {
            names.push(n);
        }
    }
    names.join("+")
}

/// A plan being executed: how each task fared so far, and the manifest of each built or
/// cached artifact.
struct Run<'a> {
    plan: &'a Plan,
    store: &'a Store,
    log: &'a (dyn Fn(&str) + Sync),
    fates: Vec<Option<Fate>>,
    manifests: Vec<Option<Manifest>>,
    /// Whose cached copy was corrupt, and is recomputed.
    replaced: Vec<bool>,
}

impl Run<'_> {
    /// Each of a stage's tasks `ids` skipped (an input failed), found cached, or to build
    /// (missing, or its cached copy corrupt): those to build.
    fn look_up(&mut self, stage: StageId, ids: &[usize]) -> Vec<usize> {
        let mut todo = Vec::new();
        for &i in ids {
            let t = &self.plan.tasks[i];
            if t.inputs.iter().any(|&j| self.manifests[j].is_none()) {
                self.fates[i] = Some(Fate::Skipped);
                (self.log)(&format!(
                    "{} {}: skipped (an input failed)",
                    stage.name(),
                    t.label
                ));
                continue;
            }
            match self.store.lookup(stage.name(), &t.key) {
                Lookup::Cached(m) => {
                    // Indexed again (idempotent): a builder that died between its commit
                    // and the index leaves a run that a longer window could not find.
                    if let Work::Shear(spec) = &t.work {
                        let n = spec.params.schedule().len();
                        let _ = self
                            .store
                            .record_lineage(stage.name(), &spec.lineage, n, &t.key);
                    }
                    self.fates[i] = Some(Fate::Cached);
                    self.manifests[i] = Some(m);
                }
                Lookup::Missing => todo.push(i),
                Lookup::Corrupt(why) => {
                    (self.log)(&format!(
                        "{} {}: cached copy is corrupt ({why}); recomputing",
                        stage.name(),
                        t.label
                    ));
                    self.replaced[i] = true;
                    todo.push(i);
                }
            }
        }
        todo
    }

    /// Build the tasks `todo` of a stage (in that order) on `jobs` threads, each with its
    /// inputs' directories and manifests, and record how each fared.
    fn build(&mut self, wave: &str, todo: &[usize], jobs: usize) {
        let (plan, store, log) = (self.plan, self.store, self.log);
        let prepared: Vec<(usize, Vec<(PathBuf, Manifest)>)> = todo
            .iter()
            .map(|&i| {
                let inputs = plan.tasks[i]
                    .inputs
                    .iter()
                    .map(|&j| {
                        let m = self.manifests[j].clone().expect("inputs built");
                        (store.dir(plan.tasks[j].stage.name(), &m.key), m)
                    })
                    .collect();
                (i, inputs)
            })
            .collect();
        let costs: Vec<f64> = todo.iter().map(|&i| plan.tasks[i].cost).collect();
        let workers = jobs.max(1).min(todo.len().max(1));
        let progress = progress::Progress::new(wave, &costs, workers);
        let results = queue::run_all(
            &prepared,
            jobs,
            wave,
            |(i, _)| plan.tasks[*i].label.clone(),
            |(i, inputs)| build::build_task(&plan.tasks[*i], inputs, store, log),
            |(i, _), r, secs| {
                let t = &plan.tasks[*i];
                log(&progress.finished(&t.label, t.cost, secs, r))
            },
            log,
        );
        for (k, r, secs) in results {
            let i = prepared[k].0;
            match r {
                Ok((m, here)) => {
                    self.fates[i] = Some(if here {
                        Fate::Computed {
                            seconds: secs,
                            replaced: self.replaced[i],
                        }
                    } else {
                        Fate::BuiltByAnother
                    });
                    self.manifests[i] = Some(m);
                }
                Err(e) => self.fates[i] = Some(Fate::Failed(std::sync::Arc::new(e))),
            }
        }
    }
}
