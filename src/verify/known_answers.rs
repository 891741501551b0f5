//! Known answers for the claims the first test file leaves without one (claims 5 and 7,
//! registered) and for the readings of 2026-12-21 on the finite-size scale (claims 1 and 11),
//! on synthetic series: each verdict must be able to go both ways.

use super::tests::{
    grid, meta, mirrored, one_seed_metas, registered, registered_on_ratio, rows, series, small_pair,
};
use super::*;

/// The revised reading of `id` dated `on`.
fn revised_on<'a>(claims: &'a [Claim], id: u32, on: &str) -> &'a Claim {
    let prefix = format!("revised on {on}");
    claims
        .iter()
        .find(|c| c.id == id && c.reading.starts_with(&prefix))
        .expect("the reading is in the table")
}

#[test]
fn the_disjoint_scale_judges_claims_1_and_11_by_networks_that_are_not_judged() {
    // The mirrored network's odd coefficient is 0.5. Spread seeds of rms 0.3 (b = 0.9) pass
    // it; scale seeds of rms 0.05 (b = 0.15) do not: the same rule, another scale.
    let m = meta(13.0, 1e-3);
    let (plus, minus) = mirrored(0.5);
    let metas = one_seed_metas(8);
    let spread: Vec<_> = [0.3, -0.3, 0.3, -0.3].map(small_pair).into();
    let scale: Vec<_> = [0.05, -0.05, 0.05, -0.05].map(small_pair).into();
    let keys: Vec<String> = (0..16).map(|i| format!("k{i}")).collect();
    let mut all = vec![
        series(Source::Plus, "p", &m, &plus),
        series(Source::Minus, "m", &m, &minus),
    ];
    for (i, (p, n)) in spread.iter().enumerate() {
        all.push(series(Source::SpreadPlus, &keys[2 * i], &metas[i], p));
        all.push(series(Source::SpreadMinus, &keys[2 * i + 1], &metas[i], n));
    }
    let without = evaluate(&all);
    assert_eq!(registered(&without, 11).verdict, Verdict::Pass);
    for id in [1, 11] {
        let c = revised_on(&without, id, PER_NETWORK_ON);
        assert_eq!(c.verdict, Verdict::NotTested, "{}", c.measured);
    }
    for (i, (p, n)) in scale.iter().enumerate() {
        all.push(series(
            Source::ScalePlus,
            &keys[8 + 2 * i],
            &metas[4 + i],
            p,
        ));
        all.push(series(
            Source::ScaleMinus,
            &keys[9 + 2 * i],
            &metas[4 + i],
            n,
        ));
    }
    let with = evaluate(&all);
    assert_eq!(registered(&with, 11).verdict, Verdict::Pass);
    let c = revised_on(&with, 11, PER_NETWORK_ON);
    assert_eq!(c.verdict, Verdict::Fail, "{}", c.measured);
    // Claim 1 (which this sigma_N, zero at the last strain, fails either way) reads the same
    // scale.
    for id in [1, 11] {
        let c = revised_on(&with, id, PER_NETWORK_ON);
        assert!(c.measured.contains("kappa 1e-3: 0.0500"), "{}", c.measured);
    }
}

#[test]
fn claim1_without_mirrored_runs_is_not_tested() {
    // A full-strain series whose sigma_N is negative throughout, and no mirrored runs: the
    // even part is not measured, so the claim is not tested (it was FAIL).
    let m = meta(13.0, 1e-3);
    let gs = grid(16, 1e-3, 1.0);
    let r = rows(&gs, |g, name| match name {
        "sigma_s" => Some(g),
        "sigma_n" => Some(-0.5 * g * g),
        _ => None,
    });
    let claims = evaluate(&[series(Source::Stresses, "s", &m, &r)]);
    let c = registered(&claims, 1);
    assert_eq!(c.verdict, Verdict::NotTested, "{}", c.measured);
}

#[test]
fn claim7_passes_curves_that_meet_at_large_strain_and_fails_ones_that_stay_apart() {
    // -sigma_N/sigma_S = 0.4 (kappa/1e-5)^a at the largest strain: |slope| = |a|.
    let gs = grid(20, 1e-3, 2.0);
    let kappas = [1e-7, 1e-5, 1e-3];
    let metas: Vec<SeriesMeta> = kappas.iter().map(|&k| meta(15.0, k)).collect();
    for (a, expect) in [
        (0.02, Verdict::Pass),
        (-0.05, Verdict::Pass),
        (0.3, Verdict::Fail),
    ] {
        let data: Vec<Vec<SeriesRow>> = kappas
            .iter()
            .map(|&k| {
                rows(&gs, move |_, name| {
                    (name == "neg_ratio").then(|| 0.4 * (k / 1e-5).powf(a))
                })
            })
            .collect();
        let c = registered_on_ratio(7, &metas, &data);
        assert_eq!(c.verdict, expect, "a = {a}: {}", c.measured);
    }
}

#[test]
fn claim5_passes_a_quadratic_range_that_shrinks_with_kappa_and_fails_one_that_grows() {
    // Mirrored runs whose even part of sigma_N is -gamma^2 (1 + (gamma/gc)^2): the local
    // exponent leaves 2 +/- 0.2 at gamma = gc/3; sigma_S = gamma exactly.
    let gs = grid(31, 1e-5, 1.0);
    let neg: Vec<f64> = gs.iter().map(|g| -g).collect();
    let kappas = [1e-7, 1e-5, 1e-3];
    let metas: Vec<SeriesMeta> = kappas.iter().map(|&k| meta(13.0, k)).collect();
    let pair = |gc: f64| {
        let model = move |g: f64, name: &str| match name {
            "sigma_s" => Some(g),
            "sigma_n" => Some(-g * g * (1.0 + (g / gc).powi(2))),
            _ => None,
        };
        (rows(&gs, model), rows(&neg, model))
    };
    // Shrinking: the stiffest (1e-3) quadratic to about 0.1, the softest to 1e-3.
    for (gcs, expect) in [
        ([3e-3, 3e-2, 0.3], Verdict::Pass),
        ([0.3, 3e-2, 3e-3], Verdict::Fail),
    ] {
        let pairs: Vec<_> = gcs.iter().map(|&c| pair(c)).collect();
        let keys = ["a", "b", "c", "d", "e", "f"];
        let mut all = Vec::new();
        for (i, (p, m)) in pairs.iter().enumerate() {
            all.push(series(Source::Plus, keys[2 * i], &metas[i], p));
            all.push(series(Source::Minus, keys[2 * i + 1], &metas[i], m));
        }
        let claims = evaluate(&all);
        let c = registered(&claims, 5);
        assert_eq!(c.verdict, expect, "{gcs:?}: {}", c.measured);
    }
}
