//! The SLURM executor against the local one, for real: the quick profile's figures built
//! once in this process and once through `mikado run --executor slurm` on a running SLURM
//! cluster (`.ci/slurm-up` makes a one-node one), each into its own cache. The published
//! figures and claims must be the same bytes, and the audit manifests the same artifacts
//! with the same outputs, where only wall-clock timings may differ. The arrays' tasks are
//! bundles of artifacts with a time limit and memory from the plan. Then the local manifest
//! is audited as on a fresh clone, with no original cache.
//!
//! Ignored by default (it needs SLURM and takes minutes): `.ci/run` runs it with
//! `cargo test --release --test slurm -- --ignored`. The method benchmarks (Figs. 6 and 8)
//! are left out: each is one artifact of one process, nothing a scheduler can change, and
//! together they cost more than the rest of the profile.

use mikado::pipeline::audit::{csv_difference, is_timing_column, toml_difference, AuditManifest};
use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::plan::Plan;
use mikado::pipeline::store::Store;
use mikado::pipeline::{execute, publish};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const FIGURES: [&str; 6] = ["fig1", "fig2", "fig3", "fig4", "fig5", "claims"];

/// A summary with its wall-clock times ("3.2 s") left out.
fn without_times(s: &str) -> String {
    let words: Vec<&str> = s.split_whitespace().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let next_is_s = words
            .get(i + 1)
            .is_some_and(|w| w.trim_end_matches([',', ';', ')']) == "s");
        if next_is_s && words[i].parse::<f64>().is_ok() {
            i += 2;
            continue;
        }
        out.push(words[i]);
        i += 1;
    }
    out.join(" ")
}

/// Wait until none of `jobs` is queued or running.
fn wait_for(jobs: &[String], limit: Duration) {
    let start = Instant::now();
    loop {
        let out = Command::new("squeue")
            .args(["-h", "-o", "%i", "-j", &jobs.join(",")])
            .output()
            .expect("squeue");
        let listed = String::from_utf8_lossy(&out.stdout).trim().to_string();
        if listed.is_empty() {
            return;
        }
        assert!(
            start.elapsed() < limit,
            "jobs still queued after {limit:?}: {listed}"
        );
        std::thread::sleep(Duration::from_secs(2));
    }
}

