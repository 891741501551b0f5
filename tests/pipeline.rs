//! The pipeline's contract on a tiny profile: caching by content key, recomputation of
//! exactly what a change touches, corruption detection, results independent of -j, strict
//! configuration errors, and an audit that reproduces the figures from their seeds.

#[macro_use]
mod common;

use common::refused;
use mikado::pipeline::audit::{
    audit, check_against_cache, check_published, csv_difference, is_timing_column, toml_difference,
    AuditManifest, Sample,
};
use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::plan::{Plan, StageId};
use mikado::pipeline::store::Store;
use mikado::pipeline::{execute, publish, Fate, PUBLISH_LOCK};
use std::path::{Path, PathBuf};

const TINY: &str = concat!(
    tiny_profile!(),
    r#"save_states = [0.1]

[profiles.tiny.figures.fig1]
density = 8.0
kappa = 1e-3
gamma = 0.1

[profiles.tiny.figures.fig2]
density = 8.0
kappas = [1e-3, 1e-5]

[profiles.tiny.figures.fig4]
density = 8.0
kappas = [1e-3, 1e-5]

[profiles.tiny.figures.fig6]
density = 8.0
kappas = [1e-3, 1e-4]
solvers = ["newton", "cg"]
work_limit = 300.0
"#
);

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mikado-pipeline-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn quiet(_: &str) {}

/// `mikado run --profile tiny -q` on `config` and `cache`, publishing to `out`, with `extra`
/// flags.
fn mikado_run(config: &Path, cache: &Path, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_mikado"));
    c.args(["run", "--profile", "tiny", "-q"])
        .args(extra)
        .arg("--config")
        .arg(config)
        .arg("--cache")
        .arg(cache)
        .arg("--out")
        .arg(out);
    c
}

fn plan_of(text: &str, figures: &[&str]) -> (mikado::pipeline::config::Profile, Plan) {
    let file = PipelineFile::parse(text, Path::new("test.toml")).unwrap();
    let p = file.profiles["tiny"].clone();
    let figs: Vec<String> = figures.iter().map(|s| s.to_string()).collect();
    let plan = Plan::new("tiny", &p, &figs).unwrap();
    (p, plan)
}

fn computed(f: &Fate) -> bool {
    matches!(f, Fate::Computed { .. })
}

#[test]
fn cached_artifacts_are_reused_and_a_change_recomputes_only_its_dependents() {
    let store = Store::new(scratch("cache"));
    let (_, plan) = plan_of(TINY, &[]);
    let first = execute(&plan, &store, 2, &quiet);
    assert_eq!(first.failed(), 0, "{:?}", first.fates);
    assert!(first.fates.iter().all(computed));
    let second = execute(&plan, &store, 2, &quiet);
    assert!(
        second.fates.iter().all(|f| *f == Fate::Cached),
        "{:?}",
        second.fates
    );

    // One kappa changed (in both figures): its four runs (one per seed and direction of
    // shear), their two symmetrized observations, its collapse, the two plots and the claims
    // judged on them are recomputed; nothing else.
    let changed = TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-6]");
    let (_, plan2) = plan_of(&changed, &[]);
    let third = execute(&plan2, &store, 2, &quiet);
    let by_stage = |s: StageId| {
        plan2
            .tasks
            .iter()
            .zip(&third.fates)
            .filter(|(t, f)| t.stage == s && computed(f))
            .count()
    };
    assert_eq!(by_stage(StageId::Generate), 0);
    assert_eq!(by_stage(StageId::Shear), 4);
    assert_eq!(by_stage(StageId::Observe), 2);
    assert_eq!(by_stage(StageId::Collapse), 1);
    assert_eq!(by_stage(StageId::Plot), 2);
    assert_eq!(by_stage(StageId::Verify), 1);
    assert_eq!(third.count(computed), 10);

    // A truncated artifact is detected by its hash and rebuilt, alone.
    let victim = plan2
        .tasks
        .iter()
        .position(|t| t.stage == StageId::Observe)
        .unwrap();
    let file = store
        .dir("observe", &plan2.tasks[victim].key)
        .join("observe.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, &text[..text.len() / 2]).unwrap();
    let fourth = execute(&plan2, &store, 2, &quiet);
    assert!(
        matches!(fourth.fates[victim], Fate::Computed { replaced: true, .. }),
        "{:?}",
        fourth.fates[victim]
    );
    assert_eq!(fourth.count(computed), 1);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);

    // One kappa of Fig. 6 changed: its column's benchmark and the figure are recomputed;
    // the other column's benchmark is the cached one.
    let column = changed.replace("kappas = [1e-3, 1e-4]", "kappas = [1e-3, 2e-4]");
    let (_, plan3) = plan_of(&column, &[]);
    let fifth = execute(&plan3, &store, 2, &quiet);
    let bench: Vec<(&str, &Fate)> = plan3
        .tasks
        .iter()
        .zip(&fifth.fates)
        .filter(|(t, _)| t.stage == StageId::Bench)
        .map(|(t, f)| (t.label.as_str(), f))
        .collect();
    assert_eq!(bench.len(), 2, "{bench:?}");
    assert!(
        bench[0].0.ends_with("kappa=1e-3") && *bench[0].1 == Fate::Cached,
        "{bench:?}"
    );
    assert!(
        bench[1].0.ends_with("kappa=2e-4") && computed(bench[1].1),
        "{bench:?}"
    );
    assert_eq!(fifth.count(computed), 2, "the column and Fig. 6");
    let _ = std::fs::remove_dir_all(&store.root);
}

/// Every task reads only artifacts of earlier waves (`StageId::WAVES`: the stages that
/// share a work queue), the waves hold every stage once, and every
/// benchmark and stability map (Figs. 6 and 8: one task per kappa) has a bound, which
/// orders it among the shear runs; in every profile of the repository.
#[test]
fn each_wave_reads_only_earlier_waves_and_every_budgeted_task_is_priced() {
    let flat: Vec<StageId> = StageId::WAVES
        .iter()
        .flat_map(|w| w.iter().copied())
        .collect();
    assert_eq!(flat.len(), StageId::ALL.len());
    assert!(StageId::ALL.iter().all(|s| flat.contains(s)), "{flat:?}");
    let wave = |s: StageId| StageId::WAVES.iter().position(|w| w.contains(&s)).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml");
    let file = PipelineFile::load(&path).unwrap();
    let model = mikado::pipeline::cost::CostModel::builtin();
    for (name, p) in &file.profiles {
        let plan = Plan::new(name, p, &[]).unwrap();
        for t in &plan.tasks {
            for &j in &t.inputs {
                let (a, b) = (plan.tasks[j].stage, t.stage);
                assert!(wave(a) < wave(b), "{name}: {} ({b:?}) reads {a:?}", t.label);
            }
        }
        let budgeted = plan.budgeted();
        for &i in &budgeted {
            let bound = plan.budget_seconds(&model, i).unwrap();
            assert!(
                bound > 0.0 && bound.is_finite(),
                "{name}: {}",
                plan.tasks[i].label
            );
            assert_eq!(plan.tasks[i].cost, bound, "{name}: the queue's order");
            assert!(
                plan.tasks[i].label.contains(" kappa="),
                "{}",
                plan.tasks[i].label
            );
        }
        let per_kappa: usize = ["fig6", "fig8"]
            .iter()
            .filter_map(|f| p.figures.get(*f))
            .map(|v| v["kappas"].as_array().map_or(0, Vec::len))
            .sum();
        assert_eq!(budgeted.len(), per_kappa, "{name}");
    }
}

