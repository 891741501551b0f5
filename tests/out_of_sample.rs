//! The out-of-sample scenes on a tiny profile: every reading of claims 8 and 10, and of
//! claims 3 and 9, judged on networks no other scene runs, each table and per-network file
//! published, and a seed set that overlaps the judged one refused naming the key.

#[macro_use]
mod common;

use common::refused;
use mikado::pipeline::config::PipelineFile;
use mikado::verify::{read_claims, Verdict};
use std::path::Path;

const SECTION: &str = r#"
[profiles.tiny.figures.out_of_sample]
declared = "2026-12-21"
seeds = [11, 12, 13]
kappa = 1e-5
densities = [8.0, 10.0, 12.0]
gamma_max = 0.1
response_density = 10.0
response_kappas = [{ kappa = 1e-3, gamma_max = 0.1 }]
response_seeds = 3
"#;

const CURVES: &str = r#"
[profiles.tiny.figures.out_of_sample_curves]
declared = "2026-12-23"
seeds = [21, 22, 23]
kappas = [1e-3, 1e-5]
stresses_density = 8.0
response_density = 10.0
buckling_kappa = 1e-5
buckling_densities = [8.0, 10.0]
buckling_gamma_max = 0.05
"#;

fn profile() -> String {
    format!("{}{SECTION}", tiny_profile!())
}

/// The distinct seeds of a per-network file's rows.
fn seeds_in(path: &Path) -> Vec<String> {
    let nets = std::fs::read_to_string(path).unwrap();
    let header: Vec<&str> = nets.lines().next().unwrap().split(',').collect();
    let seed = header.iter().position(|h| *h == "seed").unwrap();
    let mut seeds: Vec<String> = nets
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(seed).unwrap().to_string())
        .collect();
    seeds.sort();
    seeds.dedup();
    seeds
}

