//! Claim 8 (the onset of buckling against the onset of nonlinearity) recomputed from the
//! published files alone (`networks.csv`, `claims.csv`), with code that shares nothing with
//! `mikado::verify`: its registered reading and the revised readings of 2026-12-18 and
//! 2026-12-21. The recipe, found from docs/shear.md and docs/claims.md and by trying the
//! candidates against the printed numbers:
//! - each network is its +/- gamma pair: sigma_S odd, sigma_N and the energies even; a
//!   strain counts where both runs converged;
//! - K = d sigma_S / d gamma and B = (dE_C/dgamma)/(dE/dgamma), three-point second-order
//!   stencil on the non-uniform grid, two-point one-sided at the ends, empty where a point of
//!   the stencil did not converge; B over its value at the first strain; G0 = sigma_S/gamma
//!   at the first strain;
//! - an onset is the first strain where |y/ref - 1| reaches 0.1, interpolated linearly in
//!   ln gamma between that strain and the one before (-sigma_N/sigma_S: where it reaches 0.1);
//! - registered and 2026-12-18: onsets of the ensemble mean curves (mean over the networks
//!   with a value at that strain): B the mean of the normalized per-network B, K the mean of
//!   the raw K against the mean of the networks' G0, -sigma_N/sigma_S the mean of the
//!   per-network ratios; the separation's standard error that of the per-network separations;
//! - 2026-12-21: per-network onsets (a network that never departs counted at its last
//!   strain), geometric means printed, the mean per-network separation judged with Student's
//!   critical value for n - 1 degrees of freedom at the coverage of 2 normal standard errors.
use std::collections::BTreeMap;
use std::path::Path;

#[derive(serde::Deserialize)]
struct Row {
    length: f64,
    midpoints: u32,
    density: f64,
    kappa: f64,
    seed: u64,
    direction: String,
    gamma: f64,
    sigma_s: f64,
    sigma_n: f64,
    energy: f64,
    e_compress: f64,
    converged: bool,
}

/// One network's symmetrized step and what derives from it.
struct Step {
    gamma: f64,
    ok: bool,
    s: f64,
    n: f64,
    k: Option<f64>,
    b: Option<f64>,
}

/// d y / d x: three-point second-order stencil on a non-uniform grid, two-point one-sided
/// at the ends; None where a point of the stencil is not `ok`.
pub(super) fn derivative(x: &[f64], y: &[f64], ok: &[bool]) -> Vec<Option<f64>> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let (lo, hi) = if i == 0 {
                (0, 1)
            } else if i == n - 1 {
                (n - 2, n - 1)
            } else {
                (i - 1, i + 1)
            };
            if !(lo..=hi).all(|j| ok[j]) {
                return None;
            }
            Some(if i == 0 || i == n - 1 {
                (y[hi] - y[lo]) / (x[hi] - x[lo])
            } else {
                let (h1, h2) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                -h2 / (h1 * (h1 + h2)) * y[i - 1]
                    + (h2 - h1) / (h1 * h2) * y[i]
                    + h1 / (h2 * (h1 + h2)) * y[i + 1]
            })
        })
        .collect()
}

/// Every network of (density, kappa) among the runs that go furthest, as its +/- gamma pair.
fn networks(rows: &[Row], density: f64, kappa: f64) -> BTreeMap<u64, Vec<Step>> {
    let at = |r: &&Row| r.density == density && r.kappa == kappa;
    let mut count: BTreeMap<u64, usize> = BTreeMap::new();
    for r in rows.iter().filter(at) {
        *count.entry(r.seed).or_default() += 1;
    }
    let longest = count.values().copied().max().unwrap_or(0);
    let mut pair: BTreeMap<(u64, u64), [Option<&Row>; 2]> = BTreeMap::new();
    for r in rows.iter().filter(at).filter(|r| count[&r.seed] == longest) {
        let side = match r.direction.as_str() {
            "plus" => 0,
            "minus" => 1,
            d => panic!("direction {d}"),
        };
        pair.entry((r.seed, r.gamma.abs().to_bits())).or_default()[side] = Some(r);
    }
    let mut raw: BTreeMap<u64, Vec<(f64, bool, f64, f64, f64, f64)>> = BTreeMap::new();
    for ((seed, _), [p, m]) in pair {
        let (Some(p), Some(m)) = (p, m) else { continue };
        raw.entry(seed).or_default().push((
            p.gamma.abs(),
            p.converged && m.converged,
            0.5 * (p.sigma_s - m.sigma_s),
            0.5 * (p.sigma_n + m.sigma_n),
            0.5 * (p.energy + m.energy),
            0.5 * (p.e_compress + m.e_compress),
        ));
    }
    raw.into_iter()
        .map(|(seed, mut v)| {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let g: Vec<f64> = v.iter().map(|t| t.0).collect();
            let ok: Vec<bool> = v.iter().map(|t| t.1).collect();
            let col = |f: fn(&(f64, bool, f64, f64, f64, f64)) -> f64| {
                v.iter().map(f).collect::<Vec<f64>>()
            };
            let k = derivative(&g, &col(|t| t.2), &ok);
            let de = derivative(&g, &col(|t| t.4), &ok);
            let dc = derivative(&g, &col(|t| t.5), &ok);
            let braw: Vec<Option<f64>> = de
                .iter()
                .zip(&dc)
                .map(|(e, c)| Some((*c)? / (*e)?))
                .collect();
            let b0 = braw[0].expect("B at the first strain");
            let steps = (0..g.len())
                .map(|i| Step {
                    gamma: g[i],
                    ok: ok[i],
                    s: v[i].2,
                    n: v[i].3,
                    k: k[i],
                    b: braw[i].map(|x| x / b0),
                })
                .collect();
            (seed, steps)
        })
        .collect()
}

