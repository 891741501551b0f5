//! The claim machinery on synthetic series with known answers: every verdict must be able to
//! fail, and a claim without data is never passed.

use super::*;
use crate::collapse::OBSERVABLES;

/// The names of the figures in these tests: one per source, none a figure of the registry.
pub(crate) fn test_names(s: Source) -> &'static str {
    match s {
        Source::Stresses => "stresses",
        Source::Response | Source::G0 | Source::Buckling => "response",
        Source::NormalVsShear => "normal-vs-shear",
        Source::Ratio | Source::RatioDensity => "ratio",
        Source::Hlm => "hlm",
        _ => "table",
    }
}

pub(super) fn meta(density: f64, kappa: f64) -> SeriesMeta {
    SeriesMeta {
        kappa,
        mu: 1.0,
        length: 1.0,
        width: 3.0,
        target_density: density,
        midpoints: 1,
        pair: false,
        seeds: vec![1],
        measured_density: density,
        l_c: 1.0 / density,
        g_aff: 1.0,
        g_affine_measured: 1.2,
        g_affine_stretch: 1.1,
        g0_mean: Some(0.5),
        g0_std: None,
        g0_count: 1,
        g0_over_affine_max: None,
    }
}

pub(super) fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// A series whose observables at strain gamma are `f(gamma)` by name (None: no value).
pub(super) fn rows(gammas: &[f64], f: impl Fn(f64, &str) -> Option<f64>) -> Vec<SeriesRow> {
    gammas
        .iter()
        .map(|&g| {
            let mut mean = [None; OBSERVABLES.len()];
            let mut count = [0; OBSERVABLES.len()];
            for (c, name) in OBSERVABLES.iter().enumerate() {
                mean[c] = f(g, name);
                count[c] = usize::from(mean[c].is_some());
            }
            SeriesRow {
                gamma: g,
                n: 1,
                n_runs: 1,
                mean,
                std: [None; OBSERVABLES.len()],
                count,
            }
        })
        .collect()
}

/// The registered reading of claim `id`.
pub(super) fn registered(claims: &[Claim], id: u32) -> &Claim {
    claims
        .iter()
        .find(|c| c.id == id && c.reading == "registered")
        .expect("every claim has its registered reading")
}

pub(super) fn series<'a>(
    source: Source,
    key: &'a str,
    meta: &'a SeriesMeta,
    rows: &'a [SeriesRow],
) -> Series<'a> {
    Series {
        source,
        key,
        meta,
        rows,
        networks: &[],
        levels: None,
    }
}

#[test]
fn spread_vanishes_after_the_right_rescaling_only() {
    let xs = grid(60, 1e-4, 1e2);
    let scales = [1e-2, 1.0, 1e2];
    // y = tanh(x / c): the same curve once x is divided by c.
    let raw: Vec<Vec<(f64, f64)>> = scales
        .iter()
        .map(|c| xs.iter().map(|&x| (x * c, (x).tanh())).collect())
        .collect();
    let scaled: Vec<Vec<(f64, f64)>> = scales
        .iter()
        .zip(&raw)
        .map(|(c, v)| v.iter().map(|&(x, y)| (x / c, y)).collect())
        .collect();
    let before = spread(&raw).unwrap();
    let after = spread(&scaled).unwrap();
    assert!(before > 0.3, "before {before}");
    assert!(after < 1e-12, "after {after}");
    // Disjoint ranges have no spread to measure.
    let disjoint = vec![vec![(1.0, 1.0), (2.0, 1.0)], vec![(3.0, 1.0), (4.0, 1.0)]];
    assert_eq!(spread(&disjoint), None);
}

