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

use crate::collapse::{Obs, SeriesMeta, SeriesRow};
use serde::{Deserialize, Serialize};

mod claims;
mod data;
mod ensemble;
mod output;
mod per_network;
pub mod sizes;
mod stats;
pub mod student;
mod table;
pub mod two_level;

#[cfg(test)]
use claims::*;
pub use data::mirror_parts;
use data::*;
use ensemble::*;
pub use output::{claims_csv, claims_md, mirror_csv, read_claims, table_md};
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
    /// The same pairs over the scale seeds, disjoint from the judged networks.
    ScalePlus,
    ScaleMinus,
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

/// The scene that draws each source: the stem of its files (`scene::figure_of`, from the
/// scene registry; the claims name no figure themselves).
pub type Names = fn(Source) -> &'static str;

/// The table's own files beside `claims.md`: the +/- gamma parts of sigma_N, and every
/// network's own steps.
pub const MIRROR_CSV: &str = "mirror.csv";
pub const NETWORKS_CSV: &str = "networks.csv";

/// A file a claim is judged from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum File {
    /// The drawing of the figure of a source and its data (`NAME.svg NAME.csv`).
    Drawn(Source),
    /// Its data alone (`NAME.csv`).
    Data(Source),
    /// [`MIRROR_CSV`].
    Mirror,
    /// [`NETWORKS_CSV`].
    Networks,
}

/// One series of the profile: where it comes from and its data.
#[derive(Clone, Copy)]
pub struct Series<'a> {
    pub source: Source,
    /// The collapse artifact's key: the same point drawn in two figures is one network.
    pub key: &'a str,
    pub meta: &'a SeriesMeta,
    pub rows: &'a [SeriesRow],
    /// Each network's observables (empty where the point's networks are not at hand: its
    /// comparisons are then those of independent points).
    pub networks: &'a [crate::collapse::networks::NetworkRows],
    /// Where the series is a two-level estimate at a finer resolution (`two_level::correct`):
    /// both levels, so that a per-network judge takes the two-level mean and error of its
    /// own per-network quantity. None: the series is its networks' own.
    pub levels: Option<&'a two_level::Levels>,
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
    /// `registered` (the formalization set before the data) or `revised on DATE: why`, a
    /// reading added beside the registered one, never replacing it.
    pub reading: String,
    pub claim: String,
    /// The sentence of the paper the claim tests, and where it stands.
    pub paper: String,
    pub measured: String,
    pub threshold: String,
    pub verdict: Verdict,
    /// `robust`: the same verdict with each threshold in turn scaled by 0.8 and by 1.2;
    /// else `marginal:` and the scalings that change it.
    pub robustness: String,
    /// Files (beside `claims.md`) the verdict was computed from, space separated.
    pub sources: String,
    /// The resolution of the networks it was judged on: midpoints per inter-crosslink
    /// segment (1: the paper's model).
    #[serde(default = "paper_midpoints")]
    pub midpoints: u32,
    /// Where the claims are judged at two resolutions: this row's, and whether the verdict
    /// is the same at the other (`at_two_resolutions`); empty otherwise.
    #[serde(default)]
    pub resolution: String,
}

fn paper_midpoints() -> u32 {
    1
}

/// When the revised readings were added (each row says why).
pub const REVISED_ON: &str = "2026-12-18";

/// When the per-network readings (`claims/per_network.rs`: one onset definition, small-sample
/// statistics) were written, before the out-of-sample networks they are judged on were
/// computed (`pipeline.toml`'s `out_of_sample` sections).
pub const PER_NETWORK_ON: &str = "2026-12-21";

/// When the small-sample reading of claim 3 (`claims/small_sample.rs`) was written, before
/// the out-of-sample networks it is judged on were computed (`pipeline.toml`'s
/// `out_of_sample_curves`).
pub const SMALL_SAMPLE_ON: &str = "2026-12-23";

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

