//! The resolution axis: a figure's own `midpoints`, Fig. 9 across resolutions, and the
//! sharing of networks and runs between scenes at one resolution.

#[macro_use]
mod common;
mod referee;

use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::plan::{Plan, Work};
use mikado::pipeline::store::Store;
use mikado::pipeline::{execute, publish};
use std::path::Path;

const TINY: &str = concat!(
    tiny_profile!(),
    r#"save_states = []

[profiles.tiny.figures.fig2]
density = 8.0
kappas = [1e-3, 1e-5]
"#
);

const FIG9: &str = r#"
[profiles.tiny.figures.fig9]
density = 8.0
kappas = [1e-3, 1e-5]
midpoints = [1, 2, 3]
"#;

fn plan(text: &str) -> Result<Plan, String> {
    let file = PipelineFile::parse(text, Path::new("test.toml")).map_err(|e| e.to_string())?;
    let p = file.profiles["tiny"].clone();
    Plan::new("tiny", &p, &[]).map_err(|e| e.to_string())
}

/// The midpoints of each collapse artifact, by figure.
fn point_midpoints(plan: &Plan, figure: &str) -> Vec<u32> {
    plan.tasks
        .iter()
        .filter(|t| t.figures.iter().any(|f| f == figure))
        .filter_map(|t| match &t.work {
            Work::Collapse(spec) => Some(spec.midpoints),
            _ => None,
        })
        .collect()
}

#[test]
fn a_figure_at_its_own_resolution_runs_its_networks_there_and_leaves_the_others_alone() {
    let base = plan(TINY).unwrap();
    let with_fig4 =
        format!("{TINY}\n[profiles.tiny.figures.fig4]\ndensity = 8.0\nkappas = [1e-3, 1e-5]\n");
    let at_one = plan(&with_fig4).unwrap();
    let fine = plan(&format!("{with_fig4}midpoints = 2\n")).unwrap();
    // Fig. 4 at m = 2, Fig. 2 still at the profile's m = 1.
    assert!(point_midpoints(&fine, "fig4").iter().all(|&m| m == 2));
    assert!(!point_midpoints(&fine, "fig4").is_empty());
    assert!(point_midpoints(&fine, "fig2").iter().all(|&m| m == 1));
    let nets = |p: &Plan| -> Vec<u32> {
        p.tasks
            .iter()
            .filter_map(|t| match &t.work {
                Work::Generate(g) => Some(g.midpoints),
                _ => None,
            })
            .collect()
    };
    assert!(nets(&fine).contains(&2) && nets(&fine).contains(&1));
    // The profile's resolution named explicitly is the same plan, key for key; Fig. 2's
    // artifacts keep their keys whatever Fig. 4's resolution.
    let explicit = plan(&format!("{with_fig4}midpoints = 1\n")).unwrap();
    let keys = |p: &Plan| p.tasks.iter().map(|t| t.key.clone()).collect::<Vec<_>>();
    assert_eq!(keys(&explicit), keys(&at_one));
    for t in base.tasks.iter().filter(|t| t.figures == ["fig2"]) {
        assert!(fine.tasks.iter().any(|f| f.key == t.key), "{}", t.label);
    }
    // Bad values name the key.
    for bad in ["0", "17", "1.5", "\"two\""] {
        let e = plan(&format!("{with_fig4}midpoints = {bad}\n")).unwrap_err();
        assert!(e.contains("figures.fig4.midpoints"), "{bad}: {e}");
    }
}

