//! One ensemble at two system sizes (W/L), compared: where an observable moves with the size
//! beyond its errors, and the claims judged at each size side by side (Fig. 10).
//!
//! The two sizes are independent networks, so each strain is a Welch test: the difference
//! of the means over its standard error, against Student's critical value for Welch's
//! degrees of freedom at the coverage of [`RESOLVE_SE`] normal standard errors (95.45 %).
//! Of the strains tested, about 4.5 % move by chance alone; the summary says how many that is.

use super::ensemble::{estimate_of, per_network, welch, Welch};
use super::*;

/// The observables compared, all dimensionless: the stresses over G_AFF, their ratio, B and
/// K over G_AFF.
pub const SIZE_OBSERVABLES: [Obs; 5] = [
    Obs::SigmaSOverGaff,
    Obs::SigmaNOverGaff,
    Obs::NegRatio,
    Obs::B,
    Obs::KOverGaff,
];

/// One observable at one strain, at both sizes.
#[derive(Clone, Debug, PartialEq)]
pub struct Move {
    pub observable: Obs,
    pub gamma: f64,
    /// (mean, standard error, networks) at the first size and at the second.
    pub first: (f64, f64, usize),
    pub second: (f64, f64, usize),
    /// (second - first) / its standard error.
    pub t: f64,
    pub dof: f64,
    pub critical: f64,
    /// |t| beyond the critical value.
    pub moves: bool,
}

/// Every observable of [`SIZE_OBSERVABLES`] at every strain both series have, with two or
/// more networks at each size and a spread that is not zero.
pub fn moves(first: &Series, second: &Series) -> Vec<Move> {
    let mut out = Vec::new();
    for observable in SIZE_OBSERVABLES {
        let c = observable.index();
        for (i, r) in first.rows.iter().enumerate() {
            let Some(j) = second.rows.iter().position(|s| s.gamma == r.gamma) else {
                continue;
            };
            let (Some(a), Some(b)) = (
                estimate_of(&per_network(first, i, c)),
                estimate_of(&per_network(second, j, c)),
            ) else {
                continue;
            };
            let Some(Welch {
                t,
                dof,
                critical: Some(critical),
            }) = welch(&a, &b, RESOLVE_SE)
            else {
                continue;
            };
            let at = |e: &Estimate| (e.mean, e.se.unwrap_or(0.0), e.n);
            out.push(Move {
                observable,
                gamma: r.gamma,
                first: at(&a),
                second: at(&b),
                t,
                dof,
                critical,
                moves: t.abs() > critical,
            });
        }
    }
    out
}

/// The share of strains that move by chance alone: 1 - the coverage of [`RESOLVE_SE`]
/// normal standard errors.
pub fn chance() -> f64 {
    2.0 * (1.0 - student::normal_cdf(RESOLVE_SE))
}

/// `fig10_moves.csv`: one row per [`Move`], `label` (the stiffness) first.
pub fn moves_csv(rows: &[(String, Move)]) -> String {
    let mut s = String::from("stiffness,observable,gamma,mean_first,se_first,n_first,mean_second,se_second,n_second,t,dof,critical,moves\n");
    for (label, m) in rows {
        s.push_str(&format!(
            "{label},{},{:e},{:e},{:e},{},{:e},{:e},{},{:.4},{:.3},{:.4},{}\n",
            m.observable.name(),
            m.gamma,
            m.first.0,
            m.first.1,
            m.first.2,
            m.second.0,
            m.second.1,
            m.second.2,
            m.t,
            m.dof,
            m.critical,
            m.moves
        ));
    }
    s
}

/// A Markdown table: per stiffness and observable, the strains tested, those that move
/// beyond their errors, the range of those strains and the largest relative move there.
pub fn moves_md(rows: &[(String, Move)], first: &str, second: &str) -> String {
    let mut s = format!("| stiffness | observable | strains tested | move beyond the critical value | at gamma | largest (second - first)/first where it moves ({second} against {first}) |\n|---|---|---|---|---|---|\n");
    let mut keys: Vec<(&str, Obs)> = Vec::new();
    for (l, m) in rows {
        if !keys.contains(&(l.as_str(), m.observable)) {
            keys.push((l.as_str(), m.observable));
        }
    }
    let (mut tested, mut moved) = (0, 0);
    for (l, o) in keys {
        let these: Vec<&Move> = rows
            .iter()
            .filter(|r| r.0 == l && r.1.observable == o)
            .map(|r| &r.1)
            .collect();
        let hits: Vec<&&Move> = these.iter().filter(|m| m.moves).collect();
        tested += these.len();
        moved += hits.len();
        let (range, largest) = match (hits.first(), hits.last()) {
            (Some(a), Some(b)) => {
                let rel = hits
                    .iter()
                    .map(|m| (m.second.0 - m.first.0) / m.first.0.abs())
                    .max_by(|x, y| x.abs().total_cmp(&y.abs()))
                    .unwrap_or(0.0);
                (
                    format!("{:.3e} to {:.3e}", a.gamma, b.gamma),
                    format!("{:+.1} %", 100.0 * rel),
                )
            }
            _ => ("-".into(), "-".into()),
        };
        s.push_str(&format!(
            "| {l} | {} | {} | {} | {range} | {largest} |\n",
            o.name(),
            these.len(),
            hits.len()
        ));
    }
    s.push_str(&format!(
        "\nIn all, {moved} of {tested} (stiffness, observable, strain) values move beyond their critical value; by chance alone about {:.0} would ({:.2} % of them).\n",
        chance() * tested as f64,
        100.0 * chance()
    ));
    s
}

/// The claims judged at two sizes (`first`, `second`: the same readings in the same order),
/// each row at the first size followed by the same at the second, both saying whether the
/// verdict is the same; a reading neither size can test is left out.
pub fn at_two_sizes(first: Vec<Claim>, second: Vec<Claim>, la: &str, lb: &str) -> Vec<Claim> {
    let mut out = Vec::new();
    for (mut a, mut b) in first.into_iter().zip(second) {
        if a.verdict == Verdict::NotTested && b.verdict == Verdict::NotTested {
            continue;
        }
        let same = a.verdict == b.verdict;
        let note = |other: &Claim, at: &str| {
            if same {
                format!("; the same verdict at {at}")
            } else {
                format!("; VERDICT CHANGES: {} at {at}", other.verdict.label())
            }
        };
        let (na, nb) = (note(&b, lb), note(&a, la));
        a.measured = format!("{la}: {}{na}", a.measured);
        b.measured = format!("{lb}: {}{nb}", b.measured);
        out.push(a);
        out.push(b);
    }
    out
}
