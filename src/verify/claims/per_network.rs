//! Readings of 2026-12-21 ([`PER_NETWORK_ON`]), written before the networks they are judged
//! on out of sample were computed: every number is a per-network estimate, its centre and its
//! error those of one estimator (the mean over networks and its standard error), and "beyond
//! N standard errors" is Student's (paired, a mean) or Welch's (two independent means)
//! critical value for the actual number of networks ([`crate::verify::student`]).
//!
//! - Claim 8: one onset definition for every observable, the strain where it departs by
//!   [`ONSET_CHANGE`] from its own small-strain law (K from G0, sigma_N/gamma^2 from its
//!   value at the first strain, B from 1), per network.
//! - Claim 10: the trend of the onset of negative normal stress with density by two fits,
//!   unweighted over every network and weighted over the densities' means, decided only where
//!   both agree; every neighbouring pair by Welch's test, the wrong-way pairs named.

use super::super::student::critical;
use super::super::*;
use super::onset::{b_onsets, describe_densities, k_onsets, onset_densities};
use super::revised::weighted_slope;

/// A reading of this file.
fn reading(id: u32, claim: &'static str, threshold: String, why: &'static str) -> Revised {
    Revised {
        judge: Judge {
            id,
            claim,
            threshold,
            sources: NETWORKS_CSV.into(),
        },
        why,
        on: PER_NETWORK_ON,
    }
}

/// Each network's onset of the normal stress's nonlinearity: sigma_N/gamma^2 has left its
/// value at the network's first strain by `change` (ln gamma, by seed). Only for a
/// symmetrized +/- gamma pair, whose sigma_N is the part even in gamma (a single run's odd
/// finite-size term dominates sigma_N at small strain).
pub(crate) fn n_onsets(s: &Series, change: f64) -> PerNetwork {
    if !s.meta.pair {
        return PerNetwork::default();
    }
    let c = Obs::SigmaN.index();
    let dev = |n: &crate::collapse::networks::NetworkRows, r: &crate::collapse::ObsRow| {
        let first = n.rows.first()?;
        let law = first.values[c]? / (first.gamma * first.gamma);
        if law == 0.0 {
            return None;
        }
        Some((r.values[c]? / (r.gamma * r.gamma) / law - 1.0).abs())
    };
    network_crossings(s, &dev, change, true).0
}

/// How many of `per`'s networks have their value at the first (`first`) or the last strain
/// of their own rows: an onset at or before the window's start, or never within it (on a
/// two-level series, each network's own value at its finest resolution, not the imputed one).
pub(crate) fn at_window_end(s: &Series, per: &PerNetwork, first: bool) -> usize {
    per.own()
        .iter()
        .filter(|p| {
            let rows = s.networks.iter().find(|n| n.seed == p.0).map(|n| &n.rows);
            let end = rows.and_then(|r| if first { r.first() } else { r.last() });
            end.map(|r| r.gamma.ln()) == Some(p.1)
        })
        .count()
}

/// A mean of per-network values judged against a bound on its size: within `bound` beyond
/// the critical value (pass), outside it beyond (FAIL), else not resolved; one network: its
/// value decides.
fn within(e: Estimate, bound: f64, z: f64) -> (Verdict, Option<f64>) {
    let Some((se, c)) = e.se.zip(critical(z, e.n as f64 - 1.0)) else {
        return (Verdict::of(e.mean.abs() <= bound), None);
    };
    let v = if e.mean.abs() + c * se <= bound {
        Verdict::Pass
    } else if e.mean.abs() - c * se > bound {
        Verdict::Fail
    } else {
        Verdict::NotResolved
    };
    (v, Some(c))
}

