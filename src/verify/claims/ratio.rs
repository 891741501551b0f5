//! Claims 6 and 7: the peak of -sigma_N/sigma_S and its value at large strain.

use super::super::*;

/// (kappa, peak value, strain of the peak) of -sigma_N/sigma_S per curve: the largest
/// ensemble mean, with its standard error.
pub(crate) fn peaks(curves: &[&Series]) -> Vec<(f64, Estimate, f64)> {
    curves
        .iter()
        .filter_map(|s| {
            let p = points(s, Obs::NegRatio);
            let &(gp, _) = p.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
            Some((s.meta.kappa, Estimate::at(s, Obs::NegRatio, gp)?, gp))
        })
        .collect()
}

pub(crate) fn claim6(d: &Data) -> Claim {
    let text = "The peak of -sigma_N/sigma_S grows and moves to smaller strain as kappa decreases";
    let threshold = "as kappa decreases: the peak value strictly increases; its strain never increases and ends lower than at the stiffest kappa".to_string();
    let j = Judge {
        id: 6,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Ratio)]),
    };
    let curves = d.of(Source::Ratio);
    if curves.len() < 2 {
        return j.no_data(&format!(
            "{} has fewer than two kappa",
            d.name(Source::Ratio)
        ));
    }
    let pk = peaks(&curves);
    // Sorted by kappa ascending: decreasing kappa is the reverse order.
    let grows = pk.windows(2).all(|w| w[0].1.mean > w[1].1.mean);
    let moves = pk.windows(2).all(|w| w[0].2 <= w[1].2) && pk[0].2 < pk[pk.len() - 1].2;
    j.parts(
        format!(
            "L/l_c = {}: {}",
            curves[0].meta.target_density,
            pk.iter()
                .rev()
                .map(|(kap, v, gp)| format!("kappa {}: {} at gamma {}", k(*kap), v.show(), g(*gp)))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        &[
            ("a peak on every curve", pk.len() == curves.len()),
            ("peak growing", grows),
            ("peak moving to smaller strain", moves),
        ],
    )
}

/// The standard error of [`log_slope`] of the means, from theirs: the slope is a weighted
/// sum of ln y, so its variance is the sum of the squared weights times (se/y)^2, for
/// independent errors (curves on the same networks correlate, which this ignores). None
/// without standard errors.
pub(crate) fn log_slope_se(p: &[(f64, Estimate)]) -> Option<f64> {
    let n = p.len() as f64;
    let lx: Vec<f64> = p.iter().map(|(x, _)| x.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    let mut var = 0.0;
    for (x, (_, e)) in lx.iter().zip(p) {
        let w = (x - mx) / sxx;
        var += (w * e.se? / e.mean.abs()).powi(2);
    }
    Some(var.sqrt())
}

/// Least-squares slope of ln|y| against ln x.
pub(crate) fn log_slope(p: &[(f64, f64)]) -> f64 {
    let n = p.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = p.iter().map(|(x, y)| (x.ln(), y.abs().ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

pub(crate) fn claim7(d: &Data) -> Claim {
    let text = "At large strain the curves of -sigma_N/sigma_S depend only weakly on kappa";
    let threshold = format!(
        "|d ln(-sigma_N/sigma_S) / d ln kappa| < {WEAK_EXPONENT} at the largest strain where every kappa's curve has a value (the mean over the networks converged there; for contrast, the same slope at the softest curve's peak strain is reported)"
    );
    let j = Judge {
        id: 7,
        claim: text,
        threshold,
        sources: d.files(&[File::Drawn(Source::Ratio)]),
    };
    let curves = d.of(Source::Ratio);
    if curves.len() < 2 {
        return j.no_data(&format!(
            "{} has fewer than two kappa",
            d.name(Source::Ratio)
        ));
    }
    let c = Obs::NegRatio.index();
    let n = curves.iter().map(|s| s.rows.len()).min().unwrap_or(0);
    let at = |i: usize| -> Option<Vec<(f64, Estimate)>> {
        curves
            .iter()
            .map(|s| {
                Estimate::of(&s.rows[i], c)
                    .filter(|v| v.mean > 0.0)
                    .map(|v| (s.meta.kappa, v))
            })
            .collect()
    };
    let means = |v: &[(f64, Estimate)]| -> Vec<(f64, f64)> {
        v.iter().map(|(x, e)| (*x, e.mean)).collect()
    };
    let last = (0..n).rev().find_map(|i| at(i).map(|v| (i, v)));
    let Some((i, vals)) = last else {
        return j.no_data("no strain where every curve has a value with sigma_N < 0");
    };
    let slope = log_slope(&means(&vals));
    let slope_se = log_slope_se(&vals);
    let pk = peaks(&curves);
    let contrast = pk.first().and_then(|&(_, _, gp)| {
        let j = curves[0].rows.iter().position(|r| r.gamma == gp)?;
        at(j).map(|v| (gp, log_slope(&means(&v))))
    });
    let by_mean = |a: &&(f64, Estimate), b: &&(f64, Estimate)| a.1.mean.total_cmp(&b.1.mean);
    let lo = vals
        .iter()
        .min_by(by_mean)
        .expect("every curve has a value");
    let hi = vals
        .iter()
        .max_by(by_mean)
        .expect("every curve has a value");
    j.verdict(
        format!(
            "at gamma = {}: -sigma_N/sigma_S from {} to {}, slope {slope:.4}{}{}",
            g(curves[0].rows[i].gamma),
            lo.1.show(),
            hi.1.show(),
            slope_se.map_or(String::new(), |s| format!(" +/- {s:.4}")),
            contrast.map_or(String::new(), |(gp, s)| format!(
                "; at the softest peak (gamma = {}) slope {s:.4}",
                g(gp)
            ))
        ),
        slope.abs() < d.t.weak_exponent,
    )
}