#[test]
fn crossings_power_laws_and_onsets_on_exact_curves() {
    let gs = grid(31, 1e-3, 1.0);
    // y = gamma: reaches 0.01 at gamma = 0.01 exactly (linear in ln gamma between samples).
    let p: Vec<(f64, f64)> = gs.iter().map(|&g| (g, g.ln())).collect();
    let x = first_crossing(&p, 0.01f64.ln(), true).unwrap();
    assert!((x / 0.01 - 1.0).abs() < 1e-12, "{x}");
    assert_eq!(first_crossing(&p, 1.0, true), None);
    // y = gamma^2 (1 + (gamma/gc)^2): exponent 2 + 2 t/(1+t), t = (gamma/gc)^2, leaves
    // 2 +/- 0.2 where t > 1/9, i.e. gamma > gc/3.
    let gc = 0.3;
    let q: Vec<(f64, f64)> = gs
        .iter()
        .map(|&g| (g, g * g * (1.0 + (g / gc).powi(2))))
        .collect();
    let end = power_law_range(&q, 2.0, EXPONENT_TOLERANCE).unwrap();
    let ratio = gs[1] / gs[0];
    assert!(
        end <= gc / 3.0 * ratio && end >= gc / 3.0 / ratio,
        "end {end}"
    );
    // sigma_N positive up to 0.05, negative after: onset at the first sample beyond 0.05.
    let m = meta(13.0, 1e-3);
    let r = rows(&gs, |g, name| (name == "sigma_n").then_some(g - 0.05));
    let r2 = rows(&gs, |g, name| (name == "sigma_n").then_some(0.05 - g));
    let s = series(Source::Stresses, "a", &m, &r);
    let onset = negative_onset(&series(Source::Stresses, "a", &m, &r2)).unwrap();
    assert!(onset > 0.05 && onset / ratio <= 0.05, "{onset}");
    assert_eq!(negative_onset(&s), None);
}

/// The +gamma and -gamma runs of one kappa with sigma_N = -a gamma^2 + b gamma, sigma_S = g.
pub(super) fn mirrored(b: f64) -> (Vec<SeriesRow>, Vec<SeriesRow>) {
    let gs = grid(16, 1e-3, 1.0);
    let neg: Vec<f64> = gs.iter().map(|g| -g).collect();
    let model = |g: f64, name: &str| match name {
        "sigma_s" => Some(g),
        "sigma_n" => Some(-0.5 * g * g + b * g),
        "neg_ratio" => Some(-(-0.5 * g * g + b * g) / g),
        _ => None,
    };
    (rows(&gs, model), rows(&neg, model))
}

#[test]
fn an_even_normal_stress_passes_claims_1_and_11_and_a_large_odd_term_fails_them() {
    let m = meta(13.0, 1e-3);
    // N_f = pi 9 / (2 / 13) = 184 filaments: bound 3/sqrt(184) = 0.22 on |odd| / sigma_S.
    let bound = FINITE_SIZE_SIGMAS / filaments(&m).sqrt();
    assert!((bound - 0.2211).abs() < 1e-3, "{bound}");
    for (b, ok) in [(0.0, true), (0.05, true), (0.5, false)] {
        let (plus, minus) = mirrored(b);
        let all = [
            series(Source::Plus, "p", &m, &plus),
            series(Source::Minus, "m", &m, &minus),
        ];
        let claims = evaluate(&all, test_names);
        let expect = Verdict::of(ok);
        assert_eq!(
            registered(&claims, 11).verdict,
            expect,
            "b {b}: {}",
            registered(&claims, 11).measured
        );
        assert_eq!(
            registered(&claims, 1).verdict,
            expect,
            "b {b}: {}",
            registered(&claims, 1).measured
        );
        let parts = mirror_parts(&all[0], &all[1]);
        assert!(parts.iter().all(|r| (r[4] - b * r[0]).abs() < 1e-15));
    }
}