/// Claim 8 with one onset definition for every observable, per network.
pub(crate) fn claim8_onset_law(d: &Data) -> Claim {
    let ch = d.t.onset_change;
    let r = reading(
        8,
        "The onset of buckling coincides with the onset of nonlinearity: every onset read alike, as the strain where the observable leaves its own small-strain law",
        format!(
            "per network, each onset where the observable first departs by {:.0} % from its small-strain law (B from 1, K from the network's G0, sigma_N/gamma^2 from its value at the first strain; a network that never departs counted at its last strain); the separation log10(onset of B / the earlier of K's and sigma_N's), its mean over the networks within {COINCIDE_DECADES} decade beyond Student's critical value for n - 1 degrees of freedom at the coverage of {RESOLVE_SE} normal standard errors (pass), outside it beyond that value (FAIL), else not resolved; for every kappa",
            100.0 * ONSET_CHANGE
        ),
        "the revised reading of 2026-12-18 takes a level crossing of -sigma_N/sigma_S (0.1) for an onset of nonlinearity, which at kappa = 1e-3 lies inside sigma_N ~ gamma^2, and its centre (from the mean curves) and its error (of the per-network onsets) are of two estimators",
    );
    let curves = d.of(Source::Response);
    if curves.is_empty() {
        return r.no_data(&format!(
            "no response series ({}, or an out-of-sample set)",
            d.name(Source::Response)
        ));
    }
    let mut parts = Vec::new();
    let mut verdicts = Vec::new();
    for s in &curves {
        let (b, kk, n) = (b_onsets(s, ch), k_onsets(s, ch), n_onsets(s, ch));
        // Per network: B's onset against the earlier of K's and sigma_N's (the seeds with all
        // three), and which came first.
        let sep = PerNetwork::combine(&[&b, &kk, &n], &|v| {
            Some((v[0]? - v[1]?.min(v[2]?)) / std::f64::consts::LN_10)
        });
        let (mut k_first, mut n_first) = (0, 0);
        // Which came first, of each network's own onsets (at its finest resolution).
        let (own_k, own_n) = (kk.own(), n.own());
        for &(seed, _) in sep.iter() {
            let gk = own_k.iter().find(|p| p.0 == seed).map(|p| p.1);
            let gn = own_n.iter().find(|p| p.0 == seed).map(|p| p.1);
            let Some((gk, gn)) = gk.zip(gn) else { continue };
            if gk <= gn {
                k_first += 1;
            } else {
                n_first += 1;
            }
        }
        let label = format!("kappa {}", k(s.meta.kappa));
        let Some(e) = estimate_of(&sep) else {
            parts.push(format!("{label}: no network with all three onsets"));
            verdicts.push(Verdict::NotTested);
            continue;
        };
        let (v, c) = within(e, d.t.coincide_decades, d.t.resolve_se);
        let mean_of = |p: &PerNetwork| estimate_of(p).map_or("never".into(), |e| g(e.mean.exp()));
        let never = [("B", &b), ("K", &kk), ("sigma_N", &n)]
            .iter()
            .map(|(name, p)| (name, at_window_end(s, p, false)))
            .filter(|p| p.1 > 0)
            .map(|(name, c)| format!("{name} {c}"))
            .collect::<Vec<_>>();
        let never = if never.is_empty() {
            String::new()
        } else {
            format!(
                "; never departing within the window (counted at its end): {}",
                never.join(", ")
            )
        };
        parts.push(format!(
            "{label}: B at {}, K at {}, sigma_N/gamma^2 at {} (geometric means over networks); separation {:+.2}{} decades ({}{}; K first in {k_first}, sigma_N in {n_first}{never}): {}",
            mean_of(&b),
            mean_of(&kk),
            mean_of(&n),
            e.mean,
            e.se.map_or(String::new(), |se| format!(" +/- {se:.2}")),
            networks(e.n),
            c.map_or(String::new(), |c| format!(", critical {c:.2}")),
            v.label()
        ));
        verdicts.push(v);
    }
    let verdict = if verdicts.contains(&Verdict::NotTested) {
        Verdict::NotTested
    } else if verdicts.contains(&Verdict::Fail) {
        Verdict::Fail
    } else if verdicts.contains(&Verdict::NotResolved) {
        Verdict::NotResolved
    } else {
        Verdict::Pass
    };
    r.claim(
        format!(
            "L/l_c = {}, {}: {}",
            curves[0].meta.target_density,
            networks_per_point(&curves),
            parts.join("; ")
        ),
        verdict,
    )
}

/// A slope judged against zero: positive beyond the critical value for `dof` degrees of
/// freedom (pass), negative beyond it (FAIL), else not resolved.
fn sign_of(slope: f64, se: f64, dof: f64, z: f64) -> (Verdict, Option<f64>) {
    match critical(z, dof) {
        Some(c) if slope > c * se => (Verdict::Pass, Some(c)),
        Some(c) if slope < -c * se => (Verdict::Fail, Some(c)),
        c => (Verdict::NotResolved, c),
    }
}

