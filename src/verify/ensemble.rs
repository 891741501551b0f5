//! Orderings and signs judged on ensemble means with their standard errors: a relation holds
//! where it holds beyond [`RESOLVE_SE`] standard errors, its opposite where the opposite does,
//! and in between it is not resolved, with the ensemble size that would resolve it at the
//! measured spread. One network per point has no error estimate: its relations are judged on
//! the point values, as a single network shows them.

pub(crate) use super::per_network::{differences, per_network, PerNetwork};
use super::*;
use crate::collapse::networks::NetworkRows;

/// An ensemble estimate of one number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Estimate {
    pub(crate) mean: f64,
    /// Standard error of the mean; None with one network.
    pub(crate) se: Option<f64>,
    /// Networks behind the mean.
    pub(crate) n: usize,
}

impl Estimate {
    /// Observable `c` of a series row (None where no network has it).
    pub(crate) fn of(r: &SeriesRow, c: usize) -> Option<Estimate> {
        Some(Estimate {
            mean: r.mean[c]?,
            se: r.standard_error(c),
            n: r.count[c],
        })
    }
    /// The small-strain modulus G0 / G_AFF of a point.
    pub(crate) fn g0_over_gaff(m: &SeriesMeta) -> Option<Estimate> {
        Some(Estimate {
            mean: m.g0_mean? / m.g_aff,
            se: m.g0_standard_error().map(|s| s / m.g_aff),
            n: m.g0_count,
        })
    }
    /// Observable `o` of a series at strain `gamma` (None where no network has it there).
    pub(crate) fn at(s: &Series, o: Obs, gamma: f64) -> Option<Estimate> {
        let r = s.rows.iter().find(|r| r.gamma == gamma)?;
        Estimate::of(r, o.index())
    }
    /// "1.806 +/- 0.041 (8 networks)"; "1.806 (1 network)" without a standard error.
    pub(crate) fn show(&self) -> String {
        match self.se {
            Some(se) => format!("{:.3} +/- {se:.3} ({})", self.mean, networks(self.n)),
            None => format!("{:.3} ({})", self.mean, networks(self.n)),
        }
    }
    pub(crate) fn abs(self) -> Estimate {
        Estimate {
            mean: self.mean.abs(),
            ..self
        }
    }
}

/// How one relation came out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Outcome {
    Holds,
    Opposite,
    /// Within RESOLVE_SE standard errors; `needed`: networks per point that would resolve the
    /// measured difference at the measured spread (standard errors fall as 1/sqrt(n));
    /// `rel`: the difference relative to the larger of the two values.
    Unresolved {
        needed: usize,
        rel: f64,
    },
}

/// Networks per point beyond which a relation is called not resolvable at this precision.
pub const RESOLVABLE_NETWORKS: usize = 10_000;

/// The networks per point that resolve a difference `d` at RESOLVE_SE standard errors when
/// one network contributes variance `var` to it, at `z` standard errors: z^2 var / d^2.
fn needed_for(var: f64, d: f64, z: f64) -> usize {
    let needed = (z * z * var / (d * d)).ceil();
    if needed.is_finite() && needed < 1e9 {
        needed.max(1.0) as usize
    } else {
        usize::MAX
    }
}

fn relative(d: f64, a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale > 0.0 {
        d.abs() / scale
    } else {
        0.0
    }
}

/// Whether `a < b`. Where only one side has a standard error (the other rests on a single
/// network), the missing one is estimated from the other side's per-network spread; where
/// neither has one (one network per point), the point values decide.
pub(crate) fn below(a: Estimate, b: Estimate, z: f64) -> Outcome {
    let d = b.mean - a.mean;
    // Per-network standard deviations.
    let sd = |e: Estimate| e.se.map(|s| s * (e.n as f64).sqrt());
    let (sa, sb) = match (sd(a), sd(b)) {
        (None, None) => {
            return if d > 0.0 {
                Outcome::Holds
            } else {
                Outcome::Opposite
            }
        }
        (x, y) => (x.or(y).unwrap_or(0.0), y.or(x).unwrap_or(0.0)),
    };
    let s = (sa * sa / a.n as f64 + sb * sb / b.n as f64).sqrt();
    if d > z * s {
        Outcome::Holds
    } else if d < -z * s {
        Outcome::Opposite
    } else {
        // With n networks on each side the standard error of d is
        // sqrt((sa^2 + sb^2) / n): |d| = RESOLVE_SE of it at n = RESOLVE_SE^2 (sa^2 + sb^2) / d^2.
        // For independent networks (another density); points on the same networks are
        // compared by `below_paired`.
        Outcome::Unresolved {
            needed: needed_for(sa * sa + sb * sb, d, z),
            rel: relative(d, a.mean, b.mean),
        }
    }
}

