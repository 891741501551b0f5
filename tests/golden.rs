//! Golden snapshots of the `quick` profile (pipeline.toml): the observables of every series
//! that Figs. 1–5 draw, and the network files by hash (`golden/quick_profile.snap`), and the
//! verdicts of the paper's claims with the numbers behind them (`golden/quick_claims.snap`),
//! pinned with insta.
//!
//! Tolerance: floats are written to 4 significant digits (a relative tolerance of 5e-4) and
//! values below 1e-12 in magnitude as 0, so round-off noise cannot move a snapshot but any
//! change in the physics does. Fig. 6 is not pinned (its benchmark alone takes half a minute;
//! `tests/pipeline.rs` checks that it is reproduced up to its wall times). A change that
//! moves a number fails here until the snapshot is reviewed (`cargo insta review`) and
//! accepted.

use mikado::collapse::{read_series, Obs, SeriesMeta};
use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::execute;
use mikado::pipeline::plan::{Plan, StageId, Work};
use mikado::pipeline::store::Store;
use mikado::verify::read_claims;
use std::path::Path;

mod referee;

fn sig(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(v) if v.abs() < 1e-12 => "0".into(),
        Some(v) => format!("{v:.3e}"),
    }
}

#[test]
fn quick_profile_observables() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = PipelineFile::load(&root.join("pipeline.toml")).unwrap();
    let profile = &file.profiles["quick"];
    let figures: Vec<String> = ["fig1", "fig2", "fig3", "fig4", "fig5", "claims"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let plan = Plan::new("quick", profile, &figures).unwrap();
    let cache = std::env::temp_dir().join(format!("mikado-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let store = Store::new(&cache);
    let outcome = execute(&plan, &store, 2, &|_| {});
    assert_eq!(outcome.failed(), 0, "{:?}", outcome.fates);

    let mut text = String::from(
        "# quick profile; floats to 4 significant digits, |x| < 1e-12 as 0; '-' = no value (not converged)\n",
    );
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        let m = m.as_ref().unwrap();
        if t.stage == StageId::Generate {
            text.push_str(&format!("\nnetwork {}\n", t.label));
            for f in ["nodes.csv", "segments.csv", "bends.csv"] {
                text.push_str(&format!("  {f} {}\n", &m.outputs[f][..16]));
            }
        }
    }
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if !matches!(t.work, Work::Collapse(_)) {
            continue;
        }
        let dir = store.dir("collapse", &m.as_ref().unwrap().key);
        let meta: SeriesMeta =
            toml::from_str(&std::fs::read_to_string(dir.join("series.toml")).unwrap()).unwrap();
        let rows = read_series(&dir.join("series.csv")).unwrap();
        text.push_str(&format!(
            "\nseries {}\n  L/l_c {} l_c {} G_AFF {} affine {} G0 {}\n  gamma n sigma_s sigma_n k neg_ratio b\n",
            t.label,
            sig(Some(meta.measured_density)),
            sig(Some(meta.l_c)),
            sig(Some(meta.g_aff)),
            sig(Some(meta.g_affine_measured)),
            sig(meta.g0_mean)
        ));
        for r in &rows {
            let v = |o: Obs| sig(r.mean[o.index()]);
            text.push_str(&format!(
                "  {} {} {} {} {} {} {}\n",
                sig(Some(r.gamma)),
                r.n,
                v(Obs::SigmaS),
                v(Obs::SigmaN),
                v(Obs::K),
                v(Obs::NegRatio),
                v(Obs::B)
            ));
        }
    }
    // The shared grid starts in the linear regime: in every run, at every kappa and density
    // of the profile, K at the first strain is within 1% of G0 = sigma_S/gamma there (K is
    // the one-sided difference to the second strain, so this measures how linear sigma_S is
    // across the first step).
    let mut linear = 0;
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if t.stage != StageId::Shear {
            continue;
        }
        let dir = store.dir("shear", &m.as_ref().unwrap().key);
        let (_, rows) = mikado::shear::run_files::read_run(&dir.join("run.csv")).unwrap();
        let first = &rows[0];
        let k = first
            .k
            .unwrap_or_else(|| panic!("{}: no K at the first strain", t.label));
        assert!(
            (k / first.g - 1.0).abs() < 0.01,
            "{}: K {k:e} against G0 {:e} at gamma {:e}",
            t.label,
            first.g,
            first.gamma
        );
        linear += 1;
    }
    assert!(linear >= 20, "only {linear} runs checked");
    // Every published CSV (figures, claims, the +/- gamma data) is CSV: each record has the
    // header's fields (a label with a comma would add one), and a figure's header is
    // panel,curve,x,y,y_std,n,drawn.
    let mut checked = 0;
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if !matches!(t.stage, StageId::Plot | StageId::Verify) {
            continue;
        }
        let m = m.as_ref().unwrap();
        let dir = store.dir(t.stage.name(), &m.key);
        // No inset or legend hides a point of its main panel (the caption would say how many).
        for name in m.outputs.keys().filter(|f| f.ends_with(".md")) {
            let caption = std::fs::read_to_string(dir.join(name)).unwrap();
            assert!(
                !caption.contains(mikado::plot::builder::HIDDEN_POINTS),
                "{name}: {caption}"
            );
        }
        for name in m.outputs.keys().filter(|f| f.ends_with(".csv")) {
            let path = dir.join(name);
            let mut r = csv::Reader::from_path(&path).unwrap();
            let header = r.headers().unwrap().clone();
            // figN.csv (fig1.csv has its own columns, fig6_seconds.csv the wall times).
            if name.starts_with("fig") && name != "fig1.csv" && !name.contains('_') {
                assert!(
                    header.iter().eq(mikado::plot::table::HEADER),
                    "{}: {header:?}",
                    path.display()
                );
            }
            for (i, rec) in r.records().enumerate() {
                let rec =
                    rec.unwrap_or_else(|e| panic!("{}: record {}: {e}", path.display(), i + 1));
                assert_eq!(
                    rec.len(),
                    header.len(),
                    "{}: record {}",
                    path.display(),
                    i + 1
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} CSV files checked");
    // The claims: measured numbers are printed to 3-4 significant digits by `verify`.
    let mut claims = String::from("# quick profile: the paper's claims (mikado verify)\n");
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if t.stage != StageId::Verify {
            continue;
        }
        let dir = store.dir("verify", &m.as_ref().unwrap().key);
        // A referee recomputes claims 2 and 10 from the published files alone.
        let agreed = referee::recompute(&dir, profile.length, 15.0, 1e-5);
        assert!(agreed >= 9, "only {agreed} numbers recomputed");
        // ... and claim 4: its counts, maxima, exponents, tally and verdicts (3 densities,
        // 4 kappa, 1 network per point), and its exact bound network by network.
        assert_eq!(referee::claim4(&dir, &g0_points("quick")), Some(23));
        // ... and claim 8's three readings: every onset, separation and verdict (one
        // network per point here, so no standard error).
        assert_eq!(referee::claim8(&dir), 44);
        for c in read_claims(&dir.join("claims.csv")).unwrap() {
            claims.push_str(&format!(
                "\nclaim {} ({}) {}, {}\n  {}\n",
                c.id,
                c.reading.split(':').next().unwrap_or(""),
                c.verdict.label(),
                c.robustness,
                c.measured
            ));
        }
    }
    assert!(claims.contains("claim 11"), "{claims}");
    let _ = std::fs::remove_dir_all(&cache);
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path("../golden");
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::assert_snapshot!("quick_profile", text);
        insta::assert_snapshot!("quick_claims", claims);
    });
}

