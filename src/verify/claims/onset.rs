//! Claims 8, 9, 10 and 12: the onset of nonlinearity with buckling, the collapses (the
//! paper's, and Head, Levine & MacKintosh's of G0), and the onset strain against density.

use super::super::*;

pub(crate) fn claim8(d: &Data) -> Claim {
    let text = "B starts at 1 and falls where K/G_AFF starts to rise: the onset of nonlinearity coincides with buckling";
    let threshold = format!(
        "B = 1 at the first strain (its normalization); the strain where B has fallen by {:.0} % within {COINCIDE_DECADES} decade of the strain where K has left G0 by {:.0} %, for every kappa",
        100.0 * d.t.onset_change,
        100.0 * d.t.onset_change
    );
    let j = Judge {
        id: 8,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Response)]),
    };
    let curves = d.of(Source::Response);
    if curves.is_empty() {
        return j.no_data(&format!("{} not declared", d.name(Source::Response)));
    }
    let mut ok = true;
    let mut parts = Vec::new();
    for s in &curves {
        let b_first = points(s, Obs::B).first().map(|p| p.1);
        ok &= b_first.is_some_and(|v| (v - 1.0).abs() < 1e-9);
        let (gb, gk) = mean_onsets(s, d.t.onset_change);
        let sep = match (gb, gk) {
            (Some(a), Some(b)) => Some((a / b).log10()),
            _ => None,
        };
        ok &= sep.is_some_and(|x| x.abs() <= d.t.coincide_decades);
        // The separation's standard error, in decades: that of the mean of the per-network
        // separations (B and K are measured on the same networks).
        let se = estimate_of(&differences(
            &k_onsets(s, d.t.onset_change),
            &b_onsets(s, d.t.onset_change),
        ))
        .and_then(|e| e.se)
        .map(|e| e / std::f64::consts::LN_10);
        parts.push(format!(
            "kappa {}: B at {}, K at {}{}",
            k(s.meta.kappa),
            gb.map_or("never".into(), g),
            gk.map_or("never".into(), g),
            sep.map_or(String::new(), |x| match se {
                Some(e) => format!(" ({x:+.2} +/- {e:.2} decades)"),
                None => format!(" ({x:+.2} decades)"),
            })
        ));
    }
    j.verdict(
        format!(
            "L/l_c = {}, {}: {}",
            curves[0].meta.target_density,
            networks_per_point(&curves),
            parts.join("; ")
        ),
        ok,
    )
}

/// One of claim 9's collapses as judged: its verdict and "name: spread x before, y after".
pub(crate) struct Collapse {
    pub(crate) pass: bool,
    pub(crate) text: String,
}

/// Claim 9's three collapses (`kap`: one density's kappa; `dens`: one kappa's densities).
pub(crate) fn collapses(d: &Data, kap: &[&Series], dens: &[&Series]) -> Vec<Collapse> {
    let curves = |set: &[&Series], x: Obs, y: Obs| -> Vec<Vec<(f64, f64)>> {
        set.iter().map(|s| xy(s, x, y)).collect()
    };
    let cases = [
        (
            "-sigma_N/sigma_S vs sigma_S/kappa",
            kap,
            Obs::SigmaSOverKappa,
            Obs::NegRatio,
        ),
        ("B vs sigma_S/kappa", kap, Obs::SigmaSOverKappa, Obs::B),
        ("B vs sigma_S l_c^3", dens, Obs::SigmaSLc3, Obs::B),
    ];
    cases
        .into_iter()
        .map(|(name, set, x, y)| {
            let before = spread(&curves(set, Obs::SigmaS, y));
            let after = spread(&curves(set, x, y));
            let pass = match (before, after) {
                (Some(b), Some(a)) => a <= d.t.collapse_factor * b,
                // No common range of sigma_S at all: any overlap after rescaling with a small
                // spread is a collapse; judge the spread after alone against the factor.
                (None, Some(a)) => a <= d.t.collapse_factor,
                _ => false,
            };
            let text = format!(
                "{name}: spread {} before, {} after",
                before.map_or("no overlap".into(), |b| format!("{b:.3}")),
                after.map_or("no overlap".into(), |a| format!("{a:.3}"))
            );
            Collapse { pass, text }
        })
        .collect()
}

/// The onsets of the ensemble means: where B has fallen by `change`, and where K has left
/// the mean G0 by `change`.
pub(crate) fn mean_onsets(s: &Series, change: f64) -> (Option<f64>, Option<f64>) {
    let gb = first_crossing(&points(s, Obs::B), 1.0 - change, false);
    let gk = s.meta.g0_mean.and_then(|g0| {
        let dev: Vec<(f64, f64)> = points(s, Obs::K)
            .iter()
            .map(|&(x, y)| (x, (y / g0 - 1.0).abs()))
            .collect();
        first_crossing(&dev, change, true)
    });
    (gb, gk)
}

