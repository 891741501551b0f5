//! The work queue of one stage: its artifacts taken in the order given by `jobs` threads,
//! one artifact each, and a heartbeat line every `HEARTBEAT_SECONDS` naming what is still
//! being built (so that a log shows that a long artifact, a benchmark or a dense network's
//! run, is worked on).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// How often a stage names what it is still building (a line in the log).
pub const HEARTBEAT_SECONDS: u64 = 60;

/// `work` on each of `items`, in their order, by `jobs` threads; `done` hears of each as it
/// finishes (with its seconds). Each item's index, result and seconds, in finishing order.
pub(super) fn run_all<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    stage: &str,
    label: impl Fn(&T) -> String + Sync,
    work: impl Fn(&T) -> R + Sync,
    done: impl Fn(&T, &R, f64) + Sync,
    log: &(dyn Fn(&str) + Sync),
) -> Vec<(usize, R, f64)> {
    let workers = jobs.max(1).min(items.len().max(1));
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    // What each job is building and since when, for the heartbeat; the jobs that ended.
    let running: Mutex<BTreeMap<usize, Instant>> = Mutex::new(BTreeMap::new());
    let ended = (Mutex::new(0usize), Condvar::new());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                let _ended = Ended(&ended);
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(item) = items.get(k) else {
                        break;
                    };
                    let started = Instant::now();
                    running
                        .lock()
                        .expect("no panics while held")
                        .insert(k, started);
                    let r = work(item);
                    running.lock().expect("no panics while held").remove(&k);
                    let secs = started.elapsed().as_secs_f64();
                    done(item, &r, secs);
                    results
                        .lock()
                        .expect("no panics while held")
                        .push((k, r, secs));
                }
            });
        }
        // Spawned after the jobs, so that it never waits on a job that could not be spawned.
        s.spawn(|| {
            let period = Duration::from_secs(HEARTBEAT_SECONDS);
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
                    .map(|(&k, t0)| {
                        let secs = t0.elapsed().as_secs();
                        let label = label(&items[k]);
                        format!("{label} (for {} min {} s)", secs / 60, secs % 60)
                    })
                    .collect();
                if !now.is_empty() {
                    log(&format!("[{stage}] still building: {}", now.join("; ")));
                }
            }
        });
    });
    results.into_inner().expect("threads joined")
}

/// Counts a job as ended when it returns or unwinds, so the heartbeat never waits on a job
/// that is gone.
struct Ended<'a>(&'a (Mutex<usize>, Condvar));

impl Drop for Ended<'_> {
    fn drop(&mut self) {
        *self.0 .0.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.0 .1.notify_all();
    }
}