#[test]
fn peaks_that_grow_and_move_to_smaller_strain_pass_claim_6_and_reversed_ones_fail() {
    let gs = grid(40, 1e-3, 2.0);
    // -sigma_N/sigma_S: a log-normal bump of height h at strain g0 per kappa.
    let bump = |h: f64, g0: f64| {
        move |g: f64, name: &str| {
            (name == "neg_ratio").then(|| 0.4 + h * (-(g / g0).ln().powi(2)).exp())
        }
    };
    let kappas = [1e-7, 1e-5, 1e-3];
    let metas: Vec<SeriesMeta> = kappas.iter().map(|&k| meta(15.0, k)).collect();
    for (reversed, expect) in [(false, Verdict::Pass), (true, Verdict::Fail)] {
        let data: Vec<Vec<SeriesRow>> = (0..3)
            .map(|i| {
                let j = if reversed { 2 - i } else { i };
                // Softest (i = 0): highest peak at the smallest strain.
                rows(&gs, bump(1.5 - 0.5 * j as f64, 0.01 * 5f64.powi(j as i32)))
            })
            .collect();
        let c = registered_on_ratio(6, &metas, &data);
        assert_eq!(c.verdict, expect, "{}", c.measured);
    }
}

#[test]
fn claims_without_their_data_are_not_tested_never_passed() {
    for c in evaluate(&[], test_names) {
        assert_eq!(
            c.verdict,
            Verdict::NotTested,
            "claim {}: {}",
            c.id,
            c.measured
        );
    }
    let claims = evaluate(&[], test_names);
    // A table without the figures cites none of their files, only its own.
    for c in &claims {
        for f in c.sources.split_whitespace() {
            assert!(
                [MIRROR_CSV, NETWORKS_CSV].contains(&f),
                "claim {} cites {f}, which no figure drew",
                c.id
            );
        }
    }
    // ... and with Fig. 5's curves, Fig. 5's files.
    let (metas, rows) = (
        one_seed_metas(1),
        vec![rows(&grid(5, 1e-3, 1.0), |g, n| match n {
            "sigma_s" => Some(g),
            "sigma_n" => Some(-g * g),
            _ => None,
        })],
    );
    let c = registered_on_ratio(6, &metas, &rows);
    assert!(
        c.sources
            .contains(&format!("{}.csv", test_names(Source::Ratio))),
        "{}",
        c.sources
    );
    let md = claims_md(&claims);
    assert!(
        md.contains("0 pass, 0 fail, 0 not resolved, 12 not tested"),
        "{md}"
    );
    let back: Vec<Claim> = {
        let text = claims_csv(&claims).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        r.deserialize().map(|c| c.unwrap()).collect()
    };
    assert_eq!(back, claims);
}

/// A small-strain +/- gamma pair (3 strains from 1e-5) whose sigma_N is `c` sigma_S: a
/// linear odd coefficient of exactly `c`.
pub(super) fn small_pair(c: f64) -> (Vec<SeriesRow>, Vec<SeriesRow>) {
    let gs = grid(3, 1e-5, 1e-3);
    let neg: Vec<f64> = gs.iter().map(|g| -g).collect();
    let model = move |g: f64, name: &str| match name {
        "sigma_s" => Some(g),
        "sigma_n" => Some(c * g),
        _ => None,
    };
    (rows(&gs, model), rows(&neg, model))
}

/// `n` points at L/l_c = 13, kappa = 1e-3, of one network each (seeds 1 to n).
pub(super) fn one_seed_metas(n: usize) -> Vec<SeriesMeta> {
    (0..n)
        .map(|i| SeriesMeta {
            seeds: vec![i as u64 + 1],
            ..meta(13.0, 1e-3)
        })
        .collect()
}

/// The registered reading of claim `id` judged on Fig. 5 curves, one per meta.
pub(super) fn registered_on_ratio(id: u32, metas: &[SeriesMeta], data: &[Vec<SeriesRow>]) -> Claim {
    let keys: Vec<String> = (0..data.len()).map(|i| format!("r{i}")).collect();
    let all: Vec<Series> = (0..data.len())
        .map(|i| series(Source::Ratio, &keys[i], &metas[i], &data[i]))
        .collect();
    registered(&evaluate(&all, test_names), id).clone()
}

