//! Known answers for the claims the first test file leaves without one (claims 2, 4, 5, 7
//! and 9, registered, and claim 9's revised reading) and for the readings of 2026-12-21 on the
//! finite-size scale (claims 1 and 11), on synthetic series: each verdict must be able to go
//! both ways.

use super::tests::{
    grid, meta, mirrored, one_seed_metas, registered, registered_on_ratio, rows, series,
    small_pair, test_names,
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
    let without = evaluate(&all, test_names);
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
    let with = evaluate(&all, test_names);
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
    let claims = evaluate(&[series(Source::Stresses, "s", &m, &r)], test_names);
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
        let claims = evaluate(&all, test_names);
        let c = registered(&claims, 5);
        assert_eq!(c.verdict, expect, "{gcs:?}: {}", c.measured);
    }
}

/// Fig. 3's series for claim 9: at each kappa sigma_S = 1e5 kappa^e gamma, B and
/// -sigma_N/sigma_S functions of `x` (sigma_S/kappa, or sigma_S alone), with
/// -sigma_N/sigma_S's peak scaled by `peak(kappa)`; by density at kappa = 1e-5, B a function
/// of sigma_S l_c^3 (l_c = 1/density).
fn claim9_on(e: f64, by_kappa: bool, peak: fn(f64) -> f64) -> (Claim, Claim) {
    let gs = grid(40, 1e-5, 2.0);
    // Kappa a factor 2 apart: the curves against sigma_S lie a factor 2 apart.
    let kappas = [1e-5, 2e-5, 4e-5];
    let densities = [11.0, 15.0, 20.0];
    let k_metas: Vec<SeriesMeta> = kappas.iter().map(|&k| meta(15.0, k)).collect();
    let d_metas: Vec<SeriesMeta> = densities.iter().map(|&d| meta(d, 1e-5)).collect();
    // B falls from 1 as its argument grows; -sigma_N/sigma_S rises through 0.1, 0.2 and 0.4
    // to its peak and falls beyond.
    // (x = 1e5 gamma at sigma_S = 1e5 kappa gamma: the flank's levels at x near 100 to 400,
    // the peak, about top/2, at x = 1000 top: a higher peak is a longer rise.)
    let b = |x: f64| 1.0 / (1.0 + x / 1e3);
    let ratio = |x: f64, top: f64| (x / 1e3) / (1.0 + (x / (1e3 * top)).powi(2));
    let k_rows: Vec<Vec<SeriesRow>> = kappas
        .iter()
        .map(|&k| {
            rows(&gs, move |g, name| {
                let s = 1e5 * k.powf(e) * g;
                let x = if by_kappa { s / k } else { s / 1e-5 };
                match name {
                    "sigma_s" => Some(s),
                    "sigma_s_over_kappa" => Some(s / k),
                    "b" => Some(b(x)),
                    "neg_ratio" => Some(ratio(x, peak(k))),
                    _ => None,
                }
            })
        })
        .collect();
    let d_rows: Vec<Vec<SeriesRow>> = densities
        .iter()
        .map(|&d| {
            rows(&gs, move |g, name| {
                let lc3 = d.powi(-3);
                let s = 1e5 * g / lc3 * 1e-4;
                match name {
                    "sigma_s" => Some(s),
                    "sigma_s_lc3" => Some(s * lc3),
                    "b" => Some(b(s * lc3 * 1e4)),
                    _ => None,
                }
            })
        })
        .collect();
    let keys = ["a", "b", "c", "d", "e", "f"];
    let mut all: Vec<Series> = Vec::new();
    for i in 0..3 {
        all.push(series(Source::Response, keys[i], &k_metas[i], &k_rows[i]));
        all.push(series(
            Source::Buckling,
            keys[3 + i],
            &d_metas[i],
            &d_rows[i],
        ));
    }
    let claims = evaluate(&all, test_names);
    (
        registered(&claims, 9).clone(),
        revised_on(&claims, 9, REVISED_ON).clone(),
    )
}

