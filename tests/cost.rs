//! The shipped cost model against runs it was not fitted on: the quick profile's shear runs,
//! timed cold with `-j 2` after the calibration was committed and kept with
//! `mikado cost --cache CACHE --save-runs` (assets/cost-runs/).

use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::cost::saved::read_runs;
use mikado::pipeline::cost::CostModel;
use mikado::pipeline::plan::{Plan, StageId};
use std::collections::BTreeSet;
use std::path::Path;

/// The quick profile's runs, measured cold on 2026-12-24 (see docs/pipeline.md).
const QUICK_RUNS: &str = "assets/cost-runs/quick-2026-12-24.csv";

#[test]
fn the_shipped_model_prices_the_quick_profile_within_30_percent_of_its_measured_seconds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let runs = read_runs(&root.join(QUICK_RUNS)).unwrap();
    let file = PipelineFile::load(&root.join("pipeline.toml")).unwrap();
    let plan = Plan::new("quick", &file.profiles["quick"], &[]).unwrap();
    let shear = plan.stage_tasks(StageId::Shear);
    // The measured runs are the profile's runs as it is planned today, each once: a profile
    // that changed its runs needs them timed again.
    let planned: BTreeSet<&str> = shear
        .iter()
        .map(|&i| plan.tasks[i].label.as_str())
        .collect();
    let measured: BTreeSet<&str> = runs.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(planned, measured, "{QUICK_RUNS} against the quick profile");
    assert_eq!(runs.len(), shear.len());
    // What `mikado status --profile quick` estimates for them cold, against what they took.
    let model = CostModel::builtin();
    let estimated: f64 = shear
        .iter()
        .map(|&i| plan.run_seconds(&model, i, usize::MAX).unwrap())
        .sum();
    let taken: f64 = runs.iter().flat_map(|r| &r.seconds).sum();
    let ratio = estimated / taken;
    assert!(
        (0.7..=1.3).contains(&ratio),
        "estimated {estimated:.0} core-s against measured {taken:.0}: ratio {ratio:.2}"
    );
}
