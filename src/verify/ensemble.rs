//! Orderings and signs judged on ensemble means with their standard errors: a relation holds
//! where it holds beyond [`RESOLVE_SE`] standard errors, its opposite where the opposite does,
//! and in between it is not resolved, with the ensemble size that would resolve it at the
//! measured spread. One network per point has no error estimate: its relations are judged on
//! the point values, as a single network shows them.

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

/// One value per network, by seed, as the judges read it; where its series is a two-level
/// estimate (`Series::levels`), also the same quantity at both levels, network by network,
/// so that its mean and standard error are the two-level ones of that quantity
/// ([`estimate_of`], [`below_paired`]) and each value is the network's fine value or its
/// coarse value plus the mean correction (`two_level::TwoLevel::imputed`).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct PerNetwork {
    values: Vec<(u64, f64)>,
    levels: Option<Vec<(u64, two_level::Paired)>>,
}

impl std::ops::Deref for PerNetwork {
    type Target = Vec<(u64, f64)>;
    fn deref(&self) -> &Self::Target {
        &self.values
    }
}

impl FromIterator<(u64, f64)> for PerNetwork {
    fn from_iter<I: IntoIterator<Item = (u64, f64)>>(it: I) -> Self {
        PerNetwork {
            values: it.into_iter().collect(),
            levels: None,
        }
    }
}

impl From<Vec<(u64, f64)>> for PerNetwork {
    fn from(values: Vec<(u64, f64)>) -> Self {
        PerNetwork {
            values,
            levels: None,
        }
    }
}

impl PerNetwork {
    /// A per-network quantity of a series' networks; on a two-level series computed at both
    /// levels and imputed (none where no correction network has it).
    pub(crate) fn over(s: &Series, f: &dyn Fn(&NetworkRows) -> Option<f64>) -> PerNetwork {
        match s.levels {
            None => s
                .networks
                .iter()
                .filter_map(|n| Some((n.seed, f(n)?)))
                .collect(),
            Some(l) => PerNetwork::from_levels(l.paired(f)),
        }
    }

    fn from_levels(levels: Vec<(u64, two_level::Paired)>) -> PerNetwork {
        let pairs: Vec<two_level::Paired> = levels.iter().map(|p| p.1).collect();
        match two_level::estimate(&pairs) {
            None => PerNetwork::default(),
            Some(t) => PerNetwork {
                values: levels.iter().map(|p| p.0).zip(t.imputed).collect(),
                levels: Some(levels),
            },
        }
    }

    /// Each network's own value: on a two-level quantity its fine value where it has one,
    /// else its coarse value (not the imputed one); else the values as read.
    pub(crate) fn own(&self) -> Vec<(u64, f64)> {
        match &self.levels {
            Some(l) => l
                .iter()
                .map(|(seed, p)| (*seed, p.fine.unwrap_or(p.coarse)))
                .collect(),
            None => self.values.clone(),
        }
    }

    /// The same, in the order of the seeds.
    pub(crate) fn sorted_by_seed(mut self) -> PerNetwork {
        self.values.sort_by_key(|p| p.0);
        if let Some(l) = &mut self.levels {
            l.sort_by_key(|p| p.0);
        }
        self
    }

    /// The two-level estimate of its mean (None on a series of its own networks).
    pub(crate) fn two_level(&self) -> Option<two_level::TwoLevel> {
        let l = self.levels.as_ref()?;
        two_level::estimate(&l.iter().map(|p| p.1).collect::<Vec<_>>())
    }

