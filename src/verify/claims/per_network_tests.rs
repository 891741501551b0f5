//! Known answers for the readings of 2026-12-21, and for claims 8's and 10's registered
//! readings and those of 2026-12-18 on the same kind of networks: synthetic networks whose onsets are set exactly,
//! so that each verdict (pass, FAIL, not resolved, not tested) is the one built in.

use super::*;
use crate::collapse::networks::NetworkRows;
use crate::collapse::{ObsRow, SeriesMeta, SeriesRow, OBSERVABLES};
use crate::verify::tests::{means_of, test_names};

/// The shared test point (`verify::tests::meta`) over `seeds` networks, symmetrized or not.
fn meta(density: f64, kappa: f64, seeds: usize, pair: bool) -> SeriesMeta {
    SeriesMeta {
        pair,
        seeds: (1..=seeds as u64).collect(),
        g0_count: seeds,
        ..crate::verify::tests::meta(density, kappa)
    }
}

fn grid() -> Vec<f64> {
    (0..81)
        .map(|i| 1e-5 * 10f64.powf(i as f64 / 20.0))
        .collect()
}

/// One network whose observables at strain gamma are `f(gamma)` by name.
fn network(seed: u64, f: impl Fn(f64, &str) -> Option<f64>) -> NetworkRows {
    let rows = grid()
        .into_iter()
        .map(|g| {
            let mut values = [None; OBSERVABLES.len()];
            for (c, name) in OBSERVABLES.iter().enumerate() {
                values[c] = f(g, name);
            }
            ObsRow {
                gamma: g,
                converged: true,
                values,
            }
        })
        .collect();
    NetworkRows { seed, rows }
}

/// The mean rows (these readings read the networks; the means only need to exist).
fn mean_rows() -> Vec<SeriesRow> {
    grid()
        .into_iter()
        .map(|g| SeriesRow {
            gamma: g,
            n: 1,
            n_runs: 1,
            mean: [Some(0.0); OBSERVABLES.len()],
            std: [None; OBSERVABLES.len()],
            count: [1; OBSERVABLES.len()],
        })
        .collect()
}

/// A deterministic zero-mean scatter of unit spread over n networks.
fn scatter(i: usize) -> f64 {
    [1.0, -1.0, 0.5, -0.5, 1.5, -1.5, 0.0, 0.0][i % 8]
}

/// -sigma_N/sigma_S rising linearly in ln gamma through NNS_LEVEL at `onset`, exactly.
fn ratio_network(seed: u64, onset: f64) -> NetworkRows {
    network(seed, move |g, name| {
        (name == "neg_ratio").then(|| NNS_LEVEL * (1.0 + (g / onset).ln() / 5.0))
    })
}

/// Claim 10's trend reading on four densities, n networks each, with per-network onsets
/// exp(a + slope ln(L/l_c) + sd x scatter), and `shift` added to the ln onset of L/l_c 15.
fn claim10_on(slope: f64, sd: f64, n: usize, shift: f64) -> Claim {
    let densities = [11.0, 13.0, 15.0, 20.0];
    let metas: Vec<SeriesMeta> = densities.iter().map(|&d| meta(d, 1e-5, n, true)).collect();
    let rows = mean_rows();
    let nets: Vec<Vec<NetworkRows>> = densities
        .iter()
        .map(|&d| {
            (0..n)
                .map(|i| {
                    let extra = if d == 15.0 { shift } else { 0.0 };
                    // Centred on an onset of 1e-3 at L/l_c = 14, inside the grid's 1e-5 to 0.1.
                    let ln_onset =
                        f64::ln(1e-3) + slope * f64::ln(d / 14.0) + sd * scatter(i) + extra;
                    ratio_network(i as u64 + 1, ln_onset.exp())
                })
                .collect()
        })
        .collect();
    let all: Vec<Series> = metas
        .iter()
        .zip(&nets)
        .map(|(m, n)| Series {
            source: Source::RatioDensity,
            key: "k",
            meta: m,
            rows: &rows,
            networks: n,
            levels: None,
        })
        .collect();
    claim10_density_trend(&Data::new(&all, Thresholds::REGISTERED, test_names))
}

#[test]
fn claim10_trend_passes_fails_or_is_unresolved_as_built() {
    let rising = claim10_on(1.3, 0.1, 8, 0.0);
    assert_eq!(rising.verdict, Verdict::Pass, "{}", rising.measured);
    assert!(rising.measured.contains("going the wrong way: none"));
    assert!(rising.reading.starts_with("revised on 2026-12-21"));
    let falling = claim10_on(-1.3, 0.1, 8, 0.0);
    assert_eq!(falling.verdict, Verdict::Fail, "{}", falling.measured);
    assert!(
        !falling.measured.contains("first strain"),
        "{}",
        falling.measured
    );
    let flat = claim10_on(0.0, 0.4, 8, 0.0);
    assert_eq!(flat.verdict, Verdict::NotResolved, "{}", flat.measured);
}

