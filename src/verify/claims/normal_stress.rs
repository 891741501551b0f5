//! Claims 1, 2, 3 and 11: the sign, size and ordering of sigma_N, and its odd part.

use super::super::*;

pub(crate) fn claim1(d: &Data) -> Claim {
    let text = "sigma_N < 0 for every network at all but the smallest strains";
    let threshold = format!(
        "every positive sigma_N no larger than the finite-size odd term can make it, sigma_N <= b sigma_S (b = {FINITE_SIZE_SIGMAS} x the seed-to-seed spread of that term, as in claim 11, over sqrt(n) for a mean of n networks; b = 0 for a symmetrized +/- gamma pair, which has no odd term); sigma_N < 0 at each network's last strain; the even part (sigma_N(+gamma) + sigma_N(-gamma))/2 of the mirrored networks negative at every strain"
    );
    let j = Judge {
        id: 1,
        claim: text,
        threshold,
        sources: d.files(&[
            File::Data(Source::Stresses),
            File::Data(Source::Ratio),
            File::Data(Source::Response),
            File::Mirror,
        ]),
    };
    let full = d.full();
    if full.is_empty() {
        return j.no_data("no full-strain runs");
    }
    let (mut positives, mut total) = (0, 0);
    let mut worst: Option<(f64, f64, &Series)> = None;
    let mut latest: Option<(f64, &Series)> = None;
    let mut never = Vec::new();
    for s in &full {
        let bound = d.finite_size(s.meta);
        for (sn, ss) in xy(s, Obs::SigmaN, Obs::SigmaS) {
            total += 1;
            if sn >= 0.0 {
                positives += 1;
                let r = sn / ss.abs();
                if worst.is_none_or(|(w, b, _)| r / bound > w / b) {
                    worst = Some((r, bound, s));
                }
            }
        }
        match negative_onset(s) {
            Some(x) if latest.is_none_or(|(w, _)| x > w) => latest = Some((x, s)),
            Some(_) => {}
            None => never.push(*s),
        }
    }
    let (mut even_pos, mut even_n) = (0, 0);
    for (_, p, m) in d.mirrors() {
        for r in mirror_parts(p, m) {
            even_n += 1;
            even_pos += usize::from(r[3] >= 0.0);
        }
    }
    let networks = networks_per_point(&full);
    let mut measured = format!(
        "{} curves, {}: sigma_N >= 0 at {positives} of {total} strains",
        full.len(),
        networks
    );
    if let Some((r, b, s)) = worst {
        measured.push_str(&format!(
            ", largest sigma_N/sigma_S = {r:.4} against the bound {b:.4} (L/l_c = {}, kappa = {})",
            s.meta.target_density,
            k(s.meta.kappa)
        ));
    }
    if let Some((x, s)) = latest {
        measured.push_str(&format!(
            "; latest onset of sigma_N < 0 at gamma = {} (L/l_c = {}, kappa = {})",
            g(x),
            s.meta.target_density,
            k(s.meta.kappa)
        ));
    }
    if !never.is_empty() {
        measured.push_str(&format!(
            "; {} end with sigma_N >= 0 (first: L/l_c = {}, kappa = {})",
            never.len(),
            never[0].meta.target_density,
            k(never[0].meta.kappa)
        ));
    }
    measured.push_str(&format!("; {}", d.finite_size_source()));
    if even_n > 0 {
        measured.push_str(&format!(
            "; even part >= 0 at {even_pos} of {even_n} mirrored strains"
        ));
    } else {
        measured.push_str("; no mirrored runs (even part not tested)");
    }
    let within = worst.is_none_or(|(r, b, _)| r <= b);
    if even_n == 0 {
        // Without mirrored runs the even part is not measured: the claim is not tested,
        // whatever its other parts say (never FAIL or pass for missing data).
        return j.claim(measured, Verdict::NotTested);
    }
    j.parts(
        measured,
        &[
            ("positive sigma_N within the finite-size bound", within),
            ("negative at the last strain", never.is_empty()),
            ("even part negative", even_n > 0 && even_pos == 0),
        ],
    )
}

