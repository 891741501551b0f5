//! Revised readings, added beside the registered ones (never replacing them): each says why
//! it reads the paper's sentence differently, and is judged with the registered thresholds.

use super::super::*;
use super::normal_stress::{kappa_orders, KappaOrders};
use super::onset::{
    b_onsets, collapses, describe_densities, k_onsets, mean_onsets, onset_densities, ratio_onset,
};

/// One of claim 3's two orders at a strain.
type Pick = fn(&KappaOrders) -> &Option<Vec<Outcome>>;

/// Claim 3, each order with the strain regime where it holds.
pub(crate) fn claim3_revised(d: &Data) -> Claim {
    let r = Revised {
        judge: Judge {
            id: 3,
            claim: "At fixed strain, sigma_S increases with kappa while |sigma_N| decreases with kappa: each order over the regime where Fig. 2's curves show it",
            threshold: format!("each order, separately: beyond {RESOLVE_SE} standard errors of the per-network differences between every pair of neighbouring kappa at every strain of a range of at least {WIDE_RANGE}x in strain that ends at the largest strain (|sigma_N|: where the mean sigma_N < 0 at every kappa); the strains where it is reversed are reported"),
            sources: d.files(&[File::Drawn(Source::Stresses), File::Networks]),
        },
        why: "the sentence reads the orders off Fig. 2's curves, where they separate; the registered reading asks them at every strain, including small strains where the kappa differ by less than their errors or, for |sigma_N|, the order reverses",
        on: REVISED_ON,
    };
    order_regimes(d, r, Law::Normal)
}

/// Claim 3's two orders, each with the strain regime (ending at the largest strain) where
/// every neighbouring pair of kappa holds beyond `RESOLVE_SE` standard errors read by `law`:
/// a pass where both span at least `WIDE_RANGE`x in strain.
pub(crate) fn order_regimes(d: &Data, r: Revised, law: Law) -> Claim {
    let curves = d.of(Source::Stresses);
    if curves.len() < 2 {
        return r.no_data(&format!(
            "{} has fewer than two kappa",
            d.name(Source::Stresses)
        ));
    }
    let orders = kappa_orders(d, &curves, law);
    let all_hold = |v: &Option<Vec<Outcome>>| {
        v.as_ref()
            .is_some_and(|v| v.iter().all(|o| *o == Outcome::Holds))
    };
    let opposite =
        |v: &Option<Vec<Outcome>>| v.as_ref().is_some_and(|v| v.contains(&Outcome::Opposite));
    let last = orders.last().map_or(f64::NAN, |o| o.gamma);
    // The regime: from the largest strain down, the strains where every pair holds.
    let regime = |pick: Pick| -> (Option<f64>, Vec<f64>) {
        let start = orders
            .iter()
            .rev()
            .take_while(|o| all_hold(pick(o)))
            .last()
            .map(|o| o.gamma);
        let reversed = orders
            .iter()
            .filter(|o| opposite(pick(o)))
            .map(|o| o.gamma)
            .collect();
        (start, reversed)
    };
    let mut parts = Vec::new();
    let mut texts = Vec::new();
    let parts_of: [(&str, Pick); 2] = [
        ("sigma_S increasing with kappa", |o| &o.shear),
        ("|sigma_N| decreasing with kappa", |o| &o.normal),
    ];
    for (name, pick) in parts_of {
        let (start, reversed) = regime(pick);
        let wide = start.is_some_and(|s| last >= d.t.wide_range * s);
        let shown = match start {
            Some(s) => format!("holds from gamma {} to {}", g(s), g(last)),
            None => "does not hold at the largest strain".into(),
        };
        let rev = match (reversed.first(), reversed.last()) {
            (Some(a), Some(b)) => format!(
                ", reversed at {} strains from {} to {}",
                reversed.len(),
                g(*a),
                g(*b)
            ),
            _ => ", reversed nowhere".into(),
        };
        texts.push(format!("{name}: {shown}{rev}"));
        parts.push((name, Verdict::of(wide)));
    }
    let law_text = match law {
        Law::Normal => String::new(),
        Law::Student => {
            // The networks behind the differences' error: on two-level series the
            // correction's.
            let n = curves
                .iter()
                .map(|s| s.levels.map_or(s.networks.len(), |l| l.fine.len()))
                .min()
                .unwrap_or(0);
            if n < 2 {
                // `below_paired` compares the means as independent points.
                " (no Student's value below 2 networks: the means compared by their own errors)"
                    .to_string()
            } else {
                format!(
                    " (Student's paired critical value {:.2} at {n} networks)",
                    law.critical(d.t.resolve_se, n)
                )
            }
        }
    };
    let measured = format!(
        "L/l_c = {}, {}{law_text}: {}",
        curves[0].meta.target_density,
        networks_per_point(&curves),
        texts.join("; ")
    );
    let unmet: Vec<&str> = parts
        .iter()
        .filter(|p| p.1 != Verdict::Pass)
        .map(|p| p.0)
        .collect();
    let measured = if unmet.is_empty() {
        measured
    } else {
        format!("{measured}; not met: {}", unmet.join(", "))
    };
    r.claim(measured, Verdict::of(unmet.is_empty()))
}

