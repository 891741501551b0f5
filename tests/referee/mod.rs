//! A referee's recomputation of claims from the published files alone (`networks.csv`,
//! `claims.csv` of a profile's figure folder), with code that shares nothing with
//! `mikado::verify`: the csv crate, the +/- gamma symmetrization written out here, means
//! over networks and a linear interpolation in ln gamma.
#![allow(dead_code, unused_imports)]

use std::collections::BTreeMap;
use std::path::Path;

mod claim4;
mod claim8;
mod fig9;
pub use claim4::{claim4, G0Points};
pub use claim8::{claim8, claim8_files};
pub use fig9::fig9;

/// One row of `networks.csv`.
#[derive(serde::Deserialize)]
struct Row {
    width: f64,
    length: f64,
    density: f64,
    kappa: f64,
    midpoints: u32,
    seed: u64,
    l_c: f64,
    g_aff: f64,
    /// The network's affine modulus and its stretch part (absent from files written before
    /// `networks.csv` carried them).
    #[serde(default)]
    g_affine: Option<f64>,
    #[serde(default)]
    g_stretch: Option<f64>,
    direction: String,
    gamma: f64,
    sigma_s: f64,
    sigma_n: f64,
    energy: f64,
    e_stretch: f64,
    e_bend: f64,
    e_compress: f64,
    converged: bool,
}

/// -sigma_N/sigma_S of each network of (density, kappa), symmetrized: by |gamma|, the even
/// part of sigma_N over the odd part of sigma_S, where both runs converged.
/// Only the networks whose runs go furthest: a point drawn to the end, not the 3-strain runs
/// of the same density and kappa that other seeds have for the small-strain figures.
fn ratios(rows: &[Row], density: f64, kappa: f64) -> BTreeMap<u64, Vec<(f64, f64)>> {
    let at = |r: &&Row| r.density == density && r.kappa == kappa;
    let mut length: BTreeMap<u64, usize> = BTreeMap::new();
    for r in rows.iter().filter(at) {
        *length.entry(r.seed).or_default() += 1;
    }
    let longest = length.values().copied().max().unwrap_or(0);
    let mut plus: BTreeMap<(u64, u64), &Row> = BTreeMap::new();
    let mut minus: BTreeMap<(u64, u64), &Row> = BTreeMap::new();
    for r in rows
        .iter()
        .filter(at)
        .filter(|r| length[&r.seed] == longest)
    {
        let key = (r.seed, r.gamma.abs().to_bits());
        match r.direction.as_str() {
            "plus" => plus.insert(key, r),
            "minus" => minus.insert(key, r),
            d => panic!("direction {d}"),
        };
    }
    let mut out: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for (key, p) in &plus {
        let Some(m) = minus.get(key) else { continue };
        if !(p.converged && m.converged) {
            continue;
        }
        let s = 0.5 * (p.sigma_s - m.sigma_s);
        let n = 0.5 * (p.sigma_n + m.sigma_n);
        out.entry(key.0).or_default().push((p.gamma, -n / s));
    }
    out
}