pub(crate) fn claim2(d: &Data) -> Claim {
    let text = "|sigma_N| is of the order of sigma_S; for the softest filaments -sigma_N/sigma_S exceeds 1 over a range of small strains (a peak)";
    let threshold = format!(
        "every peak of -sigma_N/sigma_S within [1/{ORDER_OF}, {ORDER_OF}]; the softest kappa above 1 at 2 or more consecutive strains, its maximum before the last strain"
    );
    let j = Judge {
        id: 2,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Ratio)]),
    };
    let curves = d.of(Source::Ratio);
    if curves.is_empty() {
        return j.no_data(&format!("{} not declared", d.name(Source::Ratio)));
    }
    let mut parts = Vec::new();
    let mut in_range = true;
    for s in &curves {
        let p = points(s, Obs::NegRatio);
        let Some(&(gp, peak)) = p.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            in_range = false;
            continue;
        };
        in_range &= (1.0 / d.t.order_of..=d.t.order_of).contains(&peak);
        parts.push(format!(
            "kappa {}: {} at gamma {}",
            k(s.meta.kappa),
            Estimate::at(s, Obs::NegRatio, gp).map_or(format!("{peak:.3}"), |e| e.show()),
            g(gp)
        ));
    }
    let soft = curves[0];
    let p = points(soft, Obs::NegRatio);
    let mut run = 0;
    let mut best = 0;
    for &(_, y) in &p {
        run = if y > 1.0 { run + 1 } else { 0 };
        best = best.max(run);
    }
    let imax = p
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map(|(i, _)| i);
    let interior = imax.is_some_and(|i| i + 1 < p.len());
    j.parts(
        format!(
            "peaks: {}; softest above 1 at {best} consecutive strains",
            parts.join(", ")
        ),
        &[
            ("every peak of the order of 1", in_range),
            ("softest above 1 over a range", best >= 2),
            ("softest maximum before the last strain", interior),
        ],
    )
}

pub(crate) fn claim3(d: &Data) -> Claim {
    let text = "At fixed strain, sigma_S increases with kappa while |sigma_N| decreases with kappa";
    let threshold = format!("each order between neighbouring kappa at every strain, beyond {RESOLVE_SE} standard errors of the ensemble means (|sigma_N|: where the mean sigma_N < 0 at every kappa); the kappa of one density are the same networks, so the standard error is that of the per-network differences");
    let j = Judge {
        id: 3,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Stresses)]),
    };
    let curves = d.of(Source::Stresses);
    if curves.len() < 2 {
        return j.no_data(&format!(
            "{} has fewer than two kappa",
            d.name(Source::Stresses)
        ));
    }
    let orders = kappa_orders(d, &curves, Law::Normal);
    let (mut ts, mut tn) = (Tally::default(), Tally::default());
    let (mut s_strains, mut n_strains) = (0, 0);
    let mut n_fail: Vec<f64> = Vec::new();
    let mut s_fail: Vec<f64> = Vec::new();
    for o in &orders {
        if let Some(v) = &o.shear {
            s_strains += 1;
            v.iter().for_each(|&x| ts.add(x));
            if v.contains(&Outcome::Opposite) {
                s_fail.push(o.gamma);
            }
        }
        if let Some(v) = &o.normal {
            n_strains += 1;
            v.iter().for_each(|&x| tn.add(x));
            if v.contains(&Outcome::Opposite) {
                n_fail.push(o.gamma);
            }
        }
    }
    let range = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => format!(" (opposite at gamma {} to {})", g(*a), g(*b)),
        _ => String::new(),
    };
    let networks = networks_per_point(&curves);
    let measured = format!(
        "L/l_c = {}, kappa {} to {}, {}: sigma_S order at {s_strains} strains: {}{}; |sigma_N| order at {n_strains} strains: {}{}",
        curves[0].meta.target_density,
        k(curves[0].meta.kappa),
        k(curves[curves.len() - 1].meta.kappa),
        networks,
        ts.describe(),
        range(&s_fail),
        tn.describe(),
        range(&n_fail)
    );
    let part = |t: &Tally, strains: usize| {
        if strains == 0 {
            Verdict::Fail
        } else {
            t.verdict()
        }
    };
    j.judged_parts(
        measured,
        &[
            ("sigma_S increasing with kappa", part(&ts, s_strains)),
            ("|sigma_N| decreasing with kappa", part(&tn, n_strains)),
        ],
    )
}

/// The orders of claim 3 at one strain, between neighbouring kappa (in the order of the
/// curves): sigma_S increasing with kappa, and |sigma_N| decreasing where the mean sigma_N
/// is negative at every kappa (None where a curve has no value, or sigma_N is not negative).
pub(crate) struct KappaOrders {
    pub(crate) gamma: f64,
    pub(crate) shear: Option<Vec<Outcome>>,
    pub(crate) normal: Option<Vec<Outcome>>,
}

