//! How each artifact fared in one execution of a plan, and the outcome of the whole.

use super::super::store::Manifest;
use super::super::TaskError;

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