#[test]
fn results_do_not_depend_on_the_number_of_jobs_and_the_audit_reproduces_them() {
    let (profile, plan) = plan_of(TINY, &["fig2", "fig1", "fig6"]);
    let one = Store::new(scratch("j1"));
    let two = Store::new(scratch("j2"));
    let a = execute(&plan, &one, 1, &quiet);
    let b = execute(&plan, &two, 2, &quiet);
    for (t, (ma, mb)) in plan.tasks.iter().zip(a.manifests.iter().zip(&b.manifests)) {
        let (ma, mb) = (ma.as_ref().unwrap(), mb.as_ref().unwrap());
        for (file, sha) in &ma.outputs {
            // run.csv and run.toml record wall-clock seconds; everything else is exact.
            if file.starts_with("run.csv") || file.starts_with("run.toml") {
                continue;
            }
            // The benchmark (capped by work, not time) differs in its wall times alone.
            if file == "bench.csv" || file == "fig6_seconds.csv" {
                let read = |s: &Store| {
                    std::fs::read_to_string(s.dir(t.stage.name(), &ma.key).join(file)).unwrap()
                };
                let d = csv_difference(&read(&one), &read(&two)).unwrap();
                assert!(d.keys().all(|c| is_timing_column(c)), "{file}: {d:?}");
                continue;
            }
            assert_eq!(
                Some(sha),
                mb.outputs.get(file),
                "{} {}: {file}",
                t.stage.name(),
                t.label
            );
        }
    }
    let out = scratch("figs");
    let path = publish("tiny", &profile, &plan, &a, &one, &out).unwrap();
    assert!(out.join("fig2.svg").exists() && out.join("fig2.csv").exists());
    assert!(out.join("fig1.svg").exists());
    let manifest = AuditManifest::load(&path).unwrap();
    let audit_store = Store::new(scratch("audit"));
    let audit_fig2 = |m: &AuditManifest| {
        audit(m, Some("fig2"), None, &audit_store, Some(&one), 2, &quiet).unwrap()
    };
    let lines = audit_fig2(&manifest);
    assert!(!lines.is_empty());
    for l in &lines {
        assert!(l.matched, "{} {}: {}", l.stage, l.label, l.detail);
    }
    // Fig. 6 is audited like any figure: its benchmark is reproduced up to wall times.
    assert!(out.join("fig6.svg").exists() && out.join("fig6_seconds.csv").exists());
    let lines = audit(
        &manifest,
        Some("fig6"),
        None,
        &audit_store,
        Some(&one),
        2,
        &quiet,
    )
    .unwrap();
    assert!(lines.iter().any(|l| l.stage == "bench"), "{lines:?}");
    for l in &lines {
        assert!(l.matched, "{} {}: {}", l.stage, l.label, l.detail);
    }
    // An auditor without the original cache (a fresh clone): the runs, whose files record
    // wall-clock seconds, are judged by the manifest's timing-free hashes and pass.
    let fresh = Store::new(scratch("audit-fresh"));
    let lines = audit(&manifest, Some("fig2"), None, &fresh, None, 2, &quiet).unwrap();
    assert!(lines.iter().any(|l| l.stage == "shear"), "{lines:?}");
    for l in &lines {
        assert!(l.matched, "{} {}: {}", l.stage, l.label, l.detail);
    }
    // ... and a run whose timing-free content the manifest does not have fails.
    let mut edited = manifest.clone();
    let run = edited
        .artifacts
        .iter_mut()
        .find(|e| e.stage == "shear")
        .unwrap();
    run.content.insert("run.csv".into(), "0".repeat(64));
    let lines = audit(&edited, Some("fig2"), None, &fresh, None, 2, &quiet).unwrap();
    assert!(
        lines
            .iter()
            .any(|l| !l.matched && l.detail.contains("beyond its timing fields")),
        "{lines:?}"
    );
    let _ = std::fs::remove_dir_all(&fresh.root);
    // A manifest whose recorded hash is wrong is reported, not passed.
    let mut forged = manifest.clone();
    let e = forged
        .artifacts
        .iter_mut()
        .find(|e| e.stage == "collapse")
        .unwrap();
    let file = e.outputs.keys().next().unwrap().clone();
    e.outputs.insert(file, "0".repeat(64));
    let lines = audit_fig2(&forged);
    assert!(lines.iter().any(|l| !l.matched));
    // So is a run's timing-free hash forged (its other values agree with the
    // recomputation's, its timings not).
    let mut forged = manifest.clone();
    let e = forged
        .artifacts
        .iter_mut()
        .find(|e| e.stage == "shear" && e.figures.iter().any(|f| f == "fig2"))
        .unwrap();
    *e.content.get_mut("run.csv").unwrap() = "0".repeat(64);
    let lines = audit_fig2(&forged);
    assert!(
        lines
            .iter()
            .any(|l| !l.matched && l.detail.contains("timing-free hash of it is not")),
        "{lines:?}"
    );
    // So is a summary forged (the steps that converged), and only it.
    let mut forged = manifest.clone();
    let e = forged
        .artifacts
        .iter_mut()
        .find(|e| e.stage == "shear" && e.figures.iter().any(|f| f == "fig2"))
        .unwrap();
    assert!(e.summary.contains(" 0 not converged"), "{}", e.summary);
    e.summary = e
        .summary
        .replacen(" 0 not converged", " 2 not converged", 1);
    let lines = audit_fig2(&forged);
    let bad: Vec<_> = lines.iter().filter(|l| !l.matched).collect();
    assert!(
        bad.len() == 1 && bad[0].detail.contains("summary: the manifest says"),
        "{lines:?}"
    );
    // A sampled audit recomputes the drawn artifacts and what they need, no more, and the
    // same seed draws the same ones.
    let sample = Some(Sample { count: 2, seed: 7 });
    let sampled = Store::new(scratch("audit-sample"));
    let lines = audit(&manifest, None, sample, &sampled, Some(&one), 2, &quiet).unwrap();
    assert!(
        !lines.is_empty() && lines.len() < plan.tasks.len(),
        "{}",
        lines.len()
    );
    assert!(lines.iter().all(|l| l.matched), "{lines:?}");
    let again = audit(&manifest, None, sample, &sampled, Some(&one), 2, &quiet).unwrap();
    let labels = |v: &[mikado::pipeline::audit::AuditLine]| -> Vec<String> {
        v.iter().map(|l| l.label.clone()).collect()
    };
    assert_eq!(labels(&lines), labels(&again));
    let _ = std::fs::remove_dir_all(&sampled.root);
    // The published files are checked against the manifest without recomputation: as
    // published they match; one value edited in fig2.csv is reported for that artifact.
    let published = check_published(&manifest, &out, None);
    assert!(published.iter().any(|l| l.label.contains("fig2")));
    assert!(published.iter().all(|l| l.matched), "{published:?}");
    let csv = std::fs::read_to_string(out.join("fig2.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let last = lines.last_mut().unwrap();
    *last = last.replace('e', "1e");
    std::fs::write(out.join("fig2.csv"), lines.join("\n") + "\n").unwrap();
    let published = check_published(&manifest, &out, Some("fig2"));
    let bad: Vec<_> = published.iter().filter(|l| !l.matched).collect();
    assert_eq!(bad.len(), 1, "{published:?}");
    assert!(bad[0].detail.contains("fig2.csv"), "{}", bad[0].detail);
    // The original cache holding a corrupt copy of a run (a value edited, as `status`
    // reports it): that copy is no evidence, and the recomputed run is judged by the
    // manifest alone, so the audit passes.
    let run = manifest
        .artifacts
        .iter()
        .find(|e| e.stage == "shear" && e.figures.iter().any(|f| f == "fig2"))
        .unwrap();
    let csv = one.dir("shear", &run.key).join("run.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = rows[1].split(',').map(String::from).collect();
    cells[1] = "0.5".into();
    rows[1] = cells.join(",");
    std::fs::write(&csv, rows.join("\n") + "\n").unwrap();
    let fresh = Store::new(scratch("audit-corrupt-original"));
    let lines = audit(&manifest, Some("fig2"), None, &fresh, Some(&one), 2, &quiet).unwrap();
    assert!(lines.iter().any(|l| l.label == run.label), "{lines:?}");
    for l in &lines {
        assert!(l.matched, "{} {}: {}", l.stage, l.label, l.detail);
    }
    let _ = std::fs::remove_dir_all(&fresh.root);
    for d in [&one.root, &two.root, &out, &audit_store.root] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn verify_writes_the_claims_beside_the_figures_at_two_resolutions_and_strict_gates_on_them() {
    let dir = scratch("verify");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    let with_mirror = format!(
        "{TINY}\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3, 1e-5]\nconverged_midpoints = 2\n"
    );
    std::fs::write(&config, with_mirror).unwrap();
    let out = dir.join("figures");
    let verify = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mikado"))
            .args(["verify", "--profile", "tiny", "-q", "-j", "2"])
            .args(extra)
            .arg("--config")
            .arg(&config)
            .arg("--cache")
            .arg(dir.join("cache"))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    // A failed claim is a result: status 0.
    let plain = verify(&[]);
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    let claims = mikado::verify::read_claims(&out.join("claims.csv")).unwrap();
    // The paper's 11 and claim 12 (Head, Levine & MacKintosh, beyond the paper), each with
    // its registered reading, and the revised readings of claims 3, 8, 9 and 10 beside them
    // (3 twice: 2026-12-18 and 2026-12-23; 8 and 10 twice: 2026-12-18 and 2026-12-21), and
    // of claims 1 and 11 with the
    // finite-size scale from seeds that are not judged (not tested here: no scale seeds), on
    // the paper's model (m = 1) and again at m = 2, each row followed by its m = 2 one.
    let at = |m: u32| claims.iter().filter(move |c| c.midpoints == m);
    let registered = at(1).filter(|c| c.reading == "registered").count();
    assert_eq!((registered, at(1).count(), at(2).count()), (12, 21, 21));
    for pair in claims.chunks(2) {
        assert_eq!(
            (pair[0].id, pair[0].midpoints, pair[1].midpoints),
            (pair[1].id, 1, 2)
        );
        assert_eq!(pair[0].reading, pair[1].reading);
        let changes = pair[0].verdict != pair[1].verdict;
        for c in pair {
            assert_eq!(c.resolution.contains("VERDICT CHANGES"), changes, "{c:?}");
        }
    }
    // --strict exits 1 exactly when a registered reading fails on the paper's model.
    let failed =
        at(1).any(|c| c.reading == "registered" && c.verdict == mikado::verify::Verdict::Fail);
    let strict = verify(&["--strict"]);
    assert_eq!(
        strict.status.success(),
        !failed,
        "{}",
        String::from_utf8_lossy(&strict.stderr)
    );
    // This profile draws Figs. 1, 2 and 4 only: the claims on Figs. 3, 5 and 7 cannot be
    // judged.
    let of = |id: u32| claims.iter().filter(move |c| c.id == id);
    for id in [2, 4, 6, 7, 8, 9, 10, 12] {
        for c in of(id) {
            assert_eq!(c.verdict, mikado::verify::Verdict::NotTested, "claim {id}");
        }
    }
    // The mirrored runs judge claims 5 and 11, with their data beside the table (the
    // paper's model's).
    assert!(of(11)
        .filter(|c| c.reading == "registered")
        .all(|c| c.verdict != mikado::verify::Verdict::NotTested));
    // Without scale seeds, the finite-size scale from unjudged networks is not measured.
    assert!(of(11)
        .filter(|c| c.reading != "registered")
        .all(|c| c.verdict == mikado::verify::Verdict::NotTested));
    let mirror = std::fs::read_to_string(out.join("mirror.csv")).unwrap();
    assert_eq!(mirror.lines().count(), 1 + 2 * 5, "{mirror}");
    let md = std::fs::read_to_string(out.join("claims.md")).unwrap();
    assert!(md.contains("[mirror.csv](mirror.csv)"), "{md}");
    assert!(md.contains("at m = 2:"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_configurations_are_refused_naming_the_key() {
    let e = refused(&TINY.replace("save_states = [0.1]", "save_states = [0.1, 5.0]"));
    assert!(
        e.contains("save_states[1]") && e.contains("gamma_max"),
        "{e}"
    );
    let e = refused(&TINY.replace("steps = 5", "steps = 5\nstpes = 3"));
    assert!(e.contains("pipeline.toml") && e.contains("stpes"), "{e}");
    let e = refused(&TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, -1e-5]"));
    assert!(e.contains("profiles.tiny.figures.fig2.kappas[1]"), "{e}");
    // A kappa no run can minimize against mu, refused by name as `shear --kappa` is (before,
    // its series was planned, failed to converge at every strain and left the figure).
    let e = refused(&TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e300]"));
    assert!(
        e.contains("profiles.tiny.figures.fig2.kappas[1]")
            && e.contains("kappa/mu from 1e-12 to 1e2")
            && e.contains("shear.mu = 1e0"),
        "{e}"
    );
    // A mu that leaves the figures' kappas out of range is named with them, not as a kappa
    // of the shear section.
    let e = refused(&TINY.replace("mu = 1.0", "mu = 1e10"));
    assert!(
        e.contains("profiles.tiny.figures.fig1.kappa")
            && e.contains("shear.mu = 1e10")
            && !e.contains("shear.kappa"),
        "{e}"
    );
    let e = refused(&TINY.replace("mu = 1.0", "mu = -1.0"));
    assert!(e.contains("profiles.tiny.shear.mu"), "{e}");
    // The battery's p74: a solver twice in Fig. 6's list, the same benchmark run twice.
    let e = refused(&TINY.replace(
        "solvers = [\"newton\", \"cg\"]",
        "solvers = [\"newton\", \"cg\", \"newton\"]",
    ));
    assert!(
        e.contains("profiles.tiny.figures.fig6.solvers[2]") && e.contains("distinct"),
        "{e}"
    );
    // The battery's hang, as a profile: 100,000 midpoints per segment, refused when read.
    let e = refused(&TINY.replace("length = 1.0", "length = 1.0\nmidpoints = 100000"));
    assert!(
        e.contains("profiles.tiny.midpoints") && e.contains("at most 16"),
        "{e}"
    );
    // A kappa of one value (Fig. 1's run) is checked as a list's are.
    let e = refused(&TINY.replace("kappa = 1e-3\ngamma", "kappa = 1e300\ngamma"));
    assert!(
        e.contains("profiles.tiny.figures.fig1.kappa") && e.contains("kappa/mu"),
        "{e}"
    );
    // A network generate cannot make (L above W) is refused when planned, not in its stage.
    let long = PipelineFile::parse(
        &TINY.replace("length = 1.0", "length = 3.0"),
        Path::new("x"),
    )
    .unwrap();
    let e = Plan::new("tiny", &long.profiles["tiny"], &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("profiles.tiny.length") && e.contains("below the width"),
        "{e}"
    );
    let e = refused(&TINY.replace("kappas = [1e-3, 1e-5]", "kappas = []"));
    assert!(e.contains("fig2.kappas") && e.contains("non-empty"), "{e}");
    let e = refused(&TINY.replace("seeds = [1, 2]", "seeds = [1, 1]"));
    assert!(
        e.contains("profiles.tiny.seeds") && e.contains("distinct"),
        "{e}"
    );
    let e = refused(&TINY.replace("width = 2.0", "width = \"wide\""));
    assert!(e.contains("width"), "{e}");
    // A profile that extends another: the other's keys under its own.
    let derived = format!("{TINY}\n[profiles.more]\nextends = \"tiny\"\nseeds = [1, 2, 3]\n");
    let file = PipelineFile::parse(&derived, Path::new("x.toml")).unwrap();
    let (tiny, more) = (&file.profiles["tiny"], &file.profiles["more"]);
    assert_eq!(more.seeds, vec![1, 2, 3]);
    assert_eq!((&more.shear, &more.figures), (&tiny.shear, &tiny.figures));
    let e = refused(&format!("{TINY}\n[profiles.more]\nextends = \"nope\"\n"));
    assert!(e.contains("profiles.more.extends"), "{e}");
    let e = refused(&format!(
        "{TINY}\n[profiles.a]\nextends = \"b\"\n[profiles.b]\nextends = \"a\"\n"
    ));
    assert!(e.contains("cycle"), "{e}");
    // An inherited figure section refused in the derived profile names its line.
    let e = refused(&format!("{TINY}\n[profiles.more]\nextends = \"tiny\"\nwidth = 2.0\n[profiles.more.figures.fig2]\nkappas = [-1.0]\n"));
    assert!(e.contains("profiles.more.figures.fig2"), "{e}");
    // A scene's window must end on the profile's grid (here 1e-3 to 0.1).
    for bad in ["5.0", "1e-6"] {
        let e = refused(&buckling_to(&format!("buckling_gamma_max = {bad}\n")));
        assert!(
            e.contains("fig3.buckling_gamma_max") && e.contains("gamma_max = 1e-1"),
            "{e}"
        );
    }
    let e = refused(&TINY.replace("gamma = 0.1", "gamma = 0.05"));
    assert!(e.contains("fig1.gamma") && e.contains("save_states"), "{e}");
    let e = refused(&TINY.replace("solver = \"newton\"", "solver = \"magic\""));
    assert!(e.contains("magic"), "{e}");
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.verify]\nmirror_density = 0.5\nmirror_kappas = [1e-3]\n"
    ));
    assert!(e.contains("profiles.tiny.verify.mirror_density"), "{e}");
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\nspread_seeds = [1, 2]\n"
    ));
    assert!(e.contains("profiles.tiny.verify.spread_seeds"), "{e}");
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\nspread_seeds = [1, 2, 2]\n"
    ));
    assert!(e.contains("spread_seeds") && e.contains("distinct"), "{e}");
    // One validator for a shear run and a profile's grid; no curve twice.
    let e = refused(&TINY.replace("ftol = 1e-8", "ftol = 5.0"));
    assert!(
        e.contains("profiles.tiny.shear.ftol") && e.contains("(0, 1)"),
        "{e}"
    );
    let e = refused(&TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-3]"));
    assert!(
        e.contains("figures.fig2.kappas[1]") && e.contains("distinct"),
        "{e}"
    );
    // The small-strain schedule is the first strains of the shared grid now: the old
    // section is refused by name.
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.small_strain]\ngamma_max = 0.01\nsteps = 3\n"
    ));
    assert!(e.contains("small_strain"), "{e}");
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.figures.fig5]\ndensity = 8.0\nkappas = [1e-3]\ninset_kappa = 1e-3\ninset_densities = [8.0]\ninset_gamma_max = -1.0\n"
    ));
    assert!(
        e.contains("profiles.tiny.figures.fig5.inset_gamma_max"),
        "{e}"
    );
    // A benchmark budget beyond any run a machine finishes.
    let e = refused(&TINY.replace("work_limit = 300.0", "work_limit = 1e300"));
    assert!(
        e.contains("profiles.tiny.figures.fig6.work_limit") && e.contains("from 1 to"),
        "{e}"
    );
    let e = refused(&format!(
        "{TINY}\n[profiles.tiny.figures.fig11]\ndensity = 8.0\n"
    ));
    assert!(
        e.contains("profiles.tiny.figures.fig11") && e.contains("fig10"),
        "{e}"
    );
    // A figure the profile does not declare, and one that does not exist.
    let file = PipelineFile::parse(TINY, Path::new("p.toml")).unwrap();
    let p = &file.profiles["tiny"];
    let e = Plan::new("tiny", p, &["fig3".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("profiles.tiny.figures.fig3"), "{e}");
    let e = Plan::new("tiny", p, &["fig10".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("fig10"), "{e}");
    let e = file
        .profile("huge", Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("profiles.huge") && e.contains("tiny"), "{e}");
}

#[test]
fn the_repository_pipeline_declaration_is_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml");
    let file = PipelineFile::load(&path).unwrap();
    for (name, p) in &file.profiles {
        let plan = Plan::new(name, p, &[]).unwrap();
        assert!(!plan.tasks.is_empty());
    }
    assert!(file.profiles.contains_key("paper") && file.profiles.contains_key("quick"));
}