    /// `f` of several per-network quantities, network by network, over the networks any of
    /// them has (in the order of their first appearance): of the values as read, or, where
    /// every part is two-level, at each level and then imputed.
    pub(crate) fn combine(
        parts: &[&PerNetwork],
        f: &dyn Fn(&[Option<f64>]) -> Option<f64>,
    ) -> PerNetwork {
        let mut seeds: Vec<u64> = Vec::new();
        for p in parts {
            for &(seed, _) in p.iter() {
                if !seeds.contains(&seed) {
                    seeds.push(seed);
                }
            }
        }
        // Two-level where any part is: an empty part has no value at either level; a part
        // with values of one level alone cannot be combined with the others' two.
        let empty = Vec::new();
        let two_level = parts.iter().any(|p| p.levels.is_some());
        let levels: Option<Vec<&Vec<(u64, two_level::Paired)>>> = parts
            .iter()
            .map(|p| match &p.levels {
                Some(l) => Some(l),
                None if p.is_empty() => Some(&empty),
                None => None,
            })
            .collect();
        match levels {
            None if two_level => PerNetwork::default(),
            Some(levels) if two_level => {
                let at = |seed: u64, fine: bool| -> Vec<Option<f64>> {
                    levels
                        .iter()
                        .map(|l| {
                            let p = l.iter().find(|p| p.0 == seed)?.1;
                            if fine {
                                p.fine
                            } else {
                                Some(p.coarse)
                            }
                        })
                        .collect()
                };
                let combined = seeds
                    .iter()
                    .filter_map(|&seed| {
                        let coarse = f(&at(seed, false))?;
                        let fine = f(&at(seed, true));
                        Some((seed, two_level::Paired { coarse, fine }))
                    })
                    .collect();
                PerNetwork::from_levels(combined)
            }
            _ => seeds
                .iter()
                .filter_map(|&seed| {
                    let v: Vec<Option<f64>> = parts
                        .iter()
                        .map(|p| p.iter().find(|q| q.0 == seed).map(|q| q.1))
                        .collect();
                    Some((seed, f(&v)?))
                })
                .collect(),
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
    if d.levels.is_some() || (d.is_empty() && (a.levels.is_some() || b.levels.is_some())) {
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

/// Observable `c` of each network of a series at row `i` (the networks that have it there).
pub(crate) fn per_network(s: &Series, i: usize, c: usize) -> PerNetwork {
    PerNetwork::over(s, &|n| n.rows.get(i)?.values[c])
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

/// The per-network differences b_i - a_i over the seeds both have.
pub(crate) fn differences(a: &PerNetwork, b: &PerNetwork) -> PerNetwork {
    PerNetwork::combine(&[a, b], &|v| Some(v[1]? - v[0]?))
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
mod tests {
    use super::*;

    fn est(mean: f64, se: f64, n: usize) -> Estimate {
        Estimate {
            mean,
            se: Some(se),
            n,
        }
    }

    #[test]
    fn an_order_holds_fails_or_is_unresolved_at_two_standard_errors() {
        // Difference 1, combined standard error 0.3 (0.3 = hypot(0.18, 0.24)).
        assert_eq!(
            below(est(0.0, 0.18, 4), est(1.0, 0.24, 4), RESOLVE_SE),
            Outcome::Holds
        );
        assert_eq!(
            below(est(1.0, 0.18, 4), est(0.0, 0.24, 4), RESOLVE_SE),
            Outcome::Opposite
        );
        // Difference 0.3 against 2 x 0.3: per-network spreads 0.36 and 0.48, so resolving
        // needs 4 (0.36^2 + 0.48^2) / 0.3^2 = 16 networks per point.
        assert_eq!(
            below(est(0.0, 0.18, 4), est(0.3, 0.24, 4), RESOLVE_SE),
            Outcome::Unresolved {
                needed: 16,
                rel: 0.3 / 0.3
            }
        );
        // One side on a single network takes the other side's per-network spread (0.48):
        // the difference 1 is within 2 x sqrt(0.48^2 + 0.48^2 / 4) = 1.07.
        let single = Estimate {
            mean: 1.0,
            se: None,
            n: 1,
        };
        assert!(matches!(
            below(est(0.0, 0.24, 4), single, RESOLVE_SE),
            Outcome::Unresolved { .. }
        ));
        // One network: the point values decide.
        let one = |m| Estimate {
            mean: m,
            se: None,
            n: 1,
        };
        assert_eq!(below(one(0.0), one(1e-9), RESOLVE_SE), Outcome::Holds);
        assert_eq!(below(one(0.1), one(0.0), RESOLVE_SE), Outcome::Opposite);
    }

    /// A two-level quantity on 4 networks, its fine value on the last two.
    fn levels(coarse: [f64; 4], fine: [f64; 2]) -> PerNetwork {
        PerNetwork::from_levels(
            (0..4)
                .map(|i| {
                    let paired = two_level::Paired {
                        coarse: coarse[i],
                        fine: (i >= 2).then(|| fine[i - 2]),
                    };
                    (i as u64 + 1, paired)
                })
                .collect(),
        )
    }

    #[test]
    fn a_two_level_difference_takes_the_two_level_error_with_the_corrections_networks() {
        // The coarse differences are 0.1 on every network; the fine ones 0.4 and 0.0 on the
        // corrected networks: correction 0.1, estimate 0.2, and z = 0.05 + (0.3, -0.1), so
        // the error is sqrt(0.08 / 2) = 0.2.
        let a = levels([1.0, 5.0, 9.0, 13.0], [9.0, 13.0]);
        let b = levels([1.1, 5.1, 9.1, 13.1], [9.4, 13.0]);
        let d = differences(&a, &b);
        let e = estimate_of(&d).unwrap();
        assert!((e.mean - 0.2).abs() < 1e-12, "{e:?}");
        assert!((e.se.unwrap() - 0.2).abs() < 1e-12, "{e:?}");
        assert_eq!(e.n, 2, "the correction's networks");
        // The values as read: fine on the corrected networks, coarse + 0.1 elsewhere.
        let v: Vec<f64> = d.iter().map(|p| p.1).collect();
        for (x, y) in v.iter().zip([0.2, 0.2, 0.4, 0.0]) {
            assert!((x - y).abs() < 1e-12, "{v:?}");
        }
        let m = |p: &PerNetwork| estimate_of(p).unwrap();
        // 0.2 is within 2 two-level errors: not resolved. The same values read as four
        // networks of their own (error 0.08) would hold.
        assert!(matches!(
            below_paired(&a, &b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
            Outcome::Unresolved { .. }
        ));
        let plain_a: PerNetwork = a.iter().copied().collect();
        let plain_b: PerNetwork = b.iter().copied().collect();
        assert_eq!(
            below_paired(&plain_a, &plain_b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
            Outcome::Holds
        );
        // A per-network map keeps both levels: -d has the opposite mean, the same error.
        let neg = PerNetwork::combine(&[&d], &|v| Some(-v[0]?));
        let n = estimate_of(&neg).unwrap();
        assert!((n.mean + 0.2).abs() < 1e-12 && (n.se.unwrap() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn shared_networks_are_compared_by_their_differences() {
        // Two points on the same three networks: a large spread between networks (1, 5, 9)
        // that both share, and a per-network difference of 0.1 +/- 0.01. Unpaired, the
        // difference is far inside the spread; paired, it holds.
        let a: PerNetwork = vec![(1, 1.0), (2, 5.0), (3, 9.0)].into();
        let b: PerNetwork = vec![(1, 1.09), (2, 5.1), (3, 9.11)].into();
        let m = |v: &PerNetwork| {
            let n = v.len() as f64;
            let mean = v.iter().map(|p| p.1).sum::<f64>() / n;
            let var = v.iter().map(|p| (p.1 - mean).powi(2)).sum::<f64>() / (n - 1.0);
            est(mean, (var / n).sqrt(), v.len())
        };
        assert!(matches!(
            below(m(&a), m(&b), RESOLVE_SE),
            Outcome::Unresolved { .. }
        ));
        assert_eq!(
            below_paired(&a, &b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
            Outcome::Holds
        );
        assert_eq!(
            below_paired(&b, &a, (m(&b), m(&a)), RESOLVE_SE, Law::Normal),
            Outcome::Opposite
        );
        // Networks are matched by seed, not by position: b's seeds reversed is another pairing.
        let shuffled: PerNetwork = vec![(3, 1.09), (2, 5.1), (1, 9.11)].into();
        assert!(matches!(
            below_paired(
                &a,
                &shuffled,
                (m(&a), m(&shuffled)),
                RESOLVE_SE,
                Law::Normal
            ),
            Outcome::Unresolved { .. }
        ));
        // No network in common: the points are independent.
        let other: PerNetwork = vec![(7, 1.09), (8, 5.1), (9, 9.11)].into();
        assert_eq!(
            below_paired(&a, &other, (m(&a), m(&other)), RESOLVE_SE, Law::Normal),
            below(m(&a), m(&other), RESOLVE_SE)
        );
    }

    #[test]
    fn a_tally_is_never_a_pass_with_an_unresolved_relation() {
        let mut t = Tally::default();
        assert_eq!(t.verdict(), Verdict::Fail, "nothing held");
        t.add(Outcome::Holds);
        assert_eq!(t.verdict(), Verdict::Pass);
        t.add(Outcome::Unresolved {
            needed: 9,
            rel: 0.1,
        });
        assert_eq!(t.verdict(), Verdict::NotResolved);
        t.add(Outcome::Unresolved {
            needed: 400,
            rel: 0.01,
        });
        t.add(Outcome::Opposite);
        assert_eq!(t.verdict(), Verdict::Fail);
        // The easiest unresolved relation is the one that sets the ensemble to quote.
        assert_eq!(t.needed, 9);
        assert!(
            t.describe().contains("about 9 networks"),
            "{}",
            t.describe()
        );
        let mut hard = Tally::default();
        hard.add(Outcome::Unresolved {
            needed: usize::MAX,
            rel: 2e-3,
        });
        assert!(hard.describe().contains("not resolvable at this precision"));
        assert!(hard.describe().contains("0.2 %"), "{}", hard.describe());
    }
}