/// The first strain where |y/reference - 1| reaches 0.1 (or y reaches `level` from below,
/// with `level`), linear in ln gamma from the strain before.
fn onset(curve: &[(f64, f64)], reference: f64, level: Option<f64>) -> Option<f64> {
    let d = |y: f64| match level {
        Some(_) => y,
        None => (y / reference - 1.0).abs(),
    };
    let at = level.unwrap_or(0.1);
    let i = curve.iter().position(|p| d(p.1) >= at)?;
    if i == 0 {
        return Some(curve[0].0);
    }
    let ((g0, y0), (g1, y1)) = (curve[i - 1], curve[i]);
    let t = (at - d(y0)) / (d(y1) - d(y0));
    Some((g0.ln() + t * (g1.ln() - g0.ln())).exp())
}

/// The mean, at each strain, over the networks that have a value there.
fn mean_curve(
    nets: &BTreeMap<u64, Vec<Step>>,
    f: impl Fn(&Step) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let mut at: BTreeMap<u64, (f64, usize)> = BTreeMap::new();
    for steps in nets.values() {
        for s in steps {
            if let Some(y) = f(s) {
                let e = at.entry(s.gamma.to_bits()).or_default();
                e.0 += y;
                e.1 += 1;
            }
        }
    }
    at.into_iter()
        .map(|(g, (sum, n))| (f64::from_bits(g), sum / n as f64))
        .collect()
}

fn per_network(steps: &[Step], f: impl Fn(&Step) -> Option<f64>) -> Vec<(f64, f64)> {
    steps
        .iter()
        .filter_map(|s| Some((s.gamma, f(s)?)))
        .collect()
}

fn g0(steps: &[Step]) -> f64 {
    assert!(steps[0].ok, "first strain not converged");
    steps[0].s / steps[0].gamma
}

fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// ln Gamma (Lanczos, g = 7).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let t = x + 7.5;
    let s: f64 = C[0] + (1..9).map(|i| C[i] / (x + i as f64)).sum::<f64>();
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
}

