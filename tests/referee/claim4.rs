//! Claim 4 (the small-strain modulus G0 against the affine bounds, its exponent in kappa and
//! its rise with density) recomputed from the published files alone (`networks.csv`,
//! `claims.csv`) and the profile's declaration of the G0 points (its seeds, and Fig. 3's
//! `g0_densities` and `g0_kappas`: `pipeline.toml`, or the `[config]` of a published
//! folder's `audit.toml`), with code that shares nothing with `mikado::verify`. The recipe,
//! from docs/claims.md and the row's threshold text:
//! - a G0 point is every seed of the profile at (density, kappa), W, L and m = 1 of the
//!   profile, each network its +/- gamma pair at the first strain: sigma_S odd, the
//!   energies even, counted where both runs converged;
//! - per network G0 = sigma_S/gamma and E_bend/E; per point the mean G0 (sample standard
//!   deviation over its networks), E_bend/E's mean, and the means of G_AFF, the measured
//!   affine modulus and its stretch part over the point's networks;
//! - the exact bound is network by network: G0/G_affine <= 1 + gamma_min;
//! - "increasing with density": neighbouring densities at each kappa, the difference of the
//!   mean G0/G_AFF beyond z standard errors of the two independent means (per-network
//!   standard deviations over sqrt(n), one side's where the other has none; without any,
//!   the sign).
use std::collections::BTreeMap;
use std::path::Path;

// A row of networks.csv (fig9_networks.csv has the same columns).
use super::Row;

/// Where the G0 points are: the profile's network size and seeds, Fig. 3's densities and
/// kappas.
pub struct G0Points {
    width: f64,
    length: f64,
    seeds: Vec<u64>,
    densities: Vec<f64>,
    kappas: Vec<f64>,
}

impl G0Points {
    /// From a profile's table (a `[profiles.NAME]` of `pipeline.toml` or the `[config]` of
    /// an `audit.toml`).
    pub fn of(profile: &toml::Table) -> G0Points {
        let num = |v: &toml::Value| {
            v.as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .unwrap()
        };
        let list =
            |v: &toml::Value| -> Vec<f64> { v.as_array().unwrap().iter().map(num).collect() };
        let fig3 = profile["figures"]["fig3"].as_table().unwrap();
        G0Points {
            width: num(&profile["width"]),
            length: num(&profile["length"]),
            seeds: list(&profile["seeds"]).iter().map(|&s| s as u64).collect(),
            densities: list(&fig3["g0_densities"]),
            kappas: list(&fig3["g0_kappas"]),
        }
    }
}

/// One network's symmetrized first strain.
struct Network {
    gamma: f64,
    converged: bool,
    g0: f64,
    bend: f64,
    g_aff: f64,
    g_affine: f64,
    g_stretch: f64,
}

