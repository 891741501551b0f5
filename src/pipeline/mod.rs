//! The pipeline: `pipeline.toml` -> a plan of content-keyed artifacts -> the cache -> the
//! figures and their audit manifest.
//!
//! The runner is a short loop over the fixed stage order (generate, shear, observe,
//! collapse, bench, plot, verify). Within a stage the artifacts that are not cached are built
//! in parallel (`jobs` threads, one artifact each: the sums inside a run stay sequential, so
//! results are the same for every `jobs`). A failed artifact is reported and everything that
//! depends on it is skipped; unconverged strain steps are not failures but flagged rows.

pub mod audit;
pub mod bundle;
pub mod config;
pub mod cost;
mod error;
pub mod gallery;
pub mod plan;
mod publish;
pub mod status;
pub mod store;

use crate::bench::{build_bench, build_stability};
use crate::collapse::build::{build_observe, build_point};
use crate::hash::write_atomic;
use crate::network;
use crate::scene::Input;
use crate::shear::run_files::{build_run, continue_from};
pub use error::{PathError, TaskError};
use plan::{Plan, Stage, Task, Work};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use store::{Lookup, Manifest, Store};

pub use publish::{
    check_publish, interrupted_publish, publish, repair_publish, PublishError, PUBLISH_LOCK,
};

/// How an artifact fared in one pipeline run.
#[derive(Clone, Debug)]
pub enum Fate {
    Cached,
    /// Built now (after a corrupt copy was found, when `replaced`).
    Computed {
        seconds: f64,
        replaced: bool,
    },
    /// Its build failed (the stage's error; shared, as a fate is cloned).
    Failed(std::sync::Arc<TaskError>),
    /// Not attempted: an input failed.
    Skipped,
    /// Built by another process on the same cache while this one waited for it.
    BuiltByAnother,
}

impl PartialEq for Fate {
    /// Two failures are equal when their errors read the same.
    fn eq(&self, other: &Fate) -> bool {
        use Fate::*;
        match (self, other) {
            (Cached, Cached) | (Skipped, Skipped) | (BuiltByAnother, BuiltByAnother) => true,
            (
                Computed {
                    seconds: a,
                    replaced: x,
                },
                Computed {
                    seconds: b,
                    replaced: y,
                },
            ) => a == b && x == y,
            (Failed(a), Failed(b)) => a.to_string() == b.to_string(),
            _ => false,
        }
    }
}

/// The result of executing a plan.
pub struct Outcome {
    pub fates: Vec<Fate>,
    pub manifests: Vec<Option<Manifest>>,
    /// Wall time.
    pub seconds: f64,
    /// The jobs it ran with.
    pub jobs: usize,
}

impl Outcome {
    pub fn count(&self, f: impl Fn(&Fate) -> bool) -> usize {
        self.fates.iter().filter(|x| f(x)).count()
    }
    pub fn failed(&self) -> usize {
        self.count(|f| matches!(f, Fate::Failed(_) | Fate::Skipped))
    }
    /// The core-seconds of what was computed, over the wall time times the jobs: how busy
    /// the jobs were (None when nothing was computed).
    pub fn efficiency(&self) -> Option<(f64, f64)> {
        let core: f64 = self
            .fates
            .iter()
            .filter_map(|f| match f {
                Fate::Computed { seconds, .. } => Some(*seconds),
                _ => None,
            })
            .fold(0.0, |a, b| a + b);
        (core > 0.0 && self.seconds > 0.0)
            .then(|| (core, core / (self.seconds * self.jobs.max(1) as f64)))
    }
    pub fn summary(&self) -> String {
        format!(
            "{} computed, {} cached{}, {} failed, {} skipped; {:.1} s{}",
            self.count(|f| matches!(f, Fate::Computed { .. })),
            self.count(|f| *f == Fate::Cached),
            match self.count(|f| *f == Fate::BuiltByAnother) {
                0 => String::new(),
                n => format!(", {n} built meanwhile by another process on this cache"),
            },
            self.count(|f| matches!(f, Fate::Failed(_))),
            self.count(|f| *f == Fate::Skipped),
            self.seconds,
            match self.efficiency() {
                Some((core, e)) => format!(
                    " of wall time, {core:.1} core-seconds built: parallel efficiency {:.0} % with -j {}",
                    100.0 * e,
                    self.jobs
                ),
                None => String::new(),
            }
        )
    }
}

