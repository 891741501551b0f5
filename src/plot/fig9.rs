//! Fig. 9 (beyond the paper): convergence in the discretization. For one density and a few
//! kappa, the same networks at m = 1, 2, 3, ... midpoints per inter-crosslink segment; each
//! observable (G = sigma_S/gamma, -sigma_N/sigma_S, B, K) at four strains (linear response,
//! the onset of negative normal stress, the peak of -sigma_N/sigma_S, large strain) over its
//! continuum estimate (`collapse::resolution`), against m. The paper's model is m = 1.

use super::builder::{Builder, Drawn, Point};
use super::caption::networks;
use super::chart::{Corner, Curve, Marker, Panel};
use super::DrawError;
use crate::collapse::resolution::{convergence, regime_strains, Convergence, Regime, TOLERANCE_SE};
use crate::collapse::Obs;

/// The observables of Fig. 9's panels: (column, label).
pub const OBSERVABLES: [(Obs, &str); 4] = [
    (Obs::G, "G = sigma_S/gamma"),
    (Obs::NegRatio, "-sigma_N/sigma_S"),
    (Obs::B, "B"),
    (Obs::K, "K"),
];

/// One row of `fig9_convergence.csv`.
#[derive(serde::Serialize)]
struct Row<'a> {
    observable: &'a str,
    kappa: f64,
    regime: &'a str,
    gamma: f64,
    midpoints: u32,
    mean: f64,
    standard_error: Option<f64>,
    networks: usize,
    order: Option<f64>,
    continuum: Option<f64>,
    continuum_se: Option<f64>,
    relative_error: f64,
    relative_error_se: Option<f64>,
    against: &'a str,
    converged_midpoints: Option<u32>,
    /// Where no computed m is converged: the m the fitted law puts within the tolerance.
    needed_midpoints: Option<u32>,
}

/// Fig. 9 from the points of each kappa at each resolution (any order); `reference`: the
/// resolution whose mean curve places the regimes (the profile's); `profile_networks`: the
/// networks a figure of the profile averages over (the tolerance's).
pub fn fig9(points: &[Point], reference: u32, profile_networks: usize) -> Result<Drawn, DrawError> {
    let mut kappas: Vec<f64> = points.iter().map(|p| p.meta.kappa).collect();
    kappas.sort_by(|a, b| b.total_cmp(a));
    kappas.dedup();
    let (rows, found) = measure(points, &kappas, reference, profile_networks);
    let mut b = Builder::new();
    let panels: Vec<Panel> = OBSERVABLES
        .iter()
        .enumerate()
        .map(|(p, &(name, label))| panel(&mut b, p, name, label, &kappas, &found))
        .collect();
    let mut csv = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        csv.serialize(r).map_err(|e| DrawError(e.to_string()))?;
    }
    let table = String::from_utf8(csv.into_inner().map_err(|e| DrawError(e.to_string()))?)
        .map_err(|e| DrawError(e.to_string()))?;
    let refs: Vec<&Point> = points.iter().collect();
    let caption = format!(
        "Fig. 9 (beyond the paper). Convergence in the discretization. The same networks with m midpoints between consecutive crosslinks (the paper's model is m = {reference}); each observable at four strains of the m = {reference} ensemble (linear: the first strain; onset: where the mean -sigma_N/sigma_S first reaches 0.1; peak: its largest value; large strain: the last where K and B are central differences, the one before the window's last), over its continuum estimate, against m. The continuum estimate is a Richardson extrapolation from the three finest m, f(h) = f_0 + C h^p with h = 1/(m + 1) the piece length of a segment, the order p measured. Bars: one standard error of the per-network differences (the networks are the same at every m). A resolution is converged where it is within {TOLERANCE_SE} standard errors (of a mean over the profile's {profile_networks} networks) of the continuum estimate; where no computed m is, the fitted law f_0 + C h^p says from which m on it would be. Only an order between 1 and 4 (about the h^2 of a smooth bent piece) is extrapolated from; outside it, or where the three do not approach monotonically, the three finest are not yet in the asymptotic range: the errors are then against the finest m and the convergence is `not measured`. Networks: {}.\n\n{}\n\nEvery number is in fig9_convergence.csv.",
        networks(&refs),
        summary(&found, reference)
    );
    let mut drawn = b.finish(&panels, 2, caption)?;
    drawn.extra.push(("fig9_convergence.csv".into(), table));
    Ok(drawn)
}

/// One observable's convergence in one regime at one kappa.
type Found = (Obs, f64, Regime, Convergence);