#[test]
fn the_finite_size_scale_is_measured_from_the_spread_seeds_when_there_are_any() {
    // A mirrored network whose odd coefficient is 0.5: beyond the orientation estimate
    // 3/sqrt(184) = 0.22, within 3 x an rms spread of 0.3 measured on four seeds.
    let m = meta(13.0, 1e-3);
    let (plus, minus) = mirrored(0.5);
    let metas = one_seed_metas(4);
    let pairs: Vec<_> = [0.3, -0.3, 0.3, -0.3].map(small_pair).into();
    let mut all = vec![
        series(Source::Plus, "p", &m, &plus),
        series(Source::Minus, "m", &m, &minus),
    ];
    assert_eq!(
        registered(&evaluate(&all, test_names), 11).verdict,
        Verdict::Fail
    );
    let keys = ["a", "b", "c", "d", "e", "f", "g", "h"];
    for (i, (p, n)) in pairs.iter().enumerate() {
        all.push(series(Source::SpreadPlus, keys[2 * i], &metas[i], p));
        all.push(series(Source::SpreadMinus, keys[2 * i + 1], &metas[i], n));
    }
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    assert!(
        (d.finite_size(&m) - 0.9).abs() < 1e-12,
        "{}",
        d.finite_size(&m)
    );
    let claims = evaluate(&all, test_names);
    let c = registered(&claims, 11);
    assert_eq!(c.verdict, Verdict::Pass, "{}", c.measured);
    assert!(c.measured.contains("rms over 4 seeds"), "{}", c.measured);
}

/// The fig7 series of a G0/G_AFF given as a function of (kappa, lambda/L).
fn hlm_metas(f: impl Fn(f64, f64) -> f64) -> Vec<SeriesMeta> {
    let mut out = Vec::new();
    for density in [7.0, 13.0, 40.0] {
        for kappa in grid(13, 1e-7, 1e-1) {
            let mut m = meta(density, kappa);
            let x = crate::collapse::hlm_lambda_over_length(&m);
            m.g0_mean = Some(f(kappa, x) * m.g_aff);
            out.push(m);
        }
    }
    out
}

fn claim12_on(metas: &[SeriesMeta]) -> Claim {
    let no_rows: Vec<SeriesRow> = Vec::new();
    let all: Vec<Series> = metas
        .iter()
        .map(|m| series(Source::Hlm, "k", m, &no_rows))
        .collect();
    evaluate(&all, test_names)
        .into_iter()
        .find(|c| c.id == 12)
        .unwrap()
}

#[test]
fn claim12_passes_a_function_of_lambda_over_l_and_fails_one_of_kappa() {
    // A crossover at lambda/L = 0.1: the same curve for every density once against lambda/L.
    let by_lambda = hlm_metas(|_, x| 1.0 / (1.0 + (10.0 * x).powi(3)));
    assert_eq!(claim12_on(&by_lambda).verdict, Verdict::Pass);
    // The same crossover set by kappa alone: the densities' curves coincide against kappa
    // and fall apart against lambda/L.
    let by_kappa = hlm_metas(|k, _| 1.0 / (1.0 + 1e-4 / k));
    assert_eq!(claim12_on(&by_kappa).verdict, Verdict::Fail);
    // Without fig7: not tested, never passed.
    assert_eq!(claim12_on(&[]).verdict, Verdict::NotTested);
}

/// Claim 10 on two densities whose -sigma_N/sigma_S = 0.1 gamma / onset reach 0.1 at
/// `onsets`, measured on four networks with a relative standard deviation `rel`.
fn claim10_with_spread(onsets: [f64; 2], rel: f64) -> Claim {
    let gs = grid(9, 1e-3, 1.0);
    let metas: Vec<SeriesMeta> = [11.0, 20.0]
        .iter()
        .map(|&d| SeriesMeta {
            seeds: vec![1, 2, 3, 4],
            ..meta(d, 1e-5)
        })
        .collect();
    let c = Obs::NegRatio.index();
    let series_rows: Vec<Vec<SeriesRow>> = onsets
        .iter()
        .map(|&onset| {
            let mut r = rows(&gs, move |g, name| {
                (name == "neg_ratio").then(|| 0.1 * g / onset)
            });
            for row in &mut r {
                row.n = 4;
                row.n_runs = 4;
                row.count[c] = 4;
                row.std[c] = row.mean[c].map(|m| rel * m);
            }
            r
        })
        .collect();
    let all = vec![
        series(Source::RatioDensity, "a", &metas[0], &series_rows[0]),
        series(Source::RatioDensity, "b", &metas[1], &series_rows[1]),
    ];
    registered(&evaluate(&all, test_names), 10).clone()
}

