//! Fig. 9 (convergence in the discretization) recomputed from the published files alone
//! (`fig9_networks.csv`, every network at every m; `fig9_convergence.csv`), with code that
//! shares nothing with `mikado::collapse` or `mikado::plot` but claim 8's stencil. The recipe,
//! from the caption and docs/resolution.md:
//! - each network its +/- gamma pair (sigma_S odd, sigma_N and the energies even), a strain
//!   counted where both runs converged; G = sigma_S/gamma, -sigma_N/sigma_S, K = d sigma_S /
//!   d gamma and B = (dE_C/dgamma)/(dE/dgamma) over its value at the first strain;
//! - the regimes on the reference m's ensemble mean of -sigma_N/sigma_S (the mean over the
//!   networks with a value at each strain): linear the first strain, onset the first where it
//!   reaches 0.1, peak its largest (the first of equals), large strain the one before the last;
//! - at each, the networks with a value at every m; per m their mean and its standard error;
//!   from the three finest the order p of f(h) = f_0 + C h^p, h = 1/(m + 1) (where the two
//!   differences have one sign), the continuum f_0 = f3 + (f3 - f2) h3^p/(h2^p - h3^p) where
//!   p is within [1, 4], else the finest m is the reference; each m's relative error against it.
//!
//! Not recomputed: the continuum's and the errors' standard errors (a jackknife over
//! networks), and so the converged and needed m that read them.
use super::claim8::derivative;
use std::collections::BTreeMap;
use std::path::Path;

// A row of networks.csv (fig9_networks.csv has the same columns).
use super::Row;

/// One network's observables at each strain (None where not converged or not defined):
/// G, -sigma_N/sigma_S, B, K, in the order of the CSV's names below.
struct Net {
    gamma: Vec<f64>,
    values: [Vec<Option<f64>>; 4],
}

const NAMES: [&str; 4] = ["g", "neg_ratio", "b", "k"];

fn network(mut v: Vec<(f64, bool, f64, f64, f64, f64)>) -> Net {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let g: Vec<f64> = v.iter().map(|t| t.0).collect();
    let ok: Vec<bool> = v.iter().map(|t| t.1).collect();
    let col = |i: usize| -> Vec<f64> { v.iter().map(|t| [t.2, t.3, t.4, t.5][i]).collect() };
    let (s, n, e, c) = (col(0), col(1), col(2), col(3));
    let k = derivative(&g, &s, &ok);
    let (de, dc) = (derivative(&g, &e, &ok), derivative(&g, &c, &ok));
    let braw: Vec<Option<f64>> = de
        .iter()
        .zip(&dc)
        .map(|(e, c)| Some((*c)? / (*e)?))
        .collect();
    let finite = |x: Option<f64>| x.filter(|x| x.is_finite());
    let only = |i: usize, x: Option<f64>| if ok[i] { finite(x) } else { None };
    let len = g.len();
    Net {
        values: [
            (0..len).map(|i| only(i, Some(s[i] / g[i]))).collect(),
            (0..len).map(|i| only(i, Some(-n[i] / s[i]))).collect(),
            (0..len)
                .map(|i| only(i, braw[0].and_then(|b0| Some(braw[i]? / b0))))
                .collect(),
            (0..len).map(|i| only(i, k[i])).collect(),
        ],
        gamma: g,
    }
}

/// The networks of each (kappa, m), by seed.
fn networks(rows: &[Row]) -> BTreeMap<(u64, u32), BTreeMap<u64, Net>> {
    let mut pair: BTreeMap<(u64, u32, u64, u64), [Option<&Row>; 2]> = BTreeMap::new();
    for r in rows {
        let side = usize::from(r.direction == "minus");
        let key = (
            r.kappa.to_bits(),
            r.midpoints,
            r.seed,
            r.gamma.abs().to_bits(),
        );
        pair.entry(key).or_default()[side] = Some(r);
    }
    let mut raw: BTreeMap<(u64, u32, u64), Vec<(f64, bool, f64, f64, f64, f64)>> = BTreeMap::new();
    for ((k, m, seed, _), [p, q]) in pair {
        let (Some(p), Some(q)) = (p, q) else { continue };
        raw.entry((k, m, seed)).or_default().push((
            p.gamma.abs(),
            p.converged && q.converged,
            0.5 * (p.sigma_s - q.sigma_s),
            0.5 * (p.sigma_n + q.sigma_n),
            0.5 * (p.energy + q.energy),
            0.5 * (p.e_compress + q.e_compress),
        ));
    }
    let mut out: BTreeMap<(u64, u32), BTreeMap<u64, Net>> = BTreeMap::new();
    for ((k, m, seed), v) in raw {
        out.entry((k, m)).or_default().insert(seed, network(v));
    }
    out
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn standard_error(x: &[f64]) -> Option<f64> {
    (x.len() > 1).then(|| {
        let m = mean(x);
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64 / x.len() as f64)
            .sqrt()
    })
}