/// The law "beyond `z` standard errors" is read by, for a mean of `n` per-network values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Law {
    /// `z` itself (the registered readings and those of 2026-12-18).
    Normal,
    /// Student's critical value at the normal law's coverage of `z` for `n - 1` degrees of
    /// freedom ([`super::student::critical`]).
    Student,
}

impl Law {
    pub(crate) fn critical(self, z: f64, n: usize) -> f64 {
        match self {
            Law::Normal => z,
            Law::Student => super::student::critical(z, n as f64 - 1.0).unwrap_or(f64::INFINITY),
        }
    }
}

/// Whether `a < b` for two points measured on the same networks (one network at two kappa,
/// or sheared two ways): judged on the per-network differences b_i - a_i over the seeds both
/// have, whose mean is the difference of the means and whose standard error leaves out the
/// network-to-network spread the two points share. Fewer than two shared networks: as
/// independent points ([`below`] on `means`).
/// "Beyond `z` standard errors" is read by `law` for the number of shared networks.
pub(crate) fn below_paired(
    a: &PerNetwork,
    b: &PerNetwork,
    means: (Estimate, Estimate),
    z: f64,
    law: Law,
) -> Outcome {
    // On a two-level series: the two-level mean and error of the per-network differences,
    // with the correction's degrees of freedom.
    let d = differences(a, b);
    if d.has_levels() || (d.is_empty() && (a.has_levels() || b.has_levels())) {
        // Without two corrected networks there is no two-level error of the differences:
        // as independent points, on the means.
        let Some(t) = d.two_level().filter(|t| t.n1 >= 2 && t.se.is_finite()) else {
            return below(means.0, means.1, z);
        };
        let c = law.critical(z, t.n1);
        return if t.mean > c * t.se {
            Outcome::Holds
        } else if t.mean < -c * t.se {
            Outcome::Opposite
        } else {
            Outcome::Unresolved {
                needed: needed_for(t.se * t.se * t.n1 as f64, t.mean, z),
                rel: relative(t.mean, means.0.mean, means.1.mean),
            }
        };
    }
    let diffs: Vec<(f64, f64, f64)> = a
        .iter()
        .filter_map(|&(seed, x)| b.iter().find(|p| p.0 == seed).map(|p| (p.1 - x, x, p.1)))
        .collect();
    // Fewer than two shared networks give no spread of the differences: as independent
    // points (with one network each, the point values decide).
    if diffs.len() < 2 {
        return below(means.0, means.1, z);
    }
    let n = diffs.len() as f64;
    let d = diffs.iter().map(|t| t.0).sum::<f64>() / n;
    let var = diffs.iter().map(|t| (t.0 - d) * (t.0 - d)).sum::<f64>() / (n - 1.0);
    let se = (var / n).sqrt();
    let c = law.critical(z, diffs.len());
    if d > c * se {
        Outcome::Holds
    } else if d < -c * se {
        Outcome::Opposite
    } else {
        let ma = diffs.iter().map(|t| t.1).sum::<f64>() / n;
        let mb = diffs.iter().map(|t| t.2).sum::<f64>() / n;
        Outcome::Unresolved {
            needed: needed_for(var, d, z),
            rel: relative(d, ma, mb),
        }
    }
}

/// The outcomes of the relations a claim part consists of.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Tally {
    pub(crate) holds: usize,
    pub(crate) opposite: usize,
    pub(crate) unresolved: usize,
    /// The smallest ensemble that resolves an unresolved relation (the easiest of them).
    pub(crate) needed: usize,
    /// The largest relative difference among the unresolved relations.
    pub(crate) rel: f64,
}