/// Student's two-sided critical value for `df` degrees of freedom at the coverage of 2
/// normal standard errors (erf(sqrt 2) = 0.954500), by Simpson's rule and bisection.
fn student_critical(df: f64) -> f64 {
    let c = (ln_gamma((df + 1.0) / 2.0) - ln_gamma(df / 2.0)).exp()
        / (df * std::f64::consts::PI).sqrt();
    let pdf = |t: f64| c * (1.0 + t * t / df).powf(-(df + 1.0) / 2.0);
    let central = |x: f64| {
        let n = 4000;
        let h = x / n as f64;
        let s: f64 = (0..=n)
            .map(|i| {
                pdf(i as f64 * h)
                    * if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    }
            })
            .sum();
        2.0 * s * h / 3.0
    };
    let (mut lo, mut hi) = (0.0, 50.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if central(mid) < 0.954_499_736_103_641_6 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// The number printed right after `label` in `text` ("B at 1.458e-4," gives 1.458e-4).
fn after(text: &str, label: &str) -> f64 {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("{label} not in {text}"))
        + label.len();
    let word: String = text[at..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-' | '+'))
        .collect();
    word.trim_end_matches('.')
        .parse()
        .unwrap_or_else(|_| panic!("{word:?} after {label}"))
}

/// Within the rounding of a number printed with `digits` significant digits.
fn sig(x: f64, printed: f64, digits: i32) -> bool {
    (x - printed).abs() <= 0.5001 * 10f64.powi(-(digits - 1)) * printed.abs()
}

/// Within the rounding of a number printed to 2 decimals ("-0.26").
fn dec2(x: f64, printed: f64) -> bool {
    (x - printed).abs() <= 0.005_01
}

/// Claim 8's three readings recomputed from `dir`'s `networks.csv` and compared with its
/// `claims.csv`. Returns how many numbers agreed; panics at the first that does not.
pub fn claim8(dir: &Path) -> usize {
    claim8_files(&dir.join("networks.csv"), &dir.join("claims.csv"))
}

/// The same from any two files (`figures/out-of-sample/` has `out_of_sample_networks.csv`
/// and `out_of_sample.csv`).
pub fn claim8_files(networks_csv: &Path, claims_csv: &Path) -> usize {
    let rows: Vec<Row> = csv::Reader::from_path(networks_csv)
        .unwrap()
        .deserialize()
        .map(|x: Result<Row, _>| x.unwrap())
        .collect();
    let mut c = csv::Reader::from_path(claims_csv).unwrap();
    let header = c.headers().unwrap().clone();
    let field = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (id, reading, meas, verdict) = (
        field("id"),
        field("reading"),
        field("measured"),
        field("verdict"),
    );
    let claims: Vec<csv::StringRecord> = c.records().map(|x| x.unwrap()).collect();
    // The rows of the paper's model (m = 1): a claims table at two resolutions has each
    // reading again at the finer one, on networks networks.csv holds at that m.
    let at_m = field("midpoints");
    let row = |prefix: &str| {
        claims
            .iter()
            .find(|r| &r[id] == "8" && &r[at_m] == "1" && r[reading].starts_with(prefix))
    };
    let rows: Vec<Row> = rows.into_iter().filter(|r| r.midpoints == 1).collect();
    let registered = row("registered").expect("claim 8 registered");
    let m = &registered[meas];
    let density = after(m, "L/l_c =");
    // The filament length of the networks at that density (one per published folder).
    let length = rows
        .iter()
        .find(|r| r.density == density)
        .expect("density")
        .length;
    let rows: Vec<Row> = rows.into_iter().filter(|r| r.length == length).collect();
    let mut kappas: Vec<f64> = rows
        .iter()
        .filter(|r| r.density == density)
        .map(|r| r.kappa)
        .collect();
    kappas.sort_by(f64::total_cmp);
    kappas.dedup();
    let mut agreed = 0;
    let mut all_within = [true, true];
    let mut judged = 0;
    for kappa in kappas {
        let label = format!("kappa {kappa:e}:");
        if !m.contains(&label) {
            continue;
        }
        judged += 1;
        let section = |text: &str| -> String {
            let s = &text[text.find(&label).unwrap() + label.len()..];
            s[..s.find("; kappa").unwrap_or(s.len())].to_string()
        };
        let nets = networks(&rows, density, kappa);
        let n = nets.len();
        // Registered: the onsets of the mean curves.
        let b_on = onset(&mean_curve(&nets, |s| s.b), 1.0, None).expect("B departs");
        let g0_mean = nets.values().map(|s| g0(s)).sum::<f64>() / n as f64;
        let k_on = onset(&mean_curve(&nets, |s| s.k), g0_mean, None).expect("K departs");
        let ratio = mean_curve(&nets, |s| s.ok.then(|| -s.n / s.s));
        let r_on = onset(&ratio, 0.0, Some(0.1)).expect("-sigma_N/sigma_S reaches 0.1");
        // Per network: B, K (from its own G0), -sigma_N/sigma_S, sigma_N/gamma^2.
        let mut each = Vec::new();
        for steps in nets.values() {
            let last = |c: &[(f64, f64)]| c.last().unwrap().0;
            let bc = per_network(steps, |s| s.b);
            let kc = per_network(steps, |s| s.k);
            let rc = per_network(steps, |s| s.ok.then(|| -s.n / s.s));
            let qc = per_network(steps, |s| s.ok.then(|| s.n / (s.gamma * s.gamma)));
            each.push([
                onset(&bc, 1.0, None).unwrap_or(last(&bc)),
                onset(&kc, g0(steps), None).unwrap_or(last(&kc)),
                onset(&rc, 0.0, Some(0.1)).unwrap_or(last(&rc)),
                onset(&qc, qc[0].1, None).unwrap_or(last(&qc)),
            ]);
        }
        let reg = section(m);
        for (name, x, printed) in [
            ("B", b_on, after(&reg, "B at")),
            ("K", k_on, after(&reg, "K at")),
        ] {
            assert!(
                sig(x, printed, 4),
                "claim 8 registered {label} {name} at {x} against {printed}"
            );
            agreed += 1;
        }
        let separations = [
            (
                log10_ratio(b_on, k_on),
                each.iter()
                    .map(|o| log10_ratio(o[0], o[1]))
                    .collect::<Vec<f64>>(),
            ),
            (
                log10_ratio(b_on, k_on.min(r_on)),
                each.iter()
                    .map(|o| log10_ratio(o[0], o[1].min(o[2])))
                    .collect(),
            ),
        ];
        // A reading's separation of the mean curves and, with two or more networks, the
        // standard error of the per-network separations, against its printed text.
        let separation_agrees = |reading: &str, text: &str, (sep, per): &(f64, Vec<f64>)| {
            let printed = after(text, "(");
            assert!(
                dec2(*sep, printed),
                "claim 8 {reading} {label} separation {sep} against {printed}"
            );
            if n < 2 {
                return 1;
            }
            let se = mean_se(per).1;
            let p = after(text, "+/-");
            assert!(
                dec2(se, p),
                "claim 8 {reading} {label} standard error {se} against {p}"
            );
            2
        };
        agreed += separation_agrees("registered", &reg, &separations[0]);
        all_within[0] &= separations[0].0.abs() <= 0.5;
        // Revised on 2026-12-18: against the first of K's onset and -sigma_N/sigma_S = 0.1.
        if let Some(r18) = row("revised on 2026-12-18") {
            let t = section(&r18[meas]);
            for (name, x, lab) in [
                ("B", b_on, "B at"),
                ("K", k_on, "K at"),
                ("ratio", r_on, "-sigma_N/sigma_S at"),
            ] {
                let printed = after(&t, lab);
                assert!(
                    sig(x, printed, 4),
                    "claim 8 2026-12-18 {label} {name} at {x} against {printed}"
                );
                agreed += 1;
            }
            agreed += separation_agrees("2026-12-18", &t, &separations[1]);
            all_within[1] &= separations[1].0.abs() <= 0.5;
        }
        // Revised on 2026-12-21: per-network onsets, each from its own small-strain law.
        if let Some(r21) = row("revised on 2026-12-21") {
            let t = section(&r21[meas]);
            let geo = |j: usize| (each.iter().map(|o| o[j].ln()).sum::<f64>() / n as f64).exp();
            for (name, j, lab) in [
                ("B", 0, "B at"),
                ("K", 1, "K at"),
                ("sigma_N/gamma^2", 3, "sigma_N/gamma^2 at"),
            ] {
                let printed = after(&t, lab);
                assert!(
                    sig(geo(j), printed, 4),
                    "claim 8 2026-12-21 {label} {name} at {} against {printed}",
                    geo(j)
                );
                agreed += 1;
            }
            let seps: Vec<f64> = each
                .iter()
                .map(|o| log10_ratio(o[0], o[1].min(o[3])))
                .collect();
            let k_first = each.iter().filter(|o| o[1] < o[3]).count();
            assert_eq!(
                after(&t, "K first in") as usize,
                k_first,
                "claim 8 2026-12-21 {label} K first"
            );
            assert_eq!(
                after(&t, "sigma_N in") as usize,
                n - k_first,
                "claim 8 2026-12-21 {label} sigma_N first"
            );
            agreed += 2;
            let (mean, se) = if n > 1 {
                mean_se(&seps)
            } else {
                (seps[0], 0.0)
            };
            let printed = after(&t, "separation");
            assert!(
                dec2(mean, printed),
                "claim 8 2026-12-21 {label} separation {mean} against {printed}"
            );
            agreed += 1;
            let verdict = if n > 1 {
                let crit = student_critical(n as f64 - 1.0);
                let p = after(&t, "critical");
                assert!(
                    dec2(crit, p),
                    "claim 8 2026-12-21 {label} critical value {crit} against {p}"
                );
                let p = after(&t, "+/-");
                assert!(
                    dec2(se, p),
                    "claim 8 2026-12-21 {label} standard error {se} against {p}"
                );
                agreed += 2;
                if (0.5 - mean.abs()) > crit * se {
                    "pass"
                } else if (mean.abs() - 0.5) > crit * se {
                    "FAIL"
                } else {
                    "not resolved"
                }
            } else if mean.abs() <= 0.5 {
                "pass"
            } else {
                "FAIL"
            };
            let printed = t.rsplit(':').next().unwrap().trim();
            assert_eq!(printed, verdict, "claim 8 2026-12-21 {label} verdict");
            agreed += 1;
        }
    }
    assert!(judged > 0, "no kappa of claim 8 found");
    // The verdicts of the two readings judged on the mean curves: pass iff every kappa's
    // separation is within half a decade.
    for (i, prefix) in ["registered", "revised on 2026-12-18"]
        .into_iter()
        .enumerate()
    {
        if let Some(r) = row(prefix) {
            let want = if all_within[i] { "pass" } else { "fail" };
            assert_eq!(r[verdict].to_lowercase(), want, "claim 8 {prefix} verdict");
            agreed += 1;
        }
    }
    agreed
}

fn log10_ratio(a: f64, b: f64) -> f64 {
    (a / b).log10()
}