/// The slope of the unweighted fit over every network, from each density's mean: with n_d
/// networks at x_d, sum_d n_d (x_d - x) (y_d - y) / sum_d n_d (x_d - x)^2 (x, y the network
/// averages), and its error from the means' own, sqrt(sum_d (n_d (x_d - x) / Sxx)^2 se_d^2),
/// with the fewest degrees of freedom of a mean's (n - 1). For two-level means, whose error
/// is not the imputed values' spread. None without three densities or without errors.
fn pooled_slope(per_density: &[(f64, PerNetwork, Estimate)]) -> Option<(f64, f64, f64)> {
    if per_density.len() < 3 {
        return None;
    }
    let pts: Vec<(f64, f64, f64, f64)> = per_density
        .iter()
        .map(|(dens, per, e)| Some((dens.ln(), per.len() as f64, e.mean, e.se?)))
        .collect::<Option<_>>()?;
    let n: f64 = pts.iter().map(|p| p.1).sum();
    let xm = pts.iter().map(|p| p.1 * p.0).sum::<f64>() / n;
    let ym = pts.iter().map(|p| p.1 * p.2).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| p.1 * (p.0 - xm).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = pts
        .iter()
        .map(|p| p.1 * (p.0 - xm) * (p.2 - ym))
        .sum::<f64>()
        / sxx;
    let var: f64 = pts
        .iter()
        .map(|p| (p.1 * (p.0 - xm) / sxx).powi(2) * p.3 * p.3)
        .sum();
    let dof = per_density.iter().map(|e| e.2.n).min()? as f64 - 1.0;
    Some((slope, var.sqrt(), dof))
}

