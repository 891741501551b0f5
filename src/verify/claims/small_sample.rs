//! Readings of 2026-12-23 ([`SMALL_SAMPLE_ON`]), written before the networks they are judged
//! on out of sample were computed (`pipeline.toml`'s `out_of_sample_curves`).
//!
//! - Claim 3: the revised reading of 2026-12-18 (each order over the regime, ending at the
//!   largest strain, where it holds) with each pair of kappa judged by Student's paired
//!   critical value for the actual number of networks, not by the normal law's
//!   [`RESOLVE_SE`]: at 8 networks, 2.43 standard errors rather than 2.

use super::super::*;
use super::revised::order_regimes;

/// Claim 3, each order's regime with Student's paired critical value.
pub(crate) fn claim3_small_sample(d: &Data) -> Claim {
    let r = Revised {
        judge: Judge {
            id: 3,
            claim: "At fixed strain, sigma_S increases with kappa while |sigma_N| decreases with kappa: each order over the regime where Fig. 2's curves show it, judged for the number of networks",
            threshold: format!("each order, separately: beyond Student's paired critical value (n - 1 degrees of freedom, at the coverage of {RESOLVE_SE} normal standard errors) of the per-network differences between every pair of neighbouring kappa, at every strain of a range of at least {WIDE_RANGE}x in strain that ends at the largest strain (|sigma_N|: where the mean sigma_N < 0 at every kappa); the strains where it is reversed are reported"),
            sources: d.files(&[File::Drawn(Source::Stresses), File::Networks]),
        },
        why: "the revised reading of 2026-12-18 judges each pair of kappa with the normal law's 2 standard errors of a mean over 8 networks, whose standard error is itself estimated from 8; Student's critical value for the actual number of networks is the test a referee accepts",
        on: SMALL_SAMPLE_ON,
    };
    order_regimes(d, r, Law::Student)
}

#[cfg(test)]
#[path = "small_sample_tests.rs"]
mod known_answers;