#[test]
fn an_ordering_on_an_ensemble_passes_fails_or_is_unresolved_by_its_standard_errors() {
    // Onsets a factor 2 apart (0.69 in ln gamma). The slope of the ratio in ln gamma at the
    // crossing is ~0.1, so a relative spread rel gives a standard error of about
    // rel * 0.1 / 2 / 0.1 = rel / 2 in ln gamma per density.
    let tight = claim10_with_spread([1e-2, 2e-2], 0.1);
    assert_eq!(tight.verdict, Verdict::Pass, "{}", tight.measured);
    let reversed = claim10_with_spread([2e-2, 1e-2], 0.1);
    assert_eq!(reversed.verdict, Verdict::Fail, "{}", reversed.measured);
    let loose = claim10_with_spread([1e-2, 2e-2], 1.0);
    assert_eq!(loose.verdict, Verdict::NotResolved, "{}", loose.measured);
    assert!(
        loose.measured.contains("networks per point would resolve"),
        "{}",
        loose.measured
    );
}

#[test]
fn the_finite_size_scale_of_an_ensemble_mean_shrinks_as_one_over_sqrt_n() {
    let all: Vec<Series> = Vec::new();
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    let one = meta(13.0, 1e-3);
    let four = SeriesMeta {
        seeds: vec![1, 2, 3, 4],
        ..meta(13.0, 1e-3)
    };
    let (b1, b4) = (d.finite_size(&one), d.finite_size(&four));
    assert!((b1 / b4 - 2.0).abs() < 1e-12, "{b1} {b4}");
}

#[test]
fn the_slope_error_is_the_propagated_error_of_the_means() {
    // The slope is linear in ln y: its standard error must equal the root sum of squares of
    // the slope's changes when each mean alone moves by its standard error (to first order).
    let est = |mean: f64, se: f64| Estimate {
        mean,
        se: Some(se),
        n: 8,
    };
    let p = vec![
        (1e-7, est(0.45, 0.02)),
        (1e-6, est(0.44, 0.01)),
        (1e-5, est(0.43, 0.03)),
        (1e-4, est(0.46, 0.005)),
    ];
    let means = |q: &[(f64, Estimate)]| -> Vec<(f64, f64)> {
        q.iter().map(|(x, e)| (*x, e.mean)).collect()
    };
    let s0 = claims::log_slope(&means(&p));
    let mut var = 0.0;
    for i in 0..p.len() {
        let h = 1e-6 * p[i].1.se.unwrap();
        let mut q = p.clone();
        q[i].1.mean += h;
        let ds = (claims::log_slope(&means(&q)) - s0) / h;
        var += (ds * p[i].1.se.unwrap()).powi(2);
    }
    let se = claims::log_slope_se(&p).unwrap();
    assert!(
        (se - var.sqrt()).abs() < 1e-5 * se,
        "{se} against {}",
        var.sqrt()
    );
    // One network per point: no error to propagate.
    let single: Vec<(f64, Estimate)> = p
        .iter()
        .map(|(x, e)| {
            (
                *x,
                Estimate {
                    se: None,
                    n: 1,
                    ..*e
                },
            )
        })
        .collect();
    assert_eq!(claims::log_slope_se(&single), None);
    assert_eq!(single[0].1.show(), "0.450 (1 network)");
    assert_eq!(p[0].1.show(), "0.450 +/- 0.020 (8 networks)");
}