/// Each network's onset of buckling: B has fallen by `change` (ln gamma, by seed).
pub(crate) fn b_onsets(s: &Series, change: f64) -> PerNetwork {
    let c = Obs::B.index();
    network_crossings(s, &|_, r| r.values[c], 1.0 - change, false).0
}

/// Each network's onset of nonlinearity: K has left that network's G0 (its G at the first
/// strain) by `change`.
pub(crate) fn k_onsets(s: &Series, change: f64) -> PerNetwork {
    let (ck, cg) = (Obs::K.index(), Obs::G.index());
    let dev = |n: &crate::collapse::networks::NetworkRows, r: &crate::collapse::ObsRow| {
        let g0 = n.rows.first()?.values[cg]?;
        Some((r.values[ck]? / g0 - 1.0).abs())
    };
    network_crossings(s, &dev, change, true).0
}

/// The onset of negative normal stress of a point: where the ensemble mean of
/// -sigma_N/sigma_S first reaches `level` (ln gamma; `true`: at the first strain, censored),
/// with the standard error of the mean of the per-network onsets.
pub(crate) fn ratio_onset(s: &Series, level: f64) -> Option<(Estimate, bool)> {
    let (mean, censored) = crossing_estimate(s, Obs::NegRatio, level)?;
    let c = Obs::NegRatio.index();
    let (per, _) = network_crossings(s, &|_, r| r.values[c], level, true);
    Some(match estimate_of(&per) {
        Some(e) => (
            Estimate {
                se: e.se,
                n: e.n,
                ..mean
            },
            censored,
        ),
        None => (mean, censored),
    })
}

/// How many of a point's networks never reach `level` of -sigma_N/sigma_S: "; 2 of 8
/// networks never reach it, counted at their last strain", or "".
pub(crate) fn never_reached(s: &Series, level: f64) -> String {
    let c = Obs::NegRatio.index();
    let (per, never) = network_crossings(s, &|_, r| r.values[c], level, true);
    if never == 0 {
        String::new()
    } else {
        format!(
            "; {never} of {} networks never reach it, counted at their last strain",
            per.len()
        )
    }
}

pub(crate) fn claim9(d: &Data) -> Claim {
    let text = "-sigma_N/sigma_S and B collapse against sigma_S/kappa across kappa; B collapses against sigma_S l_c^3 across densities";
    let threshold = format!(
        "mean relative spread between the curves after rescaling <= {COLLAPSE_FACTOR} x the spread against sigma_S, for each of the three collapses"
    );
    let j = Judge {
        id: 9,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Response)]),
    };
    let kap = d.of(Source::Response);
    let dens = d.of(Source::Buckling);
    if kap.len() < 2 || dens.len() < 2 {
        return j.no_data(&format!("{} not declared", d.name(Source::Response)));
    }
    let mut ok = true;
    let mut parts = Vec::new();
    for c in collapses(d, &kap, &dens) {
        ok &= c.pass;
        parts.push(c.text);
    }
    let n = networks_per_point(&[kap.as_slice(), dens.as_slice()].concat());
    j.verdict(format!("{n}: {}", parts.join("; ")), ok)
}

/// The points of claim 10: one kappa's densities (Fig. 5's inset and Fig. 3 d), each once,
/// by density.
pub(crate) fn onset_densities<'a>(d: &Data<'a>) -> Vec<&'a Series<'a>> {
    let mut set: Vec<&Series> = d.of(Source::RatioDensity);
    set.extend(d.of(Source::Buckling));
    let kappa = set.first().map(|s| s.meta.kappa);
    set.retain(|s| Some(s.meta.kappa) == kappa);
    // A density in both figures is one point (its networks), however far each draws it.
    let mut set = once_per_point(set);
    set.sort_by(|a, b| a.meta.target_density.total_cmp(&b.meta.target_density));
    set
}

/// "kappa = 1e-5, 4 densities (L/l_c 11 to 20), 8 networks per point": a set of
/// `onset_densities`, at least one.
pub(crate) fn describe_densities(set: &[&Series]) -> String {
    format!(
        "kappa = {}, {} densities (L/l_c {} to {}), {}",
        k(set[0].meta.kappa),
        set.len(),
        set[0].meta.target_density,
        set[set.len() - 1].meta.target_density,
        networks_per_point(set)
    )
}