#[test]
fn fig9_shares_the_runs_of_a_figure_at_each_resolution_and_refuses_bad_lists() {
    // Fig. 9's m = 2 points are Fig. 2's when Fig. 2 runs at m = 2 (same networks, runs,
    // window): one artifact each.
    let text = format!("{TINY}midpoints = 2\n{FIG9}");
    let p = plan(&text).unwrap();
    let fig2: Vec<&str> = p
        .tasks
        .iter()
        .filter(|t| matches!(t.work, Work::Collapse(_)) && t.figures.iter().any(|f| f == "fig2"))
        .map(|t| t.key.as_str())
        .collect();
    assert_eq!(fig2.len(), 2);
    for k in &fig2 {
        let t = p.tasks.iter().find(|t| t.key == *k).unwrap();
        assert!(t.figures.iter().any(|f| f == "fig9"), "{}", t.label);
    }
    for (bad, why) in [
        ("[1, 2]", "three"),
        ("[2, 3, 4]", "from 1"),
        ("[1, 3, 2]", "ascending"),
        ("[1, 2, 40]", "at most"),
        ("2", "fig9"),
    ] {
        let e = plan(&format!("{TINY}{}", FIG9.replace("[1, 2, 3]", bad))).unwrap_err();
        assert!(e.contains("figures.fig9") && e.contains(why), "{bad}: {e}");
    }
}

