//! The paper's claims judged on our own data (the `verify` stage, `mikado verify`).
//!
//! Input: the ensemble series of every figure of a profile (by figure and role) and the
//! +gamma / -gamma runs of the profile's `verify` section. Output: one [`Claim`] per claim of
//! the paper, each with the number measured, the threshold it is judged by and the verdict.
//! A claim whose data the profile does not compute is `not_tested`, never passed.
//!
//! Thresholds are fixed here, once, with the physics that sets them (see each `const`); they
//! do not depend on the data. Strains are compared on the sampled grid, with crossings
//! interpolated linearly in ln(gamma).

use crate::collapse::{col, SeriesMeta, SeriesRow};
use serde::{Deserialize, Serialize};

/// One series of the profile: where it is drawn (figure, role) and its data.
pub struct Series<'a> {
    pub figure: &'a str,
    pub role: &'a str,
    /// The collapse artifact's key: the same point drawn in two figures is one network.
    pub key: &'a str,
    pub meta: &'a SeriesMeta,
    pub rows: &'a [SeriesRow],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Fail,
    NotTested,
}

impl Verdict {
    fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Pass
        } else {
            Verdict::Fail
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::NotTested => "not tested",
        }
    }
}

/// One row of `claims.md` / `claims.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub id: u32,
    pub claim: String,
    pub measured: String,
    pub threshold: String,
    pub verdict: Verdict,
    /// Files (beside `claims.md`) the verdict was computed from, space separated.
    pub sources: String,
}

/// "A wide initial range" (claim 5): at least a decade of strain from the first one.
pub const WIDE_RANGE: f64 = 10.0;
/// A power-law range is resolved when it spans at least this many strains (two local
/// exponents); shorter ones are below the grid's resolution (claim 5).
pub const RESOLVED_POINTS: usize = 3;
/// "Of the order of" (claim 2): within one decade.
pub const ORDER_OF: f64 = 10.0;
/// A power law holds locally (claim 5) while the local exponent d ln|y| / d ln gamma is within
/// this fraction of its value (2 for sigma_N, 1 for sigma_S).
pub const EXPONENT_TOLERANCE: f64 = 0.1;
/// "Linear in kappa" (claim 4): the local exponent d ln G0 / d ln kappa within 1 +/- 0.1. By
/// the envelope theorem (dE/dkappa = E_bend/kappa at the minimum) that exponent is E_bend/E at
/// small strain, measured at each kappa without finite differences across kappa.
pub const LINEAR_TOLERANCE: f64 = 0.1;
/// "Saturates" (claim 4): the local exponent of G0 against kappa below this at the stiffest
/// kappa, and "near G_AFF": G0/G_AFF at least [`NEAR_AFFINE`].
pub const SATURATED_EXPONENT: f64 = 0.1;
pub const NEAR_AFFINE: f64 = 0.5;
/// "Depends only weakly on kappa" (claim 7): |d ln(-sigma_N/sigma_S) / d ln kappa| below this
/// at the largest strain, over the kappa range of the figure (four decades: a factor below
/// 2.5 in the ratio).
pub const WEAK_EXPONENT: f64 = 0.1;
/// Onsets (claim 8): B has fallen by 10 % / K has left its small-strain value G0 by 10 %;
/// "coincide": within half a decade of strain.
pub const ONSET_CHANGE: f64 = 0.1;
pub const COINCIDE_DECADES: f64 = 0.5;
/// "Collapse" (claim 9): rescaling at least halves the mean relative spread between curves.
pub const COLLAPSE_FACTOR: f64 = 0.5;
/// Onset of negative normal stress (claim 10): -sigma_N/sigma_S first reaches 0.1.
pub const NNS_LEVEL: f64 = 0.1;
/// Finite-size size of the odd part (claims 1, 11): |sigma_N odd| / |sigma_S| at most
/// 3 x its seed-to-seed spread. The spread is the root mean square over the `spread_seeds`
/// of the linear odd coefficient sigma_N(odd)/sigma_S (its ensemble mean is zero by
/// symmetry), largest over kappa, scaled to another network by sqrt(N_f ratio) (N_f the
/// number of filaments). Without spread seeds: 1/sqrt(N_f), the orientation estimate (a sum of
/// N_f random orientation factors of spread below 1), which measured spreads exceed ~3x.
pub const FINITE_SIZE_SIGMAS: f64 = 3.0;

/// (gamma, mean) of one observable where the whole ensemble converged.
fn points(s: &Series, name: &str) -> Vec<(f64, f64)> {
    let c = col(name);
    s.rows
        .iter()
        .filter_map(|r| r.mean[c].map(|v| (r.gamma, v)))
        .collect()
}

/// (x, y) of two observables at the strains where both are known.
fn xy(s: &Series, x: &str, y: &str) -> Vec<(f64, f64)> {
    let (cx, cy) = (col(x), col(y));
    s.rows
        .iter()
        .filter_map(|r| Some((r.mean[cx]?, r.mean[cy]?)))
        .collect()
}