/// Claim 3's orders at every strain of the curves. The kappa of one density are the same
/// networks: compared network by network (`below_paired`, beyond `z` standard errors
/// read by `law`).
pub(crate) fn kappa_orders(d: &Data, curves: &[&Series], law: Law) -> Vec<KappaOrders> {
    let (cs, cn) = (Obs::SigmaS.index(), Obs::SigmaN.index());
    let n = curves.iter().map(|s| s.rows.len()).min().unwrap_or(0);
    let z = d.t.resolve_se;
    (0..n)
        .map(|i| {
            let means = |c: usize| -> Option<Vec<Estimate>> {
                curves.iter().map(|s| Estimate::of(&s.rows[i], c)).collect()
            };
            let each = |c: usize, f: fn(f64) -> f64| -> Vec<PerNetwork> {
                curves
                    .iter()
                    .map(|s| PerNetwork::combine(&[&per_network(s, i, c)], &|v| Some(f(v[0]?))))
                    .collect()
            };
            let shear = means(cs).map(|m| {
                let per = each(cs, |x| x);
                (1..m.len())
                    .map(|j| below_paired(&per[j - 1], &per[j], (m[j - 1], m[j]), z, law))
                    .collect()
            });
            // |sigma_N| where every mean is negative is -sigma_N: each network's -sigma_N
            // (not its |sigma_N|, which a network with sigma_N > 0 would flip).
            let normal = means(cn)
                .filter(|v| v.iter().all(|x| x.mean < 0.0))
                .map(|m| {
                    let per = each(cn, |x| -x);
                    (1..m.len())
                        .map(|j| {
                            let pair = (m[j].abs(), m[j - 1].abs());
                            below_paired(&per[j], &per[j - 1], pair, z, law)
                        })
                        .collect()
                });
            KappaOrders {
                gamma: curves[0].rows[i].gamma,
                shear,
                normal,
            }
        })
        .collect()
}

pub(crate) fn claim11(d: &Data) -> Claim {
    let text = "sigma_N is an even function of gamma up to finite-size effects";
    let threshold = format!(
        "the odd part (sigma_N(+gamma) - sigma_N(-gamma))/2 at the first strain of the run at most b |sigma_S|, b = {FINITE_SIZE_SIGMAS} x the root mean square over seeds of the odd coefficient in linear response (spread seeds: small-strain +/- gamma pairs at the network's kappa, else the largest over kappa; scaled by sqrt of the ratio of filament numbers N_f = pi W^2 / (2 L l_c); without spread seeds b = 3/sqrt(N_f); over sqrt(n) for the mean of n networks); and smaller than the even part wherever the even part is above that finite-size scale (-sigma_N(even)/sigma_S >= b)"
    );
    let j = Judge {
        id: 11,
        claim: text,
        threshold,
        sources: d.files(&[File::Mirror]),
    };
    let ms = d.mirrors();
    if ms.is_empty() {
        return j.no_data("no mirrored runs (profile section `verify`)");
    }
    let mut ok = true;
    let mut parts = Vec::new();
    for (kap, p, m) in &ms {
        let bound = d.finite_size(p.meta);
        let rows = mirror_parts(p, m);
        let linear = rows.first().map(|r| (r[4] / r[5]).abs());
        let significant: Vec<&[f64; 6]> = rows
            .iter()
            .filter(|r| -r[3] / r[5].abs() >= bound)
            .collect();
        let worst = significant
            .iter()
            .map(|r| (r[4] / r[3]).abs())
            .fold(0.0f64, f64::max);
        ok &= linear.is_some_and(|l| l <= bound) && worst < 1.0;
        parts.push(format!(
            "kappa {}: odd/sigma_S at the first strain = {} (bound {bound:.4}), largest |odd/even| = {worst:.3} over the {} strains with -sigma_N(even)/sigma_S above it",
            k(*kap),
            linear.map_or("none".into(), |l| format!("{l:.4}")),
            significant.len()
        ));
    }
    parts.push(d.finite_size_source());
    let mirrored: Vec<&Series> = ms.iter().flat_map(|(_, p, m)| [*p, *m]).collect();
    j.verdict(
        format!("{}: {}", networks_per_point(&mirrored), parts.join("; ")),
        ok,
    )
}