/// Run profile `text` into a fresh directory; the directory of its figures.
fn run(text: &str, tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("mikado-oos-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, text).unwrap();
    let out = dir.join("figures");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_mikado"))
        .args(["run", "--profile", "tiny", "-q", "-j", "2", "--config"])
        .arg(&config)
        .arg("--cache")
        .arg(dir.join("cache"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

#[test]
fn the_curve_readings_are_judged_on_the_out_of_sample_networks_alone() {
    let out = run(&format!("{}{CURVES}", tiny_profile!()), "curves");
    let claims = read_claims(&out.join("out_of_sample_curves.csv")).unwrap();
    let ids: Vec<(u32, &str)> = claims
        .iter()
        .map(|c| (c.id, c.reading.split(':').next().unwrap()))
        .collect();
    assert_eq!(
        ids,
        [
            (3, "registered"),
            (3, "revised on 2026-12-18"),
            (3, "revised on 2026-12-23"),
            (9, "registered"),
            (9, "revised on 2026-12-18"),
        ]
    );
    // Both kappa at both densities, and B at two densities: every row judged.
    for c in &claims {
        assert_ne!(c.verdict, Verdict::NotTested, "{c:?}");
        assert_eq!(c.sources, "out_of_sample_curves_networks.csv");
    }
    assert!(
        claims[0].measured.starts_with("L/l_c = 8"),
        "{}",
        claims[0].measured
    );
    let md = std::fs::read_to_string(out.join("out_of_sample_curves.md")).unwrap();
    assert!(
        md.contains("seeds 21 to 23") && md.contains("declared in `pipeline.toml` on 2026-12-23"),
        "{md}"
    );
    assert_eq!(
        seeds_in(&out.join("out_of_sample_curves_networks.csv")),
        ["21", "22", "23"]
    );
    let _ = std::fs::remove_dir_all(out.parent().unwrap());
}

#[test]
fn a_curve_set_must_be_out_of_sample_and_dated() {
    let curves = format!("{}{CURVES}", tiny_profile!());
    let e = refused(&curves.replace("seeds = [21, 22, 23]", "seeds = [1, 22, 23]"));
    assert!(
        e.contains("profiles.tiny.figures.out_of_sample_curves.seeds") && e.contains("[1] in both"),
        "{e}"
    );
    let e = refused(&curves.replace("\"2026-12-23\"", "\"before the data\""));
    assert!(
        e.contains("out_of_sample_curves.declared") && e.contains("YYYY-MM-DD"),
        "{e}"
    );
    // The battery's p84: a declaration dated in the future was accepted.
    let e = refused(&curves.replace("\"2026-12-23\"", "\"2099-01-01\""));
    assert!(
        e.contains("out_of_sample_curves.declared") && e.contains("not after today"),
        "{e}"
    );
    let e = refused(&curves.replace("buckling_gamma_max = 0.05", "buckling_gamma_max = 5.0"));
    assert!(e.contains("out_of_sample_curves.buckling_gamma_max"), "{e}");
}

#[test]
fn the_onset_readings_are_judged_on_the_out_of_sample_networks_alone() {
    let out = run(&profile(), "onsets");
    let claims = read_claims(&out.join("out_of_sample.csv")).unwrap();
    // Claims 8 and 10, each registered, revised on 2026-12-18 and on 2026-12-21.
    let ids: Vec<(u32, &str)> = claims
        .iter()
        .map(|c| (c.id, c.reading.split(':').next().unwrap()))
        .collect();
    assert_eq!(
        ids,
        [
            (8, "registered"),
            (8, "revised on 2026-12-18"),
            (8, "revised on 2026-12-21"),
            (10, "registered"),
            (10, "revised on 2026-12-18"),
            (10, "revised on 2026-12-21"),
        ]
    );
    // Three densities at kappa = 1e-5 and the response density at two kappa: claim 10 has
    // its densities, claim 8 its kappa (each row judged, never passed without its data).
    for c in &claims {
        assert_ne!(c.verdict, Verdict::NotTested, "{c:?}");
        assert_eq!(c.sources, "out_of_sample_networks.csv");
    }
    let c8 = &claims[2];
    assert!(
        c8.measured.contains("kappa 1e-3") && c8.measured.contains("kappa 1e-5"),
        "{}",
        c8.measured
    );
    let md = std::fs::read_to_string(out.join("out_of_sample.md")).unwrap();
    assert!(
        md.contains("seeds 11 to 13") && md.contains("2026-12-21"),
        "{md}"
    );
    // The gallery shows the table as a table, with no drawing to link.
    let gallery = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        gallery.contains("## Claims 8 and 10 judged out of sample")
            && !gallery.contains("out_of_sample.svg"),
        "{gallery}"
    );
    // The per-network file holds each network's own steps: 3 seeds x 3 densities at
    // kappa = 1e-5 and 3 at 1e-3, each sheared both ways.
    assert_eq!(
        seeds_in(&out.join("out_of_sample_networks.csv")),
        ["11", "12", "13"]
    );
    let _ = std::fs::remove_dir_all(out.parent().unwrap());
}

#[test]
fn an_out_of_sample_set_must_be_out_of_sample() {
    // The profile's seeds are 1 and 2.
    let e = refused(&profile().replace("seeds = [11, 12, 13]", "seeds = [2, 12, 13]"));
    assert!(
        e.contains("profiles.tiny.figures.out_of_sample.seeds") && e.contains("[2] in both"),
        "{e}"
    );
    let e = refused(&profile().replace("seeds = [11, 12, 13]", "seeds = [11, 12, 12]"));
    assert!(
        e.contains("out_of_sample.seeds") && e.contains("distinct"),
        "{e}"
    );
    let e = refused(&profile().replace("response_density = 10.0", "response_density = 9.0"));
    assert!(e.contains("out_of_sample.response_density"), "{e}");
    let e = refused(&profile().replace("response_seeds = 3", "response_seeds = 4"));
    assert!(e.contains("out_of_sample.response_seeds"), "{e}");
    let e = refused(&profile().replace("{ kappa = 1e-3,", "{ kappa = 1e-5,"));
    assert!(e.contains("out_of_sample.response_kappas[0].kappa"), "{e}");
}

#[test]
fn a_finite_size_scale_must_come_from_networks_that_are_not_judged() {
    let verify = |seeds: &str| {
        format!(
            "{}\n[profiles.tiny.figures.fig2]\ndensity = 8.0\nkappas = [1e-3]\n\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\nscale_seeds = {seeds}\n",
            tiny_profile!()
        )
    };
    assert!(PipelineFile::parse(&verify("[5, 6, 7]"), Path::new("p.toml")).is_ok());
    // The profile's seeds are 1 and 2: the scale would be measured on judged networks.
    let e = refused(&verify("[2, 6, 7]"));
    assert!(
        e.contains("profiles.tiny.verify.scale_seeds") && e.contains("[2] in both"),
        "{e}"
    );
    let e = refused(&verify("[5, 6]"));
    assert!(
        e.contains("verify.scale_seeds") && e.contains("at least 3"),
        "{e}"
    );
}

#[test]
fn with_the_two_level_correction_each_out_of_sample_row_is_followed_by_its_converged_one() {
    let verify = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\n";
    let corrected = format!(
        "{}{verify}correction = {{ midpoints = 2, networks = 2, max_density = 11.0 }}\n",
        profile()
    );
    let plain =
        read_claims(&run(&format!("{}{verify}", profile()), "plain").join("out_of_sample.csv"))
            .unwrap();
    let out = run(&corrected, "two-level");
    let two = read_claims(&out.join("out_of_sample.csv")).unwrap();
    assert_eq!(two.len(), 2 * plain.len());
    for (pair, p) in two.chunks(2).zip(&plain) {
        // The model's row is the table without correction's; its converged row follows.
        assert_eq!((pair[0].id, &pair[0].measured), (p.id, &p.measured));
        assert_eq!(pair[0].verdict, p.verdict);
        assert_eq!(pair[1].id, p.id);
        assert_eq!(pair[1].midpoints, 2, "{:?}", pair[1]);
        assert!(pair[1].resolution.contains("two-level"), "{:?}", pair[1]);
        // L/l_c = 12, beyond max_density, has no correction.
        assert!(
            pair[1]
                .resolution
                .contains("1 points without a correction left out"),
            "{}",
            pair[1].resolution
        );
    }
    // The correction networks' own steps are published beside the others'.
    let nets = std::fs::read_to_string(out.join("out_of_sample_networks.csv")).unwrap();
    let header: Vec<&str> = nets.lines().next().unwrap().split(',').collect();
    let m = header.iter().position(|h| *h == "midpoints").unwrap();
    let seed = header.iter().position(|h| *h == "seed").unwrap();
    let fine: Vec<&str> = nets
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(m) == Some("2"))
        .map(|l| l.split(',').nth(seed).unwrap())
        .collect();
    assert!(!fine.is_empty());
    assert!(
        fine.iter().all(|s| *s == "12" || *s == "13"),
        "the last 2 seeds: {fine:?}"
    );
}

#[test]
fn the_curve_set_with_the_two_level_correction_pairs_each_window_with_its_own() {
    // Two points at one density and kappa with different windows (Fig. 3's whole curves and
    // its buckling panel to gamma = 0.05 at L/l_c = 10, kappa = 1e-5): each correction
    // corrects its own.
    let verify = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\n";
    let text = format!(
        "{}{CURVES}{verify}correction = {{ midpoints = 2, networks = 2, max_density = 10.0 }}\n",
        tiny_profile!()
    );
    let out = run(&text, "curves-two-level");
    let two = read_claims(&out.join("out_of_sample_curves.csv")).unwrap();
    assert_eq!(two.len(), 10, "five readings, each at m = 1 and m = 2");
    for pair in two.chunks(2) {
        assert_eq!(pair[0].id, pair[1].id);
        assert_eq!((pair[0].midpoints, pair[1].midpoints), (1, 2));
        assert_ne!(pair[1].verdict, Verdict::NotTested, "{:?}", pair[1]);
        assert!(pair[1].resolution.contains("two-level"), "{:?}", pair[1]);
        assert!(!pair[1].resolution.contains("left out"), "{:?}", pair[1]);
    }
}

#[test]
fn out_of_sample_sets_and_the_scale_seeds_share_no_network() {
    // The battery's: two sets (or a set and the finite-size scale) on one network were
    // accepted, though each set's networks are judged by it alone.
    let both = format!("{}{CURVES}", profile());
    let e = refused(&both.replace("seeds = [21, 22, 23]", "seeds = [13, 22, 23]"));
    assert!(
        e.contains("out_of_sample_curves.seeds") && e.contains("[13] in both"),
        "{e}"
    );
    let scale = "\n[profiles.tiny.verify]\nmirror_density = 8.0\nmirror_kappas = [1e-3]\nscale_seeds = [12, 31, 32]\n";
    let e = refused(&format!("{}{scale}", profile()));
    assert!(
        e.contains("verify.scale_seeds")
            && e.contains("out_of_sample.seeds")
            && e.contains("[12] in both"),
        "{e}"
    );
    // Disjoint: accepted.
    let ok = format!("{both}{}", scale.replace("12, 31, 32", "30, 31, 32"));
    mikado::pipeline::config::PipelineFile::parse(&ok, Path::new("pipeline.toml")).unwrap();
}