#[test]
fn claim10_names_the_pair_that_goes_the_wrong_way() {
    // L/l_c = 15 half a unit of ln gamma early: 13 -> 15 goes the wrong way, beyond Welch's
    // critical value at this spread, while the trend over four densities still rises.
    let c = claim10_on(1.3, 0.05, 8, -0.4);
    assert!(
        c.measured.contains("going the wrong way: 1"),
        "{}",
        c.measured
    );
    assert!(c.measured.contains("13 -> 15: -0.2"), "{}", c.measured);
    assert!(c.measured.contains("opposite"), "{}", c.measured);
}

#[test]
fn claim10_fits_that_disagree_are_not_resolved() {
    // Two networks per density at a large spread: the unweighted fit over 8 networks has
    // 6 degrees of freedom, the weighted one over the 4 means 2 (critical about 4.5), so a
    // moderate trend passes the first and not the second.
    let c = claim10_on(1.0, 0.15, 2, 0.0);
    assert!(c.measured.contains("(pass)"), "{}", c.measured);
    assert!(c.measured.contains("(not resolved)"), "{}", c.measured);
    assert_eq!(c.verdict, Verdict::NotResolved);
}

#[test]
fn claim10_needs_three_densities() {
    let metas = [meta(11.0, 1e-5, 2, true), meta(13.0, 1e-5, 2, true)];
    let rows = mean_rows();
    let nets = vec![ratio_network(1, 1e-3), ratio_network(2, 2e-3)];
    let all: Vec<Series> = metas
        .iter()
        .map(|m| Series {
            source: Source::RatioDensity,
            key: "k",
            meta: m,
            rows: &rows,
            networks: &nets,
            levels: None,
        })
        .collect();
    let c = claim10_density_trend(&Data::new(&all, Thresholds::REGISTERED, test_names));
    assert_eq!(c.verdict, Verdict::NotTested);
}

/// A network of a +/- gamma pair whose B, K and sigma_N/gamma^2 leave their small-strain
/// laws by ONSET_CHANGE exactly at `gb`, `gk` and `gn` (each departure linear in gamma).
fn response_network(seed: u64, gb: f64, gk: f64, gn: f64) -> NetworkRows {
    let g0 = 0.3;
    network(seed, move |g, name| match name {
        "b" => Some(1.0 - ONSET_CHANGE * g / gb),
        "g" => Some(g0),
        "k" => Some(g0 * (1.0 + ONSET_CHANGE * g / gk)),
        "sigma_n" => Some(-0.2 * g * g * (1.0 + ONSET_CHANGE * (g - 1e-5) / gn)),
        _ => None,
    })
}

/// Claim 8's onset-law reading at one kappa: n networks whose B onset is `sep` decades
/// (plus `sd` x scatter) from the earlier of K's and sigma_N's.
fn claim8_on(sep: f64, sd: f64, n: usize, pair: bool) -> Claim {
    let m = meta(15.0, 1e-5, n, pair);
    let rows = mean_rows();
    let nets: Vec<NetworkRows> = (0..n)
        .map(|i| {
            let gk = 1e-3;
            let gn = 3e-3;
            let gb = gk * 10f64.powf(sep + sd * scatter(i));
            response_network(i as u64 + 1, gb, gk, gn)
        })
        .collect();
    let all = [Series {
        source: Source::Response,
        key: "k",
        meta: &m,
        rows: &rows,
        networks: &nets,
        levels: None,
    }];
    claim8_onset_law(&Data::new(&all, Thresholds::REGISTERED, test_names))
}

#[test]
fn claim8_onsets_coincide_or_not_as_built() {
    let near = claim8_on(-0.2, 0.05, 8, true);
    assert_eq!(near.verdict, Verdict::Pass, "{}", near.measured);
    assert!(
        near.measured.contains("separation -0.20"),
        "{}",
        near.measured
    );
    assert!(near.measured.contains("K first in 8"), "{}", near.measured);
    let far = claim8_on(-1.5, 0.05, 8, true);
    assert_eq!(far.verdict, Verdict::Fail, "{}", far.measured);
    // At the bound, with a spread: neither inside nor outside beyond Student's value.
    let edge = claim8_on(-0.45, 0.3, 4, true);
    assert_eq!(edge.verdict, Verdict::NotResolved, "{}", edge.measured);
}

#[test]
fn claim8_reads_sigma_n_only_from_a_symmetrized_pair() {
    let single = claim8_on(-0.2, 0.05, 8, false);
    assert_eq!(single.verdict, Verdict::NotTested, "{}", single.measured);
}

