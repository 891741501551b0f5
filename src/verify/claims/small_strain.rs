//! Claims 4 and 5: the small-strain modulus against the affine bound, and the linear and
//! quadratic laws of sigma_S and sigma_N.

use super::super::*;

pub(crate) fn claim4(d: &Data) -> Claim {
    let text = "G0 <= the network's affine modulus (exact) and <= G_AFF (the formula); G0 ~ kappa for soft filaments, saturating near G_AFF for stiff ones; G0/G_AFF increases with density";
    let threshold = format!(
        "G0 <= G_affine (the measured affine modulus, an exact bound) x (1 + gamma_min); G0/G_AFF <= 1 + |G_stretch/G_AFF - 1| (G_stretch: the stretch part of G_affine, which the formula approximates); the exponent d ln G0/d ln kappa = E_bend/E (envelope theorem, at the first strain) rising toward 1 as kappa falls at every density and within 1 +/- {LINEAR_TOLERANCE} at the softest kappa of the lowest density, below {SATURATED_EXPONENT} at the stiffest kappa with G0/G_AFF >= {NEAR_AFFINE}; G0/G_AFF increasing from each density to the next at every kappa, beyond {RESOLVE_SE} standard errors of the ensemble means"
    );
    let j = Judge {
        id: 4,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::G0)]),
    };
    let pts = d.of(Source::G0);
    if pts.is_empty() {
        return j.no_data(&format!("{} not declared", d.name(Source::G0)));
    }
    let gmin = pts[0].rows.first().map_or(0.0, |r| r.gamma);
    let mut densities: Vec<f64> = pts.iter().map(|s| s.meta.target_density).collect();
    densities.sort_by(f64::total_cmp);
    densities.dedup();
    let mut kappas: Vec<f64> = pts.iter().map(|s| s.meta.kappa).collect();
    kappas.sort_by(f64::total_cmp);
    kappas.dedup();
    let at = |dens: f64, kap: f64| {
        pts.iter()
            .find(|s| s.meta.target_density == dens && s.meta.kappa == kap)
    };
    // (G0/G_AFF, E_bend/E at the first strain) of one point.
    let point = |dens: f64, kap: f64| {
        let s = at(dens, kap)?;
        let f = points(s, Obs::BendFraction).first().map(|p| p.1)?;
        Some((s.meta.g0_mean? / s.meta.g_aff, f))
    };
    let (mut bound_ratio, mut formula_ratio, mut formula_dev) = (0.0f64, 0.0f64, 0.0f64);
    let (mut bound_ok, mut formula_ok, mut missing) = (true, true, 0);
    for s in &pts {
        let Some(g) = s.meta.g0_mean else {
            missing += 1;
            continue;
        };
        let m = s.meta;
        // Network by network: the bound is exact for each, not for a mean.
        let r = m.g0_over_affine_max.unwrap_or(g / m.g_affine_measured);
        bound_ratio = bound_ratio.max(r);
        bound_ok &= r <= 1.0 + gmin;
        let dev = (m.g_affine_stretch / m.g_aff - 1.0).abs();
        formula_dev = formula_dev.max(dev);
        formula_ratio = formula_ratio.max(g / m.g_aff);
        formula_ok &= g / m.g_aff <= 1.0 + dev;
    }
    let (mut rising, mut saturated) = (true, true);
    let mut per_density = Vec::new();
    for &dens in &densities {
        let f: Vec<Option<f64>> = kappas
            .iter()
            .map(|&kap| point(dens, kap).map(|p| p.1))
            .collect();
        rising &= f
            .windows(2)
            .all(|w| matches!((w[0], w[1]), (Some(a), Some(b)) if a > b));
        let top = point(dens, kappas[kappas.len() - 1]);
        saturated &= top.is_some_and(|(r, f)| f < d.t.saturated_exponent && r >= d.t.near_affine);
        per_density.push(format!(
            "L/l_c {dens}: {} to {} (G0/G_AFF {})",
            f[0].map_or("-".into(), |x| format!("{x:.3}")),
            f[f.len() - 1].map_or("-".into(), |x| format!("{x:.3}")),
            top.map_or("-".into(), |(r, _)| format!("{r:.3}"))
        ));
    }
    let linear = point(densities[0], kappas[0])
        .is_some_and(|(_, f)| (f - 1.0).abs() <= d.t.linear_tolerance);
    let mut by_density = Tally::default();
    for &kap in &kappas {
        let r: Vec<Option<Estimate>> = densities
            .iter()
            .map(|&dens| at(dens, kap).and_then(|s| Estimate::g0_over_gaff(s.meta)))
            .collect();
        for w in r.windows(2) {
            match (w[0], w[1]) {
                (Some(a), Some(b)) => by_density.add(below(a, b, d.t.resolve_se)),
                // A point without G0 cannot show the order.
                _ => by_density.add(Outcome::Opposite),
            }
        }
    }
    // The largest G0/G_AFF of one network, beside that of a mean (the registered bound reads
    // the means; the formula is not an exact bound for each network): of the networks
    // measured at the series' resolution (on a two-level series, its correction networks:
    // the others' values there are imputed), where they are at hand.
    let own = pts
        .iter()
        .flat_map(|s| s.levels.map_or(s.networks, |l| l.fine.as_slice()))
        .filter_map(|n| n.rows.first()?.values[Obs::GOverGaff.index()]);
    let network_max = own.fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    let networks = networks_per_point(&pts);
    let measured = format!(
        "{} points (kappa {} to {}), {}{}: max G0/G_affine = {:.4}, max G0/G_AFF = {:.4}{}, max |G_stretch/G_AFF - 1| = {:.4}; exponent E_bend/E from softest to stiffest kappa: {}; G0/G_AFF between neighbouring densities: {}",
        pts.len(),
        k(kappas[0]),
        k(kappas[kappas.len() - 1]),
        networks,
        if missing > 0 { format!(", {missing} without G0") } else { String::new() },
        bound_ratio,
        formula_ratio,
        network_max.map_or(String::new(), |x| format!(" (of a mean; of one network: {x:.4})")),
        formula_dev,
        per_density.join("; "),
        by_density.describe()
    );
    j.judged_parts(
        measured,
        &[
            ("G0 at every point", Verdict::of(missing == 0)),
            ("exact affine bound", Verdict::of(bound_ok)),
            ("G_AFF bound", Verdict::of(formula_ok)),
            ("exponent rising as kappa falls", Verdict::of(rising)),
            ("linear at the softest kappa", Verdict::of(linear)),
            ("saturated at the stiffest kappa", Verdict::of(saturated)),
            ("increasing with density", by_density.verdict()),
        ],
    )
}