/// The committed paper profile's claims 2 and 10, recomputed from `figures/paper/` alone
/// (its `networks.csv` and `claims.csv`): every peak and onset the table prints.
#[test]
fn published_paper_claims_recompute_from_the_published_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/paper");
    let agreed = referee::recompute(&dir, 2.0, 15.0, 1e-5);
    // Five kappa (peak and strain each) and eight densities.
    assert_eq!(agreed, 2 * 5 + 8);
    // Claim 8's three readings at five kappa on 8 networks each, with their standard
    // errors and critical values (47 numbers while the folder, published before the
    // reading of 2026-12-21 was judged, had only the first two).
    assert_eq!(referee::claim8(&dir), 92);
    // Fig. 9's table from its per-network file (a folder published before Fig. 9 wrote
    // fig9_networks.csv has none): every row, which `fig9` checks is every published one.
    if dir.join("fig9_networks.csv").exists() {
        assert!(referee::fig9(&dir) > 0);
    }
    // Claim 4 at the G0 points the folder's manifest declares (4 densities, 7 kappa, 8
    // networks each), where its networks.csv has the affine moduli (a folder published
    // before it carried them has none).
    let manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(dir.join("audit.toml")).unwrap()).unwrap();
    let at = referee::G0Points::of(manifest["config"].as_table().unwrap());
    if let Some(agreed) = referee::claim4(&dir, &at) {
        assert_eq!(agreed, 26);
    }
}

/// The G0 points of a profile of `pipeline.toml`.
fn g0_points(profile: &str) -> referee::G0Points {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file: toml::Table =
        toml::from_str(&std::fs::read_to_string(root.join("pipeline.toml")).unwrap()).unwrap();
    referee::G0Points::of(file["profiles"][profile].as_table().unwrap())
}

/// The committed out-of-sample set's claim 8 (its revised readings judged on networks the
/// profile's other scenes never run), recomputed from its published files alone.
#[test]
fn published_out_of_sample_claim8_recomputes_from_the_published_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/out-of-sample");
    let agreed = referee::claim8_files(
        &dir.join("out_of_sample_networks.csv"),
        &dir.join("out_of_sample.csv"),
    );
    assert_eq!(agreed, 56);
}