/// One G0 point over its networks.
struct Point {
    networks: usize,
    /// Mean G0 over G_AFF, and the per-network standard deviation of G0 over G_AFF; None
    /// without a converged network (the sd: below two).
    ratio: Option<(f64, Option<f64>, usize)>,
    bend: Option<f64>,
    /// The largest G0/G_affine and G0/G_AFF of one network.
    affine_max: Option<f64>,
    own_max: Option<f64>,
    stretch_dev: f64,
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn point(nets: &[Network]) -> Point {
    let ok: Vec<&Network> = nets.iter().filter(|n| n.converged).collect();
    let g_aff = mean(&nets.iter().map(|n| n.g_aff).collect::<Vec<_>>());
    let g_stretch = mean(&nets.iter().map(|n| n.g_stretch).collect::<Vec<_>>());
    let g0: Vec<f64> = ok.iter().map(|n| n.g0).collect();
    let ratio = (!g0.is_empty()).then(|| {
        let m = mean(&g0);
        let sd = (g0.len() > 1).then(|| {
            (g0.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (g0.len() - 1) as f64).sqrt()
        });
        (m / g_aff, sd.map(|s| s / g_aff), g0.len())
    });
    let max = |f: &dyn Fn(&Network) -> f64| ok.iter().map(|n| f(n)).reduce(f64::max);
    Point {
        networks: nets.len(),
        ratio,
        bend: (!ok.is_empty()).then(|| mean(&ok.iter().map(|n| n.bend).collect::<Vec<_>>())),
        affine_max: max(&|n| n.g0 / n.g_affine),
        own_max: max(&|n| n.g0 / n.g_aff),
        stretch_dev: (g_stretch / g_aff - 1.0).abs(),
    }
}

/// The networks of each G0 point, by (density, kappa) bits.
fn networks(rows: &[Row], at: &G0Points) -> BTreeMap<(u64, u64), Vec<Network>> {
    let mut first: BTreeMap<(u64, u64, u64, bool), &Row> = BTreeMap::new();
    for r in rows.iter().filter(|r| {
        r.width == at.width
            && r.length == at.length
            && r.midpoints == 1
            && at.seeds.contains(&r.seed)
            && at.densities.contains(&r.density)
            && at.kappas.contains(&r.kappa)
    }) {
        let key = (
            r.density.to_bits(),
            r.kappa.to_bits(),
            r.seed,
            r.direction == "plus",
        );
        first
            .entry(key)
            .and_modify(|f| {
                if r.gamma.abs() < f.gamma.abs() {
                    *f = r
                }
            })
            .or_insert(r);
    }
    let mut out: BTreeMap<(u64, u64), Vec<Network>> = BTreeMap::new();
    for (&(d, k, seed, plus), p) in &first {
        if !plus {
            continue;
        }
        let m = first[&(d, k, seed, false)];
        assert!(
            (p.gamma + m.gamma).abs() <= 1e-12 * p.gamma,
            "seed {seed}: no mirror"
        );
        let even = |f: fn(&Row) -> f64| 0.5 * (f(p) + f(m));
        out.entry((d, k)).or_default().push(Network {
            gamma: p.gamma,
            converged: p.converged && m.converged,
            g0: 0.5 * (p.sigma_s - m.sigma_s) / p.gamma,
            bend: even(|r| r.e_bend) / even(|r| r.energy),
            g_aff: p.g_aff,
            g_affine: p.g_affine.unwrap(),
            g_stretch: p.g_stretch.unwrap(),
        });
    }
    out
}

/// The number after `label` in `text` (up to the next space, comma, semicolon or
/// parenthesis).
fn after(text: &str, label: &str) -> f64 {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("{label:?} not in {text}"))
        + label.len();
    let rest = text[at..].trim_start();
    let end = rest
        .find(|c: char| matches!(c, ' ' | ',' | ';' | '(' | ')'))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("no number after {label:?} in {text}"))
}

/// Within the rounding of a number printed to `decimals` decimals.
fn printed(x: f64, printed: f64, decimals: i32) -> bool {
    (x - printed).abs() <= 0.5001 * 10f64.powi(-decimals)
}

