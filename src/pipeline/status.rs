//! `mikado status`: each artifact's state, and what each scene costs (estimated cold, and
//! measured on what is cached). Every artifact is looked up (and its hashes verified) once.

use super::audit::AuditManifest;
use super::config::Profile;
use super::plan::{Plan, SceneCost, Stage, Task};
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
                if let (Stage::Shear, Lookup::Cached(m)) = (t.stage, &l) {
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
    pub fn scenes(&self, plan: &Plan, p: &Profile) -> Vec<SceneSeconds> {
        plan.scene_costs(p)
            .into_iter()
            .map(|cost| {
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
                    .filter(|(_, t)| t.stage != Stage::Shear && t.figures.contains(&cost.scene))
                    .filter_map(|(i, _)| self.seconds(i))
                    .fold(0.0, |a, b| a + b);
                SceneSeconds {
                    seconds: runs + others,
                    cost,
                }
            })
            .collect()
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
                        "stale (parameters changed since the last run)".into(),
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
