//! Orderings and signs judged on ensemble means with their standard errors: a relation holds
//! where it holds beyond [`RESOLVE_SE`] standard errors, its opposite where the opposite does,
//! and in between it is not resolved, with the ensemble size that would resolve it at the
//! measured spread. One network per point has no error estimate: its relations are judged on
//! the point values, as a single network shows them.

use super::*;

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
    /// Observable `name` of a series at strain `gamma` (None where no network has it there).
    pub(crate) fn at(s: &Series, name: &str, gamma: f64) -> Option<Estimate> {
        let r = s.rows.iter().find(|r| r.gamma == gamma)?;
        Estimate::of(r, col(name))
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
    /// measured difference at the measured spread (standard errors fall as 1/sqrt(n)).
    Unresolved {
        needed: usize,
    },
}

/// Whether `a < b`. Where only one side has a standard error (the other rests on a single
/// network), the missing one is estimated from the other side's per-network spread; where
/// neither has one (one network per point), the point values decide.
pub(crate) fn below(a: Estimate, b: Estimate) -> Outcome {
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
    if d > RESOLVE_SE * s {
        Outcome::Holds
    } else if d < -RESOLVE_SE * s {
        Outcome::Opposite
    } else {
        // With n networks on each side the standard error of d is
        // sqrt((sa^2 + sb^2) / n): |d| = RESOLVE_SE of it at n = RESOLVE_SE^2 (sa^2 + sb^2) / d^2.
        // The points are treated as independent: where they share networks (claim 3 compares
        // kappa on the same networks) their errors correlate and this is conservative.
        let needed = (RESOLVE_SE * RESOLVE_SE * (sa * sa + sb * sb) / (d * d)).ceil();
        Outcome::Unresolved {
            needed: if needed.is_finite() && needed < 1e9 {
                needed.max(1.0) as usize
            } else {
                usize::MAX
            },
        }
    }
}

/// The outcomes of the relations a claim part consists of.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Tally {
    pub(crate) holds: usize,
    pub(crate) opposite: usize,
    pub(crate) unresolved: usize,
    /// The largest ensemble an unresolved relation needs.
    pub(crate) needed: usize,
}

impl Tally {
    pub(crate) fn add(&mut self, o: Outcome) {
        match o {
            Outcome::Holds => self.holds += 1,
            Outcome::Opposite => self.opposite += 1,
            Outcome::Unresolved { needed } => {
                self.unresolved += 1;
                self.needed = self.needed.max(needed);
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
                needed_text(self.needed)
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
    if lo == hi {
        per_point(hi)
    } else {
        format!("{lo} to {hi} networks per point")
    }
}

pub(crate) fn needed_text(n: usize) -> String {
    if n == usize::MAX {
        "no measured difference to resolve".into()
    } else {
        format!("about {n} networks per point would resolve them at the measured spread")
    }
}

/// The strain where a curve first reaches `level` from below (as `first_crossing`), in
/// ln(gamma), with a standard error propagated from those of the two values that bracket the
/// crossing, interpolated as the crossing is ((1 - t) s0 + t s1: exact for fully correlated
/// errors, an upper bound otherwise), through the curve's slope there. A curve at or above
/// the level from its first strain has its crossing there or before: `censored`.
pub(crate) fn crossing_estimate(s: &Series, name: &str, level: f64) -> Option<(Estimate, bool)> {
    let c = col(name);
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
        assert_eq!(below(est(0.0, 0.18, 4), est(1.0, 0.24, 4)), Outcome::Holds);
        assert_eq!(
            below(est(1.0, 0.18, 4), est(0.0, 0.24, 4)),
            Outcome::Opposite
        );
        // Difference 0.3 against 2 x 0.3: per-network spreads 0.36 and 0.48, so resolving
        // needs 4 (0.36^2 + 0.48^2) / 0.3^2 = 16 networks per point.
        assert_eq!(
            below(est(0.0, 0.18, 4), est(0.3, 0.24, 4)),
            Outcome::Unresolved { needed: 16 }
        );
        // One side on a single network takes the other side's per-network spread (0.48):
        // the difference 1 is within 2 x sqrt(0.48^2 + 0.48^2 / 4) = 1.07.
        let single = Estimate {
            mean: 1.0,
            se: None,
            n: 1,
        };
        assert!(matches!(
            below(est(0.0, 0.24, 4), single),
            Outcome::Unresolved { .. }
        ));
        // One network: the point values decide.
        let one = |m| Estimate {
            mean: m,
            se: None,
            n: 1,
        };
        assert_eq!(below(one(0.0), one(1e-9)), Outcome::Holds);
        assert_eq!(below(one(0.1), one(0.0)), Outcome::Opposite);
    }

    #[test]
    fn a_tally_is_never_a_pass_with_an_unresolved_relation() {
        let mut t = Tally::default();
        assert_eq!(t.verdict(), Verdict::Fail, "nothing held");
        t.add(Outcome::Holds);
        assert_eq!(t.verdict(), Verdict::Pass);
        t.add(Outcome::Unresolved { needed: 9 });
        assert_eq!(t.verdict(), Verdict::NotResolved);
        t.add(Outcome::Opposite);
        assert_eq!(t.verdict(), Verdict::Fail);
        assert_eq!(t.needed, 9);
    }
}