/// The strain at which `y` first reaches `level`, from below when `upward`, else from above
/// (interpolated in ln gamma; the first strain if it starts there).
fn first_crossing(p: &[(f64, f64)], level: f64, upward: bool) -> Option<f64> {
    let reached = |y: f64| if upward { y >= level } else { y <= level };
    let i = p.iter().position(|&(_, y)| reached(y))?;
    if i == 0 {
        return Some(p[0].0);
    }
    let ((g0, y0), (g1, y1)) = (p[i - 1], p[i]);
    let t = if y1 == y0 {
        1.0
    } else {
        (level - y0) / (y1 - y0)
    };
    Some((g0.ln() + t * (g1.ln() - g0.ln())).exp())
}

/// The strain from which sigma_N stays negative to the end of the run (None if it ends >= 0).
pub fn negative_onset(s: &Series) -> Option<f64> {
    let p = points(s, "sigma_n");
    match p.iter().rposition(|&(_, y)| y >= 0.0) {
        None => p.first().map(|q| q.0),
        Some(i) => p.get(i + 1).map(|q| q.0),
    }
}

/// Local exponents d ln|y| / d ln x between consecutive points.
fn exponents(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    p.windows(2)
        .map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            (x1, (y1.abs().ln() - y0.abs().ln()) / (x1.ln() - x0.ln()))
        })
        .collect()
}

/// The largest strain up to which every local exponent from the start is within
/// `EXPONENT_TOLERANCE * expected` of `expected` (None if the first one is not).
fn power_law_range(p: &[(f64, f64)], expected: f64) -> Option<f64> {
    let mut end = None;
    for (x, e) in exponents(p) {
        if (e - expected).abs() > EXPONENT_TOLERANCE * expected {
            break;
        }
        end = Some(x);
    }
    end
}

fn interp(p: &[(f64, f64)], x: f64) -> Option<f64> {
    p.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (x0 <= x && x <= x1).then(|| {
            if x1 == x0 {
                y0
            } else {
                y0 + (y1 - y0) * (x.ln() - x0.ln()) / (x1.ln() - x0.ln())
            }
        })
    })
}

/// The mean relative spread between curves y_i(x): on 40 log-spaced x over the range every
/// curve covers, the standard deviation of y over the curves divided by the mean |y|,
/// averaged. None when the ranges do not overlap.
pub fn spread(curves: &[Vec<(f64, f64)>]) -> Option<f64> {
    let mut cs: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            let mut c: Vec<(f64, f64)> = c
                .iter()
                .copied()
                .filter(|(x, y)| *x > 0.0 && x.is_finite() && y.is_finite())
                .collect();
            c.sort_by(|a, b| a.0.total_cmp(&b.0));
            c
        })
        .collect();
    cs.retain(|c| c.len() >= 2);
    if cs.len() < 2 {
        return None;
    }
    let lo = cs.iter().map(|c| c[0].0).fold(f64::MIN, f64::max);
    let hi = cs.iter().map(|c| c[c.len() - 1].0).fold(f64::MAX, f64::min);
    if !(lo < hi) {
        return None;
    }
    // Grid strictly inside the common range, so that every curve is interpolated at every x.
    let (a, b) = (lo.ln() + 1e-9, hi.ln() - 1e-9);
    if !(a < b) {
        return None;
    }
    let n = 40;
    let mut total = 0.0;
    for k in 0..n {
        let x = (a + (b - a) * k as f64 / (n - 1) as f64).exp();
        let ys: Vec<f64> = cs.iter().filter_map(|c| interp(c, x)).collect();
        debug_assert_eq!(ys.len(), cs.len());
        let m = ys.iter().sum::<f64>() / ys.len() as f64;
        let ma = ys.iter().map(|y| y.abs()).sum::<f64>() / ys.len() as f64;
        let var = ys.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / (ys.len() - 1) as f64;
        total += if ma > 0.0 { var.sqrt() / ma } else { 0.0 };
    }
    Some(total / n as f64)
}

/// Number of filaments of a W x W box at the series' measured l_c: l_c = pi / (2 rho L) for
/// random straight filaments of length L at number density rho.
pub fn filaments(m: &SeriesMeta) -> f64 {
    std::f64::consts::PI * m.width * m.width / (2.0 * m.length * m.l_c)
}

/// The name of the claims table as a pseudo-figure, and the figure of its own runs (the
/// mirrored and spread pairs).
pub const CLAIMS: &str = "claims";
const CLAIMS_FIGURE: &str = CLAIMS;

/// Root mean square.
fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn g(x: f64) -> String {
    format!("{x:.3e}")
}

fn k(x: f64) -> String {
    format!("{x:e}")
}