/// Claim 8, the onset of nonlinearity as the first of K's and -sigma_N/sigma_S's.
pub(crate) fn claim8_revised(d: &Data) -> Claim {
    let r = Revised {
        judge: Judge {
            id: 8,
            claim: "B falls where the rheology becomes nonlinear: the onset of buckling coincides with the first of the onsets of K/G_AFF and of -sigma_N/sigma_S",
            threshold: format!(
                "for every kappa, the strain where B has fallen by {:.0} % within {COINCIDE_DECADES} decade of the earlier of: the strain where K has left G0 by {:.0} %, and the strain where -sigma_N/sigma_S reaches {NNS_LEVEL} (claim 10's onset); ensemble means, the separation's standard error that of the per-network separations",
                100.0 * ONSET_CHANGE,
                100.0 * ONSET_CHANGE
            ),
            sources: d.files(&[File::Drawn(Source::Response), File::Networks]),
        },
        why: "the sentence speaks of the onset of nonlinearities in the rheology, and the caption reads the coincidence from the insets of (b) and (c), -sigma_N/sigma_S and B; the registered reading takes K's onset alone",
        on: REVISED_ON,
    };
    let curves = d.of(Source::Response);
    if curves.is_empty() {
        return r.no_data(&format!("{} not declared", d.name(Source::Response)));
    }
    let mut ok = true;
    let mut parts = Vec::new();
    for s in &curves {
        let (gb, gk) = mean_onsets(s, d.t.onset_change);
        let gr = ratio_onset(s, d.t.nns_level).map(|(e, _)| e.mean.exp());
        let first = match (gk, gr) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let sep = match (gb, first) {
            (Some(a), Some(b)) => Some((a / b).log10()),
            _ => None,
        };
        ok &= sep.is_some_and(|x| x.abs() <= d.t.coincide_decades);
        // Per network: B's onset against the earlier of its K and ratio onsets.
        let c = Obs::NegRatio.index();
        let (gr_net, _) = network_crossings(s, &|_, row| row.values[c], d.t.nns_level, true);
        let k_net = k_onsets(s, d.t.onset_change);
        // Each network's first onset: the earlier of its two, or the one it has.
        let first_net = PerNetwork::combine(&[&k_net, &gr_net], &|v| match (v[0], v[1]) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        })
        .sorted_by_seed();
        let se = estimate_of(&differences(&first_net, &b_onsets(s, d.t.onset_change)))
            .and_then(|e| e.se)
            .map(|e| e / std::f64::consts::LN_10);
        parts.push(format!(
            "kappa {}: B at {}, K at {}, -sigma_N/sigma_S at {}{}",
            k(s.meta.kappa),
            gb.map_or("never".into(), g),
            gk.map_or("never".into(), g),
            gr.map_or("never".into(), g),
            sep.map_or(String::new(), |x| match se {
                Some(e) => format!(" ({x:+.2} +/- {e:.2} decades from the first)"),
                None => format!(" ({x:+.2} decades from the first)"),
            })
        ));
    }
    r.claim(
        format!(
            "L/l_c = {}, {}: {}",
            curves[0].meta.target_density,
            networks_per_point(&curves),
            parts.join("; ")
        ),
        Verdict::of(ok),
    )
}

