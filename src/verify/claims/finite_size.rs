//! Claims 1 and 11 with their finite-size scale measured on networks that are not judged
//! (readings of 2026-12-21, [`PER_NETWORK_ON`]).
//!
//! The registered readings measure the seed-to-seed spread of sigma_N's odd part on the
//! profile's `spread_seeds`, which are the judged networks' own seeds: their bound is then met
//! almost by construction. These readings judge the same data by the same rules, with the
//! scale measured on `verify.scale_seeds` (disjoint from the profile's seeds, refused
//! otherwise), and show the direct per-network evidence beside it: each network's even part
//! of sigma_N at every strain, and the ensemble mean of the odd part against zero by
//! Student's critical value.

use super::super::student::critical;
use super::super::*;
use super::normal_stress::{claim1, claim11};

/// The direct evidence of the mirrored networks, per network: how many (network, strain)
/// have an even part of sigma_N below zero, and the largest |t| of the odd part's mean
/// over networks (t = mean / se) with the critical value at its degrees of freedom.
fn per_network_parts(d: &Data) -> Option<String> {
    let c = Obs::SigmaN.index();
    let (mut negative, mut total) = (0, 0);
    let mut worst: Option<(f64, f64, f64, usize)> = None; // (|t|, critical, gamma, kappa index)
    let mut strains = 0;
    let mut beyond = 0;
    let mirrors = d.mirrors();
    for (i, (_, p, m)) in mirrors.iter().enumerate() {
        // Each network's parts at each strain both of its runs have (on a two-level series,
        // each part at both levels: its mean and error are the two-level ones).
        for (j, (a, b)) in p.rows.iter().zip(m.rows).enumerate() {
            if (a.gamma.abs() - b.gamma.abs()).abs() > 1e-12 * a.gamma.abs() {
                continue;
            }
            let parts = [&per_network(p, j, c), &per_network(m, j, c)];
            let even = PerNetwork::combine(&parts, &|v| Some(0.5 * (v[0]? + v[1]?)));
            let odd = PerNetwork::combine(&parts, &|v| Some(0.5 * (v[0]? - v[1]?)));
            total += even.len();
            negative += even.own().iter().filter(|e| e.1 < 0.0).count();
            let Some(e) = estimate_of(&odd) else { continue };
            let (Some(se), Some(crit)) = (e.se, critical(d.t.resolve_se, e.n as f64 - 1.0)) else {
                continue;
            };
            if se <= 0.0 {
                continue;
            }
            strains += 1;
            let t = (e.mean / se).abs();
            beyond += usize::from(t > crit);
            if worst.is_none_or(|w| t > w.0) {
                worst = Some((t, crit, a.gamma.abs(), i));
            }
        }
    }
    if total == 0 {
        return None;
    }
    let mut text = format!(
        "per network: the even part of sigma_N negative at {negative} of {total} (network, strain)"
    );
    if let Some((t, crit, g, i)) = worst {
        text.push_str(&format!(
            "; the odd part's mean over networks beyond Student's critical value at {beyond} of {strains} strains (largest |t| = {t:.2} against {crit:.2}, kappa {} at gamma {})",
            k(mirrors[i].0),
            super::super::stats::g(g)
        ));
    }
    Some(text)
}

/// A registered claim judged again with the scale seeds' finite-size scale.
fn with_disjoint_scale(d: &Data, id: u32, registered: fn(&Data) -> Claim) -> Claim {
    let why = "the registered reading measures its finite-size scale on the spread seeds, the very networks it judges, so that its bound is met almost by construction";
    let Some(dd) = d.with_disjoint_scale() else {
        let mut c = registered(d);
        c.reading = format!("revised on {PER_NETWORK_ON}: {why}");
        c.measured = "no data: no scale seeds (verify.scale_seeds)".into();
        c.verdict = Verdict::NotTested;
        return c;
    };
    let mut c = registered(&dd);
    c.reading = format!("revised on {PER_NETWORK_ON}: {why}");
    c.claim = format!(
        "{}: the finite-size scale from networks that are not judged",
        c.claim
    );
    c.threshold = format!(
        "the registered reading's, with the finite-size scale b measured on the scale seeds (small-strain +/- gamma pairs of seeds disjoint from the profile's; claim {id}'s finite-size scale line says so); the per-network evidence is shown, not judged"
    );
    if let Some(direct) = per_network_parts(d) {
        c.measured = format!("{}; {direct}", c.measured);
    }
    c.sources = format!("{} networks.csv", c.sources);
    c
}

pub(crate) fn claim1_disjoint_scale(d: &Data) -> Claim {
    with_disjoint_scale(d, 1, claim1)
}

pub(crate) fn claim11_disjoint_scale(d: &Data) -> Claim {
    with_disjoint_scale(d, 11, claim11)
}