pub(crate) fn claim5(d: &Data) -> Claim {
    let text = "For stiff filaments sigma_N ~ gamma^2 (so ~ sigma_S^2) over a wide initial range while sigma_S ~ gamma; the quadratic range shrinks as kappa decreases";
    let threshold = format!(
        "local exponent of the even part of sigma_N within 2 +/- {} and of sigma_S within 1 +/- {} from the first strain; for the stiffest kappa both over at least a decade of strain ({WIDE_RANGE}x); the end of the quadratic range non-increasing as kappa decreases (ranges of fewer than {RESOLVED_POINTS} strains count as unresolved, equal), and lower at the softest than at the stiffest",
        2.0 * d.t.exponent_tolerance,
        d.t.exponent_tolerance
    );
    let j = Judge {
        id: 5,
        claim: text,
        threshold,
        sources: d.files(&[File::Mirror, File::Drawn(Source::NormalVsShear)]),
    };
    let ms = d.mirrors();
    if ms.len() < 2 {
        return j.no_data("fewer than two mirrored kappa (profile section `verify`)");
    }
    let mut ends = Vec::new();
    for (kap, p, m) in &ms {
        let parts = mirror_parts(p, m);
        let even: Vec<(f64, f64)> = parts.iter().map(|r| (r[0], r[3])).collect();
        let odd_s: Vec<(f64, f64)> = parts.iter().map(|r| (r[0], r[5])).collect();
        let start = parts.first().map_or(f64::NAN, |r| r[0]);
        ends.push((
            *kap,
            start,
            power_law_range(&even, 2.0, d.t.exponent_tolerance),
            power_law_range(&odd_s, 1.0, d.t.exponent_tolerance),
        ));
    }
    // Stiffest last (mirrors sorted by kappa ascending).
    let (_, start, q_stiff, l_stiff) = ends[ends.len() - 1];
    let wide = |e: Option<f64>| e.is_some_and(|e| e >= d.t.wide_range * start);
    // A range of fewer than RESOLVED_POINTS strains is not resolved: such ends compare as equal
    // (the floor), so the trend is judged on resolved ranges, not on grid noise.
    let floor = ms[0]
        .1
        .rows
        .get(RESOLVED_POINTS - 1)
        .map_or(start, |r| r.gamma.abs());
    let q: Vec<f64> = ends
        .iter()
        .map(|e| e.2.unwrap_or(start).max(floor))
        .collect();
    let shrinks = q.windows(2).all(|w| w[0] <= w[1]) && q[0] < q[q.len() - 1];
    let fmt_end = |e: Option<f64>| match e {
        Some(x) if x > floor => g(x),
        _ => format!("unresolved (<= {})", g(floor)),
    };
    j.parts(
        format!(
            "{}: end of sigma_N ~ gamma^2 / sigma_S ~ gamma from gamma {}: {}",
            networks_per_point(&ms.iter().flat_map(|(_, p, m)| [*p, *m]).collect::<Vec<_>>()),
            g(start),
            ends.iter()
                .rev()
                .map(|(kap, _, q, l)| format!(
                    "kappa {}: {} / {}",
                    k(*kap),
                    fmt_end(*q),
                    fmt_end(*l)
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        &[
            ("wide quadratic range (stiffest)", wide(q_stiff)),
            ("wide linear range (stiffest)", wide(l_stiff)),
            ("range shrinking with kappa", shrinks),
        ],
    )
}