/// Declares [`Thresholds`] from one list: each field beside the constant that registers it,
/// so that a threshold added to the list is judged, registered and perturbed alike.
macro_rules! thresholds {
    ($($field:ident: $constant:ident),+ $(,)?) => {
        /// The thresholds the claims are judged by: the registered values above, or one of
        /// them scaled (the robustness of each verdict, [`evaluate`]).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub(crate) struct Thresholds {
            $(pub(crate) $field: f64,)+
        }

        impl Thresholds {
            pub(crate) const REGISTERED: Thresholds = Thresholds {
                $($field: $constant,)+
            };

            /// Every threshold: the name of its constant and its value here, in the order
            /// of the list.
            fn each(&mut self) -> Vec<(&'static str, &mut f64)> {
                vec![$((stringify!($constant), &mut self.$field),)+]
            }
        }
    };
}

thresholds! {
    resolve_se: RESOLVE_SE,
    wide_range: WIDE_RANGE,
    order_of: ORDER_OF,
    exponent_tolerance: EXPONENT_TOLERANCE,
    linear_tolerance: LINEAR_TOLERANCE,
    saturated_exponent: SATURATED_EXPONENT,
    near_affine: NEAR_AFFINE,
    weak_exponent: WEAK_EXPONENT,
    onset_change: ONSET_CHANGE,
    coincide_decades: COINCIDE_DECADES,
    collapse_factor: COLLAPSE_FACTOR,
    nns_level: NNS_LEVEL,
    finite_size_sigmas: FINITE_SIZE_SIGMAS,
}

/// A verdict is `robust` when it is the same with each threshold in turn scaled by these.
pub const ROBUSTNESS_FACTORS: [f64; 2] = [0.8, 1.2];

impl Thresholds {
    /// The registered thresholds with one of them scaled by each robustness factor in turn:
    /// (its name, the factor, the thresholds).
    pub(crate) fn perturbed() -> Vec<(&'static str, f64, Thresholds)> {
        let count = { Thresholds::REGISTERED }.each().len();
        let mut out = Vec::new();
        for f in ROBUSTNESS_FACTORS {
            for i in 0..count {
                let mut t = Thresholds::REGISTERED;
                let name = {
                    let mut each = t.each();
                    let (name, x) = &mut each[i];
                    **x *= f;
                    *name
                };
                out.push((name, f, t));
            }
        }
        out
    }
}

/// Every claim judged with thresholds `t`: the readings of the claims table in its order,
/// each registered reading followed by its revised readings.
fn judge(all: &[Series], t: Thresholds, names: Names) -> Vec<Claim> {
    let d = Data::new(all, t, names);
    table::CLAIMS
        .iter()
        .flat_map(|c| c.readings.iter().map(|read| read(&d)))
        .collect()
}

/// Judge every claim on the profile's series, and mark each verdict `robust` or `marginal`
/// by judging it again with each threshold in turn scaled by [`ROBUSTNESS_FACTORS`].
/// `names` gives the figure that draws each source.
pub fn evaluate(all: &[Series], names: Names) -> Vec<Claim> {
    let mut claims = judge(all, Thresholds::REGISTERED, names);
    let midpoints = all.first().map_or(1, |s| s.meta.midpoints);
    let others: Vec<(&str, f64, Vec<Claim>)> = Thresholds::perturbed()
        .into_iter()
        .map(|(name, f, t)| (name, f, judge(all, t, names)))
        .collect();
    for (i, c) in claims.iter_mut().enumerate() {
        let flips: Vec<String> = others
            .iter()
            .filter(|o| o.2[i].verdict != c.verdict)
            .map(|o| format!("{} with {} x {}", o.2[i].verdict.label(), o.0, o.1))
            .collect();
        c.robustness = if c.verdict == Verdict::NotTested {
            "n/a".into()
        } else if flips.is_empty() {
            "robust".into()
        } else {
            format!("marginal: {}", flips.join(", "))
        };
        c.midpoints = midpoints;
    }
    claims
}