/// The order p with (f1 - f2)/(f2 - f3) = (h1^p - h2^p)/(h2^p - h3^p), by Newton's method on
/// ln of both sides from p = 2 (then bisection where it leaves (0.05, 12)); None where the
/// differences change sign.
fn order(h: [f64; 3], f: [f64; 3]) -> Option<f64> {
    let (d1, d2) = (f[0] - f[1], f[1] - f[2]);
    if d1 == 0.0 || d2 == 0.0 || (d1 > 0.0) != (d2 > 0.0) {
        return None;
    }
    let g = |p: f64| {
        ((h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p))).ln() - (d1 / d2).ln()
    };
    let (mut lo, mut hi) = (0.05f64, 12.0f64);
    if g(lo) > 0.0 || g(hi) < 0.0 {
        return None;
    }
    let mut p = 2.0;
    for _ in 0..100 {
        let dg = (g(p + 1e-7) - g(p - 1e-7)) / 2e-7;
        let next = p - g(p) / dg;
        if g(p) > 0.0 {
            hi = p
        } else {
            lo = p
        }
        p = if next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    Some(p)
}

/// Fig. 9's convergence table of `dir` recomputed: every row's strain, mean, standard error,
/// networks, order, continuum and relative error; and no (observable, kappa, regime) more or
/// less than the referee finds. Returns the rows that agreed; panics at the first that does
/// not.
pub fn fig9(dir: &Path) -> usize {
    let rows: Vec<Row> = csv::Reader::from_path(dir.join("fig9_networks.csv"))
        .unwrap()
        .deserialize()
        .map(|x: Result<Row, _>| x.unwrap())
        .collect();
    let nets = networks(&rows);
    let mut printed: Vec<csv::StringRecord> = Vec::new();
    let mut r = csv::Reader::from_path(dir.join("fig9_convergence.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    for rec in r.records() {
        printed.push(rec.unwrap());
    }
    let num = |rec: &csv::StringRecord, name: &str| -> Option<f64> {
        let t = &rec[at(name)];
        (!t.is_empty()).then(|| t.parse().unwrap())
    };
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1e-12),
            "Fig. 9 {what}: {a} recomputed, {b} published"
        )
    };
    let mut kappas: Vec<u64> = nets.keys().map(|k| k.0).collect();
    kappas.dedup();
    let mut found = 0;
    let mut agreed = 0;
    for kappa in kappas {
        let mut ms: Vec<u32> = nets.keys().filter(|k| k.0 == kappa).map(|k| k.1).collect();
        ms.sort();
        let reference = &nets[&(kappa, ms[0])];
        let len = reference.values().next().unwrap().gamma.len();
        let gamma = reference.values().next().unwrap().gamma.clone();
        // The reference ensemble's mean -sigma_N/sigma_S at each strain.
        let curve: Vec<Option<f64>> = (0..len)
            .map(|j| {
                let x: Vec<f64> = reference.values().filter_map(|n| n.values[1][j]).collect();
                (!x.is_empty()).then(|| mean(&x))
            })
            .collect();
        let mut regimes = vec![("linear", 0)];
        if let Some(j) = curve.iter().position(|x| x.is_some_and(|x| x >= 0.1)) {
            regimes.push(("onset", j));
        }
        let mut peak: Option<(usize, f64)> = None;
        for (j, x) in curve.iter().enumerate() {
            if let Some(x) = *x {
                if peak.is_none_or(|(_, b)| x > b) {
                    peak = Some((j, x));
                }
            }
        }
        if let Some((j, _)) = peak {
            regimes.push(("peak", j));
        }
        regimes.push(("large strain", if len >= 3 { len - 2 } else { len - 1 }));
        for (regime, j) in regimes {
            for (o, name) in NAMES.iter().enumerate() {
                let first = &nets[&(kappa, ms[0])];
                let seeds: Vec<u64> = first
                    .keys()
                    .copied()
                    .filter(|s| {
                        ms.iter().all(|m| {
                            nets[&(kappa, *m)]
                                .get(s)
                                .is_some_and(|n| n.values[o][j].is_some())
                        })
                    })
                    .collect();
                if seeds.is_empty() {
                    continue;
                }
                let per: Vec<Vec<f64>> = ms
                    .iter()
                    .map(|m| {
                        seeds
                            .iter()
                            .map(|s| nets[&(kappa, *m)][s].values[o][j].unwrap())
                            .collect()
                    })
                    .collect();
                let means: Vec<f64> = per.iter().map(|v| mean(v)).collect();
                let k = ms.len();
                let h = |i: usize| 1.0 / (f64::from(ms[i]) + 1.0);
                let p = (k >= 3)
                    .then(|| {
                        order(
                            [h(k - 3), h(k - 2), h(k - 1)],
                            [means[k - 3], means[k - 2], means[k - 1]],
                        )
                    })
                    .flatten();
                let accepted = p.filter(|p| (1.0..=4.0).contains(p));
                let reference = match accepted {
                    Some(p) => {
                        let w = h(k - 1).powf(p) / (h(k - 2).powf(p) - h(k - 1).powf(p));
                        means[k - 1] + w * (means[k - 1] - means[k - 2])
                    }
                    None => means[k - 1],
                };
                if reference == 0.0 {
                    continue;
                }
                let kappa_f = f64::from_bits(kappa);
                let mine: Vec<&csv::StringRecord> = printed
                    .iter()
                    .filter(|r| &r[at("observable")] == *name && &r[at("regime")] == regime)
                    .filter(|r| r[at("kappa")].parse::<f64>().unwrap() == kappa_f)
                    .collect();
                assert_eq!(
                    mine.len(),
                    k,
                    "Fig. 9 {name} {regime} kappa {kappa_f}: rows"
                );
                found += 1;
                for (i, rec) in mine.iter().enumerate() {
                    let what = format!("{name} {regime} kappa {kappa_f} m {}", ms[i]);
                    assert_eq!(
                        rec[at("midpoints")].parse::<u32>().unwrap(),
                        ms[i],
                        "{what}"
                    );
                    close(
                        num(rec, "gamma").unwrap(),
                        gamma[j],
                        &format!("{what} gamma"),
                    );
                    close(means[i], num(rec, "mean").unwrap(), &format!("{what} mean"));
                    match (standard_error(&per[i]), num(rec, "standard_error")) {
                        (Some(a), Some(b)) => close(a, b, &format!("{what} standard error")),
                        (a, b) => assert_eq!(a.is_some(), b.is_some(), "{what} standard error"),
                    }
                    assert_eq!(
                        num(rec, "networks").unwrap() as usize,
                        seeds.len(),
                        "{what}"
                    );
                    match (p, num(rec, "order")) {
                        (Some(a), Some(b)) => {
                            assert!((a - b).abs() < 1e-8, "{what} order {a} against {b}")
                        }
                        (a, b) => assert_eq!(a.is_some(), b.is_some(), "{what} order"),
                    }
                    match (accepted, num(rec, "continuum")) {
                        (Some(_), Some(b)) => close(reference, b, &format!("{what} continuum")),
                        (a, b) => assert_eq!(a.is_some(), b.is_some(), "{what} continuum"),
                    }
                    let e = means[i] / reference - 1.0;
                    let printed_e = num(rec, "relative_error").unwrap();
                    assert!(
                        (e - printed_e).abs() <= 1e-9,
                        "{what} relative error {e} against {printed_e}"
                    );
                    let against = if accepted.is_some() {
                        "continuum"
                    } else {
                        "finest"
                    };
                    assert_eq!(&rec[at("against")], against, "{what}");
                    agreed += 1;
                }
            }
        }
    }
    // Every published (observable, kappa, regime) recomputed, none more.
    let mut groups: Vec<(String, String, String)> = printed
        .iter()
        .map(|r| {
            (
                r[at("observable")].to_string(),
                r[at("kappa")].to_string(),
                r[at("regime")].to_string(),
            )
        })
        .collect();
    groups.dedup();
    assert_eq!(groups.len(), found, "Fig. 9: published groups");
    assert_eq!(agreed, printed.len());
    agreed
}