/// Claim 10: the trend with density by two fits, and every neighbouring pair by Welch.
pub(crate) fn claim10_density_trend(d: &Data) -> Claim {
    let z = d.t.resolve_se;
    let r = reading(
        10,
        "The strain at which negative normal stress sets in increases with density: the trend, by a weighted and an unweighted fit that must agree",
        format!(
            "per network, the strain where -sigma_N/sigma_S first reaches {NNS_LEVEL} (counted at the last strain where it never does); the slope of ln(onset) on ln(L/l_c) (1) unweighted over every network (N - 2 degrees of freedom) and (2) over the densities' means weighted by 1/se^2 (its error widened by sqrt(chi^2/dof) where they scatter beyond it; densities - 2 degrees of freedom), each positive or negative beyond Student's critical value at the coverage of {RESOLVE_SE} normal standard errors; pass where both are positive beyond it, FAIL where both are negative beyond it, else not resolved; each neighbouring pair of densities reported by Welch's test"
        ),
        "the revised reading of 2026-12-18 rests on a 1/se^2-weighted fit whose weights come from 4 networks at the densest points, and judges with the normal law; the registered pairs go the wrong way between L/l_c 13 and 15 without the row saying so",
    );
    let set = onset_densities(d);
    if set.len() < 3 {
        return r.no_data("fewer than three densities at one kappa");
    }
    let c = Obs::NegRatio.index();
    let mut per_density = Vec::new();
    let (mut never_total, mut at_first) = (0, 0);
    for s in &set {
        let (per, never) = network_crossings(s, &|_, row| row.values[c], d.t.nns_level, true);
        never_total += never;
        // A network at the level from its first strain: its onset is there or before.
        at_first += at_window_end(s, &per, true);
        let Some(e) = estimate_of(&per) else {
            return r.no_data(&format!(
                "no network's onset at L/l_c = {}",
                s.meta.target_density
            ));
        };
        per_density.push((s.meta.target_density, per, e));
    }
    // Every neighbouring pair, by Welch's test.
    let mut pairs = Vec::new();
    let mut wrong = Vec::new();
    for w in per_density.windows(2) {
        let ((da, _, a), (db, _, b)) = (&w[0], &w[1]);
        let diff = b.mean - a.mean;
        let text = match welch(a, b, z) {
            Some(Welch { t, dof, critical }) => {
                let crit = critical.unwrap_or(f64::INFINITY);
                let outcome = if t > crit {
                    "holds"
                } else if t < -crit {
                    "opposite"
                } else {
                    "within the critical value"
                };
                format!("{da} -> {db}: {diff:+.3} in ln gamma (t = {t:+.2}, critical {crit:.2} at {dof:.1} dof, {outcome})")
            }
            None => format!("{da} -> {db}: {diff:+.3} in ln gamma"),
        };
        if diff < 0.0 {
            wrong.push(text.clone());
        }
        pairs.push(text);
    }
    // The two fits.
    let all: Vec<(f64, f64)> = per_density
        .iter()
        .flat_map(|(dens, per, _)| per.iter().map(move |p| (dens.ln(), p.1)))
        .collect();
    let means: Vec<(f64, Estimate)> = per_density
        .iter()
        .map(|(dens, _, e)| (dens.ln(), *e))
        .collect();
    // On two-level series the networks' values are imputed (a constant correction on most of
    // them): the unweighted slope, the same sum, takes the two-level error of each
    // density's mean instead of the residuals, with the correction's degrees of freedom.
    let two_level = per_density
        .iter()
        .any(|(_, per, _)| per.two_level().is_some());
    let unweighted = if two_level {
        pooled_slope(&per_density).map(|(s, se, dof)| (s, se, sign_of(s, se, dof, z)))
    } else {
        ols_slope(&all).map(|(s, se)| (s, se, sign_of(s, se, all.len() as f64 - 2.0, z)))
    };
    let weighted =
        weighted_slope(&means).map(|(s, se)| (s, se, sign_of(s, se, means.len() as f64 - 2.0, z)));
    let fit = |name: &str, f: Option<(f64, f64, (Verdict, Option<f64>))>| match f {
        Some((s, se, (v, c))) => format!(
            "{name} {s:.3} +/- {se:.3}{} ({})",
            c.map_or(String::new(), |c| format!(", critical {c:.2}")),
            v.label()
        ),
        None => format!("{name}: no fit"),
    };
    let verdict = match (unweighted.map(|f| f.2 .0), weighted.map(|f| f.2 .0)) {
        (Some(a), Some(b)) if a == b => a,
        (Some(_), Some(_)) => Verdict::NotResolved,
        _ => Verdict::NotTested,
    };
    let never = if never_total == 0 {
        String::new()
    } else {
        format!("; {never_total} networks never reach the level, counted at their last strain")
    };
    let never = if at_first == 0 {
        never
    } else {
        format!("{never}; {at_first} networks at the level from their first strain (counted there, an upper bound)")
    };
    r.claim(
        format!(
            "{}: d ln(onset) / d ln(L/l_c) {}; {}; neighbouring pairs: {}; going the wrong way: {}{never}",
            describe_densities(&set),
            fit("unweighted over the networks", unweighted),
            fit("weighted over the densities", weighted),
            pairs.join(", "),
            if wrong.is_empty() { "none".to_string() } else { wrong.len().to_string() }
        ),
        verdict,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_uses_the_small_sample_critical_value() {
        // A mean 0.3 +/- 0.1 of 4 networks against a bound of 0.5: the normal law's 2 se
        // would pass it (0.5), Student's 3.3 at 3 dof does not resolve it.
        let e = Estimate {
            mean: 0.3,
            se: Some(0.1),
            n: 4,
        };
        let (v, c) = within(e, 0.5, 2.0);
        assert_eq!(v, Verdict::NotResolved);
        assert!(c.unwrap() > 3.0);
        // The same at 100 networks passes, and far outside fails.
        let many = Estimate {
            n: 100,
            se: Some(0.05),
            ..e
        };
        assert_eq!(within(many, 0.5, 2.0).0, Verdict::Pass);
        let far = Estimate { mean: -1.0, ..e };
        assert_eq!(within(far, 0.5, 2.0).0, Verdict::Fail);
        // One network: its value decides.
        let one = Estimate {
            se: None,
            n: 1,
            ..e
        };
        assert_eq!(within(one, 0.5, 2.0), (Verdict::Pass, None));
    }

    #[test]
    fn sign_of_a_slope() {
        assert_eq!(sign_of(1.0, 0.1, 30.0, 2.0).0, Verdict::Pass);
        assert_eq!(sign_of(-1.0, 0.1, 30.0, 2.0).0, Verdict::Fail);
        assert_eq!(sign_of(0.1, 0.1, 30.0, 2.0).0, Verdict::NotResolved);
        // Two densities' means leave no degree of freedom for a weighted fit's error.
        assert_eq!(sign_of(1.0, 0.1, 0.0, 2.0).0, Verdict::NotResolved);
    }
}

#[cfg(test)]
#[path = "per_network_tests.rs"]
mod known_answers;