/// The claims table names a source's files by the scene that reads it (`Kind::reads`): in
/// every profile of the repository, each series a figure gives the claims is of a source its
/// kind declares, and `figure_of` names that figure.
#[test]
fn every_judged_series_is_of_a_source_its_figure_declares() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml");
    let file = PipelineFile::load(&path).unwrap();
    let mut seen = 0;
    for (name, p) in &file.profiles {
        for s in p.scenes(name).unwrap() {
            let kind = mikado::scene::REGISTRY
                .iter()
                .find(|k| k.name == s.name())
                .unwrap();
            for need in s.needs(&p.context()) {
                if let Some(src) = need.source {
                    assert!(kind.reads.contains(&src), "{name}: {} {src:?}", kind.name);
                    assert_eq!(mikado::scene::figure_of(src), kind.name);
                    seen += 1;
                }
            }
        }
    }
    assert!(seen > 0);
}

#[test]
fn a_damaged_partial_run_is_discarded_and_recomputed() {
    let (_, plan) = plan_of(TINY, &["fig2"]);
    let store = Store::new(scratch("partial"));
    let shear = plan
        .tasks
        .iter()
        .position(|t| t.stage == StageId::Shear)
        .unwrap();
    let partial = store.partial_dir("shear", &plan.tasks[shear].key);
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("run.toml"), "steps_done = [").unwrap();
    let out = execute(&plan, &store, 1, &quiet);
    assert_eq!(out.failed(), 0, "{:?}", out.fates);
    assert!(!partial.exists());
    // The result equals a clean build's.
    let clean = Store::new(scratch("partial-clean"));
    let ref_out = execute(&plan, &clean, 1, &quiet);
    let a = &out.manifests[shear].as_ref().unwrap().outputs;
    let b = &ref_out.manifests[shear].as_ref().unwrap().outputs;
    assert_eq!(a.len(), b.len());
    let obs = plan
        .tasks
        .iter()
        .position(|t| t.stage == StageId::Observe && t.inputs.contains(&shear))
        .unwrap();
    assert_eq!(
        out.manifests[obs].as_ref().unwrap().outputs,
        ref_out.manifests[obs].as_ref().unwrap().outputs
    );
    let _ = std::fs::remove_dir_all(&store.root);
    let _ = std::fs::remove_dir_all(&clean.root);
}