impl Tally {
    pub(crate) fn add(&mut self, o: Outcome) {
        match o {
            Outcome::Holds => self.holds += 1,
            Outcome::Opposite => self.opposite += 1,
            Outcome::Unresolved { needed, rel } => {
                self.needed = if self.unresolved == 0 {
                    needed
                } else {
                    self.needed.min(needed)
                };
                self.unresolved += 1;
                self.rel = self.rel.max(rel);
            }
        }
    }
    /// Fails if any relation is opposite beyond RESOLVE_SE standard errors, is not resolved if
    /// any is within them, passes if all hold (and there is at least one).
    pub(crate) fn verdict(&self) -> Verdict {
        if self.opposite > 0 {
            Verdict::Fail
        } else if self.unresolved > 0 {
            Verdict::NotResolved
        } else {
            Verdict::of(self.holds > 0)
        }
    }
    /// "12 hold, 1 opposite, 2 within 2 standard errors (about 9 networks per point would
    /// resolve them)".
    pub(crate) fn describe(&self) -> String {
        let mut s = format!("{} hold", self.holds);
        if self.opposite > 0 {
            s.push_str(&format!(", {} opposite", self.opposite));
        }
        if self.unresolved > 0 {
            s.push_str(&format!(
                ", {} within {RESOLVE_SE} standard errors ({})",
                self.unresolved,
                needed_text(self.needed, self.rel)
            ));
        }
        s
    }
}

/// "1 network per point", "4 networks per point".
pub(crate) fn per_point(n: usize) -> String {
    format!("{} per point", networks(n))
}

/// "1 network", "4 networks".
pub(crate) fn networks(n: usize) -> String {
    format!("{n} network{}", if n == 1 { "" } else { "s" })
}

/// "8 networks per point", or "4 to 8 networks per point" where `series` (a claim's
/// points) rest on different numbers of networks (the profile's `dense` runs). A point
/// where a network did not converge has fewer; the claims' data files count those.
pub(crate) fn networks_per_point(series: &[&Series]) -> String {
    let n = series.iter().map(|s| s.meta.seeds.len());
    let (lo, hi) = (n.clone().min().unwrap_or(0), n.max().unwrap_or(0));
    let all = if lo == hi {
        per_point(hi)
    } else {
        format!("{lo} to {hi} networks per point")
    };
    // Two-level points: how many of them carry the correction.
    let fine: Vec<usize> = series
        .iter()
        .filter_map(|s| s.levels.map(|l| l.fine.len()))
        .collect();
    match (fine.iter().min(), fine.iter().max()) {
        (Some(a), Some(b)) if a == b => format!(
            "{all}, {a} of them corrected at m = {}",
            series[0].meta.midpoints
        ),
        (Some(a), Some(b)) => format!(
            "{all}, {a} to {b} of them corrected at m = {}",
            series[0].meta.midpoints
        ),
        _ => all,
    }
}

/// The ensemble that would resolve the easiest unresolved relation, or, beyond
/// [`RESOLVABLE_NETWORKS`], that none is resolvable at this precision: every unresolved
/// difference is below `rel` of the values compared.
pub(crate) fn needed_text(n: usize, rel: f64) -> String {
    if n > RESOLVABLE_NETWORKS {
        format!(
            "not resolvable at this precision: every such difference is below {} of the values compared",
            percent(rel)
        )
    } else {
        format!(
            "about {n} networks per point would resolve the easiest of them at the measured spread"
        )
    }
}

/// "0.3 %", "1.2e-3 %".
fn percent(x: f64) -> String {
    let p = 100.0 * x;
    if p >= 0.1 {
        format!("{p:.1} %")
    } else {
        format!("{p:.1e} %")
    }
}

/// Each network's first strain where `value` (of the network and a row, None where it has
/// none) reaches `level`, from below when `upward` (as `first_crossing`), in ln gamma, by
/// seed. A network that never reaches it within its strains is counted at its last strain (a
/// lower bound on its onset, so that the spread is not that of the early networks alone);
/// the second number is how many did not.
pub(crate) fn network_crossings(
    s: &Series,
    value: &dyn Fn(
        &crate::collapse::networks::NetworkRows,
        &crate::collapse::ObsRow,
    ) -> Option<f64>,
    level: f64,
    upward: bool,
) -> (PerNetwork, usize) {
    let onset = |n: &NetworkRows| -> Option<(f64, bool)> {
        let pts: Vec<(f64, f64)> = n
            .rows
            .iter()
            .filter_map(|r| Some((r.gamma, value(n, r)?)))
            .collect();
        match first_crossing(&pts, level, upward) {
            Some(g) => Some((g.ln(), true)),
            None => Some((pts.last()?.0.ln(), false)),
        }
    };
    let per = PerNetwork::over(s, &|n| onset(n).map(|o| o.0));
    // Each network's own crossing, at its finest resolution (on a two-level series, its
    // fine run where it has one).
    let never = match s.levels {
        None => s
            .networks
            .iter()
            .filter(|n| onset(n).is_some_and(|o| !o.1))
            .count(),
        Some(l) => l
            .paired(&|n| onset(n).map(|o| if o.1 { 1.0 } else { 0.0 }))
            .iter()
            .filter(|(_, p)| p.fine.unwrap_or(p.coarse) == 0.0)
            .count(),
    };
    (per, never)
}

