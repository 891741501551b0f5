//! A stage's missing artifacts as the tasks of one SLURM job array: bundled to a target
//! length of estimated work (a cluster's scheduler charges a task more than a 3-strain G0 run
//! costs), with the time limit and the memory the array asks for.
//!
//! - **Work.** A shear run's estimate is the cost model's (`Plan::run_seconds`). The
//!   benchmarks and the stability map (Figs. 6 and 8) run under a work budget the model does
//!   not price: each is a task of its own, and their array gets no time limit from the plan.
//!   Every other artifact (a network, a run's observables, an ensemble point, a figure, the
//!   claims) reads and writes files: `SMALL_TASK_SECONDS` each (measured: at most 0.1 s
//!   each in the quick profile).
//! - **Bundles.** First fit in decreasing order of the estimate: the longest tasks first,
//!   each into the first bundle it fits in under the target; a task longer than the target
//!   is a bundle alone. The order is fixed (ties by plan order), so a plan and a cache give
//!   the same bundles on every machine.
//! - **Time.** The longest bundle's estimate times a safety factor, plus a margin for
//!   starting the process and planning: per-run estimates are within 0.73-1.54 of the
//!   measured time for 80 % of the runs (`mikado cost`), but up to 2.4x low on the largest
//!   networks. A task the limit stops loses only its unfinished step: a shear run resumes
//!   from its saved steps, and a resubmission submits only what is missing.
//! - **Memory.** `MEM_BASE_MB` plus `MEM_PER_DOF_KB` per degree of freedom of the task's
//!   network, twice the peak resident size measured of a Newton shear run (16 MB at 6,900
//!   degrees of freedom, 100 MB at 50,700, 415 MB at 203,500: about 2 KB per degree of
//!   freedom), rounded up to 100 MB.

use super::cost::{self, CostModel};
use super::plan::{Plan, Work};

/// The estimated core-seconds of an artifact that only reads, computes from and writes files.
pub const SMALL_TASK_SECONDS: f64 = 1.0;
/// Seconds added to a time limit: the process starting, planning the profile, loading inputs.
pub const TIME_MARGIN_SECONDS: f64 = 600.0;
/// Memory of a task beyond its network's, in MB.
pub const MEM_BASE_MB: f64 = 256.0;
/// Memory per degree of freedom of a task's network, in KB (twice the measured).
pub const MEM_PER_DOF_KB: f64 = 4.0;

/// How the tasks of an array are sized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sizing {
    /// The target estimated core-seconds of one array task.
    pub target_seconds: f64,
    /// The time limit as a multiple of the longest bundle's estimate (before the margin).
    pub time_factor: f64,
}

impl Default for Sizing {
    fn default() -> Sizing {
        Sizing {
            target_seconds: 600.0,
            time_factor: 4.0,
        }
    }
}

/// The artifacts one array task builds, in the order it builds them.
#[derive(Clone, Debug, PartialEq)]
pub struct Bundle {
    /// Plan indices.
    pub tasks: Vec<usize>,
    /// The estimated core-seconds; None when a task of it is not in the cost model.
    pub seconds: Option<f64>,
}

/// One job array: its bundles, the longest one's estimated core-seconds and the time limit
/// in minutes it sets (None: a bundle is not estimated), and its memory per task in MB.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub bundles: Vec<Bundle>,
    pub longest: Option<f64>,
    pub minutes: Option<u64>,
    pub mem_mb: u64,
}

/// The estimated core-seconds of task `i` (None: a benchmark or a stability map, whose
/// price by its work budgets, `Plan::budget_seconds`, leans on the cost model's estimate
/// of its Newton references: not a time limit for a task that cannot resume).
pub fn task_seconds(plan: &Plan, model: &CostModel, i: usize) -> Option<f64> {
    match &plan.tasks[i].work {
        Work::Shear(_) => plan.run_seconds(model, i, usize::MAX),
        Work::Bench(_) | Work::Stability(_) => None,
        _ => Some(SMALL_TASK_SECONDS),
    }
}

/// The memory of task `i` in MB: the base, and its network's degrees of freedom where it
/// minimizes or builds one (a network, a run, a benchmark, the stability map).
pub fn task_mem_mb(plan: &Plan, i: usize) -> f64 {
    let network = |j: usize| match &plan.tasks[j].work {
        Work::Generate(g) => Some(cost::dof(g)),
        _ => None,
    };
    let t = &plan.tasks[i];
    let dof = match &t.work {
        Work::Generate(g) => cost::dof(g),
        Work::Shear(_) | Work::Bench(_) | Work::Stability(_) => t
            .inputs
            .iter()
            .filter_map(|&j| network(j))
            .fold(0.0, f64::max),
        _ => 0.0,
    };
    MEM_BASE_MB + MEM_PER_DOF_KB * dof / 1024.0
}