/// Each observable's convergence at each kappa (stiffest first) and regime strain of the
/// reference resolution's ensemble: the rows of fig9_convergence.csv, and each found.
fn measure(
    points: &[Point],
    kappas: &[f64],
    reference: u32,
    profile_networks: usize,
) -> (Vec<Row<'static>>, Vec<Found>) {
    let mut rows = Vec::new();
    // (observable, kappa, regime, convergence)
    let mut found: Vec<Found> = Vec::new();
    for &kappa in kappas {
        let at: Vec<&Point> = points.iter().filter(|p| p.meta.kappa == kappa).collect();
        let Some(refp) = at
            .iter()
            .find(|p| p.meta.midpoints == reference)
            .or_else(|| at.iter().min_by_key(|p| p.meta.midpoints))
        else {
            continue;
        };
        let nets: Vec<(u32, &[crate::collapse::networks::NetworkRows])> =
            at.iter().map(|p| (p.meta.midpoints, p.networks)).collect();
        for (regime, j) in regime_strains(refp.rows) {
            for (name, _) in OBSERVABLES {
                let Some(c) = convergence(&nets, j, name, profile_networks) else {
                    continue;
                };
                for (i, &m) in c.midpoints.iter().enumerate() {
                    rows.push(Row {
                        observable: name.name(),
                        kappa,
                        regime: regime.name(),
                        gamma: refp.rows[j].gamma,
                        midpoints: m,
                        mean: c.means[i],
                        standard_error: c.standard_errors[i],
                        networks: c.networks,
                        order: c.order,
                        continuum: c.continuum.map(|x| x.0),
                        continuum_se: c.continuum.and_then(|x| x.1),
                        relative_error: c.errors[i].0,
                        relative_error_se: c.errors[i].1,
                        against: if c.against_continuum {
                            "continuum"
                        } else {
                            "finest"
                        },
                        converged_midpoints: c.converged,
                        needed_midpoints: c.needed,
                    });
                }
                found.push((name, kappa, regime, c));
            }
        }
    }
    (rows, found)
}

/// Panel `p` (of observable `name`): its relative error against m, one curve per kappa and
/// regime.
fn panel(
    b: &mut Builder,
    p: usize,
    name: Obs,
    label: &str,
    kappas: &[f64],
    found: &[Found],
) -> Panel {
    let panel = ["a", "b", "c", "d"][p];
    let mut curves = Vec::new();
    for (ki, &kappa) in kappas.iter().enumerate() {
        for (ri, regime) in Regime::ALL.iter().enumerate() {
            let Some((_, _, _, c)) = found
                .iter()
                .find(|f| f.0 == name && f.1 == kappa && f.2 == *regime)
            else {
                continue;
            };
            let curve = format!("kappa = {kappa:.0e}, {}", regime.name());
            let mut pts = Vec::new();
            let mut bars = Vec::new();
            for (i, &m) in c.midpoints.iter().enumerate() {
                let (e, se) = c.errors[i];
                let sd = se.map(|s| s * (c.networks as f64).sqrt());
                let stats = (sd, c.networks, false);
                b.point(
                    panel,
                    &curve,
                    (f64::from(m), 1.0 + e),
                    stats,
                    &mut pts,
                    &mut bars,
                );
            }
            curves.push(Curve {
                label: curve,
                points: pts,
                spread: bars,
                color: ki,
                marker: Some(Marker::ALL[ri % Marker::ALL.len()]),
                dashed: ri % 2 == 1,
                ..Curve::default()
            });
        }
    }
    Panel {
        title: format!("({panel}) {label}"),
        x_label: "midpoints per segment m".into(),
        y_label: format!("{label} / continuum"),
        x_log: false,
        y_log: false,
        curves,
        inset: None,
        legend: (p == 0).then_some(Corner::LowerRight),
    }
}

/// A Markdown table: for each observable and regime, the error of the reference resolution
/// against the continuum (over the kappa), the measured order and the smallest converged m.
fn summary(found: &[Found], reference: u32) -> String {
    let mut s = format!(
        "| observable | regime | kappa | error of m = {reference} | order p | converged at m |\n|---|---|---|---|---|---|\n"
    );
    for (name, label) in OBSERVABLES {
        for regime in Regime::ALL {
            for (_, kappa, _, c) in found.iter().filter(|f| f.0 == name && f.2 == regime) {
                let i = c.midpoints.iter().position(|&m| m == reference);
                let err = i.map_or("-".into(), |i| {
                    let (e, se) = c.errors[i];
                    match se {
                        Some(se) => format!("{:+.1}% +/- {:.1}%", 100.0 * e, 100.0 * se),
                        None => format!("{:+.1}%", 100.0 * e),
                    }
                });
                let vs = if c.against_continuum {
                    ""
                } else {
                    " (vs finest)"
                };
                s.push_str(&format!(
                    "| {label} | {} | {kappa:.0e} | {err}{vs} | {} | {} |\n",
                    regime.name(),
                    c.order.map_or("-".into(), |p| format!("{p:.2}")),
                    match (c.converged, c.needed) {
                        (Some(m), _) => m.to_string(),
                        (None, Some(n)) => format!("about {n} (fitted law)"),
                        (None, None) if !c.against_continuum => "not measured".to_string(),
                        (None, None) if c.standard_errors.iter().all(Option::is_none) => {
                            "no error estimate (one network)".to_string()
                        }
                        (None, None) => format!("> {}", c.midpoints.last().copied().unwrap_or(0)),
                    },
                ));
            }
        }
    }
    s
}