#[test]
fn a_falling_crossing_has_the_error_of_its_bracketing_values_through_the_slope() {
    // B falls linearly in ln gamma from 1 by 0.05 per unit: it reaches 0.9 at ln gamma = 2,
    // between the points at 1.5 and 2.5 (t = 1/2), with error (0.01 + 0.03)/2 / 0.05 = 0.4.
    let pts: Vec<(f64, Estimate)> = [0.0, 1.5, 2.5, 3.5]
        .iter()
        .zip([0.0, 0.01, 0.03, 0.0])
        .map(|(&l, se)| {
            (
                f64::exp(l),
                Estimate {
                    mean: 1.0 - 0.05 * l,
                    se: Some(se),
                    n: 4,
                },
            )
        })
        .collect();
    let (e, censored) = crossing(&pts, 0.9, false).unwrap();
    assert!(!censored);
    assert!((e.mean - 2.0).abs() < 1e-12, "{}", e.mean);
    assert!((e.se.unwrap() - 0.4).abs() < 1e-12, "{:?}", e.se);
    // Upward, the same points never reach 1.1.
    assert!(crossing(&pts, 1.1, true).is_none());
}

#[test]
fn a_point_two_figures_draw_to_different_strains_is_judged_once() {
    // L/l_c = 11 in Fig. 5's inset (to the end) and in Fig. 3(d) (cut shorter), with
    // L/l_c = 20 in Fig. 3(d) only: two densities, one ordered pair, not three.
    let gs = grid(31, 1e-3, 1.0);
    let metas = [meta(11.0, 1e-5), meta(20.0, 1e-5)];
    let long = rows(&gs, |g, name| (name == "neg_ratio").then(|| 0.1 * g / 1e-2));
    let short: Vec<SeriesRow> = long[..20].to_vec();
    let later = rows(&gs, |g, name| (name == "neg_ratio").then(|| 0.1 * g / 2e-2));
    let all = vec![
        series(Source::RatioDensity, "inset-11", &metas[0], &long),
        series(Source::Buckling, "panel-d-11", &metas[0], &short),
        series(Source::Buckling, "panel-d-20", &metas[1], &later),
    ];
    let c = registered(&evaluate(&all, test_names), 10).clone();
    assert_eq!(c.measured.matches("L/l_c 11").count(), 1, "{}", c.measured);
    assert!(c.measured.contains("1 hold"), "{}", c.measured);
    // And once among the +gamma series of claim 1 (the longer of the two).
    let d = Data::new(&all, Thresholds::REGISTERED, test_names);
    let full = d.full();
    assert_eq!(full.len(), 2);
    assert!(full.iter().any(|s| s.key == "inset-11"));
}

#[test]
fn a_row_not_tested_is_not_counted_marginal() {
    // No data at all: every reading is not tested, with robustness n/a.
    let claims = evaluate(&[], test_names);
    assert!(claims.iter().all(|c| c.verdict == Verdict::NotTested));
    let md = table_md("# t", &claims);
    let line = md
        .lines()
        .find(|l| l.starts_with("Registered readings"))
        .expect("the summary line");
    assert!(line.ends_with("12 not tested; 0 marginal."), "{line}");
}

/// The mean rows of `nets` (each observable over the networks that have it), for the
/// readings that read the ensemble means.
pub(super) fn means_of(nets: &[crate::collapse::networks::NetworkRows]) -> Vec<SeriesRow> {
    (0..nets[0].rows.len())
        .map(|j| {
            let mut mean = [None; OBSERVABLES.len()];
            let mut std = [None; OBSERVABLES.len()];
            let mut count = [0; OBSERVABLES.len()];
            for c in 0..OBSERVABLES.len() {
                let v: Vec<f64> = nets.iter().filter_map(|n| n.rows[j].values[c]).collect();
                if v.is_empty() {
                    continue;
                }
                let n = v.len() as f64;
                let m = v.iter().sum::<f64>() / n;
                mean[c] = Some(m);
                count[c] = v.len();
                if v.len() > 1 {
                    std[c] =
                        Some((v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
                }
            }
            SeriesRow {
                gamma: nets[0].rows[j].gamma,
                n: nets.len(),
                n_runs: nets.len(),
                mean,
                std,
                count,
            }
        })
        .collect()
}