/// Execute `plan` against `store` with `jobs` threads; `log` hears about every artifact.
/// How often a stage names what it is still building (a line in the log).
pub const HEARTBEAT_SECONDS: u64 = 60;

pub fn execute(plan: &Plan, store: &Store, jobs: usize, log: &(dyn Fn(&str) + Sync)) -> Outcome {
    let t0 = Instant::now();
    let n = plan.tasks.len();
    let mut fates: Vec<Option<Fate>> = vec![None; n];
    let mut manifests: Vec<Option<Manifest>> = vec![None; n];
    for stage in Stage::ALL {
        let ids = plan.stage_tasks(stage);
        let mut todo = Vec::new();
        let mut replaced = vec![false; n];
        for &i in &ids {
            let t = &plan.tasks[i];
            if t.inputs.iter().any(|&j| manifests[j].is_none()) {
                fates[i] = Some(Fate::Skipped);
                log(&format!(
                    "{} {}: skipped (an input failed)",
                    stage.name(),
                    t.label
                ));
                continue;
            }
            match store.lookup(stage.name(), &t.key) {
                Lookup::Cached(m) => {
                    // Indexed again (idempotent): a builder that died between its commit
                    // and the index leaves a run that a longer window could not find.
                    if let Work::Shear(spec) = &t.work {
                        let n = spec.params.schedule().len();
                        let _ = store.record_lineage(stage.name(), &spec.lineage, n, &t.key);
                    }
                    fates[i] = Some(Fate::Cached);
                    manifests[i] = Some(m);
                }
                Lookup::Missing => todo.push(i),
                Lookup::Corrupt(why) => {
                    log(&format!(
                        "{} {}: cached copy is corrupt ({why}); recomputing",
                        stage.name(),
                        t.label
                    ));
                    replaced[i] = true;
                    todo.push(i);
                }
            }
        }
        // Longest first (the largest networks, the most steps), which shortens the stage on
        // several jobs.
        todo.sort_by(|&a, &b| plan.tasks[b].cost.total_cmp(&plan.tasks[a].cost));
        let cached = ids.len() - todo.len();
        if !ids.is_empty() {
            log(&format!(
                "{}: {} artifacts, {} cached, {} to compute",
                stage.name(),
                ids.len(),
                cached,
                todo.len()
            ));
        }
        let next = AtomicUsize::new(0);
        // Finished artifacts, their summed cost and their summed seconds, for the ETA: the
        // stage's remaining cost at the seconds per cost measured so far, over the jobs.
        let done = Mutex::new((0usize, 0.0f64, 0.0f64));
        let workers = jobs.max(1).min(todo.len().max(1));
        let stage_cost: f64 = todo.iter().map(|&i| plan.tasks[i].cost).sum();
        let results: Mutex<Vec<(usize, Result<(Manifest, bool), TaskError>, f64)>> =
            Mutex::new(Vec::new());
        let inputs_of = |t: &Task| -> Vec<(PathBuf, Manifest)> {
            t.inputs
                .iter()
                .map(|&j| {
                    let m = manifests[j].clone().expect("inputs built");
                    (store.dir(plan.tasks[j].stage.name(), &m.key), m)
                })
                .collect()
        };
        let prepared: Vec<(usize, Vec<(PathBuf, Manifest)>)> = todo
            .iter()
            .map(|&i| (i, inputs_of(&plan.tasks[i])))
            .collect();
        // What each job is building and since when, for the heartbeat; the jobs that ended.
        let running: Mutex<BTreeMap<usize, Instant>> = Mutex::new(BTreeMap::new());
        let ended = (Mutex::new(0usize), std::sync::Condvar::new());
        std::thread::scope(|s| {
            /// Counts a job as ended when it returns or unwinds, so the heartbeat never waits
            /// on a job that is gone.
            struct Ended<'a>(&'a (Mutex<usize>, std::sync::Condvar));
            impl Drop for Ended<'_> {
                fn drop(&mut self) {
                    *self.0 .0.lock().unwrap_or_else(|e| e.into_inner()) += 1;
                    self.0 .1.notify_all();
                }
            }
            for _ in 0..workers {
                s.spawn(|| {
                    let _ended = Ended(&ended);
                    loop {
                        let k = next.fetch_add(1, Ordering::SeqCst);
                        let Some((i, inputs)) = prepared.get(k) else {
                            break;
                        };
                        let t = &plan.tasks[*i];
                        let started = Instant::now();
                        running
                            .lock()
                            .expect("no panics while held")
                            .insert(*i, started);
                        let r = build_task(t, inputs, store, log);
                        running.lock().expect("no panics while held").remove(i);
                        let secs = started.elapsed().as_secs_f64();
                        let (finished, done_cost, done_secs) = {
                            let mut d = done.lock().expect("no panics while held");
                            d.0 += 1;
                            d.1 += t.cost;
                            d.2 += secs;
                            *d
                        };
                        let left = prepared.len() - finished;
                        let eta = (stage_cost - done_cost).max(0.0) * done_secs
                            / done_cost.max(f64::MIN_POSITIVE)
                            / workers as f64;
                        match &r {
                            Ok((m, built)) => log(&format!(
                                "[{} {finished}/{}] {}: {}{} in {secs:.1} s{}",
                                stage.name(),
                                prepared.len(),
                                t.label,
                                if *built {
                                    ""
                                } else {
                                    "built meanwhile by another process (waited for it); "
                                },
                                m.summary,
                                if left > 0 {
                                    format!(" (stage ETA {eta:.0} s)")
                                } else {
                                    String::new()
                                }
                            )),
                            Err(e) => log(&format!(
                                "[{} {finished}/{}] {}: FAILED: {e}",
                                stage.name(),
                                prepared.len(),
                                t.label
                            )),
                        }
                        results
                            .lock()
                            .expect("no panics while held")
                            .push((*i, r, secs));
                    }
                });
            }
            // Spawned after the jobs, so that it never waits on a job that could not be
            // spawned.
            // A line every HEARTBEAT_SECONDS naming what is still being built, so that a log
            // shows that a long artifact (a benchmark, a dense network's run) is worked on.
            s.spawn(|| {
                let period = std::time::Duration::from_secs(HEARTBEAT_SECONDS);
                let mut count = ended.0.lock().expect("no panics while held");
                while *count < workers {
                    let (c, wait) = ended
                        .1
                        .wait_timeout(count, period)
                        .expect("no panics while held");
                    count = c;
                    if !wait.timed_out() {
                        continue;
                    }
                    let now: Vec<String> = running
                        .lock()
                        .expect("no panics while held")
                        .iter()
                        .map(|(&i, t0)| {
                            let secs = t0.elapsed().as_secs();
                            let label = &plan.tasks[i].label;
                            format!("{label} (for {} min {} s)", secs / 60, secs % 60)
                        })
                        .collect();
                    if !now.is_empty() {
                        log(&format!(
                            "[{}] still building: {}",
                            stage.name(),
                            now.join("; ")
                        ));
                    }
                }
            });
        });
        for (i, r, secs) in results.into_inner().expect("threads joined") {
            match r {
                Ok((m, here)) => {
                    fates[i] = Some(if here {
                        Fate::Computed {
                            seconds: secs,
                            replaced: replaced[i],
                        }
                    } else {
                        Fate::BuiltByAnother
                    });
                    manifests[i] = Some(m);
                }
                Err(e) => fates[i] = Some(Fate::Failed(std::sync::Arc::new(e))),
            }
        }
    }
    Outcome {
        fates: fates
            .into_iter()
            .map(|f| f.expect("every task visited"))
            .collect(),
        manifests,
        seconds: t0.elapsed().as_secs_f64(),
        jobs,
    }
}