pub(crate) fn claim10(d: &Data) -> Claim {
    let text = "The strain at which negative normal stress sets in increases with density";
    let threshold = format!(
        "the strain where -sigma_N/sigma_S first reaches {NNS_LEVEL} (of the ensemble mean; its standard error that of the mean of the per-network onsets) increases from each density to the next, at one kappa, beyond {RESOLVE_SE} standard errors (the densities are independent networks)"
    );
    let j = Judge {
        id: 10,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Ratio), File::Data(Source::Buckling)]),
    };
    let set = onset_densities(d);
    let kappa = set.first().map(|s| s.meta.kappa);
    if set.len() < 2 {
        return j.no_data(&format!(
            "fewer than two densities at one kappa ({} inset, {} d)",
            d.name(Source::RatioDensity),
            d.name(Source::Buckling)
        ));
    }
    let onsets: Vec<(f64, Option<(Estimate, bool)>)> = set
        .iter()
        .map(|s| (s.meta.target_density, ratio_onset(s, d.t.nns_level)))
        .collect();
    let mut order = Tally::default();
    for w in onsets.windows(2) {
        match (w[0].1, w[1].1) {
            (Some((a, _)), Some((b, _))) => order.add(below(a, b, d.t.resolve_se)),
            // A density that never reaches the level cannot show the order.
            _ => order.add(Outcome::Opposite),
        }
    }
    let networks = networks_per_point(&set);
    let shown = |&(e, censored): &(Estimate, bool)| match (censored, e.se) {
        (true, _) => format!("<= {} (the first strain)", g(e.mean.exp())),
        (false, Some(se)) => format!(
            "{} (+/- {:.2} in ln gamma, {} networks)",
            g(e.mean.exp()),
            se,
            e.n
        ),
        (false, None) => g(e.mean.exp()),
    };
    j.claim(
        format!(
            "kappa = {}, {}: {}; neighbouring densities: {}",
            k(kappa.unwrap_or(f64::NAN)),
            networks,
            onsets
                .iter()
                .zip(&set)
                .map(|((dd, o), s)| format!(
                    "L/l_c {dd}: {}{}",
                    o.as_ref().map_or("never".into(), shown),
                    never_reached(s, d.t.nns_level)
                ))
                .collect::<Vec<_>>()
                .join(", "),
            order.describe()
        ),
        order.verdict(),
    )
}

/// Beyond the paper: the collapse of Head, Levine & MacKintosh (PRL 2003), judged as the
/// collapses of claim 9 are.
pub(crate) fn claim12(d: &Data) -> Claim {
    let text = "Beyond the paper (Head, Levine & MacKintosh 2003): G0/G_AFF of every density falls on one curve against lambda/L, lambda = l_c (l_c/l_b)^(1/3), l_b = sqrt(kappa/mu)";
    let threshold = format!(
        "mean relative spread between the densities' curves against lambda/L <= {COLLAPSE_FACTOR} x their spread against kappa (as claim 9, but averaged over the pairs of curves whose ranges overlap: against lambda/L each density covers its own range)"
    );
    let j = Judge {
        id: 12,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Hlm)]),
    };
    let hlm = d.of(Source::Hlm);
    let mut densities: Vec<f64> = hlm.iter().map(|s| s.meta.target_density).collect();
    densities.sort_by(f64::total_cmp);
    densities.dedup();
    if densities.len() < 2 {
        return j.no_data(&format!(
            "{} not declared, or fewer than two densities",
            d.name(Source::Hlm)
        ));
    }
    let curves = |x: &dyn Fn(&SeriesMeta) -> f64| -> Vec<Vec<(f64, f64)>> {
        densities
            .iter()
            .map(|dens| {
                let mut c: Vec<(f64, f64)> = hlm
                    .iter()
                    .filter(|s| s.meta.target_density == *dens)
                    .filter_map(|s| Some((x(s.meta), s.meta.g0_mean? / s.meta.g_aff)))
                    .collect();
                c.sort_by(|a, b| a.0.total_cmp(&b.0));
                c
            })
            .collect()
    };
    let before = pairwise_spread(&curves(&|m| m.kappa));
    let after = pairwise_spread(&curves(&crate::collapse::hlm_lambda_over_length));
    let measured = format!(
        "{}: spread {} against kappa, {} against lambda/L (L/l_c = {})",
        networks_per_point(&hlm),
        before.map_or("no overlap".into(), |b| format!("{b:.3}")),
        after.map_or("no overlap".into(), |a| format!("{a:.3}")),
        densities
            .iter()
            .map(|d| d.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let ok = matches!((before, after), (Some(b), Some(a)) if a <= d.t.collapse_factor * b);
    j.verdict(measured, ok)
}