/// Claim 10's three readings (registered, revised on 2026-12-18 and on 2026-12-21) on four
/// densities, n networks each, onsets built as in [`claim10_on`] (no shift), with the means
/// computed from the networks.
fn claim10_readings(slope: f64, sd: f64, n: usize) -> [Claim; 3] {
    let densities = [11.0, 13.0, 15.0, 20.0];
    let metas: Vec<SeriesMeta> = densities.iter().map(|&d| meta(d, 1e-5, n, true)).collect();
    let nets: Vec<Vec<NetworkRows>> = densities
        .iter()
        .map(|&d| {
            (0..n)
                .map(|i| {
                    let ln_onset = f64::ln(1e-3) + slope * f64::ln(d / 14.0) + sd * scatter(i);
                    ratio_network(i as u64 + 1, ln_onset.exp())
                })
                .collect()
        })
        .collect();
    let rows: Vec<Vec<SeriesRow>> = nets.iter().map(|n| means_of(n)).collect();
    let all: Vec<Series> = (0..densities.len())
        .map(|i| Series {
            source: Source::RatioDensity,
            key: "k",
            meta: &metas[i],
            rows: &rows[i],
            networks: &nets[i],
            levels: None,
        })
        .collect();
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    [claim10(&d), claim10_revised(&d), claim10_density_trend(&d)]
}

#[test]
fn claim10_every_reading_follows_the_trend_it_was_built_with() {
    // A steep rise with little scatter: every pair and every fit rises.
    for c in claim10_readings(1.3, 0.1, 8) {
        assert_eq!(c.verdict, Verdict::Pass, "{}: {}", c.reading, c.measured);
    }
    // A steep fall: every reading fails.
    for c in claim10_readings(-1.3, 0.1, 8) {
        assert_eq!(c.verdict, Verdict::Fail, "{}: {}", c.reading, c.measured);
    }
    // No trend, much scatter: none can decide.
    for c in claim10_readings(0.0, 0.4, 8) {
        assert_eq!(
            c.verdict,
            Verdict::NotResolved,
            "{}: {}",
            c.reading,
            c.measured
        );
    }
}

/// Claim 8's registered reading and that of 2026-12-18 at one kappa, 8 networks: B (1 at
/// the first strain) leaves 1 by ONSET_CHANGE at `gb`, K leaves G0 = 0.3 by it at `gk`, and -sigma_N/sigma_S reaches
/// NNS_LEVEL at `gr` (each linear in gamma), every network alike but for a small scatter.
fn claim8_early_readings(gb: f64, gk: f64, gr: f64) -> [Claim; 2] {
    let m = SeriesMeta {
        g0_mean: Some(0.3),
        ..meta(15.0, 1e-5, 8, true)
    };
    let nets: Vec<NetworkRows> = (0..8)
        .map(|i| {
            let f = 10f64.powf(0.02 * scatter(i));
            let base = response_network(i as u64 + 1, gb * f, gk * f, 1.0);
            // B normalized to 1 at the first strain (1e-5), as the runs' B is.
            let extra = network(0, |g, name| match name {
                "neg_ratio" => Some(NNS_LEVEL * g / (gr * f)),
                "b" => Some(1.0 - ONSET_CHANGE * (g - 1e-5) / (gb * f - 1e-5)),
                _ => None,
            });
            let (c, cb) = (Obs::NegRatio.index(), Obs::B.index());
            NetworkRows {
                seed: base.seed,
                rows: base
                    .rows
                    .into_iter()
                    .zip(extra.rows)
                    .map(|(mut r, q)| {
                        r.values[c] = q.values[c];
                        r.values[cb] = q.values[cb];
                        r
                    })
                    .collect(),
            }
        })
        .collect();
    let rows = means_of(&nets);
    let all = [Series {
        source: Source::Response,
        key: "k",
        meta: &m,
        rows: &rows,
        networks: &nets,
        levels: None,
    }];
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    [claim8(&d), claim8_revised(&d)]
}

#[test]
fn claim8_registered_and_revised_readings_as_built() {
    // B with K (0.08 decade apart): both pass.
    let [reg, rev] = claim8_early_readings(1e-3, 1.2e-3, 5e-3);
    assert_eq!(reg.verdict, Verdict::Pass, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    // K two decades after B, -sigma_N/sigma_S with it: the registered reading fails, the
    // revised one (the earlier of the two) passes.
    let [reg, rev] = claim8_early_readings(1e-3, 0.1, 1.5e-3);
    assert_eq!(reg.verdict, Verdict::Fail, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    // Both two decades after B: both fail.
    let [reg, rev] = claim8_early_readings(1e-3, 0.1, 0.1);
    assert_eq!(reg.verdict, Verdict::Fail, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Fail, "{}", rev.measured);
}