/// Build one artifact into its partial directory and commit it; `false` beside its manifest
/// when another process built it while this one waited for its lock.
fn build_task(
    t: &Task,
    inputs: &[(PathBuf, Manifest)],
    store: &Store,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(Manifest, bool), TaskError> {
    let stage = t.stage.name();
    // One builder per artifact across processes: a second run on the same cache waits here,
    // then finds the artifact built (or resumes what a killed builder left).
    let lock_path = format!("{}/{stage}/.{}.lock", store.root.display(), t.key);
    let _lock = store
        .lock(stage, &t.key)
        .map_err(PathError::at(&lock_path))?;
    if let Lookup::Cached(m) = store.lookup(stage, &t.key) {
        return Ok((m, false));
    }
    let partial = store.partial_dir(stage, &t.key);
    // Only a shear run resumes from a partial directory; anything else starts clean.
    if !matches!(t.work, Work::Shear(_)) && partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(PathError::at(partial.display()))?;
    }
    std::fs::create_dir_all(&partial).map_err(PathError::at(partial.display()))?;
    let t0 = Instant::now();
    let summary = match &t.work {
        Work::Generate(p) => network::io::build(p, &partial)?,
        Work::Shear(spec) => {
            let label = t.label.clone();
            let points = spec.params.schedule().len();
            let csv = partial.join("run.csv");
            if !partial.join("run.toml").exists() {
                // A cached shorter window of the same run is its beginning: continue it. Its
                // files are read without its lock: a copy being replaced at that moment
                // fails a check of continue_from or of the resume, and the run starts afresh.
                if let Some((n, dir)) = store.longest_before(stage, &spec.lineage, points) {
                    match continue_from(&dir.join("run.csv"), &csv, &spec.params) {
                        Ok(()) => log(&format!(
                            "shear {label}: continuing the cached run of its first {n} strains"
                        )),
                        // Never trusted half-way: start from the first strain instead.
                        Err(e) => {
                            log(&format!(
                                "shear {label}: cannot continue the cached run ({e}); starting again"
                            ));
                            std::fs::remove_dir_all(&partial)
                                .map_err(PathError::at(partial.display()))?;
                            std::fs::create_dir_all(&partial)
                                .map_err(PathError::at(partial.display()))?;
                        }
                    }
                }
            }
            let said = |m: &str| log(&format!("shear {label}: {m}"));
            build_run(
                &inputs[0].0,
                &spec.params,
                &spec.save_states,
                &partial,
                &said,
            )?
        }
        Work::Observe { points, seed, .. } => {
            let runs: Vec<&Path> = inputs[1..].iter().map(|(d, _)| d.as_path()).collect();
            build_observe(&runs, *points, *seed, &partial)?
        }
        Work::Collapse(spec) => {
            let dirs: Vec<&Path> = inputs.iter().map(|(d, _)| d.as_path()).collect();
            build_point(spec, &dirs, &partial)?
        }
        Work::Bench(spec) => build_bench(spec, &inputs[0].0, &partial)?,
        Work::Stability(spec) => build_stability(spec, &inputs[0].0, &partial)?,
        Work::Scene(spec) => scene_task(spec, inputs, &partial)?,
    };
    let manifest = Manifest {
        stage: stage.to_string(),
        version: t.stage.version(),
        key: t.key.clone(),
        label: t.label.clone(),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        params: t.params.clone(),
        inputs: inputs.iter().map(|(_, m)| m.key.clone()).collect(),
        outputs: Default::default(),
        seconds: t0.elapsed().as_secs_f64(),
        summary,
    };
    let m = store
        .commit(&partial, manifest)
        .map_err(PathError::at(partial.display()))?;
    if let Work::Shear(spec) = &t.work {
        let points = spec.params.schedule().len();
        store
            .record_lineage(stage, &spec.lineage, points, &m.key)
            .map_err(PathError::at(format!("{stage}/.lineage/{}", spec.lineage)))?;
    }
    Ok((m, true))
}

