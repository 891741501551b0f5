//! Known answers for claim 3's three readings (registered, revised on 2026-12-18, and the
//! small-sample reading of 2026-12-23): synthetic networks at three kappa whose per-network
//! differences between neighbouring kappa have a mean and a spread set exactly, so that the
//! ratio of the mean difference to its standard error is the one built in.

use super::*;
use crate::collapse::networks::NetworkRows;
use crate::collapse::{ObsRow, SeriesMeta, SeriesRow, OBSERVABLES};
use crate::verify::student::critical;
use crate::verify::tests::{means_of, test_names};

const KAPPAS: [f64; 3] = [1e-6, 1e-5, 1e-4];

/// A zero-mean scatter over four networks: sample standard deviation sqrt(5/6).
const SCATTER: [f64; 4] = [1.0, -1.0, 0.5, -0.5];

fn grid() -> Vec<f64> {
    (0..41).map(|i| 1e-5 * 10f64.powf(i as f64 / 8.0)).collect()
}

/// Network `i` at kappa index `j`: sigma_S = gamma (1 + j (d + s_i)) and sigma_N = -gamma^2
/// (3 - j (dn + s_i)), where s_i is the scatter scaled so that the mean difference between
/// neighbouring kappa is `t` of its standard errors (and `tn` for |sigma_N|).
fn network(i: usize, j: usize, t: f64, tn: f64) -> NetworkRows {
    let n = SCATTER.len() as f64;
    let sd = (SCATTER.iter().map(|x| x * x).sum::<f64>() / (n - 1.0)).sqrt();
    // The per-network difference is delta + 0.01 s_i, its standard error 0.01 sd / sqrt(n).
    let se = 0.01 * sd / n.sqrt();
    let s = 0.01 * SCATTER[i];
    let (d, dn) = (t * se, tn * se);
    let j = j as f64;
    let rows = grid()
        .into_iter()
        .map(|g| {
            let mut values = [None; OBSERVABLES.len()];
            for (c, name) in OBSERVABLES.iter().enumerate() {
                values[c] = match *name {
                    "sigma_s" => Some(g * (1.0 + j * (d + s))),
                    "sigma_n" => Some(-g * g * (3.0 - j * (dn + s))),
                    _ => None,
                };
            }
            ObsRow {
                gamma: g,
                converged: true,
                values,
            }
        })
        .collect();
    NetworkRows {
        seed: i as u64 + 1,
        rows,
    }
}

/// Claim 3's three readings on Fig. 2's series built with `t` and `tn`.
fn claim3_on(t: f64, tn: f64) -> [Claim; 3] {
    let metas: Vec<SeriesMeta> = KAPPAS
        .iter()
        .map(|&k| SeriesMeta {
            pair: true,
            seeds: (1..=SCATTER.len() as u64).collect(),
            g0_count: SCATTER.len(),
            ..crate::verify::tests::meta(13.0, k)
        })
        .collect();
    let nets: Vec<Vec<NetworkRows>> = (0..KAPPAS.len())
        .map(|j| (0..SCATTER.len()).map(|i| network(i, j, t, tn)).collect())
        .collect();
    let rows: Vec<Vec<SeriesRow>> = nets.iter().map(|n| means_of(n)).collect();
    let all: Vec<Series> = (0..KAPPAS.len())
        .map(|j| Series {
            source: Source::Stresses,
            key: "k",
            meta: &metas[j],
            rows: &rows[j],
            networks: &nets[j],
            levels: None,
        })
        .collect();
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    [claim3(&d), claim3_revised(&d), claim3_small_sample(&d)]
}

#[test]
fn the_construction_sits_between_the_normal_law_and_students() {
    // 4 networks: 3 degrees of freedom.
    let c = critical(RESOLVE_SE, 3.0).unwrap();
    assert!(c > 3.0 && c < 4.0, "{c}");
}

#[test]
fn clear_orders_pass_every_reading_and_reversed_ones_fail_every_reading() {
    for c in claim3_on(10.0, 10.0) {
        assert_eq!(c.verdict, Verdict::Pass, "{}: {}", c.reading, c.measured);
    }
    let [reg, rev, small] = claim3_on(-10.0, 10.0);
    for c in [&reg, &rev, &small] {
        assert_eq!(c.verdict, Verdict::Fail, "{}: {}", c.reading, c.measured);
        assert!(c.measured.contains("sigma_S"), "{}", c.measured);
    }
    assert!(small.reading.starts_with("revised on 2026-12-23"));
    assert!(
        small.measured.contains("critical value 3."),
        "{}",
        small.measured
    );
}

#[test]
fn an_order_beyond_two_standard_errors_but_within_students_value_is_not_met_by_the_small_sample_reading(
) {
    // 2.7 standard errors: beyond the normal law's 2, within Student's value at 3 degrees of
    // freedom (above 3).
    let [reg, rev, small] = claim3_on(2.7, 10.0);
    assert_eq!(reg.verdict, Verdict::Pass, "{}", reg.measured);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    assert_eq!(small.verdict, Verdict::Fail, "{}", small.measured);
    assert!(
        small
            .measured
            .contains("not met: sigma_S increasing with kappa"),
        "{}",
        small.measured
    );
    // The same for |sigma_N|: its order is what the small-sample reading misses.
    let [_, rev, small] = claim3_on(10.0, 2.7);
    assert_eq!(rev.verdict, Verdict::Pass, "{}", rev.measured);
    assert!(
        small
            .measured
            .contains("not met: |sigma_N| decreasing with kappa"),
        "{}",
        small.measured
    );
}