/// The mean of per-network values with its standard error (None below two networks).
pub(crate) fn estimate_of(v: &PerNetwork) -> Option<Estimate> {
    // A two-level quantity: its two-level mean and error, over the correction's networks
    // (whose n - 1 are the degrees of freedom of the small-sample tests).
    // Fewer than two correction networks: no estimate (as for the table's rows).
    if let Some(t) = v.two_level() {
        return t.se.is_finite().then_some(Estimate {
            mean: t.mean,
            se: Some(t.se),
            n: t.n1,
        });
    }
    let n = v.len();
    if n == 0 {
        return None;
    }
    let mean = v.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let se = (n > 1).then(|| {
        let var = v.iter().map(|p| (p.1 - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        (var / n as f64).sqrt()
    });
    Some(Estimate { mean, se, n })
}

/// Welch's test of two independent means, b against a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Welch {
    /// (b - a) over the standard error of the difference.
    pub(crate) t: f64,
    /// Welch-Satterthwaite's degrees of freedom.
    pub(crate) dof: f64,
    /// Student's critical value at the coverage of `z` normal standard errors (None below
    /// one degree of freedom).
    pub(crate) critical: Option<f64>,
}

/// [`Welch`] of `b` against `a`; None unless both have a standard error and one of them is
/// above zero.
pub(crate) fn welch(a: &Estimate, b: &Estimate, z: f64) -> Option<Welch> {
    let (sa, sb) = (a.se?, b.se?);
    if !(sa > 0.0 || sb > 0.0) {
        return None;
    }
    let dof = super::student::welch_dof(sa * sa * a.n as f64, a.n, sb * sb * b.n as f64, b.n);
    Some(Welch {
        t: (b.mean - a.mean) / (sa * sa + sb * sb).sqrt(),
        dof,
        critical: super::student::critical(z, dof),
    })
}

/// The strain where a curve first reaches `level` from below (as `first_crossing`), in
/// ln(gamma), with a standard error propagated from those of the two values that bracket the
/// crossing, interpolated as the crossing is ((1 - t) s0 + t s1: exact for fully correlated
/// errors, an upper bound otherwise), through the curve's slope there. A curve at or above
/// the level from its first strain has its crossing there or before: `censored`.
pub(crate) fn crossing_estimate(s: &Series, o: Obs, level: f64) -> Option<(Estimate, bool)> {
    let c = o.index();
    let pts: Vec<(f64, Estimate)> = s
        .rows
        .iter()
        .filter_map(|r| Some((r.gamma, Estimate::of(r, c)?)))
        .collect();
    crossing(&pts, level, true)
}

/// As [`crossing_estimate`], on (gamma, estimate) points, reaching `level` from below
/// (`upward`) or from above.
pub(crate) fn crossing(
    pts: &[(f64, Estimate)],
    level: f64,
    upward: bool,
) -> Option<(Estimate, bool)> {
    let reached = |y: f64| if upward { y >= level } else { y <= level };
    let i = pts.iter().position(|p| reached(p.1.mean))?;
    let n = pts[i].1.n;
    if i == 0 {
        // Reached at the first strain (censored): no slope to propagate through.
        let e = Estimate {
            mean: pts[0].0.ln(),
            se: pts[0].1.se.map(|_| 0.0),
            n,
        };
        return Some((e, true));
    }
    let ((g0, a), (g1, b)) = (pts[i - 1], pts[i]);
    let (l0, l1) = (g0.ln(), g1.ln());
    let slope = (b.mean - a.mean) / (l1 - l0);
    let t = (level - a.mean) / (b.mean - a.mean);
    let se = match (a.se, b.se) {
        (Some(x), Some(y)) => Some(((1.0 - t) * x + t * y) / slope.abs()),
        _ => None,
    };
    let e = Estimate {
        mean: l0 + t * (l1 - l0),
        se,
        n: a.n.min(n),
    };
    Some((e, false))
}

#[cfg(test)]
#[path = "ensemble_tests.rs"]
mod tests;