/// The claims judged on the paper's model (`model`) and again at a resolution where the
/// judged quantities have converged (`converged`, the same rows in the same order): each
/// model row followed by its converged one, both saying whether the verdict changes.
pub fn at_two_resolutions(model: Vec<Claim>, converged: Vec<Claim>) -> Vec<Claim> {
    let mut out = Vec::with_capacity(model.len() + converged.len());
    for (mut a, mut b) in model.into_iter().zip(converged) {
        let (ma, mb) = (a.midpoints, b.midpoints);
        if a.verdict == b.verdict {
            a.resolution = format!("m = {ma}, the paper's model; the same verdict at m = {mb}");
            b.resolution = format!("m = {mb}; the same verdict as at m = {ma}");
        } else {
            a.resolution = format!(
                "m = {ma}, the paper's model; VERDICT CHANGES: {} at m = {mb}",
                b.verdict.label()
            );
            b.resolution = format!(
                "m = {mb}; VERDICT CHANGES: {} at m = {ma}",
                a.verdict.label()
            );
        }
        // Its numbers are the finer networks' own: in networks.csv, by midpoints (the
        // figure files beside the table are the paper's model).
        b.sources = NETWORKS_CSV.into();
        out.push(a);
        out.push(b);
    }
    out
}

/// The claim that reads large strain alone (claim 7: -sigma_N/sigma_S at the largest
/// strain), where m = 1 is within 0.3 % to 2.1 % of the continuum (Fig. 9): the two-level
/// reading takes its m = 1 verdict as its converged one (docs/claims.md, registered
/// 2026-12-23).
pub const LARGE_STRAIN_CLAIM: u32 = 7;

/// The claims judged on the paper's model (`model`) and by the two-level estimate at a finer
/// resolution (`two_level`, the same rows in the same order, judged on the corrected points;
/// `networks` correction networks per point; `left_out` says which points have none, empty
/// if every point has one): as [`at_two_resolutions`], each converged row saying which
/// estimator it is, and claim 7's converged row its m = 1 row.
pub fn at_two_levels(
    model: Vec<Claim>,
    mut two_level: Vec<Claim>,
    networks: usize,
    left_out: &str,
) -> Vec<Claim> {
    let fine = two_level.first().map_or(1, |c| c.midpoints);
    for (m, c) in model.iter().zip(two_level.iter_mut()) {
        if m.id == LARGE_STRAIN_CLAIM {
            // Its m = 1 judgement, as the row of the finer resolution (which says so).
            *c = Claim {
                midpoints: fine,
                ..m.clone()
            };
        }
    }
    let mut out = at_two_resolutions(model, two_level);
    for pair in out.chunks_mut(2) {
        let [a, b] = pair else { continue };
        if a.id == LARGE_STRAIN_CLAIM {
            a.resolution = format!(
                "m = {0}, the paper's model, and its converged resolution: it reads large strain, where m = {0} is converged (Fig. 9)",
                a.midpoints
            );
            b.resolution = format!(
                "m = {fine}: its converged verdict is the one at m = {} (large strain; not corrected), its numbers those of m = {}",
                a.midpoints, a.midpoints
            );
            b.sources = a.sources.clone();
            continue;
        }
        let left_out = if left_out.is_empty() {
            String::new()
        } else {
            format!("; {left_out}")
        };
        b.resolution = format!(
            "{}; two-level estimate at m = {fine}: every network at m = {}, plus the mean correction (m = {fine} minus m = {}) on the last {networks} seeds of each point, its error over both, with their n - 1 degrees of freedom (a count of networks that would resolve a relation is one of correction networks beside this m = 1 ensemble){left_out}",
            b.resolution, a.midpoints, a.midpoints
        );
    }
    out
}

#[cfg(test)]
mod known_answers;
#[cfg(test)]
mod tests;