#[test]
fn fig9_measures_each_resolution_against_the_continuum_on_the_same_networks() {
    let text = format!("{TINY}{FIG9}");
    let file = PipelineFile::parse(&text, Path::new("test.toml")).unwrap();
    let profile = file.profiles["tiny"].clone();
    let plan = Plan::new("tiny", &profile, &["fig9".to_string()]).unwrap();
    let dir = std::env::temp_dir().join(format!("mikado-resolution-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let store = Store::new(&dir.join("cache"));
    let outcome = execute(&plan, &store, 2, &|_| {});
    assert_eq!(outcome.failed(), 0, "{:?}", outcome.fates);
    let out = dir.join("figures");
    publish("tiny", &profile, &plan, &outcome, &store, &out).unwrap();
    for f in [
        "fig9.svg",
        "fig9.csv",
        "fig9.md",
        "fig9_convergence.csv",
        "fig9_networks.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let mut r = csv::Reader::from_path(out.join("fig9_convergence.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let at = |name: &str| h.iter().position(|c| c == name).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert!(!rows.is_empty());
    let mut resolved = 0;
    for row in &rows {
        let m: u32 = row[at("midpoints")].parse().unwrap();
        assert!((1..=3).contains(&m));
        let n: usize = row[at("networks")].parse().unwrap();
        assert_eq!(n, 2, "both networks at every resolution");
        let err: f64 = row[at("relative_error")].parse().unwrap();
        assert!(err.is_finite());
        // Against the finest m alone (no extrapolation) no resolution is called converged:
        // the approach is not measured.
        if &row[at("against")] == "finest" {
            assert!(row[at("converged_midpoints")].is_empty(), "{row:?}");
            assert!(row[at("continuum")].is_empty(), "{row:?}");
        }
        // An extrapolation's order is within the bracket it was solved on.
        if let Ok(p) = row[at("order")].parse::<f64>() {
            assert!((0.05..=12.0).contains(&p), "{p}");
            resolved += 1;
        }
    }
    assert!(resolved > 0, "no observable has a continuum estimate");
    // A referee recomputes every row from fig9_networks.csv alone.
    assert_eq!(referee::fig9(&out), rows.len());
    // G at the first strain differs between m = 1 and m = 3 at kappa = 1e-5: the
    // resolution reached the networks the runs sheared.
    let g = |m: &str| -> f64 {
        rows.iter()
            .find(|r| {
                &r[at("observable")] == "g"
                    && &r[at("regime")] == "linear"
                    && r[at("kappa")].parse::<f64>().unwrap() == 1e-5
                    && &r[at("midpoints")] == m
            })
            .map(|r| r[at("mean")].parse().unwrap())
            .unwrap()
    };
    assert!(
        (g("1") / g("3") - 1.0).abs() > 1e-6,
        "{} {}",
        g("1"),
        g("3")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_claims_judge_the_profiles_model_whatever_resolution_a_figure_draws_at() {
    let verify = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\n";
    // The midpoints of the collapse artifacts the verify artifact reads.
    let judged = |p: &Plan| -> Vec<u32> {
        let v = p
            .tasks
            .iter()
            .find(|t| t.stage == mikado::pipeline::plan::StageId::Verify)
            .unwrap();
        let mut m: Vec<u32> = v
            .inputs
            .iter()
            .filter_map(|&i| match &p.tasks[i].work {
                Work::Collapse(spec) => Some(spec.midpoints),
                _ => None,
            })
            .collect();
        m.sort();
        m.dedup();
        m
    };
    // Fig. 2 drawn at m = 2: the claims still judge m = 1 (planned for them).
    let fine = plan(&format!("{TINY}midpoints = 2\n{verify}")).unwrap();
    assert_eq!(judged(&fine), vec![1]);
    assert!(point_midpoints(&fine, "fig2").contains(&2));
    // With a converged resolution, m = 1 and that one.
    let both = plan(&format!(
        "{TINY}midpoints = 2\n{verify}converged_midpoints = 3\n"
    ))
    .unwrap();
    assert_eq!(judged(&both), vec![1, 3]);
    // Their cost alone counts the converged copies (mikado status's per-scene table).
    let cost = |text: &str| {
        let file = PipelineFile::parse(text, Path::new("test.toml")).unwrap();
        let p = file.profiles["tiny"].clone();
        let plan = Plan::new("tiny", &p, &[]).unwrap();
        let c = plan.scene_costs(&p);
        let model = mikado::pipeline::cost::CostModel::builtin();
        let runs = &c.iter().find(|c| c.scene == "claims").unwrap().runs;
        runs.iter()
            .map(|&(i, points)| plan.run_seconds(&model, i, points).unwrap())
            .sum::<f64>()
    };
    let one = cost(&format!("{TINY}{verify}"));
    let two = cost(&format!("{TINY}{verify}converged_midpoints = 3\n"));
    assert!(two > 2.0 * one, "{one} {two}");
    // ... Fig. 2's kappa = 1e-5 among them, which the claims' own runs (kappa 1e-3) lack.
    let text = format!("{TINY}{verify}converged_midpoints = 3\n");
    let file = PipelineFile::parse(&text, Path::new("test.toml")).unwrap();
    let p = file.profiles["tiny"].clone();
    let whole = Plan::new("tiny", &p, &[]).unwrap();
    let costs = whole.scene_costs(&p);
    let claims = costs.iter().find(|c| c.scene == "claims").unwrap();
    let label = |i: usize| whole.tasks[i].label.as_str();
    assert!(
        claims
            .runs
            .iter()
            .any(|&(i, _)| label(i).contains("m=3") && label(i).contains("kappa=1e-5")),
        "{:?}",
        claims
            .runs
            .iter()
            .map(|&(i, _)| label(i))
            .collect::<Vec<_>>()
    );
    // The profile's own resolution is not a second one.
    let e = plan(&format!("{TINY}{verify}converged_midpoints = 1\n")).unwrap_err();
    assert!(e.contains("verify.converged_midpoints"), "{e}");
}

#[test]
fn the_two_level_correction_runs_the_last_seeds_of_each_judged_point_at_the_finer_resolution() {
    let three = TINY.replace("seeds = [1, 2]", "seeds = [1, 2, 3]");
    let verify = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\n";
    let corrected = |c: &str| format!("{three}{verify}correction = {{ {c} }}\n");
    // The collapse artifacts the verify artifact reads: (midpoints, seeds, negative).
    let judged = |p: &Plan| -> Vec<(u32, Vec<u64>, bool)> {
        let v = p
            .tasks
            .iter()
            .find(|t| t.stage == mikado::pipeline::plan::StageId::Verify)
            .unwrap();
        v.inputs
            .iter()
            .filter_map(|&i| match &p.tasks[i].work {
                Work::Collapse(spec) => Some((spec.midpoints, spec.seeds.clone(), spec.negative)),
                _ => None,
            })
            .collect()
    };
    let p = plan(&corrected("midpoints = 2, networks = 2, max_density = 8.0")).unwrap();
    let j = judged(&p);
    let fine: Vec<_> = j.iter().filter(|t| t.0 == 2).collect();
    // Fig. 2's two kappa and the mirrored kappa's +gamma and -gamma runs, each on its
    // last two seeds; every judged point at m = 1 keeps its three.
    assert_eq!(fine.len(), 2 + 2, "{j:?}");
    assert!(fine.iter().all(|t| t.1 == vec![2, 3]), "{j:?}");
    assert!(
        fine.iter().any(|t| t.2),
        "the -gamma runs are corrected too: {j:?}"
    );
    assert!(j.iter().filter(|t| t.0 == 1).all(|t| t.1 == vec![1, 2, 3]));
    // Beyond max_density (and beyond linear response) nothing is corrected.
    let none = plan(&corrected("midpoints = 2, networks = 2, max_density = 5.0")).unwrap();
    assert!(
        judged(&none).iter().all(|t| t.0 == 1),
        "{:?}",
        judged(&none)
    );
    // Without the section the same plan less the finer runs.
    let base = plan(&format!("{three}{verify}")).unwrap();
    assert_eq!(judged(&base).len() + fine.len(), j.len());
    // Refused: one network (no spread), more than the profile's seeds, the profile's own
    // resolution, another resolution than converged_midpoints beside it.
    for (c, key) in [
        (
            "midpoints = 2, networks = 1, max_density = 8.0",
            "verify.correction.networks",
        ),
        (
            "midpoints = 2, networks = 4, max_density = 8.0",
            "verify.correction.networks",
        ),
        (
            "midpoints = 1, networks = 2, max_density = 8.0",
            "verify.correction.midpoints",
        ),
        (
            "midpoints = 2, networks = 2, max_density = 0.5",
            "verify.correction.max_density",
        ),
    ] {
        let e = plan(&corrected(c)).unwrap_err();
        assert!(e.contains(key), "{c}: {e}");
    }
    let e = plan(&format!(
        "{}converged_midpoints = 3\n",
        corrected("midpoints = 2, networks = 2, max_density = 8.0")
    ))
    .unwrap_err();
    assert!(e.contains("verify.correction.midpoints"), "{e}");
    // Beside converged_midpoints at its resolution, every network is there already: no
    // correction runs of their own.
    let both = plan(&format!(
        "{}converged_midpoints = 2\n",
        corrected("midpoints = 2, networks = 2, max_density = 8.0")
    ))
    .unwrap();
    assert!(judged(&both)
        .iter()
        .all(|t| t.0 == 1 || t.1 == vec![1, 2, 3]));
}

/// The claims table of profile text `text` run into `dir` (cache shared across calls):
/// claims.csv's rows.
fn claims_rows(text: &str, dir: &Path, out: &str) -> Vec<csv::StringRecord> {
    let file = PipelineFile::parse(text, Path::new("test.toml")).unwrap();
    let profile = file.profiles["tiny"].clone();
    let plan = Plan::new("tiny", &profile, &["claims".to_string()]).unwrap();
    let store = Store::new(&dir.join("cache"));
    let outcome = execute(&plan, &store, 2, &|_| {});
    assert_eq!(outcome.failed(), 0, "{:?}", outcome.fates);
    let out = dir.join(out);
    publish("tiny", &profile, &plan, &outcome, &store, &out).unwrap();
    let mut r = csv::Reader::from_path(out.join("claims.csv")).unwrap();
    let mut rows = vec![r.headers().unwrap().clone()];
    rows.extend(r.records().map(|x| x.unwrap()));
    rows
}

#[test]
fn the_two_level_claims_on_every_network_are_the_converged_claims_and_on_fewer_keep_the_model_rows()
{
    // Every claim's data: Figs. 2, 3, 5 and 7 besides the mirrored runs.
    let three = format!(
        "{}{}",
        TINY.replace("seeds = [1, 2]", "seeds = [1, 2, 3]"),
        r#"
[profiles.tiny.figures.fig3]
density = 8.0
kappas = [1e-3, 1e-5]
g0_densities = [8.0, 10.0]
g0_kappas = [1e-5, 1e-3]
buckling_kappa = 1e-5
buckling_densities = [8.0, 10.0]

[profiles.tiny.figures.fig5]
density = 8.0
kappas = [1e-3, 1e-5]
inset_kappa = 1e-5
inset_densities = [8.0, 10.0]

[profiles.tiny.figures.fig7]
densities = [8.0, 10.0]
kappas = [1e-5, 1e-3]
"#
    );
    let verify = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3, 1e-5]\n";
    let dir = std::env::temp_dir().join(format!("mikado-two-level-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let converged = claims_rows(
        &format!("{three}{verify}converged_midpoints = 2\n"),
        &dir,
        "converged",
    );
    let all = claims_rows(
        &format!(
            "{three}{verify}correction = {{ midpoints = 2, networks = 3, max_density = 10.0 }}\n"
        ),
        &dir,
        "all",
    );
    let some = claims_rows(
        &format!(
            "{three}{verify}correction = {{ midpoints = 2, networks = 2, max_density = 10.0 }}\n"
        ),
        &dir,
        "some",
    );
    let model = claims_rows(&format!("{three}{verify}"), &dir, "model");
    let h = &converged[0];
    let at = |name: &str| h.iter().position(|c| c == name).unwrap();
    assert_eq!(converged.len(), all.len());
    assert_eq!(some.len(), all.len());
    let (mut same, mut judged) = (0, 0);
    for (c, a) in converged.iter().zip(&all).skip(1) {
        assert_eq!(c[at("id")], a[at("id")]);
        assert_eq!(c[at("reading")], a[at("reading")]);
        // Claim 7's converged row is its m = 1 row; claims 1 and 11 keep the finite-size
        // scale of the profile's model under the correction, where converged_midpoints
        // measures it again at m = 2.
        if c[at("midpoints")] == *"1" || ["1", "7", "11"].contains(&&a[at("id")]) {
            continue;
        }
        // Every network corrected: the estimate is the finer ensemble's own mean and error
        // (to round-off), so each converged row measures and judges as converged_midpoints.
        let tested = &c[at("verdict")] != "not_tested";
        judged += usize::from(tested);
        assert_eq!(c[at("verdict")], a[at("verdict")], "{c:?}\n{a:?}");
        // The same text but for saying which networks were corrected.
        let a_measured = a[at("measured")].replace(", 3 of them corrected at m = 2", "");
        same += usize::from(tested && c[at("measured")] == a_measured);
        assert!(
            a[at("resolution")].contains("two-level"),
            "{a:?}\n{}",
            dir.display()
        );
    }
    assert!(judged >= 12, "{judged} tested rows");
    assert_eq!(same, judged, "tested rows measured alike");
    // On 2 of 3 networks: the rows of the paper's model are the table without correction's,
    // each followed by its two-level row; claim 7's is its m = 1 row.
    let model_rows: Vec<_> = some.iter().skip(1).step_by(2).collect();
    assert_eq!(model_rows.len(), model.len() - 1);
    for (r, m) in model_rows.iter().zip(model.iter().skip(1)) {
        for col in ["id", "reading", "measured", "verdict"] {
            assert_eq!(r[at(col)], m[at(col)], "{col}");
        }
    }
    for pair in some[1..].chunks(2) {
        assert_eq!(pair[1][at("midpoints")], *"2");
        if pair[0][at("id")] == *"7" {
            assert_eq!(pair[1][at("measured")], pair[0][at("measured")]);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