#[test]
fn two_runs_started_together_on_one_cache_both_finish_with_the_same_complete_outputs() {
    let dir = scratch("concurrent");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let cache = dir.join("cache");
    let run = |out: &str| {
        mikado_run(&config, &cache, &dir.join(out), &["-j", "2"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (run("a"), run("b"));
    let (oa, ob) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let (ea, eb) = (
        String::from_utf8_lossy(&oa.stderr),
        String::from_utf8_lossy(&ob.stderr),
    );
    assert!(oa.status.success() && ob.status.success(), "{ea}\n{eb}");
    // Each artifact is built once and counted once: by the process that built it; the
    // other says it found it built meanwhile (or cached, had it looked later).
    let computed = |e: &str| -> usize {
        let line = e.lines().find(|l| l.contains(" computed, ")).expect(e);
        line.split(" computed")
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let (_, all) = plan_of(TINY, &[]);
    assert_eq!(computed(&ea) + computed(&eb), all.tasks.len(), "{ea}\n{eb}");
    let files = |d: &str| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join(d))
            .unwrap()
            .map(|e| e.unwrap())
            .map(|e| {
                (
                    e.file_name().to_string_lossy().into_owned(),
                    std::fs::read(e.path()).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let (fa, fb) = (files("a"), files("b"));
    assert!(
        fa.iter().any(|(n, _)| n == "fig2.csv"),
        "{:?}",
        fa.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert_eq!(fa, fb);
    // Every artifact complete, nothing half-built or temporary left behind.
    let store = Store::new(&cache);
    let (profile, plan) = plan_of(TINY, &[]);
    let _ = profile;
    for t in &plan.tasks {
        assert!(
            matches!(
                store.lookup(t.stage.name(), &t.key),
                mikado::pipeline::store::Lookup::Cached(_)
            ),
            "{} {}",
            t.stage.name(),
            t.label
        );
    }
    for stage in std::fs::read_dir(&cache).unwrap() {
        for e in std::fs::read_dir(stage.unwrap().path()).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(
                !name.ends_with(".partial") && !name.contains(".tmp."),
                "left behind: {name}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_run_publishes_nothing_and_leaves_the_last_good_outputs() {
    let dir = scratch("all-or-nothing");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let out = dir.join("figures");
    let run = |cache: &Path| {
        mikado_run(&config, cache, &out, &["--figure", "fig2"])
            .output()
            .unwrap()
    };
    assert!(run(&dir.join("cache")).status.success());
    let before = std::fs::read(out.join("audit.toml")).unwrap();
    assert!(!before.is_empty());
    // A cache that is itself a file is refused before planning.
    let not_a_dir = dir.join("afile");
    std::fs::write(&not_a_dir, "").unwrap();
    let refused = run(&not_a_dir);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && err.contains("expected a cache directory"),
        "{err}"
    );
    // A cache whose stage directory is a plain file: refused naming it, before anything is
    // computed.
    let odd = dir.join("odd");
    std::fs::create_dir_all(&odd).unwrap();
    std::fs::write(odd.join("generate"), "").unwrap();
    let refused = run(&odd);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && err.contains("a file where the cache keeps a folder"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("audit.toml")).unwrap(), before);
    // One artifact that cannot be built (its lock file's place taken by a folder): the run
    // fails and publishes nothing.
    let broken = dir.join("broken");
    let (_, plan) = plan_of(TINY, &["fig2"]);
    let first = plan
        .tasks
        .iter()
        .find(|t| t.stage == StageId::Generate)
        .unwrap();
    std::fs::create_dir_all(broken.join("generate").join(format!(".{}.lock", first.key))).unwrap();
    let failed = run(&broken);
    assert!(!failed.status.success());
    let err = String::from_utf8_lossy(&failed.stderr);
    assert!(err.contains("nothing published"), "{err}");
    assert_eq!(std::fs::read(out.join("audit.toml")).unwrap(), before);
    let leftovers: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".publish.") && n != PUBLISH_LOCK)
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_far_beyond_the_work_bound_needs_yes() {
    let dir = scratch("work-bound");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    // A box 200 times wider: 40,000 times the degrees of freedom, and iterations that cost
    // far more than that each (the cost model), so days of shear runs.
    std::fs::write(&config, TINY.replace("width = 2.0", "width = 400.0")).unwrap();
    let out = mikado_run(&config, &dir.join("cache"), &dir.join("figures"), &[])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("estimated work") && err.contains("core-hours") && err.contains("--yes"),
        "{err}"
    );
    // Nothing was computed.
    assert!(!dir.join("cache").exists());
    // A hundred million strains is refused by the profile's check, before any estimate.
    std::fs::write(&config, TINY.replace("steps = 5", "steps = 100000000")).unwrap();
    let out = mikado_run(&config, &dir.join("cache"), &dir.join("figures"), &[])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("steps") && err.contains("at most 100000"),
        "{err}"
    );
    assert!(!dir.join("cache").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dense_full_runs_use_the_first_seeds_and_small_strain_runs_all() {
    // Fig. 2 and 4 at L/l_c = 8 (full schedule), and a Fig. 3 G0 inset (small-strain runs)
    // with the buckling panel at 8 and 12; from L/l_c = 10 full runs take one seed.
    let text = TINY.replace("seeds = [1, 2]", "seeds = [1, 2]\ndense = { from_density = 10.0, seeds = 1 }")
        + "\n[profiles.tiny.figures.fig3]\ndensity = 8.0\nkappas = [1e-3]\ng0_densities = [8.0, 12.0]\ng0_kappas = [1e-3]\nbuckling_kappa = 1e-3\nbuckling_densities = [8.0, 12.0]\n";
    let (_, plan) = plan_of(&text, &["fig3"]);
    let mut seen = Vec::new();
    for t in plan.tasks.iter().filter(|t| t.stage == StageId::Collapse) {
        let full = t.label.contains(" 5 strains");
        let twelve = t.label.contains("L/lc=12 ");
        let seeds = t.label.split("seeds=").nth(1).unwrap().to_string();
        let expected = if full && twelve { "[1]" } else { "[1, 2]" };
        assert_eq!(seeds, expected, "{}", t.label);
        seen.push((full, twelve));
    }
    assert!(
        seen.contains(&(true, true)) && seen.contains(&(false, true)),
        "{seen:?}"
    );
    let e = refused(&TINY.replace(
        "seeds = [1, 2]",
        "seeds = [1, 2]\ndense = { from_density = 10.0, seeds = 3 }",
    ));
    assert!(
        e.contains("profiles.tiny.dense.seeds") && e.contains("1 to 2"),
        "{e}"
    );
}

/// Fig. 3 at L/l_c = 8 with its buckling panel at kappa = 1e-4 (no other scene runs that
/// kappa) to `window`.
fn buckling_to(window: &str) -> String {
    format!(
        "{TINY}\n[profiles.tiny.figures.fig3]\ndensity = 8.0\nkappas = [1e-3]\ng0_densities = [8.0]\ng0_kappas = [1e-3]\nbuckling_kappa = 1e-4\nbuckling_densities = [8.0]\n{window}"
    )
}

#[test]
fn each_run_goes_as_far_as_its_longest_window_and_a_longer_window_continues_it() {
    // One run per network, kappa and direction: the G0 inset's kappa = 1e-3 at L/l_c = 8 is
    // the first strains of the main panel's run, not a run of its own.
    let short = buckling_to("buckling_gamma_max = 0.01\n");
    let (_, plan) = plan_of(&short, &["fig3"]);
    let runs: Vec<&str> = plan
        .tasks
        .iter()
        .filter(|t| t.stage == StageId::Shear)
        .map(|t| t.label.as_str())
        .collect();
    let at = |kappa: &str| runs.iter().filter(|l| l.contains(kappa)).count();
    assert_eq!(at("kappa=1e-3"), 4, "{runs:#?}"); // seeds 1 and 2, +gamma and -gamma
    assert!(
        runs.iter()
            .filter(|l| l.contains("kappa=1e-3"))
            .all(|l| l.contains("(5 strains)")),
        "{runs:#?}"
    );
    // The buckling panel to 0.01: the grid's first 3 strains (1e-3, 3.2e-3, 1e-2).
    assert!(
        runs.iter()
            .filter(|l| l.contains("kappa=1e-4"))
            .all(|l| l.contains("(3 strains)")),
        "{runs:#?}"
    );
    let store = Store::new(scratch("window"));
    let first = execute(&plan, &store, 2, &quiet);
    assert_eq!(first.failed(), 0);
    // The whole grid now: the four kappa = 1e-4 runs continue their cached beginnings.
    let (_, longer) = plan_of(&buckling_to(""), &["fig3"]);
    let said = std::sync::Mutex::new(Vec::new());
    let log = |m: &str| said.lock().unwrap().push(m.to_string());
    let second = execute(&longer, &store, 2, &log);
    assert_eq!(second.failed(), 0);
    let said = said.into_inner().unwrap();
    let continued = said
        .iter()
        .filter(|m| m.contains("continuing the cached run of its first 3 strains"))
        .count();
    assert_eq!(continued, 4, "{said:#?}");
    // ... and give the same bytes as runs computed in one go (but for wall times).
    let cold = Store::new(scratch("window-cold"));
    assert_eq!(execute(&longer, &cold, 2, &quiet).failed(), 0);
    for (t, m) in longer.tasks.iter().zip(&second.manifests) {
        let m = m.as_ref().unwrap();
        for file in m.outputs.keys() {
            let read = |s: &Store| std::fs::read(s.dir(t.stage.name(), &m.key).join(file)).unwrap();
            let (a, b) = (read(&store), read(&cold));
            let text = |v: Vec<u8>| String::from_utf8(v).unwrap();
            if file == "run.csv" {
                let d = csv_difference(&text(a), &text(b)).unwrap();
                assert!(d.keys().all(|c| is_timing_column(c)), "{}: {d:?}", t.label);
            } else if file == "run.toml" {
                let d = toml_difference(&text(a), &text(b)).unwrap();
                assert!(d.iter().all(|k| is_timing_column(k)), "{}: {d:?}", t.label);
            } else {
                assert!(a == b, "{} {}: {file} differs", t.stage.name(), t.label);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&store.root);
    let _ = std::fs::remove_dir_all(&cold.root);
}

#[test]
fn a_series_cut_from_a_longer_run_is_the_series_of_a_run_of_its_own_window() {
    // Fig. 3(d) to 0.01 (3 strains) alone, and with Fig. 5's inset taking the same networks
    // and kappa to the end: K and B at its last strain are the one-sided differences of its
    // own strains either way, so the series are the same bytes.
    let short = buckling_to("buckling_gamma_max = 0.01\n");
    let with_inset = format!(
        "{short}\n[profiles.tiny.figures.fig5]\ndensity = 8.0\nkappas = [1e-3]\ninset_kappa = 1e-4\ninset_densities = [8.0]\n"
    );
    let series = |text: &str, figures: &[&str], name: &str| -> String {
        let (_, plan) = plan_of(text, figures);
        let store = Store::new(scratch(name));
        let out = execute(&plan, &store, 2, &quiet);
        assert_eq!(out.failed(), 0);
        let (t, m) = plan
            .tasks
            .iter()
            .zip(&out.manifests)
            .find(|(t, _)| t.stage == StageId::Collapse && t.label.contains("kappa=1e-4 3 strains"))
            .expect("the buckling point");
        let m = m.as_ref().unwrap();
        let text = std::fs::read_to_string(store.dir(t.stage.name(), &m.key).join("series.csv"));
        let _ = std::fs::remove_dir_all(&store.root);
        text.unwrap()
    };
    let alone = series(&short, &["fig3"], "cut-alone");
    let shared = series(&with_inset, &["fig3", "fig5"], "cut-shared");
    assert_eq!(alone.lines().count(), 4, "{alone}");
    assert_eq!(alone, shared);
}

#[test]
fn one_figure_of_a_manifest_is_audited_on_the_runs_the_manifest_has() {
    // Fig. 3(d) alone would take its kappa = 1e-4 runs to 0.01; with Fig. 5's inset in the
    // manifest they go to the end. Auditing Fig. 3 alone recomputes the manifest's runs.
    let text = format!(
        "{}\n[profiles.tiny.figures.fig5]\ndensity = 8.0\nkappas = [1e-3]\ninset_kappa = 1e-4\ninset_densities = [8.0]\n",
        buckling_to("buckling_gamma_max = 0.01\n")
    );
    let (profile, plan) = plan_of(&text, &["fig3", "fig5"]);
    let store = Store::new(scratch("audit-one-cache"));
    let outcome = execute(&plan, &store, 2, &quiet);
    assert_eq!(outcome.failed(), 0);
    let out = scratch("audit-one-figs");
    let path = publish("tiny", &profile, &plan, &outcome, &store, &out).unwrap();
    let manifest = AuditManifest::load(&path).unwrap();
    let scratch_store = Store::new(scratch("audit-one-scratch"));
    let lines = audit(
        &manifest,
        Some("fig3"),
        None,
        &scratch_store,
        Some(&store),
        2,
        &quiet,
    )
    .unwrap();
    assert!(lines
        .iter()
        .any(|l| l.label.contains("kappa=1e-4") && l.label.contains("(5 strains)")));
    for l in &lines {
        assert!(l.matched, "{} {}: {}", l.stage, l.label, l.detail);
    }
    for d in [&store.root, &out, &scratch_store.root] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn status_measures_each_scene_to_its_own_strains_and_each_artifact_once() {
    // Fig. 3(d) needs the kappa = 1e-4 runs to 0.01 (3 strains), Fig. 5's inset to the end
    // (5): Fig. 3 is charged the first 3 strains' seconds of those runs, Fig. 5 all 5, the
    // total each run once.
    let text = format!(
        "{}\n[profiles.tiny.figures.fig5]\ndensity = 8.0\nkappas = [1e-3]\ninset_kappa = 1e-4\ninset_densities = [8.0]\n",
        buckling_to("buckling_gamma_max = 0.01\n")
    );
    let (profile, plan) = plan_of(&text, &["fig3", "fig5"]);
    let store = Store::new(scratch("status-cache"));
    let before = mikado::pipeline::status::Status::of(&plan, &store);
    assert_eq!(before.total_seconds(), 0.0);
    let model = mikado::pipeline::cost::CostModel::builtin();
    assert!(before
        .scenes(&plan, &profile, &model)
        .iter()
        .all(|s| s.seconds == 0.0 && s.cached_measured == 0.0 && s.estimated > 0.0));
    let outcome = execute(&plan, &store, 2, &quiet);
    assert_eq!(outcome.failed(), 0);
    let status = mikado::pipeline::status::Status::of(&plan, &store);
    // The kappa = 1e-4 runs, read independently: their per-strain seconds.
    let mut first3 = 0.0;
    let mut all5 = 0.0;
    let mut shear_total = 0.0;
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if t.stage != StageId::Shear {
            continue;
        }
        let dir = store.dir("shear", &m.as_ref().unwrap().key);
        let (_, rows) = mikado::shear::run_files::read_run(&dir.join("run.csv")).unwrap();
        let s: Vec<f64> = rows.iter().map(|r| r.seconds).collect();
        shear_total += s.iter().sum::<f64>();
        if t.label.contains("kappa=1e-4") {
            assert_eq!(s.len(), 5, "{}", t.label);
            first3 += s[..3].iter().sum::<f64>();
            all5 += s.iter().sum::<f64>();
        }
    }
    // The kappa = 1e-3 runs at L/l_c = 8 (both scenes' main panels, and Fig. 3's G0 inset
    // to 3 strains: the same runs), whole; each scene's other artifacts as built.
    let mut main = 0.0;
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if t.stage == StageId::Shear && t.label.contains("kappa=1e-3") {
            let dir = store.dir("shear", &m.as_ref().unwrap().key);
            let (_, rows) = mikado::shear::run_files::read_run(&dir.join("run.csv")).unwrap();
            main += rows.iter().map(|r| r.seconds).sum::<f64>();
        }
    }
    let built = |scene: &str| -> f64 {
        plan.tasks
            .iter()
            .zip(&outcome.manifests)
            .filter(|(t, _)| t.stage != StageId::Shear && t.figures.iter().any(|f| f == scene))
            .map(|(_, m)| m.as_ref().unwrap().seconds)
            .sum()
    };
    let scenes = status.scenes(&plan, &profile, &model);
    // The cost model prices each scene's runs to its own strains, cached or not: Fig. 3's
    // kappa = 1e-4 runs to 3 strains cost less than Fig. 5's to 5; once cached, the
    // estimate of what is cached is the whole estimate, and the measured the runs' seconds.
    let priced = |name: &str| -> f64 {
        let s = scenes.iter().find(|s| s.cost.scene == name).unwrap();
        s.cost
            .runs
            .iter()
            .map(|&(i, points)| plan.run_seconds(&model, i, points).unwrap())
            .sum()
    };
    for s in &scenes {
        let close = (s.estimated - priced(&s.cost.scene)).abs() <= 1e-9 * s.estimated;
        assert!(
            close && s.cached_estimated == s.estimated,
            "{}",
            s.cost.scene
        );
        assert!(s.cached_measured > 0.0, "{}", s.cost.scene);
    }
    let fig3_1e4 = |name: &str| -> f64 {
        let s = scenes.iter().find(|s| s.cost.scene == name).unwrap();
        s.cost
            .runs
            .iter()
            .filter(|&&(i, _)| plan.tasks[i].label.contains("kappa=1e-4"))
            .map(|&(i, points)| plan.run_seconds(&model, i, points).unwrap())
            .sum()
    };
    assert!(fig3_1e4("fig3") < fig3_1e4("fig5"));
    let of = |name: &str| {
        scenes
            .iter()
            .find(|s| s.cost.scene == name)
            .unwrap()
            .seconds
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
    assert!(first3 < all5);
    assert!(
        close(of("fig3"), main + first3 + built("fig3")),
        "{} {}",
        of("fig3"),
        main + first3 + built("fig3")
    );
    assert!(
        close(of("fig5"), main + all5 + built("fig5")),
        "{} {}",
        of("fig5"),
        main + all5 + built("fig5")
    );
    let others: f64 = plan
        .tasks
        .iter()
        .zip(&outcome.manifests)
        .filter(|(t, _)| t.stage != StageId::Shear)
        .map(|(_, m)| m.as_ref().unwrap().seconds)
        .sum();
    assert!(close(status.total_seconds(), shear_total + others));
    let _ = std::fs::remove_dir_all(&store.root);
}

/// Fig. 6 has no shear runs of its own: its cost in `status` is its benchmarks' price by
/// their work budgets, and once built its measured seconds are those of its benchmark
/// tasks, read here from their manifests; the "all" row counts the price too.
#[test]
fn status_prices_a_scene_of_benchmarks_by_their_budgets_and_measures_their_builds() {
    let (profile, plan) = plan_of(TINY, &["fig6"]);
    let store = Store::new(scratch("status-bench"));
    let model = mikado::pipeline::cost::CostModel::builtin();
    let fig6 = |s: &mikado::pipeline::status::Status| {
        let scenes = s.scenes(&plan, &profile, &model);
        let f = scenes.into_iter().find(|s| s.cost.scene == "fig6").unwrap();
        (
            f.budgeted,
            f.estimated,
            f.cached_estimated,
            f.cached_measured,
        )
    };
    let benches: Vec<usize> = (0..plan.tasks.len())
        .filter(|&i| plan.tasks[i].stage == StageId::Bench)
        .collect();
    assert!(!benches.is_empty());
    let price: f64 = benches
        .iter()
        .map(|&i| plan.budget_seconds(&model, i).unwrap())
        .sum();
    let before = mikado::pipeline::status::Status::of(&plan, &store);
    let (n, estimated, ce, cm) = fig6(&before);
    assert_eq!(n, benches.len());
    assert!(
        price > 0.0 && (estimated - price).abs() <= 1e-9 * price,
        "{estimated} {price}"
    );
    assert_eq!((ce, cm), (0.0, 0.0));
    let all = |s: &mikado::pipeline::status::Status| {
        let table = s.cost_table(&plan, &profile, &model, 2);
        let row = table
            .iter()
            .find(|l| l.starts_with("all "))
            .unwrap()
            .clone();
        row.split_whitespace()
            .nth(3)
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let hours = (plan.estimated_seconds(&model) + price) / 3600.0;
    assert!(
        (all(&before) - hours).abs() <= 0.005 + 1e-9,
        "{} {hours}",
        all(&before)
    );
    let outcome = execute(&plan, &store, 2, &quiet);
    assert_eq!(outcome.failed(), 0);
    let built: f64 = benches
        .iter()
        .map(|&i| outcome.manifests[i].as_ref().unwrap().seconds)
        .sum();
    let after = mikado::pipeline::status::Status::of(&plan, &store);
    let (_, estimated_after, ce, cm) = fig6(&after);
    assert_eq!(estimated_after, estimated);
    assert!((ce - price).abs() <= 1e-9 * price, "{ce} {price}");
    assert!(
        built > 0.0 && (cm - built).abs() <= 1e-9 * built,
        "{cm} {built}"
    );
    let _ = std::fs::remove_dir_all(&store.root);
}

#[test]
fn runs_of_single_figures_merge_into_one_manifest_and_another_configuration_is_refused() {
    let dir = scratch("merge");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let (cache, out) = (dir.join("cache"), dir.join("figures"));
    for fig in ["fig2", "fig1"] {
        let o = mikado_run(&config, &cache, &out, &["--figure", fig])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // The gallery shows both, in drawing order, each with its caption.
    let gallery = std::fs::read_to_string(out.join("README.md")).unwrap();
    let (one, two) = (
        gallery.find("![fig1](fig1.svg)").unwrap(),
        gallery.find("![fig2](fig2.svg)").unwrap(),
    );
    assert!(one < two, "{gallery}");
    let caption = std::fs::read_to_string(out.join("fig2.md")).unwrap();
    assert!(gallery.contains(caption.trim_end()), "{gallery}");
    // The gallery is in the manifest: an edit of it is reported.
    let m = AuditManifest::load(&out.join("audit.toml")).unwrap();
    assert!(check_published(&m, &out, None).iter().all(|l| l.matched));
    std::fs::write(out.join("README.md"), format!("{gallery}edited\n")).unwrap();
    let lines = check_published(&m, &out, None);
    assert!(
        lines.iter().any(|l| l.label == "gallery" && !l.matched),
        "{lines:?}"
    );
    // The battery's case: a note added to the gallery is the user's; a run into the
    // folder refuses, naming it, and keeps it.
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("README.md") && err.contains("gallery changed"),
        "{err}"
    );
    assert!(std::fs::read_to_string(out.join("README.md"))
        .unwrap()
        .ends_with("edited\n"));
    std::fs::write(out.join("README.md"), &gallery).unwrap();
    // The battery's missed tampers: the manifest's profile name or tool version edited
    // (its files untouched) is reported, by the gallery it no longer matches and by the
    // version this tool is; so is a figure dropped from its list.
    // The entries are checked against the plan of the manifest's own configuration (no
    // recomputation): a parameter, label or key edited, an entry deleted, a figure dropped
    // from the list while its entries stay.
    fn entry<'a>(
        m: &'a mut AuditManifest,
        stage: &str,
    ) -> &'a mut mikado::pipeline::audit::AuditEntry {
        m.artifacts.iter_mut().find(|a| a.stage == stage).unwrap()
    }
    let edits: [(&[&str], fn(&mut AuditManifest)); 9] = [
        (&["gallery"], |m| m.profile = "paper".into()),
        (&["tool_version"], |m| m.tool_version = "9.9.9".into()),
        (&["gallery", "entries"], |m| {
            m.figures.retain(|f| f != "fig1")
        }),
        (&["entries"], |m| {
            let e = entry(m, "shear");
            e.params = e.params.replacen("kappa = 0.001", "kappa = 0.002", 1);
            assert!(e.params.contains("kappa = 0.002"));
        }),
        (&["entries"], |m| entry(m, "plot").label.push_str(" FORGED")),
        (&["entries"], |m| entry(m, "collapse").key = "0".repeat(64)),
        (&["entries"], |m| {
            m.artifacts
                .retain(|a| a.stage != "plot" || a.label != "fig2")
        }),
        (&["entries"], |m| {
            m.artifacts.retain(|a| a.stage != "observe")
        }),
        // The battery's duplicated entry: an artifact listed twice.
        (&["entries"], |m| {
            let copy = entry(m, "shear").clone();
            m.artifacts.push(copy);
        }),
    ];
    for (i, (labels, edit)) in edits.into_iter().enumerate() {
        let mut t = m.clone();
        edit(&mut t);
        let lines = check_published(&t, &out, None);
        let bad: Vec<&str> = lines
            .iter()
            .filter(|l| !l.matched)
            .map(|l| l.label.as_str())
            .collect();
        assert_eq!(bad, labels, "edit {i}: {lines:?}");
    }
    let mut twice = m.clone();
    let copy = entry(&mut twice, "shear").clone();
    twice.artifacts.push(copy);
    let lines = check_published(&twice, &out, None);
    assert!(
        lines
            .iter()
            .any(|l| l.label == "entries" && l.detail.contains("repeat an earlier entry")),
        "{lines:?}"
    );
    // Where the cache the manifest was made from is at hand, each entry is its artifact
    // there: an output hash or a summary edited in the manifest alone shows.
    let store = mikado::pipeline::store::Store::new(&cache);
    let line = |m: &AuditManifest| check_against_cache(m, None, &store).unwrap();
    assert!(line(&m).matched, "{:?}", line(&m));
    // A run's hash of its file with wall times, not the cached copy's, beside the same
    // timing-free hash: another build (rebuilt since, or recomputed into this cache), told
    // and not a fault.
    let mut other = m.clone();
    *entry(&mut other, "shear")
        .outputs
        .get_mut("run.csv")
        .unwrap() = "0".repeat(64);
    let told = line(&other);
    assert!(
        told.matched && told.detail.contains("another build"),
        "{told:?}"
    );
    let edits: [fn(&mut AuditManifest); 5] = [
        |m| {
            let e = entry(m, "collapse");
            let sha = e.outputs.values_mut().next().unwrap();
            *sha = "0".repeat(64);
        },
        // The battery's t27 and t47: a run's timing-free hash edited, or removed.
        |m| {
            let e = entry(m, "shear");
            *e.content.get_mut("run.csv").unwrap() = "0".repeat(64);
        },
        |m| entry(m, "shear").content.clear(),
        |m| entry(m, "shear").summary = "5 steps, 5 not converged, 0.1 s of minimization".into(),
        |m| {
            entry(m, "plot").outputs.remove("fig2.csv");
        },
    ];
    for (i, edit) in edits.into_iter().enumerate() {
        let mut t = m.clone();
        edit(&mut t);
        assert!(!line(&t).matched, "edit {i}: {:?}", line(&t));
    }
    // A shear run's summary differs between builds in its wall-clock time alone.
    let mut t = m.clone();
    let e = entry(&mut t, "shear");
    e.summary = e.summary.replace(" s of", "9 s of");
    assert!(line(&t).matched, "{:?}", line(&t));
    // A configuration that no longer declares a published figure (fig1): refused before
    // anything is computed, and not told to "run every figure", which would not redraw it;
    // one that still declares them all, with --figure, is.
    let fig1 = "[profiles.tiny.figures.fig1]\ndensity = 8.0\nkappa = 1e-3\ngamma = 0.1\n";
    assert!(TINY.contains(fig1));
    let other = dir.join("other.toml");
    for (text, figure, said) in [
        (
            TINY.replace(fig1, ""),
            None,
            "this configuration does not, so this run cannot redraw them",
        ),
        (
            TINY.replace(fig1, ""),
            Some("fig2"),
            "this configuration does not, so this run cannot redraw them",
        ),
        (
            TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-6]"),
            Some("fig2"),
            "Run every figure (no --figure)",
        ),
    ] {
        std::fs::write(&other, text).unwrap();
        let args: Vec<&str> = figure.iter().flat_map(|f| ["--figure", *f]).collect();
        let o = mikado_run(&other, &cache, &out, &args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && e.contains(said) && e.contains("fig1"),
            "{e}"
        );
    }
    // Nothing of a user's is written into the tool's own folders, whose files the cache or
    // the audit vouches for (the battery's x01, x04-x06, x08, r44): a network, a drawing or
    // a run into the published folder or the cache, a cache in the published folder.
    let net = dir.join("net");
    let mikado = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mikado"))
            .args(args)
            .output()
            .unwrap()
    };
    let gen = |to: &Path| {
        mikado(&[
            "generate".as_ref(),
            "--width".as_ref(),
            "2".as_ref(),
            "--length".as_ref(),
            "1".as_ref(),
            "--density".as_ref(),
            "8".as_ref(),
            "--out".as_ref(),
            to.as_os_str(),
        ])
    };
    assert!(gen(&net).status.success());
    let run_key = std::fs::read_dir(cache.join("shear"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.join("manifest.toml").is_file())
        .unwrap();
    let fig2 = std::fs::read(out.join("fig2.svg")).unwrap();
    let before = std::fs::read(run_key.join("run.csv")).unwrap();
    for (o, said) in [
        (gen(&out.join("net")), "is a published folder"),
        (gen(&cache), "is a cache"),
        (
            mikado(&[
                "draw".as_ref(),
                "--network".as_ref(),
                net.as_os_str(),
                "--out".as_ref(),
                out.join("fig2.svg").as_os_str(),
                "--force".as_ref(),
            ]),
            "is a published folder",
        ),
        (
            mikado(&[
                "shear".as_ref(),
                "--network".as_ref(),
                net.as_os_str(),
                "--kappa".as_ref(),
                "1e-3".as_ref(),
                "--steps".as_ref(),
                "3".as_ref(),
                "--force".as_ref(),
                "--out".as_ref(),
                run_key.join("run.csv").as_os_str(),
            ]),
            "is a cache artifact",
        ),
        // A benchmark table neither (the day's review: bench --out could).
        (
            mikado(&[
                "bench".as_ref(),
                "--only".as_ref(),
                "minimize".as_ref(),
                "--width".as_ref(),
                "2".as_ref(),
                "--density".as_ref(),
                "8".as_ref(),
                "--work-limit".as_ref(),
                "50".as_ref(),
                "--force".as_ref(),
                "--out".as_ref(),
                run_key.join("run.csv").as_os_str(),
            ]),
            "is a cache artifact",
        ),
        (
            mikado_run(&config, &out, &dir.join("o2"), &["--figure", "fig2"])
                .output()
                .unwrap(),
            "is a published folder",
        ),
    ] {
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(said), "{said}: {e}");
    }
    assert_eq!(std::fs::read(out.join("fig2.svg")).unwrap(), fig2);
    assert_eq!(std::fs::read(run_key.join("run.csv")).unwrap(), before);
    assert!(!out.join("shear").exists() && !out.join("net").exists());
    // A README.md of the user's in --out is not replaced: nothing is published there.
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("README.md"), "my notes\n").unwrap();
    let o = mikado_run(&config, &cache, &mine, &["--figure", "fig2"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("README.md") && e.contains("gallery"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("README.md")).unwrap(),
        "my notes\n"
    );
    assert!(!mine.join("fig2.svg").exists());
    // Nor a directory of that name (the battery's: moved to a hidden .README.md.old.PID/ and
    // never restored).
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(theirs.join("README.md")).unwrap();
    std::fs::write(theirs.join("README.md").join("notes.txt"), "mine\n").unwrap();
    let o = mikado_run(&config, &cache, &theirs, &["--figure", "fig2"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("README.md"), "{e}");
    let left: Vec<_> = std::fs::read_dir(&theirs)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("README.md")]);
    assert_eq!(
        std::fs::read_to_string(theirs.join("README.md").join("notes.txt")).unwrap(),
        "mine\n"
    );
    // The battery's data loss: a table of the user's where a figure file goes, a link there,
    // a foreign audit.toml, and a published file changed since: each refused by name before
    // anything is computed, and kept as it was.
    let cases: [(&str, &dyn Fn(&Path), &str); 5] = [
        (
            // Refused before anything is computed or locked: no .publish.lock left.
            "directory",
            &|d: &Path| std::fs::create_dir(d.join("fig2.svg")).unwrap(),
            "fig2.svg: a directory where the figure file goes",
        ),
        (
            "user-table",
            &|d: &Path| std::fs::write(d.join("fig2.csv"), "mine\n").unwrap(),
            "fig2.csv: a file the folder's audit.toml does not list",
        ),
        (
            "user-link",
            &|d: &Path| {
                std::fs::write(d.join("precious.csv"), "mine\n").unwrap();
                std::os::unix::fs::symlink(d.join("precious.csv"), d.join("fig2.csv")).unwrap();
            },
            "fig2.csv: a link",
        ),
        (
            "user-manifest",
            &|d: &Path| std::fs::write(d.join("audit.toml"), "x = 1\n").unwrap(),
            "audit.toml: not this tool's audit manifest",
        ),
        (
            "edited",
            &|d: &Path| {
                for f in std::fs::read_dir(&out).unwrap() {
                    let f = f.unwrap();
                    std::fs::copy(f.path(), d.join(f.file_name())).unwrap();
                }
                let csv = std::fs::read_to_string(d.join("fig2.csv")).unwrap();
                std::fs::write(d.join("fig2.csv"), format!("{csv}1,2,3,4,5,6\n")).unwrap();
            },
            "fig2.csv: changed since it was published",
        ),
    ];
    // Every file of a folder with its bytes, by name.
    let listing = |d: &Path| -> Vec<(std::ffi::OsString, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                let bytes = match e.path().is_dir() {
                    true => b"a directory".to_vec(),
                    false => std::fs::read(e.path()).unwrap(),
                };
                (e.file_name(), bytes)
            })
            .collect();
        v.sort();
        v
    };
    for (name, make, why) in cases {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        make(&d);
        let before = listing(&d);
        let o = mikado_run(&config, &cache, &d, &["--figure", "fig2"])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(why), "{name}: {e}");
        assert_eq!(before, listing(&d), "{name}: the folder was changed");
    }
    // The battery's: --out as the cache or inside it wrote the figures among the artifacts.
    for inside in [cache.clone(), cache.join("shear")] {
        let o = mikado_run(&config, &cache, &inside, &["--figure", "fig2"])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && e.contains("outside the cache"),
            "{e}"
        );
        assert!(!inside.join("fig2.svg").exists());
    }
    // Each figure as PDF beside its SVG, in the manifest with it.
    for fig in ["fig1", "fig2"] {
        let pdf = std::fs::read(out.join(format!("{fig}.pdf"))).unwrap();
        assert!(pdf.starts_with(b"%PDF-"), "{fig}");
    }
    // Both figures stay audited, each artifact listed once.
    let m = AuditManifest::load(&out.join("audit.toml")).unwrap();
    assert!(m.figures.contains(&"fig1".to_string()) && m.figures.contains(&"fig2".to_string()));
    let mut keys: Vec<&str> = m.artifacts.iter().map(|a| a.key.as_str()).collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), n);
    assert!(m
        .artifacts
        .iter()
        .any(|a| a.stage == "plot" && a.outputs.contains_key("fig2.pdf")));
    let published = check_published(&m, &out, None);
    for fig in ["fig1", "fig2"] {
        assert!(
            published.iter().any(|l| l.label == fig && l.matched),
            "{published:?}"
        );
    }
    // An entry of fig2 the plan no longer has (a stage version changed since) goes when fig2
    // is published again; fig1's entries stay.
    let mut stale = m.clone();
    let mut gone = stale
        .artifacts
        .iter()
        .find(|a| a.figures == ["fig2"])
        .unwrap()
        .clone();
    gone.key = "0".repeat(64);
    stale.artifacts.push(gone);
    std::fs::write(out.join("audit.toml"), toml::to_string(&stale).unwrap()).unwrap();
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = AuditManifest::load(&out.join("audit.toml")).unwrap();
    assert!(again.artifacts.iter().all(|a| a.key != "0".repeat(64)));
    assert_eq!(again.artifacts.len(), m.artifacts.len());
    // An old entry that published fig2's files, listed under a figure not redrawn: two
    // entries for one file are reported, and republishing fig2 leaves one.
    let mut twice = again.clone();
    let mut old_plot = twice
        .artifacts
        .iter()
        .find(|a| a.stage == "plot" && a.figures == ["fig2"])
        .unwrap()
        .clone();
    old_plot.key = "1".repeat(64);
    old_plot.figures = vec!["fig1".into()];
    old_plot
        .outputs
        .values_mut()
        .for_each(|h| *h = "2".repeat(64));
    twice.artifacts.push(old_plot);
    let lines = check_published(&twice, &out, None);
    assert!(
        lines
            .iter()
            .any(|l| !l.matched && l.detail.contains("2 entries of the manifest publish it")),
        "{lines:?}"
    );
    std::fs::write(out.join("audit.toml"), toml::to_string(&twice).unwrap()).unwrap();
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let once = AuditManifest::load(&out.join("audit.toml")).unwrap();
    assert!(once.artifacts.iter().all(|a| a.key != "1".repeat(64)));
    assert!(check_published(&once, &out, None).iter().all(|l| l.matched));
    // A one-figure artifact is the whole profile's: the full run finds fig2's cached.
    let (_, whole) = plan_of(TINY, &[]);
    let (_, part) = plan_of(TINY, &["fig2"]);
    assert!(part
        .tasks
        .iter()
        .all(|t| whole.tasks.iter().any(|w| w.key == t.key)));
    // Another configuration of the profile, one figure: refused before computing, naming
    // the figures it would leave unaudited.
    std::fs::write(
        &config,
        TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-6]"),
    )
    .unwrap();
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig2"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("fig1") && e.contains("--out"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_publish_that_cannot_complete_leaves_the_old_figures_and_no_staged_files() {
    let dir = scratch("publish");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let (cache, out) = (dir.join("cache"), dir.join("figures"));
    let o = mikado_run(&config, &cache, &out, &[]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = |name: &str| std::fs::read(out.join(name)).unwrap();
    let (fig2, manifest) = (before("fig2.csv"), before("audit.toml"));
    // Another kappa (fig2 and fig4 change), and a directory where claims.md goes.
    std::fs::write(
        &config,
        TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-6]"),
    )
    .unwrap();
    let claims = before("claims.md");
    std::fs::remove_file(out.join("claims.md")).unwrap();
    std::fs::create_dir(out.join("claims.md")).unwrap();
    let o = mikado_run(&config, &cache, &out, &[]).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("claims.md"), "{e}");
    assert_eq!(before("fig2.csv"), fig2, "fig2.csv replaced");
    assert_eq!(before("audit.toml"), manifest, "audit.toml replaced");
    // Nothing staged or set aside is left in the folder.
    let hidden = || -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        v.sort();
        v
    };
    assert_eq!(hidden(), vec![PUBLISH_LOCK], "{:?}", hidden());
    // What publishes killed part way leave (pids above any Linux pid), swept by the next
    // under the folder's lock. One killed while renaming (its manifest still staged) had
    // put a new fig2.csv in: the old one goes back. One killed after its manifest was in:
    // its set-aside copy is removed, unless its file is missing (never lost). Staged files
    // and their temporaries go; a user's hidden file is not touched.
    std::fs::remove_dir(out.join("claims.md")).unwrap();
    std::fs::write(out.join("claims.md"), claims).unwrap();
    std::fs::write(&config, TINY).unwrap();
    let (renaming, finished) = (999_999_998, 999_999_999);
    let (fig1, fig2) = (before("fig1.svg"), before("fig2.csv"));
    std::fs::rename(
        out.join("fig2.csv"),
        out.join(format!(".fig2.csv.old.{renaming}")),
    )
    .unwrap();
    std::fs::rename(
        out.join("fig1.svg"),
        out.join(format!(".fig1.svg.old.{finished}")),
    )
    .unwrap();
    for name in [
        "fig2.csv".to_string(),
        format!(".audit.toml.publish.{renaming}"),
        format!(".fig4.svg.publish.{renaming}"),
        format!("..fig4.csv.publish.{renaming}.tmp.{renaming}"),
        format!(".fig4.csv.old.{finished}"),
        ".notes.old.123".to_string(),
    ] {
        std::fs::write(out.join(name), "left by a killed publish").unwrap();
    }
    // An interrupted publish is a state the tool names: the audit (files alone) and
    // `status` say so, with the process.
    let m = AuditManifest::load(&out.join("audit.toml")).unwrap();
    let lines = check_published(&m, &out, None);
    let named = lines
        .iter()
        .find(|l| l.label == "interrupted publish")
        .unwrap_or_else(|| panic!("{lines:?}"));
    assert!(
        !named.matched && named.detail.contains(&renaming.to_string()),
        "{named:?}"
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_mikado"))
        .args(["status", "--profile", "tiny", "-q", "--config"])
        .arg(&config)
        .arg("--cache")
        .arg(&cache)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("interrupted publish"), "{said}");
    // A run of another configuration, refused for the figures it would leave unaudited,
    // still finishes or undoes the killed publish first (the battery's: refused, unrepaired).
    std::fs::write(
        &config,
        TINY.replace("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-6]"),
    )
    .unwrap();
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig4"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("interrupted publish"),
        "{e}"
    );
    std::fs::write(&config, TINY).unwrap();
    // Fig. 4 alone: the sweep does not depend on what this publish writes.
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig4"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        before("fig2.csv"),
        fig2,
        "the old fig2.csv was not put back"
    );
    assert_eq!(
        before("fig1.svg"),
        fig1,
        "the set-aside fig1.svg was not put back"
    );
    let left = hidden();
    assert_eq!(left, vec![".notes.old.123", PUBLISH_LOCK], "{left:?}");
    let files = check_published(
        &AuditManifest::load(&out.join("audit.toml")).unwrap(),
        &out,
        None,
    );
    assert!(files.iter().all(|l| l.matched), "{files:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn progress_lines_reach_a_log_that_is_not_a_terminal_unless_quiet() {
    let dir = scratch("progress");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let run = |quiet: bool| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_mikado"));
        c.args(["run", "--profile", "tiny", "--figure", "fig2"]);
        if quiet {
            c.arg("-q");
        }
        let cache = dir.join(if quiet { "cache-q" } else { "cache" });
        c.arg("--config")
            .arg(&config)
            .arg("--cache")
            .arg(cache)
            .arg("--out")
            .arg(dir.join(if quiet { "out-q" } else { "out" }));
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    // stderr is a pipe here, as in `make quick > log 2>&1`.
    let log = run(false);
    for stage in ["generate", "shear", "observe", "collapse", "plot"] {
        assert!(log.contains(&format!("[{stage} 1/")), "{stage}: {log}");
    }
    let quiet = run(true);
    assert!(!quiet.contains("[shear 1/"), "{quiet}");
    // --quiet is one line: the summary and where the figures are (the battery's 3 lines).
    assert_eq!(quiet.lines().count(), 1, "{quiet}");
    assert!(
        quiet.contains("computed") && quiet.contains("figures in"),
        "{quiet}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A folder published before Figs. 6 and 8 were one artifact per kappa holds one benchmark
/// entry for all kappas: its audit says the tool now plans it as several artifacts (not that
/// the entry was edited, nor that the columns are missing).
#[test]
fn an_entry_this_tool_plans_as_one_artifact_per_kappa_is_told_as_such() {
    let dir = scratch("split");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, TINY).unwrap();
    let (cache, out) = (dir.join("cache"), dir.join("figures"));
    let o = mikado_run(&config, &cache, &out, &["--figure", "fig6"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = AuditManifest::load(&out.join("audit.toml")).unwrap();
    assert!(check_published(&m, &out, None).iter().all(|l| l.matched));
    // The two columns' entries as the one entry an earlier build wrote.
    let mut old = m.clone();
    let columns: Vec<_> = old
        .artifacts
        .iter()
        .filter(|a| a.stage == "bench")
        .cloned()
        .collect();
    assert_eq!(columns.len(), 2);
    old.artifacts.retain(|a| a.stage != "bench");
    let mut whole = columns[0].clone();
    whole.label = mikado::scene::of_all_kappas(&whole.label).to_string();
    whole.key = "1".repeat(64);
    old.artifacts.push(whole);
    let lines = check_published(&old, &out, None);
    let entries = lines.iter().find(|l| l.label == "entries").unwrap();
    assert!(!entries.matched, "{lines:?}");
    let said = format!("{lines:?}");
    assert!(
        said.contains("plans as several artifacts, one per kappa"),
        "{said}"
    );
    assert!(
        !said.contains("not in the manifest") && !said.contains("does not plan"),
        "{said}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