/// The levels of -sigma_N/sigma_S at which claim 9's revised reading compares the curves'
/// rising flanks, in units of claim 10's onset level: 0.1, 0.2 and 0.4 (below the stiffest
/// kappa's peak, about 0.65 in the paper profile).
const FLANK_LEVELS: [f64; 3] = [1.0, 2.0, 4.0];

/// Claim 9, the -sigma_N/sigma_S collapse judged on the rising flank.
pub(crate) fn claim9_revised(d: &Data) -> Claim {
    let r = Revised {
        judge: Judge {
            id: 9,
            claim: "-sigma_N/sigma_S collapses against sigma_S/kappa on its rising flank (the peak heights grow as kappa falls, claim 6); B collapses against sigma_S/kappa and against sigma_S l_c^3",
            threshold: format!("-sigma_N/sigma_S: the standard deviation over kappa of ln(sigma_S/kappa) where the mean curve first reaches {}, {} and {} (averaged over the levels every curve reaches) <= {COLLAPSE_FACTOR} x that of ln sigma_S there; B: as the registered reading", FLANK_LEVELS[0] * NNS_LEVEL, FLANK_LEVELS[1] * NNS_LEVEL, FLANK_LEVELS[2] * NNS_LEVEL),
            sources: d.files(&[File::Drawn(Source::Response)]),
        },
        why: "the paper itself says the peak of -sigma_N/sigma_S grows as kappa falls (Fig. 5), so its curves cannot collapse at the peak; the registered reading's spread is dominated by the peak heights, while the sentence's collapse is of the rise that buckling controls",
        on: REVISED_ON,
    };
    let kap = d.of(Source::Response);
    let dens = d.of(Source::Buckling);
    if kap.len() < 2 || dens.len() < 2 {
        return r.no_data(&format!("{} not declared", d.name(Source::Response)));
    }
    let sd = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for f in FLANK_LEVELS {
        let level = f * d.t.nns_level;
        let at: Option<Vec<(f64, f64)>> = kap
            .iter()
            .map(|s| {
                let x = first_crossing(&xy(s, Obs::SigmaS, Obs::NegRatio), level, true)?;
                Some((x.ln(), (x / s.meta.kappa).ln()))
            })
            .collect();
        if let Some(at) = at {
            before.push(sd(&at.iter().map(|p| p.0).collect::<Vec<_>>()));
            after.push(sd(&at.iter().map(|p| p.1).collect::<Vec<_>>()));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let flank = !before.is_empty() && mean(&after) <= d.t.collapse_factor * mean(&before);
    let rest: Vec<_> = collapses(d, &kap, &dens).into_iter().skip(1).collect();
    let ok = flank && rest.iter().all(|c| c.pass);
    let flank_text = if before.is_empty() {
        "-sigma_N/sigma_S: no level reached by every kappa".to_string()
    } else {
        format!(
            "-sigma_N/sigma_S on its flank ({} levels): spread of ln sigma_S {:.3} before, of ln(sigma_S/kappa) {:.3} after",
            before.len(),
            mean(&before),
            mean(&after)
        )
    };
    let mut texts = vec![flank_text];
    texts.extend(rest.into_iter().map(|c| c.text));
    let n = networks_per_point(&[kap.as_slice(), dens.as_slice()].concat());
    r.claim(format!("{n}: {}", texts.join("; ")), Verdict::of(ok))
}

/// Claim 10 as the trend of the onset over all densities.
pub(crate) fn claim10_revised(d: &Data) -> Claim {
    let r = Revised {
        judge: Judge {
            id: 10,
            claim: "The strain at which negative normal stress sets in increases with density: the trend over all densities",
            threshold: format!("the slope of a least-squares fit of ln(onset) on ln(L/l_c), each density weighted by 1/se^2 of its onset (claim 10's; the slope's error widened by sqrt(chi^2/dof) where the densities scatter beyond their errors), positive beyond {RESOLVE_SE} of its standard errors; negative beyond them: FAIL; a density whose onset is not measured: not tested"),
            sources: d.files(&[File::Drawn(Source::Ratio), File::Data(Source::Buckling), File::Networks]),
        },
        why: "a trend with density is a statement about the whole range; the registered reading asks it of every neighbouring pair, which at 1.15x to 1.3x steps in density asks for differences below the ensemble's resolution",
        on: REVISED_ON,
    };
    let set = onset_densities(d);
    let mut pts: Vec<(f64, Estimate)> = Vec::new();
    let mut censored = Vec::new();
    for s in &set {
        let dens = s.meta.target_density;
        let Some((e, c)) = ratio_onset(s, d.t.nns_level) else {
            return r.no_data(&format!(
                "the mean -sigma_N/sigma_S at L/l_c = {dens} never reaches {}",
                d.t.nns_level
            ));
        };
        if c {
            censored.push(dens);
        }
        pts.push((dens.ln(), e));
    }
    if pts.len() < 3 {
        return r.no_data("fewer than three densities at one kappa");
    }
    let Some((slope, se)) = weighted_slope(&pts) else {
        return r.no_data("no spread of the densities' onsets to fit");
    };
    let z = d.t.resolve_se;
    let verdict = if slope > z * se {
        Verdict::Pass
    } else if slope < -z * se {
        Verdict::Fail
    } else {
        Verdict::NotResolved
    };
    let cens = if censored.is_empty() {
        String::new()
    } else {
        format!(
            "; at the first strain already (an upper bound, fitted as it is): L/l_c {censored:?}"
        )
    };
    r.claim(
        format!(
            "{}: d ln(onset) / d ln(L/l_c) = {slope:.3} +/- {se:.3}{cens}",
            describe_densities(&set)
        ),
        verdict,
    )
}

/// The slope of y on x, weighted by 1/se^2, and its standard error. Where a point has no
/// standard error (one network), or a zero one: the unweighted fit, with the standard error
/// from its residuals (three or more points).
pub(crate) fn weighted_slope(pts: &[(f64, Estimate)]) -> Option<(f64, f64)> {
    let w: Option<Vec<f64>> = pts
        .iter()
        .map(|p| p.1.se.filter(|s| *s > 0.0).map(|s| 1.0 / (s * s)))
        .collect();
    let Some(w) = w else {
        return ordinary_slope(pts);
    };
    let sw: f64 = w.iter().sum();
    let xm = pts.iter().zip(&w).map(|(p, w)| w * p.0).sum::<f64>() / sw;
    let ym = pts.iter().zip(&w).map(|(p, w)| w * p.1.mean).sum::<f64>() / sw;
    let sxx: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm).powi(2))
        .sum();
    let sxy: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm) * (p.1.mean - ym))
        .sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    // Points scattered beyond their errors widen the slope's error by sqrt(chi^2 / dof).
    let chi2: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.1.mean - ym - slope * (p.0 - xm)).powi(2))
        .sum();
    let dof = pts.len().saturating_sub(2).max(1) as f64;
    Some((slope, (chi2 / dof).max(1.0).sqrt() / sxx.sqrt()))
}