struct Data<'a> {
    all: &'a [Series<'a>],
    /// The spread pairs' linear odd coefficients (see [`Data::spreads`]), computed once.
    spread: Vec<(f64, Vec<f64>, f64)>,
}

impl<'a> Data<'a> {
    fn new(all: &'a [Series<'a>]) -> Self {
        let mut d = Data {
            all,
            spread: Vec::new(),
        };
        d.spread = d.spreads();
        d
    }

    /// The series of one figure and role, sorted by kappa then density.
    fn of(&self, figure: &str, role: &str) -> Vec<&'a Series<'a>> {
        let mut v: Vec<&Series> = self
            .all
            .iter()
            .filter(|s| s.figure == figure && s.role == role)
            .collect();
        v.sort_by(|a, b| {
            (a.meta.kappa, a.meta.target_density)
                .partial_cmp(&(b.meta.kappa, b.meta.target_density))
                .expect("finite parameters")
        });
        v
    }

    /// Every full-schedule +gamma series, each network once.
    fn full(&self) -> Vec<&'a Series<'a>> {
        let mut seen = std::collections::BTreeSet::new();
        self.all
            .iter()
            .filter(|s| matches!(s.role, "main" | "buckling" | "inset" | "plus"))
            .filter(|s| seen.insert(s.key))
            .collect()
    }

    /// The linear odd coefficients sigma_N(odd)/sigma_S at the first strain of the spread
    /// pairs, by kappa: (kappa, coefficients over seeds, N_f of those networks).
    fn spreads(&self) -> Vec<(f64, Vec<f64>, f64)> {
        let plus = self.of(CLAIMS_FIGURE, "spread_plus");
        let minus = self.of(CLAIMS_FIGURE, "spread_minus");
        let mut out: Vec<(f64, Vec<f64>, f64)> = Vec::new();
        for p in &plus {
            let Some(m) = minus
                .iter()
                .find(|m| m.meta.kappa == p.meta.kappa && m.meta.seeds == p.meta.seeds)
            else {
                continue;
            };
            let Some(r) = mirror_parts(p, m).first().copied() else {
                continue;
            };
            let c = r[4] / r[5];
            match out.iter_mut().find(|o| o.0 == p.meta.kappa) {
                Some(o) => o.1.push(c),
                None => out.push((p.meta.kappa, vec![c], filaments(p.meta))),
            }
        }
        out
    }

    /// The finite-size scale b of |sigma_N(odd)| / |sigma_S| for a network like `m` (see
    /// [`FINITE_SIZE_SIGMAS`]).
    fn finite_size(&self, m: &SeriesMeta) -> f64 {
        let spreads: Vec<(f64, f64)> = self
            .spread
            .iter()
            .filter(|s| s.1.len() >= 3)
            .map(|(kap, c, nf)| (*kap, rms(c) * (nf / filaments(m)).sqrt()))
            .collect();
        // The spread at the network's kappa, else the largest measured.
        let measured = spreads
            .iter()
            .find(|s| s.0 == m.kappa)
            .map(|s| s.1)
            .or_else(|| spreads.iter().map(|s| s.1).reduce(f64::max));
        FINITE_SIZE_SIGMAS * measured.unwrap_or_else(|| 1.0 / filaments(m).sqrt())
    }

    /// How the finite-size scale was set, for the measured column.
    fn finite_size_source(&self) -> String {
        let s: Vec<&(f64, Vec<f64>, f64)> = self.spread.iter().filter(|s| s.1.len() >= 3).collect();
        if s.is_empty() {
            return "finite-size scale: the orientation estimate 3/sqrt(N_f) (no spread seeds)"
                .into();
        }
        format!(
            "finite-size scale: rms over {} seeds of the linear odd coefficient (N_f = {:.0}): {}",
            s[0].1.len(),
            s[0].2,
            s.iter()
                .map(|(kap, c, _)| format!("kappa {}: {:.4}", k(*kap), rms(c)))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    /// The +gamma and -gamma series of each mirrored kappa: (kappa, plus, minus).
    fn mirrors(&self) -> Vec<(f64, &'a Series<'a>, &'a Series<'a>)> {
        let plus = self.of(CLAIMS_FIGURE, "plus");
        let minus = self.of(CLAIMS_FIGURE, "minus");
        plus.into_iter()
            .filter_map(|p| {
                let m = minus.iter().find(|m| m.meta.kappa == p.meta.kappa)?;
                Some((p.meta.kappa, p, *m))
            })
            .collect()
    }
}

/// Even and odd parts of sigma_N and the odd part of sigma_S at each |gamma| both runs
/// converged: (|gamma|, sigma_N(+), sigma_N(-), even, odd, sigma_S odd).
pub fn mirror_parts(plus: &Series, minus: &Series) -> Vec<[f64; 6]> {
    let (cs, cn) = (col("sigma_s"), col("sigma_n"));
    plus.rows
        .iter()
        .zip(minus.rows)
        .filter(|(a, b)| (a.gamma + b.gamma).abs() <= 1e-12 * a.gamma.abs())
        .filter_map(|(a, b)| {
            let (np, nm) = (a.mean[cn]?, b.mean[cn]?);
            let (sp, sm) = (a.mean[cs]?, b.mean[cs]?);
            Some([
                a.gamma.abs(),
                np,
                nm,
                0.5 * (np + nm),
                0.5 * (np - nm),
                0.5 * (sp - sm),
            ])
        })
        .collect()
}

/// A claim being judged: what it says, its threshold and the files it is judged on.
struct Judge {
    id: u32,
    claim: &'static str,
    threshold: String,
    sources: &'static str,
}

impl Judge {
    fn claim(self, measured: String, verdict: Verdict) -> Claim {
        Claim {
            id: self.id,
            claim: self.claim.into(),
            measured,
            threshold: self.threshold,
            verdict,
            sources: self.sources.into(),
        }
    }
    fn verdict(self, measured: String, ok: bool) -> Claim {
        self.claim(measured, Verdict::of(ok))
    }
    /// A claim of several parts: passes when all hold; the measured text names those that
    /// do not.
    fn parts(self, mut measured: String, parts: &[(&str, bool)]) -> Claim {
        let unmet: Vec<&str> = parts.iter().filter(|p| !p.1).map(|p| p.0).collect();
        if !unmet.is_empty() {
            measured.push_str(&format!("; not met: {}", unmet.join(", ")));
        }
        self.verdict(measured, unmet.is_empty())
    }
    /// The profile does not compute what the claim needs: never a pass.
    fn no_data(self, why: &str) -> Claim {
        self.claim(format!("no data: {why}"), Verdict::NotTested)
    }
}

/// Judge every claim on the profile's series.
pub fn evaluate(all: &[Series]) -> Vec<Claim> {
    let d = Data::new(all);
    vec![
        claim1(&d),
        claim2(&d),
        claim3(&d),
        claim4(&d),
        claim5(&d),
        claim6(&d),
        claim7(&d),
        claim8(&d),
        claim9(&d),
        claim10(&d),
        claim11(&d),
    ]
}

fn claim1(d: &Data) -> Claim {
    let text = "sigma_N < 0 for every network at all but the smallest strains";
    let threshold = format!(
        "every positive sigma_N no larger than the finite-size odd term can make it, sigma_N <= b sigma_S (b = {FINITE_SIZE_SIGMAS} x the seed-to-seed spread of that term, as in claim 11); sigma_N < 0 at each network's last strain; the even part (sigma_N(+gamma) + sigma_N(-gamma))/2 of the mirrored networks negative at every strain"
    );
    let j = Judge {
        id: 1,
        claim: text,
        threshold,
        sources: "fig2.csv fig5.csv fig3.csv mirror.csv",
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
        for (sn, ss) in xy(s, "sigma_n", "sigma_s") {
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
    let mut measured = format!(
        "{} networks: sigma_N >= 0 at {positives} of {total} strains",
        full.len()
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
    j.parts(
        measured,
        &[
            ("positive sigma_N within the finite-size bound", within),
            ("negative at the last strain", never.is_empty()),
            ("even part negative", even_n > 0 && even_pos == 0),
        ],
    )
}

fn claim2(d: &Data) -> Claim {
    let text = "|sigma_N| is of the order of sigma_S; for the softest filaments -sigma_N/sigma_S exceeds 1 over a range of small strains (a peak)";
    let threshold = format!(
        "every peak of -sigma_N/sigma_S within [1/{ORDER_OF}, {ORDER_OF}]; the softest kappa above 1 at 2 or more consecutive strains, its maximum before the last strain"
    );
    let j = Judge {
        id: 2,
        claim: text,
        threshold,
        sources: "fig5.svg fig5.csv",
    };
    let curves = d.of("fig5", "main");
    if curves.is_empty() {
        return j.no_data("fig5 not declared");
    }
    let mut parts = Vec::new();
    let mut in_range = true;
    for s in &curves {
        let p = points(s, "neg_ratio");
        let Some(&(gp, peak)) = p.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            in_range = false;
            continue;
        };
        in_range &= (1.0 / ORDER_OF..=ORDER_OF).contains(&peak);
        parts.push(format!(
            "kappa {}: {:.3} at gamma {}",
            k(s.meta.kappa),
            peak,
            g(gp)
        ));
    }
    let soft = curves[0];
    let p = points(soft, "neg_ratio");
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

fn claim3(d: &Data) -> Claim {
    let text = "At fixed strain, sigma_S increases with kappa while |sigma_N| decreases with kappa";
    let threshold = "the order over kappa holds at every strain where all runs converged (|sigma_N|: where sigma_N < 0 in every run; positive values are the finite-size term of claims 1 and 11)".to_string();
    let j = Judge {
        id: 3,
        claim: text,
        threshold,
        sources: "fig2.svg fig2.csv",
    };
    let curves = d.of("fig2", "main");
    if curves.len() < 2 {
        return j.no_data("fig2 has fewer than two kappa");
    }
    let (cs, cn) = (col("sigma_s"), col("sigma_n"));
    let n = curves.iter().map(|s| s.rows.len()).min().unwrap_or(0);
    let (mut s_ok, mut s_n, mut n_ok, mut n_n) = (0, 0, 0, 0);
    let mut n_fail: Vec<f64> = Vec::new();
    let mut s_fail: Vec<f64> = Vec::new();
    for i in 0..n {
        let gamma = curves[0].rows[i].gamma;
        let ss: Option<Vec<f64>> = curves.iter().map(|s| s.rows[i].mean[cs]).collect();
        let sn: Option<Vec<f64>> = curves.iter().map(|s| s.rows[i].mean[cn]).collect();
        if let Some(ss) = ss {
            s_n += 1;
            if ss.windows(2).all(|w| w[0] < w[1]) {
                s_ok += 1;
            } else {
                s_fail.push(gamma);
            }
        }
        if let Some(sn) = sn.filter(|v| v.iter().all(|&x| x < 0.0)) {
            n_n += 1;
            if sn.windows(2).all(|w| w[0].abs() > w[1].abs()) {
                n_ok += 1;
            } else {
                n_fail.push(gamma);
            }
        }
    }
    let range = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) => format!(" (fails at gamma {} to {})", g(*a), g(*b)),
        _ => String::new(),
    };
    let measured = format!(
        "L/l_c = {}, kappa {} to {}: sigma_S ordered at {s_ok} of {s_n} strains{}; |sigma_N| ordered at {n_ok} of {n_n} strains{}",
        curves[0].meta.target_density,
        k(curves[0].meta.kappa),
        k(curves[curves.len() - 1].meta.kappa),
        range(&s_fail),
        range(&n_fail)
    );
    j.verdict(measured, s_n > 0 && n_n > 0 && s_ok == s_n && n_ok == n_n)
}

fn claim4(d: &Data) -> Claim {
    let text = "G0 <= the network's affine modulus (exact) and <= G_AFF (the formula); G0 ~ kappa for soft filaments, saturating near G_AFF for stiff ones; G0/G_AFF increases with density";
    let threshold = format!(
        "G0 <= G_affine (the measured affine modulus, an exact bound) x (1 + gamma_min); G0/G_AFF <= 1 + |G_stretch/G_AFF - 1| (G_stretch: the stretch part of G_affine, which the formula approximates); the exponent d ln G0/d ln kappa = E_bend/E (envelope theorem, at the first strain) rising toward 1 as kappa falls at every density and within 1 +/- {LINEAR_TOLERANCE} at the softest kappa of the lowest density, below {SATURATED_EXPONENT} at the stiffest kappa with G0/G_AFF >= {NEAR_AFFINE}; G0/G_AFF increasing with density at every kappa"
    );
    let j = Judge {
        id: 4,
        claim: text,
        threshold,
        sources: "fig3.svg fig3.csv",
    };
    let pts = d.of("fig3", "g0");
    if pts.is_empty() {
        return j.no_data("fig3 not declared");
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
        let f = points(s, "bend_fraction").first().map(|p| p.1)?;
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
        bound_ratio = bound_ratio.max(g / m.g_affine_measured);
        bound_ok &= g <= m.g_affine_measured * (1.0 + gmin);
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
        saturated &= top.is_some_and(|(r, f)| f < SATURATED_EXPONENT && r >= NEAR_AFFINE);
        per_density.push(format!(
            "L/l_c {dens}: {} to {} (G0/G_AFF {})",
            f[0].map_or("-".into(), |x| format!("{x:.3}")),
            f[f.len() - 1].map_or("-".into(), |x| format!("{x:.3}")),
            top.map_or("-".into(), |(r, _)| format!("{r:.3}"))
        ));
    }
    let linear =
        point(densities[0], kappas[0]).is_some_and(|(_, f)| (f - 1.0).abs() <= LINEAR_TOLERANCE);
    let mut inversions = 0;
    for &kap in &kappas {
        let r: Vec<Option<f64>> = densities
            .iter()
            .map(|&dens| point(dens, kap).map(|p| p.0))
            .collect();
        inversions += r
            .windows(2)
            .filter(|w| !matches!((w[0], w[1]), (Some(a), Some(b)) if a < b))
            .count();
    }
    let measured = format!(
        "{} points (kappa {} to {}){}: max G0/G_affine = {:.4}, max G0/G_AFF = {:.4}, max |G_stretch/G_AFF - 1| = {:.4}; exponent E_bend/E from softest to stiffest kappa: {}; {inversions} density inversions",
        pts.len(),
        k(kappas[0]),
        k(kappas[kappas.len() - 1]),
        if missing > 0 { format!(", {missing} without G0") } else { String::new() },
        bound_ratio,
        formula_ratio,
        formula_dev,
        per_density.join("; ")
    );
    j.parts(
        measured,
        &[
            ("G0 at every point", missing == 0),
            ("exact affine bound", bound_ok),
            ("G_AFF bound", formula_ok),
            ("exponent rising as kappa falls", rising),
            ("linear at the softest kappa", linear),
            ("saturated at the stiffest kappa", saturated),
            ("increasing with density", inversions == 0),
        ],
    )
}

fn claim5(d: &Data) -> Claim {
    let text = "For stiff filaments sigma_N ~ gamma^2 (so ~ sigma_S^2) over a wide initial range while sigma_S ~ gamma; the quadratic range shrinks as kappa decreases";
    let threshold = format!(
        "local exponent of the even part of sigma_N within 2 +/- {} and of sigma_S within 1 +/- {} from the first strain; for the stiffest kappa both over at least a decade of strain ({WIDE_RANGE}x); the end of the quadratic range non-increasing as kappa decreases (ranges of fewer than {RESOLVED_POINTS} strains count as unresolved, equal), and lower at the softest than at the stiffest",
        2.0 * EXPONENT_TOLERANCE,
        EXPONENT_TOLERANCE
    );
    let j = Judge {
        id: 5,
        claim: text,
        threshold,
        sources: "mirror.csv fig4.svg fig4.csv",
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
            power_law_range(&even, 2.0),
            power_law_range(&odd_s, 1.0),
        ));
    }
    // Stiffest last (mirrors sorted by kappa ascending).
    let (_, start, q_stiff, l_stiff) = ends[ends.len() - 1];
    let wide = |e: Option<f64>| e.is_some_and(|e| e >= WIDE_RANGE * start);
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
            "end of sigma_N ~ gamma^2 / sigma_S ~ gamma from gamma {}: {}",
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

/// (kappa, peak value, strain of the peak) of -sigma_N/sigma_S per curve.
fn peaks(curves: &[&Series]) -> Vec<(f64, f64, f64)> {
    curves
        .iter()
        .filter_map(|s| {
            let p = points(s, "neg_ratio");
            let &(gp, v) = p.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
            Some((s.meta.kappa, v, gp))
        })
        .collect()
}

fn claim6(d: &Data) -> Claim {
    let text = "The peak of -sigma_N/sigma_S grows and moves to smaller strain as kappa decreases";
    let threshold = "as kappa decreases: the peak value strictly increases; its strain never increases and ends lower than at the stiffest kappa".to_string();
    let j = Judge {
        id: 6,
        claim: text,
        threshold,
        sources: "fig5.svg fig5.csv",
    };
    let curves = d.of("fig5", "main");
    if curves.len() < 2 {
        return j.no_data("fig5 has fewer than two kappa");
    }
    let pk = peaks(&curves);
    // Sorted by kappa ascending: decreasing kappa is the reverse order.
    let grows = pk.windows(2).all(|w| w[0].1 > w[1].1);
    let moves = pk.windows(2).all(|w| w[0].2 <= w[1].2) && pk[0].2 < pk[pk.len() - 1].2;
    j.parts(
        format!(
            "L/l_c = {}: {}",
            curves[0].meta.target_density,
            pk.iter()
                .rev()
                .map(|(kap, v, gp)| format!("kappa {}: {v:.3} at gamma {}", k(*kap), g(*gp)))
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

/// Least-squares slope of ln|y| against ln x.
fn log_slope(p: &[(f64, f64)]) -> f64 {
    let n = p.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = p.iter().map(|(x, y)| (x.ln(), y.abs().ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn claim7(d: &Data) -> Claim {
    let text = "At large strain the curves of -sigma_N/sigma_S depend only weakly on kappa";
    let threshold = format!(
        "|d ln(-sigma_N/sigma_S) / d ln kappa| < {WEAK_EXPONENT} at the largest strain where every run converged (for contrast, the same slope at the softest curve's peak strain is reported)"
    );
    let j = Judge {
        id: 7,
        claim: text,
        threshold,
        sources: "fig5.svg fig5.csv",
    };
    let curves = d.of("fig5", "main");
    if curves.len() < 2 {
        return j.no_data("fig5 has fewer than two kappa");
    }
    let c = col("neg_ratio");
    let n = curves.iter().map(|s| s.rows.len()).min().unwrap_or(0);
    let at = |i: usize| -> Option<Vec<(f64, f64)>> {
        curves
            .iter()
            .map(|s| {
                s.rows[i].mean[c]
                    .filter(|v| *v > 0.0)
                    .map(|v| (s.meta.kappa, v))
            })
            .collect()
    };
    let last = (0..n).rev().find_map(|i| at(i).map(|v| (i, v)));
    let Some((i, vals)) = last else {
        return j.no_data("no strain where every run converged with sigma_N < 0");
    };
    let slope = log_slope(&vals);
    let pk = peaks(&curves);
    let contrast = pk.first().and_then(|&(_, _, gp)| {
        let j = curves[0].rows.iter().position(|r| r.gamma == gp)?;
        at(j).map(|v| (gp, log_slope(&v)))
    });
    j.verdict(
        format!(
            "at gamma = {}: -sigma_N/sigma_S from {:.3} to {:.3}, slope {slope:.4}{}",
            g(curves[0].rows[i].gamma),
            vals.iter().map(|v| v.1).fold(f64::MAX, f64::min),
            vals.iter().map(|v| v.1).fold(f64::MIN, f64::max),
            contrast.map_or(String::new(), |(gp, s)| format!(
                "; at the softest peak (gamma = {}) slope {s:.4}",
                g(gp)
            ))
        ),
        slope.abs() < WEAK_EXPONENT,
    )
}

fn claim8(d: &Data) -> Claim {
    let text = "B starts at 1 and falls where K/G_AFF starts to rise: the onset of nonlinearity coincides with buckling";
    let threshold = format!(
        "B = 1 at the first strain (its normalization); the strain where B has fallen by {:.0} % within {COINCIDE_DECADES} decade of the strain where K has left G0 by {:.0} %, for every kappa",
        100.0 * ONSET_CHANGE,
        100.0 * ONSET_CHANGE
    );
    let j = Judge {
        id: 8,
        claim: text,
        threshold,
        sources: "fig3.svg fig3.csv",
    };
    let curves = d.of("fig3", "main");
    if curves.is_empty() {
        return j.no_data("fig3 not declared");
    }
    let mut ok = true;
    let mut parts = Vec::new();
    for s in &curves {
        let b = points(s, "b");
        let kk = points(s, "k");
        let b_first = b.first().map(|p| p.1);
        ok &= b_first.is_some_and(|v| (v - 1.0).abs() < 1e-9);
        let gb = first_crossing(&b, 1.0 - ONSET_CHANGE, false);
        let gk = s.meta.g0_mean.and_then(|g0| {
            let dev: Vec<(f64, f64)> = kk.iter().map(|&(x, y)| (x, (y / g0 - 1.0).abs())).collect();
            first_crossing(&dev, ONSET_CHANGE, true)
        });
        let sep = match (gb, gk) {
            (Some(a), Some(b)) => Some((a / b).log10()),
            _ => None,
        };
        ok &= sep.is_some_and(|x| x.abs() <= COINCIDE_DECADES);
        parts.push(format!(
            "kappa {}: B at {}, K at {}{}",
            k(s.meta.kappa),
            gb.map_or("never".into(), g),
            gk.map_or("never".into(), g),
            sep.map_or(String::new(), |x| format!(" ({x:+.2} decades)"))
        ));
    }
    j.verdict(
        format!(
            "L/l_c = {}: {}",
            curves[0].meta.target_density,
            parts.join("; ")
        ),
        ok,
    )
}

fn claim9(d: &Data) -> Claim {
    let text = "-sigma_N/sigma_S and B collapse against sigma_S/kappa across kappa; B collapses against sigma_S l_c^3 across densities";
    let threshold = format!(
        "mean relative spread between the curves after rescaling <= {COLLAPSE_FACTOR} x the spread against sigma_S, for each of the three collapses"
    );
    let j = Judge {
        id: 9,
        claim: text,
        threshold,
        sources: "fig3.svg fig3.csv",
    };
    let kap = d.of("fig3", "main");
    let dens = d.of("fig3", "buckling");
    if kap.len() < 2 || dens.len() < 2 {
        return j.no_data("fig3 not declared");
    }
    let curves = |set: &[&Series], x: &str, y: &str| -> Vec<Vec<(f64, f64)>> {
        set.iter().map(|s| xy(s, x, y)).collect()
    };
    let cases = [
        (
            "-sigma_N/sigma_S vs sigma_S/kappa",
            &kap,
            "sigma_s_over_kappa",
            "neg_ratio",
        ),
        ("B vs sigma_S/kappa", &kap, "sigma_s_over_kappa", "b"),
        ("B vs sigma_S l_c^3", &dens, "sigma_s_lc3", "b"),
    ];
    let mut ok = true;
    let mut parts = Vec::new();
    for (name, set, x, y) in cases {
        let before = spread(&curves(set, "sigma_s", y));
        let after = spread(&curves(set, x, y));
        let pass = match (before, after) {
            (Some(b), Some(a)) => a <= COLLAPSE_FACTOR * b,
            // No common range of sigma_S at all: any overlap after rescaling with a small
            // spread is a collapse; judge the spread after alone against the factor.
            (None, Some(a)) => a <= COLLAPSE_FACTOR,
            _ => false,
        };
        ok &= pass;
        parts.push(format!(
            "{name}: spread {} before, {} after",
            before.map_or("no overlap".into(), |b| format!("{b:.3}")),
            after.map_or("no overlap".into(), |a| format!("{a:.3}"))
        ));
    }
    j.verdict(parts.join("; "), ok)
}

fn claim10(d: &Data) -> Claim {
    let text = "The strain at which negative normal stress sets in increases with density";
    let threshold = format!(
        "the strain where -sigma_N/sigma_S first reaches {NNS_LEVEL} increases from each density to the next, at one kappa"
    );
    let j = Judge {
        id: 10,
        claim: text,
        threshold,
        sources: "fig5.svg fig5.csv fig3.csv",
    };
    let mut set: Vec<&Series> = d.of("fig5", "inset");
    set.extend(d.of("fig3", "buckling"));
    let kappa = set.first().map(|s| s.meta.kappa);
    let mut seen = std::collections::BTreeSet::new();
    set.retain(|s| Some(s.meta.kappa) == kappa && seen.insert(s.key));
    set.sort_by(|a, b| a.meta.target_density.total_cmp(&b.meta.target_density));
    if set.len() < 2 {
        return j.no_data("fewer than two densities at one kappa (fig5 inset, fig3 d)");
    }
    let onsets: Vec<(f64, Option<f64>)> = set
        .iter()
        .map(|s| {
            (
                s.meta.target_density,
                first_crossing(&points(s, "neg_ratio"), NNS_LEVEL, true),
            )
        })
        .collect();
    let ok = onsets
        .windows(2)
        .all(|w| matches!((w[0].1, w[1].1), (Some(a), Some(b)) if a < b));
    j.verdict(
        format!(
            "kappa = {}: {}",
            k(kappa.unwrap_or(f64::NAN)),
            onsets
                .iter()
                .map(|(dd, o)| format!("L/l_c {dd}: {}", o.map_or("never".into(), g)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        ok,
    )
}

fn claim11(d: &Data) -> Claim {
    let text = "sigma_N is an even function of gamma up to finite-size effects";
    let threshold = format!(
        "the odd part (sigma_N(+gamma) - sigma_N(-gamma))/2 at the first strain of the run at most b |sigma_S|, b = {FINITE_SIZE_SIGMAS} x the root mean square over seeds of the odd coefficient in linear response (spread seeds: small-strain +/- gamma pairs at the network's kappa, else the largest over kappa; scaled by sqrt of the ratio of filament numbers N_f = pi W^2 / (2 L l_c); without spread seeds b = 3/sqrt(N_f)); and smaller than the even part wherever the even part is above that finite-size scale (-sigma_N(even)/sigma_S >= b)"
    );
    let j = Judge {
        id: 11,
        claim: text,
        threshold,
        sources: "mirror.csv",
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
    j.verdict(parts.join("; "), ok)
}

/// `mirror.csv`: the +/- gamma parts of every mirrored kappa.
pub fn mirror_csv(all: &[Series]) -> String {
    let d = Data::new(all);
    let mut out = String::from(
        "kappa,gamma,sigma_n_plus,sigma_n_minus,sigma_n_even,sigma_n_odd,sigma_s_odd\n",
    );
    for (kap, p, m) in d.mirrors() {
        for r in mirror_parts(p, m) {
            out.push_str(&format!(
                "{kap:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ));
        }
    }
    out
}

/// `claims.md`: the table, then what the verdicts mean.
pub fn claims_md(claims: &[Claim]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut out = String::from(
        "# The paper's claims, judged on this profile's data\n\nEach row: the claim (Conti & MacKintosh 2009), what we measured on this profile's networks, the threshold it is judged by (set in `src/verify/mod.rs` from physics, not tuned to the verdicts; the finite-size scale of claims 1 and 11 is itself measured, on the seed-spread runs), and the verdict. `not tested`: the profile does not compute the data the claim needs.\n\n| # | claim | measured | threshold | verdict | data |\n|---|---|---|---|---|---|\n"
    );
    for c in claims {
        let links = c
            .sources
            .split_whitespace()
            .map(|f| format!("[{f}]({f})"))
            .collect::<Vec<_>>()
            .join(" ");
        out.push_str(&format!(
            "| {} | {} | {} | {} | **{}** | {} |\n",
            c.id,
            cell(&c.claim),
            cell(&c.measured),
            cell(&c.threshold),
            c.verdict.label(),
            links
        ));
    }
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    out.push_str(&format!(
        "\n{} pass, {} fail, {} not tested.\n",
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::NotTested)
    ));
    out
}

pub fn claims_csv(claims: &[Claim]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for c in claims {
        w.serialize(c).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}

/// Read `claims.csv` back (for the exit status of `mikado verify`), naming the bad line.
pub fn read_claims(path: &std::path::Path) -> Result<Vec<Claim>, String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    r.deserialize()
        .enumerate()
        .map(|(i, c)| c.map_err(|e| format!("{}: line {}: {e}", path.display(), i + 2)))
        .collect()
}

#[cfg(test)]
mod tests;