#[test]
#[ignore = "needs a running SLURM cluster (.ci/slurm-up)"]
fn the_slurm_executor_publishes_what_the_local_one_does() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = root.join("pipeline.toml");
    let file = PipelineFile::load(&config).unwrap();
    let profile = &file.profiles["quick"];
    let figures: Vec<String> = FIGURES.iter().map(|s| s.to_string()).collect();
    let plan = Plan::new("quick", profile, &figures).unwrap();
    let scratch = std::env::temp_dir().join(format!("mikado-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let (local_cache, local_out) = (scratch.join("local-cache"), scratch.join("local"));
    let (slurm_cache, slurm_out) = (scratch.join("slurm-cache"), scratch.join("slurm"));

    // Bundles of about a minute of estimated work, so that the shear array has several
    // tasks and both cores of the one-node cluster are busy.
    let submission = |extra: &[&str]| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_mikado"));
        cmd.args(["run", "--profile", "quick", "--executor", "slurm"])
            .args(["--bundle-seconds", "60"])
            .args(extra)
            .arg("--config")
            .arg(&config)
            .arg("--cache")
            .arg(&slurm_cache)
            .arg("--out")
            .arg(&slurm_out);
        for f in FIGURES {
            cmd.args(["--figure", f]);
        }
        cmd.output().unwrap()
    };

    // A dry run prints the sbatch lines, each array with its time and memory, and writes
    // nothing.
    let dry = submission(&["--dry-run"]);
    let said = String::from_utf8_lossy(&dry.stdout).to_string();
    assert!(
        dry.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&dry.stderr)
    );
    let shear_line = said
        .lines()
        .find(|l| l.starts_with("sbatch") && l.contains("--job-name=mikado-shear"))
        .unwrap_or_else(|| panic!("{said}"));
    for flag in [
        "'--time=",
        "'--mem=",
        "'--array=0-",
        "'--dependency=afterok:",
    ] {
        assert!(shear_line.contains(flag), "{flag}: {shear_line}");
    }
    assert!(
        !shear_line.contains("'--array=0-0'"),
        "one shear task: {shear_line}"
    );
    assert!(!slurm_cache.exists() && !slurm_out.exists());

    // The SLURM run first: it returns at once, and the cluster works while we do.
    let out = submission(&[]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let jobs: Vec<String> = stdout
        .lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            let at = w
                .iter()
                .position(|x| *x == "array")
                .or_else(|| w.iter().position(|x| *x == "job"))?;
            Some(w.get(at + 1)?.trim_end_matches(['(', ',']).to_string())
        })
        .collect();
    assert!(jobs.len() >= 5, "{stdout}");
    // Every array asks for a time limit and memory from the plan (`scontrol` keeps a job's
    // record for minutes after it ends).
    for id in &jobs {
        let out = Command::new("scontrol")
            .args(["show", "job", "-o", id])
            .output()
            .expect("scontrol");
        let record = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(
            record.contains("TimeLimit=") && !record.contains("TimeLimit=UNLIMITED"),
            "job {id}: {record}"
        );
        assert!(record.contains("MinMemoryNode="), "job {id}: {record}");
    }

    let store = Store::new(&local_cache);
    let outcome = execute(&plan, &store, 2, &|_| {});
    assert_eq!(outcome.failed(), 0, "{:?}", outcome.fates);
    publish("quick", profile, &plan, &outcome, &store, &local_out).unwrap();

    wait_for(&jobs, Duration::from_secs(1200));
    let logs = slurm_cache.join("slurm");
    let a = AuditManifest::load(&local_out.join("audit.toml")).unwrap();
    let b = AuditManifest::load(&slurm_out.join("audit.toml"))
        .unwrap_or_else(|e| panic!("{e} (job logs in {})", logs.display()));

    // The published files: the same bytes.
    let mut published = 0;
    for e in a
        .artifacts
        .iter()
        .filter(|e| e.stage == "plot" || e.stage == "verify")
    {
        for file in e.outputs.keys() {
            let read = |d: &PathBuf| std::fs::read(d.join(file)).unwrap();
            assert!(read(&local_out) == read(&slurm_out), "{file} differs");
            published += 1;
        }
    }
    assert!(published >= 15, "{published}");

    // The manifests: the same artifacts, parameters and outputs; a hash may differ only
    // where the file's wall-clock fields do.
    assert_eq!(a.config, b.config);
    assert_eq!(a.artifacts.len(), b.artifacts.len());
    let (ca, cb) = (Store::new(&local_cache), Store::new(&slurm_cache));
    for (x, y) in a.artifacts.iter().zip(&b.artifacts) {
        assert_eq!(
            (&x.stage, &x.key, &x.label, &x.params),
            (&y.stage, &y.key, &y.label, &y.params)
        );
        assert_eq!(
            without_times(&x.summary),
            without_times(&y.summary),
            "{}",
            x.label
        );
        assert_eq!(
            x.outputs.keys().collect::<Vec<_>>(),
            y.outputs.keys().collect::<Vec<_>>()
        );
        for (file, sha) in &x.outputs {
            if &y.outputs[file] == sha {
                continue;
            }
            let text =
                |s: &Store| std::fs::read_to_string(s.dir(&x.stage, &x.key).join(file)).unwrap();
            let (ta, tb) = (text(&ca), text(&cb));
            if file.ends_with(".csv") {
                let d = csv_difference(&ta, &tb).unwrap();
                assert!(
                    d.keys().all(|c| is_timing_column(c)),
                    "{} {file}: {d:?}",
                    x.label
                );
            } else if file.ends_with(".toml") {
                let d = toml_difference(&ta, &tb).unwrap();
                assert!(d.is_empty(), "{} {file}: {d:?}", x.label);
            } else {
                panic!("{} {file}: differs", x.label);
            }
        }
    }

    // An auditor on a fresh clone, as CI is: no cache/ beside the manifest (`--cache` names
    // a directory that does not exist). The quick profile's files are checked against the
    // manifest, then a sample of its artifacts recomputed from their seeds is judged against
    // the manifest alone (the runs by their timing-free hashes): nothing may differ.
    for args in [vec!["--files-only"], vec!["--sample", "3", "-j", "2"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_mikado"))
            .current_dir(&scratch)
            .arg("audit")
            .args(&args)
            .arg("--cache")
            .arg(scratch.join("no-cache"))
            .arg(local_out.join("audit.toml"))
            .output()
            .unwrap();
        let said = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "audit {args:?}: {said}");
        assert!(
            said.contains(" checked, 0 differ"),
            "audit {args:?}: {said}"
        );
        assert!(!scratch.join("no-cache").exists(), "{said}");
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