/// The unweighted least-squares slope and its standard error from the residuals.
fn ordinary_slope(pts: &[(f64, Estimate)]) -> Option<(f64, f64)> {
    let means: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1.mean)).collect();
    ols_slope(&means)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(mean: f64, se: Option<f64>) -> Estimate {
        Estimate { mean, se, n: 4 }
    }

    #[test]
    fn the_weighted_slope_follows_the_precise_points() {
        // y = 2 x exactly on the precise points; one imprecise point far off the line barely
        // moves the weighted slope, and the slope's error is that of the weights alone.
        let pts = [
            (0.0, e(0.0, Some(0.01))),
            (1.0, e(2.0, Some(0.01))),
            (2.0, e(4.0, Some(0.01))),
            (3.0, e(0.0, Some(100.0))),
        ];
        let (slope, se) = weighted_slope(&pts).unwrap();
        assert!((slope - 2.0).abs() < 1e-3, "{slope}");
        // Three points of weight 1e4 at x = 0, 1, 2: S_xx = 2e4, se = 1/sqrt(2e4).
        assert!((se - 1.0 / 2e4f64.sqrt()).abs() < 1e-5, "{se}");
        // Without errors: the ordinary fit; points on a line have no residual.
        let line = [
            (0.0, e(1.0, None)),
            (1.0, e(0.5, None)),
            (2.0, e(0.0, None)),
        ];
        let (slope, se) = weighted_slope(&line).unwrap();
        assert!((slope + 0.5).abs() < 1e-12 && se < 1e-12);
        assert_eq!(weighted_slope(&line[..2]), None);
    }
}