/// The mean over the networks that have a value, at each strain.
fn mean_curve(per: &BTreeMap<u64, Vec<(f64, f64)>>) -> Vec<(f64, f64)> {
    let mut at: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for curve in per.values() {
        for &(g, y) in curve {
            at.entry(g.to_bits()).or_default().push(y);
        }
    }
    let mut out: Vec<(f64, f64)> = at
        .into_iter()
        .map(|(g, ys)| (f64::from_bits(g), ys.iter().sum::<f64>() / ys.len() as f64))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The first numbers after `label` in `text`: "kappa 1e-7: 2.141 (1 network) at gamma
/// 2.512e-2" gives [2.141, 1, 2.512e-2] after the label "kappa 1e-7:".
fn numbers_after(text: &str, label: &str) -> Vec<f64> {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("{label} not in {text}"));
    text[at + label.len()..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .filter_map(|w| w.trim_end_matches('.').parse::<f64>().ok())
        .take(4)
        .collect()
}

/// Within the rounding of a number printed to 4 significant digits ("2.512e-2").
fn printed_as(x: f64, printed: f64) -> bool {
    (x - printed).abs() <= 5.001e-4 * printed.abs()
}

/// Within the rounding of a number printed to 3 decimals ("0.570").
fn printed_as_fixed(x: f64, printed: f64) -> bool {
    (x - printed).abs() <= 5.001e-4
}

/// Claims 2 and 10 recomputed from `dir`'s `networks.csv` (its filaments of `length`) and
/// compared with its `claims.csv`: the peak of -sigma_N/sigma_S (value and strain) of each
/// kappa at `peak_density`, and the strain where the mean first reaches 0.1 of each density at
/// `onset_kappa`. Returns how many numbers agreed; panics at the first that does not.
pub fn recompute(dir: &Path, length: f64, peak_density: f64, onset_kappa: f64) -> usize {
    let mut r = csv::Reader::from_path(dir.join("networks.csv")).unwrap();
    let rows: Vec<Row> = r
        .deserialize()
        .map(|x: Result<Row, _>| x.unwrap())
        // The paper's model (m = 1): a table at two resolutions also has the correction
        // networks at m > 1, with the same seeds.
        .filter(|r| r.length == length && r.midpoints == 1)
        .collect();
    let mut c = csv::Reader::from_path(dir.join("claims.csv")).unwrap();
    let header = c.headers().unwrap().clone();
    let field = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (id, reading, meas) = (field("id"), field("reading"), field("measured"));
    let claims: Vec<csv::StringRecord> = c.records().map(|x| x.unwrap()).collect();
    let measured = |n: &str| -> String {
        claims
            .iter()
            .find(|r| &r[id] == n && &r[reading] == "registered")
            .unwrap_or_else(|| panic!("claim {n}"))[meas]
            .to_string()
    };
    let mut agreed = 0;
    // Claim 2: each kappa's peak of the mean curve.
    let m2 = measured("2");
    let mut kappas: Vec<f64> = rows
        .iter()
        .filter(|r| r.density == peak_density)
        .map(|r| r.kappa)
        .collect();
    kappas.sort_by(f64::total_cmp);
    kappas.dedup();
    for kappa in kappas {
        let label = format!("kappa {kappa:e}:");
        if !m2.contains(&label) {
            continue;
        }
        let curve = mean_curve(&ratios(&rows, peak_density, kappa));
        let (g, y) =
            curve.iter().copied().fold(
                (0.0, f64::NEG_INFINITY),
                |a, p| if p.1 > a.1 { p } else { a },
            );
        // "kappa 1e-7: 2.026 +/- 0.082 (8 networks) at gamma 2.818e-2".
        let printed = numbers_after(&m2, &label);
        let from = &m2[m2.find(&label).unwrap()..];
        let strain = numbers_after(from, "at gamma")[0];
        assert!(
            printed_as_fixed(y, printed[0]),
            "claim 2 {label} peak {y} against {printed:?}"
        );
        assert!(
            printed_as(g, strain),
            "claim 2 {label} strain {g} against {strain}"
        );
        agreed += 2;
    }
    // Claim 10: each density's onset at one kappa.
    let m10 = measured("10");
    let mut densities: Vec<f64> = rows
        .iter()
        .filter(|r| r.kappa == onset_kappa)
        .map(|r| r.density)
        .collect();
    densities.sort_by(f64::total_cmp);
    densities.dedup();
    for density in densities {
        let label = format!("L/l_c {density}:");
        if !m10.contains(&label) {
            continue;
        }
        let curve = mean_curve(&ratios(&rows, density, onset_kappa));
        let i = curve
            .iter()
            .position(|p| p.1 >= 0.1)
            .expect("the level is reached");
        let onset = if i == 0 {
            curve[0].0
        } else {
            let ((g0, y0), (g1, y1)) = (curve[i - 1], curve[i]);
            let t = (0.1 - y0) / (y1 - y0);
            (g0.ln() + t * (g1.ln() - g0.ln())).exp()
        };
        let printed = numbers_after(&m10, &label);
        assert!(
            printed_as(onset, printed[0]),
            "claim 10 {label} onset {onset} against {printed:?}"
        );
        agreed += 1;
    }
    agreed
}