/// Claim 4's registered row at m = 1 recomputed from `dir`'s `networks.csv` and compared
/// with its `claims.csv`: every number the row prints (the counts, the three maxima, each
/// density's exponents and G0/G_AFF at the stiffest kappa, the tally by density) and each
/// part's verdict, and the exact bound asserted network by network. Returns how many
/// numbers and verdicts agreed (None where the file has no affine moduli); panics at the
/// first that does not.
pub fn claim4(dir: &Path, at: &G0Points) -> Option<usize> {
    let rows: Vec<Row> = csv::Reader::from_path(dir.join("networks.csv"))
        .unwrap()
        .deserialize()
        .map(|x: Result<Row, _>| x.unwrap())
        .collect();
    if rows.iter().any(|r| r.g_affine.is_none()) {
        return None;
    }
    // The exact bound holds for every run of every network, G0 point or not.
    for r in rows.iter().filter(|r| r.converged) {
        let first = rows
            .iter()
            .filter(|q| {
                (q.width, q.length, q.density, q.kappa, q.midpoints, q.seed)
                    == (r.width, r.length, r.density, r.kappa, r.midpoints, r.seed)
                    && q.direction == r.direction
            })
            .map(|q| q.gamma.abs())
            .fold(f64::INFINITY, f64::min);
        if r.gamma.abs() == first {
            let ratio = r.sigma_s / r.gamma / r.g_affine.unwrap();
            assert!(
                ratio <= 1.0 + r.gamma.abs(),
                "G0/G_affine = {ratio} above the exact bound (seed {} L/l_c {} kappa {})",
                r.seed,
                r.density,
                r.kappa
            );
        }
    }
    let nets = networks(&rows, at);
    let mut c = csv::Reader::from_path(dir.join("claims.csv")).unwrap();
    let header = c.headers().unwrap().clone();
    let field = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (id, reading, meas, thr, verdict, m) = (
        field("id"),
        field("reading"),
        field("measured"),
        field("threshold"),
        field("verdict"),
        field("midpoints"),
    );
    let row = c
        .records()
        .map(|x| x.unwrap())
        .find(|r| &r[id] == "4" && &r[reading] == "registered" && &r[m] == "1")
        .expect("claim 4 at m = 1");
    let (text, threshold) = (row[meas].to_string(), row[thr].to_string());
    let linear_tolerance = after(&threshold, "within 1 +/-");
    let saturated_exponent = after(&threshold, "below");
    let near_affine = after(&threshold, "with G0/G_AFF >=");
    let z = after(&threshold, "beyond");

    let mut densities = at.densities.clone();
    densities.sort_by(f64::total_cmp);
    let mut kappas = at.kappas.clone();
    kappas.sort_by(f64::total_cmp);
    let points: BTreeMap<(u64, u64), Point> = nets.iter().map(|(k, n)| (*k, point(n))).collect();
    let get = |d: f64, k: f64| points.get(&(d.to_bits(), k.to_bits()));
    let mut agreed = 0;

    // The counts.
    let counts: Vec<usize> = points.values().map(|p| p.networks).collect();
    let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    let per = if lo == hi {
        format!("{hi} network{} per point", if hi == 1 { "" } else { "s" })
    } else {
        format!("{lo} to {hi} networks per point")
    };
    assert!(
        text.starts_with(&format!("{} points", points.len())) && text.contains(&per),
        "claim 4: {} points, {per}, against {text}",
        points.len()
    );
    agreed += 1;

    // The three maxima, and the exact and formula bounds.
    let gamma_min = nets
        .values()
        .flatten()
        .map(|n| n.gamma)
        .fold(f64::INFINITY, f64::min);
    let fold = |f: &dyn Fn(&Point) -> Option<f64>| {
        points
            .values()
            .filter_map(f)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let affine_max = fold(&|p| p.affine_max);
    let formula_max = fold(&|p| p.ratio.map(|r| r.0));
    let own_max = fold(&|p| p.own_max);
    let stretch_max = fold(&|p| p.ratio.map(|_| p.stretch_dev));
    for (label, x) in [
        ("max G0/G_affine =", affine_max),
        ("max G0/G_AFF =", formula_max),
        ("max |G_stretch/G_AFF - 1| =", stretch_max),
    ] {
        let p = after(&text, label);
        assert!(printed(x, p, 4), "claim 4 {label} {x} against {p}");
        agreed += 1;
    }
    if text.contains("of one network:") {
        let p = after(&text, "of one network:");
        assert!(
            printed(own_max, p, 4),
            "claim 4 of one network {own_max} against {p}"
        );
        agreed += 1;
    }
    let missing = points.values().filter(|p| p.ratio.is_none()).count();
    let bound_ok = points
        .values()
        .all(|p| p.affine_max.is_none_or(|r| r <= 1.0 + gamma_min));
    let formula_ok = points
        .values()
        .all(|p| p.ratio.is_none_or(|r| r.0 <= 1.0 + p.stretch_dev));

    // Each density's exponent E_bend/E from the softest kappa to the stiffest, and G0/G_AFF
    // at the stiffest.
    let (mut rising, mut saturated) = (true, true);
    for &d in &densities {
        let f: Vec<Option<f64>> = kappas
            .iter()
            .map(|&k| get(d, k).and_then(|p| p.bend))
            .collect();
        rising &= f
            .windows(2)
            .all(|w| matches!((w[0], w[1]), (Some(a), Some(b)) if a > b));
        let top = get(d, kappas[kappas.len() - 1]);
        let top_ratio = top.and_then(|p| p.ratio.map(|r| r.0));
        let top_bend = top.and_then(|p| p.bend);
        saturated &= matches!((top_ratio, top_bend), (Some(r), Some(b)) if b < saturated_exponent && r >= near_affine);
        let label = format!("L/l_c {d}:");
        let at = text
            .find(&label)
            .unwrap_or_else(|| panic!("{label} not in {text}"))
            + label.len();
        let segment = &text[at..text[at..].find(';').map_or(text.len(), |e| at + e)];
        let words: Vec<&str> = segment
            .split([' ', '(', ')'])
            .filter(|w| !w.is_empty())
            .collect();
        // "0.984 to 0.104 (G0/G_AFF 0.718)"
        assert_eq!(words.len(), 5, "claim 4 {label} {segment}");
        for (x, w) in [
            (f[0], words[0]),
            (f[f.len() - 1], words[2]),
            (top_ratio, words[4]),
        ] {
            match x {
                Some(x) => assert!(
                    printed(x, w.parse().unwrap(), 3),
                    "claim 4 {label} {x} against {w}"
                ),
                None => assert_eq!(w, "-", "claim 4 {label}"),
            }
            agreed += 1;
        }
    }
    let linear = get(densities[0], kappas[0])
        .and_then(|p| p.bend)
        .is_some_and(|f| (f - 1.0).abs() <= linear_tolerance);

    // G0/G_AFF from each density to the next, at every kappa.
    let (mut holds, mut opposite, mut unresolved) = (0, 0, 0);
    for &k in &kappas {
        for w in densities.windows(2) {
            let (a, b) = (
                get(w[0], k).and_then(|p| p.ratio),
                get(w[1], k).and_then(|p| p.ratio),
            );
            let (Some((ma, sa, na)), Some((mb, sb, nb))) = (a, b) else {
                opposite += 1;
                continue;
            };
            let diff = mb - ma;
            let (sa, sb) = match (sa, sb) {
                (None, None) => {
                    if diff > 0.0 {
                        holds += 1
                    } else {
                        opposite += 1
                    }
                    continue;
                }
                (x, y) => (x.or(y).unwrap(), y.or(x).unwrap()),
            };
            let se = (sa * sa / na as f64 + sb * sb / nb as f64).sqrt();
            if diff > z * se {
                holds += 1
            } else if diff < -z * se {
                opposite += 1
            } else {
                unresolved += 1
            }
        }
    }
    let tally = text
        .split("G0/G_AFF between neighbouring densities: ")
        .nth(1)
        .expect("the tally");
    assert!(
        tally.starts_with(&format!("{holds} hold")),
        "claim 4 tally {holds} hold against {tally}"
    );
    assert_eq!(
        tally.contains(&format!("{opposite} opposite")),
        opposite > 0,
        "{tally}"
    );
    assert_eq!(
        tally.contains(&format!("{unresolved} within")),
        unresolved > 0,
        "{tally}"
    );
    agreed += 1;

    // The parts' verdicts, and the row's.
    let by_density = if opposite > 0 {
        "fail"
    } else if unresolved > 0 {
        "not resolved"
    } else if holds > 0 {
        "pass"
    } else {
        "fail"
    };
    let of = |ok: bool| if ok { "pass" } else { "fail" };
    let parts = [
        ("G0 at every point", of(missing == 0)),
        ("exact affine bound", of(bound_ok)),
        ("G_AFF bound", of(formula_ok)),
        ("exponent rising as kappa falls", of(rising)),
        ("linear at the softest kappa", of(linear)),
        ("saturated at the stiffest kappa", of(saturated)),
        ("increasing with density", by_density),
    ];
    let listed = |what: &str| -> Vec<&str> {
        text.split(&format!("; {what}: "))
            .nth(1)
            .map_or(vec![], |s| {
                s.split(';').next().unwrap().split(", ").collect()
            })
    };
    for (name, v) in parts {
        let named = match v {
            "fail" => listed("not met").contains(&name),
            "not resolved" => listed("not resolved").contains(&name),
            _ => !listed("not met").contains(&name) && !listed("not resolved").contains(&name),
        };
        assert!(named, "claim 4 part {name:?}: {v}, against {text}");
        agreed += 1;
    }
    let expected = if parts.iter().any(|p| p.1 == "fail") {
        "fail"
    } else if parts.iter().any(|p| p.1 == "not resolved") {
        "not resolved"
    } else {
        "pass"
    };
    assert_eq!(&row[verdict], expected, "claim 4's verdict");
    agreed += 1;
    Some(agreed)
}