#[test]
fn claim9_passes_curves_that_are_functions_of_sigma_s_over_kappa_and_fails_others() {
    // sigma_S = 1e5 kappa gamma: the curves lie apart against sigma_S, and on one another
    // against sigma_S/kappa; the peaks equal. Both readings pass.
    let (reg, rev) = claim9_on(1.0, true, |_| 1.0);
    assert_eq!(reg.verdict, Verdict::Pass, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    // The peak of -sigma_N/sigma_S grows as kappa falls (claim 6): the whole curves no longer
    // collapse, their rising flank still does. The registered reading fails, the revised
    // one passes.
    let (reg, rev) = claim9_on(1.0, true, |k| (4e-5 / k).powi(2));
    assert_eq!(reg.verdict, Verdict::Fail, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    // B and -sigma_N/sigma_S functions of sigma_S alone: rescaling by kappa pulls apart
    // curves that were one. Both readings fail.
    let (reg, rev) = claim9_on(1.0, false, |_| 1.0);
    assert_eq!(reg.verdict, Verdict::Fail, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Fail, "{}", rev.measured);
}

/// Fig. 3's G0 inset for claim 4: L/l_c 9 and 13 at kappa 1e-7, 1e-5 and 1e-3, 8 networks
/// a point, G0/G_AFF = base(density) x s(kappa) (a spread of 1 % over networks), the bending
/// share of the energy `bend(kappa)` at the first strains; G_AFF = 1, the affine modulus 1.2
/// and its stretch part 1 (so G0/G_AFF <= 1 is the G_AFF bound). `bound`: the largest
/// network's G0/G_affine at the first point.
fn claim4_on(base: [f64; 2], bend: [f64; 3], bound: Option<f64>) -> Claim {
    claim4_with(base, bend, bound, &[])
}

/// [`claim4_on`] with `networks` as the first point's own (each network's observables).
fn claim4_with(
    base: [f64; 2],
    bend: [f64; 3],
    bound: Option<f64>,
    networks: &[crate::collapse::networks::NetworkRows],
) -> Claim {
    let densities = [9.0, 13.0];
    let kappas = [1e-7, 1e-5, 1e-3];
    let s = [0.01, 0.5, 1.0];
    let gs = grid(3, 1e-5, 1.47e-5);
    let mut metas = Vec::new();
    let mut data = Vec::new();
    for (i, &d) in densities.iter().enumerate() {
        for (j, &k) in kappas.iter().enumerate() {
            let g0 = base[i] * s[j];
            metas.push(SeriesMeta {
                g0_mean: Some(g0),
                g0_std: Some(0.01 * g0),
                g0_count: 8,
                seeds: (1..=8).collect(),
                g_affine_measured: 1.2,
                g_affine_stretch: 1.0,
                g0_over_affine_max: if i == 0 && j == 0 { bound } else { None },
                ..meta(d, k)
            });
            let f = bend[j];
            data.push(rows(&gs, move |_, name| {
                (name == "bend_fraction").then_some(f)
            }));
        }
    }
    let keys: Vec<String> = (0..6).map(|i| format!("g{i}")).collect();
    let mut all: Vec<Series> = (0..6)
        .map(|i| series(Source::G0, &keys[i], &metas[i], &data[i]))
        .collect();
    all[0].networks = networks;
    registered(&evaluate(&all, test_names), 4).clone()
}

#[test]
fn claim4_reports_the_largest_modulus_of_one_network_beside_that_of_a_mean() {
    use crate::collapse::networks::NetworkRows;
    use crate::collapse::{Obs, ObsRow, OBSERVABLES};
    // The first point's networks: G0/G_AFF 1.05 and 0.01 at the first strain (one above the
    // formula, as a network may be), none at the next; the means stay as in the passing case.
    let net = |seed, g0: f64| {
        let mut values = [None; OBSERVABLES.len()];
        values[Obs::GOverGaff.index()] = Some(g0);
        let first = ObsRow {
            gamma: 1e-5,
            converged: true,
            values,
        };
        let next = ObsRow {
            gamma: 1.2e-5,
            converged: true,
            values: [None; OBSERVABLES.len()],
        };
        NetworkRows {
            seed,
            rows: vec![first, next],
        }
    };
    let nets = [net(1, 1.05), net(2, 0.01)];
    let c = claim4_with([0.6, 0.9], [1.0, 0.5, 0.05], None, &nets);
    assert!(
        c.measured
            .contains("max G0/G_AFF = 0.9000 (of a mean; of one network: 1.0500)"),
        "{}",
        c.measured
    );
    // Reported, not judged: the registered bound reads the means.
    assert_eq!(c.verdict, Verdict::Pass, "{}", c.measured);
    // Without the networks at hand, nothing is said of them.
    let c = claim4_on([0.6, 0.9], [1.0, 0.5, 0.05], None);
    assert!(!c.measured.contains("of one network"), "{}", c.measured);
}

#[test]
fn claim4_passes_a_bounded_saturating_modulus_rising_with_density_and_fails_each_part_alone() {
    let good = claim4_on([0.6, 0.9], [1.0, 0.5, 0.05], None);
    assert_eq!(good.verdict, Verdict::Pass, "{}", good.measured);
    let cases = [
        (
            claim4_on([0.6, 0.9], [1.0, 0.5, 0.05], Some(1.1)),
            "exact affine bound",
        ),
        (
            claim4_on([0.6, 0.9], [1.0, 0.5, 0.2], None),
            "saturated at the stiffest kappa",
        ),
        (
            claim4_on([0.6, 0.9], [1.0, 0.02, 0.05], None),
            "exponent rising as kappa falls",
        ),
        (
            claim4_on([0.9, 0.6], [1.0, 0.5, 0.05], None),
            "increasing with density",
        ),
        (claim4_on([0.6, 1.1], [1.0, 0.5, 0.05], None), "G_AFF bound"),
    ];
    for (c, part) in cases {
        assert_eq!(c.verdict, Verdict::Fail, "{part}: {}", c.measured);
        let unmet = c.measured.split("not met: ").nth(1).unwrap_or("");
        assert_eq!(unmet, part, "{}", c.measured);
    }
}

#[test]
fn claim2_passes_peaks_of_order_one_with_the_softest_above_one_and_fails_each_departure() {
    // -sigma_N/sigma_S = top x a bump in ln gamma peaking at gamma = 0.02 (1 at its top),
    // or rising to the last strain.
    let gs = grid(30, 1e-5, 2.0);
    let kappas = [1e-7, 1e-5, 1e-3];
    let metas: Vec<SeriesMeta> = kappas.iter().map(|&k| meta(15.0, k)).collect();
    let bump = |g: f64| (-(g / 0.02f64).ln().powi(2) / 8.0).exp();
    let on = |tops: [f64; 3], rising: bool| {
        let data: Vec<Vec<SeriesRow>> = tops
            .iter()
            .enumerate()
            .map(|(i, &top)| {
                let up = rising && i == 0;
                rows(&gs, move |g, name| {
                    (name == "neg_ratio").then(|| top * if up { g / 2.0 } else { bump(g) })
                })
            })
            .collect();
        registered_on_ratio(2, &metas, &data)
    };
    let good = on([2.0, 0.8, 0.5], false);
    assert_eq!(good.verdict, Verdict::Pass, "{}", good.measured);
    for (c, why) in [
        (on([0.8, 0.6, 0.5], false), "the softest never above 1"),
        (
            on([2.0, 0.8, 0.5], true),
            "the softest's maximum at the last strain",
        ),
        (on([20.0, 0.8, 0.5], false), "a peak beyond 10"),
        (on([2.0, 0.8, 0.05], false), "a peak below 1/10"),
    ] {
        assert_eq!(c.verdict, Verdict::Fail, "{why}: {}", c.measured);
    }
}
