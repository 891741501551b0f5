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

mod claims;
mod data;
mod ensemble;
mod output;
mod stats;

use claims::*;
pub use data::mirror_parts;
use data::*;
use ensemble::*;
pub use output::{claims_csv, claims_md, mirror_csv, read_claims};
pub(crate) use stats::*;
pub use stats::{filaments, negative_onset, spread};

/// Where a series comes from: the part of a figure that draws it, or the claims' own
/// +/- gamma runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// Fig. 2: sigma_S and sigma_N against gamma, by kappa.
    Stresses,
    /// Fig. 3 (a)-(c): K, -sigma_N/sigma_S and B against sigma_S, by kappa.
    Response,
    /// Fig. 3 (a), inset: the small-strain G0, by density and kappa.
    G0,
    /// Fig. 3 (d): B at one kappa, by density.
    Buckling,
    /// Fig. 4: sigma_N against sigma_S, by kappa.
    NormalVsShear,
    /// Fig. 5: -sigma_N/sigma_S against gamma, by kappa.
    Ratio,
    /// Fig. 5, inset: the same at one kappa, by density.
    RatioDensity,
    /// Fig. 7: G0/G_AFF against lambda/L (small-strain runs).
    Hlm,
    /// The `verify` section's networks sheared by +gamma and by -gamma.
    Plus,
    Minus,
    /// The small-strain +/- gamma pairs of the spread seeds.
    SpreadPlus,
    SpreadMinus,
}

impl Source {
    /// A full-schedule +gamma run.
    pub fn full_plus(self) -> bool {
        use Source::*;
        matches!(
            self,
            Stresses | Response | Buckling | NormalVsShear | Ratio | RatioDensity | Plus
        )
    }
}

/// One series of the profile: where it comes from and its data.
pub struct Series<'a> {
    pub source: Source,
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
    /// Neither the relation nor its opposite holds beyond RESOLVE_SE standard errors of the
    /// ensemble: never counted as a pass.
    NotResolved,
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
            Verdict::NotResolved => "not resolved",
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

/// Orderings and signs on an ensemble (claims 3, 4, 10): a relation holds, or its opposite
/// does, beyond this many standard errors of the difference of the means (about 95% for
/// Gaussian errors); in between it is not resolved. Set on 2026-12-15, before any ensemble
/// was computed; every other threshold here was set before that, on single networks.
pub const RESOLVE_SE: f64 = 2.0;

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
/// For the ensemble mean of n networks the scale is divided by sqrt(n).
pub const FINITE_SIZE_SIGMAS: f64 = 3.0;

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
        claim12(&d),
    ]
}

#[cfg(test)]
mod tests;
