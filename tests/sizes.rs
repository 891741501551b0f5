//! Fig. 10, the paper's two sizes: the scaling that makes its comparison one of W/L alone
//! (a network scaled by s at kappa s^2 has stresses 1/s and energies s times as large), and
//! the scene on a tiny profile: its files, its runs at the scaled kappa, the claims at both
//! sizes, and a bad section refused naming the key.

#[macro_use]
mod common;

use common::refused;
use mikado::verify::{read_claims, Verdict};
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mikado-sizes-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mikado(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_mikado"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The columns of a run's CSV, by name.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(c).unwrap().parse().unwrap())
        .collect()
}

/// The reading's premise: the seed's network at W = 1, L = 0.5 is its W = 2, L = 1 network
/// scaled by s = 1/2 (the generator deposits in units of the box), and at kappa s^2 its
/// relaxed states are the scaled ones: sigma_S and sigma_N 1/s = 2 times as large, every
/// energy s = 1/2 times, the dimensionless -sigma_N/sigma_S and B the same. At kappa itself
/// (the stiffness not scaled) the stresses are not twice as large.
#[test]
fn a_network_scaled_by_s_at_kappa_s_squared_has_stresses_over_s() {
    let dir = scratch("scaling");
    for (w, l, net) in [("2", "1", "big"), ("1", "0.5", "small")] {
        let args = [
            "generate",
            "--width",
            w,
            "--length",
            l,
            "--density",
            "8",
            "--seed",
            "5",
            "--out",
            net,
        ];
        mikado(&args, &dir);
    }
    let shear = |net: &str, kappa: &str, out: &str| {
        let args = [
            "shear",
            "--network",
            net,
            "--kappa",
            kappa,
            "--steps",
            "5",
            "--gamma-min",
            "1e-3",
            "--gamma-max",
            "0.3",
            "--out",
            out,
        ];
        mikado(&args, &dir);
        dir.join(out)
    };
    let big = shear("big", "1e-4", "big.csv");
    let small = shear("small", "2.5e-5", "small.csv");
    let unscaled = shear("small", "1e-4", "unscaled.csv");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
    for (name, factor) in [
        ("sigma_s", 2.0),
        ("sigma_n", 2.0),
        ("energy", 0.5),
        ("e_bend", 0.5),
        ("neg_ratio", 1.0),
        ("b", 1.0),
    ] {
        let (a, b) = (column(&big, name), column(&small, name));
        assert_eq!(a.len(), 5);
        for (x, y) in a.iter().zip(&b) {
            assert!(close(*y, factor * x), "{name}: {y} against {factor} x {x}");
        }
    }
    let (a, u) = (column(&big, "sigma_s"), column(&unscaled, "sigma_s"));
    assert!(a.iter().zip(&u).any(|(x, y)| !close(*y, 2.0 * x)));
}

const SECTION: &str = r#"
[profiles.tiny.figures.fig10]
declared = "2026-12-23"
density = 8.0
kappas = [1e-3, 1e-5]
other_length = 0.5
seeds = [1, 2, 3]
"#;

#[test]
fn both_sizes_are_drawn_compared_and_judged() {
    let dir = scratch("scene");
    let config = dir.join("pipeline.toml");
    std::fs::write(&config, format!("{}{SECTION}", tiny_profile!())).unwrap();
    let args = [
        "run",
        "--profile",
        "tiny",
        "-q",
        "-j",
        "2",
        "--config",
        "pipeline.toml",
        "--cache",
        "cache",
        "--out",
        "figures",
    ];
    mikado(&args, &dir);
    let out = dir.join("figures");
    for f in [
        "fig10.svg",
        "fig10.pdf",
        "fig10.csv",
        "fig10.md",
        "fig10_claims.md",
        "fig10_claims.csv",
        "fig10_moves.csv",
        "fig10_networks.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The second size's networks at a quarter of each kappa: the same kappa/(mu L^2).
    let nets = std::fs::read_to_string(out.join("fig10_networks.csv")).unwrap();
    let header: Vec<&str> = nets.lines().next().unwrap().split(',').collect();
    let (cl, ck) = (
        header.iter().position(|h| *h == "length").unwrap(),
        header.iter().position(|h| *h == "kappa").unwrap(),
    );
    let mut pairs: Vec<(f64, f64)> = nets
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[cl].parse().unwrap(), v[ck].parse().unwrap())
        })
        .collect();
    pairs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pairs.dedup();
    assert_eq!(
        pairs,
        [(0.5, 2.5e-6), (0.5, 2.5e-4), (1.0, 1e-5), (1.0, 1e-3)]
    );
    // Each reading at the first size followed by the same at the second.
    let claims = read_claims(&out.join("fig10_claims.csv")).unwrap();
    assert!(!claims.is_empty() && claims.len() % 2 == 0);
    for p in claims.chunks(2) {
        assert_eq!((p[0].id, &p[0].reading), (p[1].id, &p[1].reading));
        assert!(p[0].measured.starts_with("W/L = 2:"), "{}", p[0].measured);
        assert!(p[1].measured.starts_with("W/L = 4:"), "{}", p[1].measured);
        let same = p[0].verdict == p[1].verdict;
        assert_eq!(p[0].measured.contains("VERDICT CHANGES"), !same);
        assert!(p[0].verdict != Verdict::NotTested || p[1].verdict != Verdict::NotTested);
    }
    // Claim 3 reads sigma_S and sigma_N by kappa: judged at both sizes.
    assert!(claims
        .iter()
        .any(|c| c.id == 3 && c.verdict != Verdict::NotTested));
    // Every (stiffness, observable, strain) value compared, each with its verdict.
    let moves = std::fs::read_to_string(out.join("fig10_moves.csv")).unwrap();
    assert!(moves.lines().count() > 10);
    let md = std::fs::read_to_string(out.join("fig10_claims.md")).unwrap();
    assert!(md.contains("by chance alone"), "{md}");
}

#[test]
fn a_bad_section_is_refused_naming_the_key() {
    let bad = |from: &str, to: &str| {
        let text = format!("{}{}", tiny_profile!(), SECTION.replace(from, to));
        refused(&text)
    };
    let e = bad("other_length = 0.5", "other_length = 1.0");
    assert!(
        e.contains("fig10.other_length") && e.contains("other than"),
        "{e}"
    );
    let e = bad("seeds = [1, 2, 3]", "seeds = [1, 1]");
    assert!(e.contains("fig10.seeds"), "{e}");
    let e = bad("declared = \"2026-12-23\"", "declared = \"yesterday\"");
    assert!(e.contains("fig10.declared"), "{e}");
    let e = bad("kappas = [1e-3, 1e-5]", "kappas = [1e-3, 1e-13]");
    assert!(e.contains("fig10.kappas"), "{e}");
}