/// Draw a figure or judge the claims (`plot` and `verify` stages): the scene's files.
fn scene_task(
    spec: &plan::SceneSpec,
    inputs: &[(PathBuf, Manifest)],
    partial: &Path,
) -> Result<String, TaskError> {
    let given: Vec<Input> = spec
        .inputs
        .iter()
        .zip(inputs)
        .map(|(i, (dir, m))| Input {
            need: &i.need,
            dir,
            key: &m.key,
            label: &m.label,
        })
        .collect();
    let r = spec.scene.render(&given, partial)?;
    for (name, text) in &r.files {
        let p = partial.join(name);
        write_atomic(&p, text.as_bytes()).map_err(PathError::at(p.display()))?;
    }
    // Every figure as PDF beside its SVG (published and audited with it), those the scene
    // drew into the directory itself included, in name order.
    let mut svgs: Vec<PathBuf> = std::fs::read_dir(partial)
        .map_err(PathError::at(partial.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    svgs.sort();
    for svg in svgs {
        let text = std::fs::read_to_string(&svg).map_err(PathError::at(svg.display()))?;
        let pdf = crate::plot::pdf::pdf(&text).map_err(|e| TaskError::Pdf {
            svg: svg.display().to_string(),
            msg: e.to_string(),
        })?;
        let p = svg.with_extension("pdf");
        write_atomic(&p, &pdf).map_err(PathError::at(p.display()))?;
    }
    Ok(r.summary)
}