/// `tasks` (plan indices with their estimates) in bundles of at most `target` estimated
/// seconds: first fit, longest first; an unestimated task, or one longer than the target,
/// alone.
pub fn bundles(tasks: &[(usize, Option<f64>)], target: f64) -> Vec<Bundle> {
    let mut order: Vec<(usize, Option<f64>)> = tasks.to_vec();
    // Unestimated first (they may be the longest), then by decreasing estimate; ties by
    // plan order.
    order.sort_by(|a, b| {
        let key = |s: Option<f64>| s.map_or(f64::INFINITY, |x| x);
        key(b.1).total_cmp(&key(a.1)).then(a.0.cmp(&b.0))
    });
    let mut out: Vec<Bundle> = Vec::new();
    for (i, s) in order {
        let Some(s) = s else {
            out.push(Bundle {
                tasks: vec![i],
                seconds: None,
            });
            continue;
        };
        let fits = out
            .iter()
            .position(|b| b.seconds.is_some_and(|x| x + s <= target));
        match fits {
            Some(k) => {
                out[k].tasks.push(i);
                out[k].seconds = out[k].seconds.map(|x| x + s);
            }
            None => out.push(Bundle {
                tasks: vec![i],
                seconds: Some(s),
            }),
        }
    }
    out
}

/// The array of the plan tasks `missing` (one stage's): bundles, time limit and memory.
pub fn array(plan: &Plan, model: &CostModel, missing: &[usize], sizing: Sizing) -> Array {
    let estimated: Vec<(usize, Option<f64>)> = missing
        .iter()
        .map(|&i| (i, task_seconds(plan, model, i)))
        .collect();
    let bundles = bundles(&estimated, sizing.target_seconds);
    let longest: Option<f64> = bundles
        .iter()
        .map(|b| b.seconds)
        .try_fold(0.0, |m: f64, s| s.map(|s| m.max(s)));
    let minutes =
        longest.map(|s| ((s * sizing.time_factor + TIME_MARGIN_SECONDS) / 60.0).ceil() as u64);
    let mem = missing
        .iter()
        .map(|&i| task_mem_mb(plan, i))
        .fold(MEM_BASE_MB, f64::max);
    Array {
        bundles,
        longest,
        minutes,
        mem_mb: ((mem / 100.0).ceil() * 100.0) as u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tasks(s: &[f64]) -> Vec<(usize, Option<f64>)> {
        s.iter().enumerate().map(|(i, &x)| (i, Some(x))).collect()
    }

    #[test]
    fn every_task_is_in_one_bundle_and_a_bundle_is_over_the_target_only_alone() {
        let s = [
            0.4, 300.0, 5.0, 900.0, 250.0, 1.0, 120.0, 599.0, 2.0, 60.0, 0.3,
        ];
        let b = bundles(&tasks(&s), 600.0);
        let mut seen: Vec<usize> = b.iter().flat_map(|b| b.tasks.clone()).collect();
        seen.sort();
        assert_eq!(seen, (0..s.len()).collect::<Vec<_>>());
        for x in &b {
            let sum: f64 = x.tasks.iter().map(|&i| s[i]).sum();
            assert_eq!(x.seconds, Some(sum));
            assert!(sum <= 600.0 || x.tasks.len() == 1, "{x:?}");
        }
        // 2,137.7 s of work in bundles of 600 s: at least 4, and first fit decreasing finds
        // 4 (900 alone; 599 + 1; 300 + 250 + 5 + 2 + 0.4 + 0.3; 120 + 60).
        assert_eq!(b.len(), 4, "{b:?}");
        assert_eq!(b[0].tasks, vec![3]);
        assert_eq!(b[1].tasks, vec![7, 5]);
    }

    #[test]
    fn an_unestimated_task_is_alone_and_first() {
        let mut t = tasks(&[10.0, 20.0]);
        t.push((2, None));
        let b = bundles(&t, 600.0);
        assert_eq!(
            b[0],
            Bundle {
                tasks: vec![2],
                seconds: None
            }
        );
        assert_eq!(b[1].tasks, vec![1, 0]);
        assert_eq!(b.len(), 2);
    }

    #[test]
    fn bundles_do_not_depend_on_the_order_tasks_are_given_in() {
        let t = tasks(&[3.0, 3.0, 7.0, 1.0, 9.0, 3.0]);
        let mut r = t.clone();
        r.reverse();
        assert_eq!(bundles(&t, 10.0), bundles(&r, 10.0));
    }
}
