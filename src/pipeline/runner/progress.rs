//! A wave's progress lines: each artifact as it finishes, with the wave's ETA (its
//! remaining cost at the seconds per cost measured so far, over the jobs).

use super::super::store::Manifest;
use super::super::TaskError;
use std::sync::Mutex;

pub(super) struct Progress<'a> {
    stage: &'a str,
    total: usize,
    /// The summed cost of the stage's work (`Task::cost`) and its jobs.
    cost: f64,
    workers: usize,
    /// Finished artifacts, their summed cost and their summed seconds.
    done: Mutex<(usize, f64, f64)>,
}

impl<'a> Progress<'a> {
    pub(super) fn new(stage: &'a str, costs: &[f64], workers: usize) -> Self {
        Progress {
            stage,
            total: costs.len(),
            cost: costs.iter().sum(),
            workers: workers.max(1),
            done: Mutex::new((0, 0.0, 0.0)),
        }
    }

    /// The line of an artifact that finished in `secs` (built, built by another process
    /// meanwhile, or failed).
    pub(super) fn finished(
        &self,
        label: &str,
        cost: f64,
        secs: f64,
        r: &Result<(Manifest, bool), TaskError>,
    ) -> String {
        let (finished, done_cost, done_secs) = {
            let mut d = self.done.lock().expect("no panics while held");
            d.0 += 1;
            d.1 += cost;
            d.2 += secs;
            *d
        };
        let (stage, total) = (self.stage, self.total);
        let left = total - finished;
        let eta = (self.cost - done_cost).max(0.0) * done_secs
            / done_cost.max(f64::MIN_POSITIVE)
            / self.workers as f64;
        match r {
            Ok((m, built)) => format!(
                "[{stage} {finished}/{total}] {label}: {}{} in {secs:.1} s{}",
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
            ),
            Err(e) => format!("[{stage} {finished}/{total}] {label}: FAILED: {e}"),
        }
    }
}
