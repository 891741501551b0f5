//! What a network is generated from (`GenerateParams`), the bounds every parameter is held to
//! before anything is allocated, and the refusals (`GenerateError`).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Parameters of `generate`. All lengths in the same unit as L.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateParams {
    /// W: box width and plate separation.
    pub width: f64,
    /// L: filament length.
    pub length: f64,
    /// Target L/l_c.
    pub density: f64,
    pub seed: u64,
    /// Midpoints between consecutive anchors (the paper uses 1).
    pub midpoints: u32,
    /// Anchors closer than this along a filament are merged (absolute length).
    pub merge_tolerance: f64,
}

impl GenerateParams {
    /// The default merge tolerance, 5e-5 L (at W = 7, L = 2, L/l_c = 60: about 240 merges of
    /// some 50,000 crossings).
    pub fn default_merge_tolerance(length: f64) -> f64 {
        5e-5 * length
    }
}

/// Reasons a parameter set is refused before any work.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GenerateError {
    #[error("invalid parameter `{key}`: {expected}, got {got}")]
    Invalid {
        key: &'static str,
        expected: &'static str,
        got: String,
    },
    #[error(
        "refusing to build a network of about {estimated_gib:.1} GiB (about {nodes:.2e} nodes); \
         the limit is {limit_gib:.0} GiB: lower the density or the width"
    )]
    TooLarge {
        estimated_gib: f64,
        nodes: f64,
        limit_gib: f64,
    },
    #[error(
        "no filament path joins the plates at L/l_c = {density} ({deposited} filaments deposited, \
         none kept): the network would be empty; raise the density or narrow the box"
    )]
    Empty { density: f64, deposited: u64 },
}

/// The expected number of filaments and nodes of a network, before it is built.
/// Filaments: L/l_c ~ (2/pi) N L^2 / W^2 for uniform isotropic rods, so
/// N ~ (pi/2) (L/l_c) W^2/L^2; crossings ~ N (L/l_c) / 2, each a crosslink with its midpoints.
pub fn estimated_size(p: &GenerateParams) -> (f64, f64) {
    let n_fil = 0.5 * PI * p.density * (p.width / p.length).powi(2);
    let crossings = 0.5 * n_fil * p.density;
    let nodes = crossings * (1.0 + 2.0 * f64::from(p.midpoints)) + n_fil;
    (n_fil, nodes)
}

/// The most midpoints per segment a network is built with: beyond it the segments are
/// shorter than anything the observables resolve (they converge by m = 4, Fig. 9), and a
/// small box already has tens of millions of nodes.
pub const MAX_MIDPOINTS: u32 = 64;

/// Memory the generator may plan for.
pub const MEMORY_LIMIT_BYTES: f64 = 12.0 * 1024.0 * 1024.0 * 1024.0;

/// The lengths W and L may take: a product of four stays a normal double.
pub const LENGTH_RANGE: (f64, f64) = (1e-50, 1e50);

/// A value as an error shows it: as written for ordinary magnitudes, in exponent notation
/// far from 1 (1e-300, not three hundred digits).
fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-6..1e15).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// Check parameters and estimate the memory the network needs.
pub fn check_params(p: &GenerateParams) -> Result<(), GenerateError> {
    let bad = |key, expected, got: f64| GenerateError::Invalid {
        key,
        expected,
        got: shown(got),
    };
    if !(p.width.is_finite() && p.width > 0.0) {
        return Err(bad("width", "a finite number > 0", p.width));
    }
    if !(p.length.is_finite() && p.length > 0.0) {
        return Err(bad("length", "a finite number > 0", p.length));
    }
    // The geometry multiplies lengths (cross products, squared distances, the energies'
    // products of them): outside this range they under- or overflow, a crossing is never
    // found and deposition never reaches its density.
    let range = |x: f64| (LENGTH_RANGE.0..=LENGTH_RANGE.1).contains(&x);
    const IN_RANGE: &str = "a length between 1e-50 and 1e50 (the geometry's products of \
                            lengths under- or overflow outside it; the unit is free)";
    if !range(p.width) {
        return Err(bad("width", IN_RANGE, p.width));
    }
    if !range(p.length) {
        return Err(bad("length", IN_RANGE, p.length));
    }
    if p.length >= p.width {
        return Err(GenerateError::Invalid {
            key: "length",
            expected: "a filament length L below the width W (widen the box or shorten L)",
            got: format!("L = {} with W = {}", shown(p.length), shown(p.width)),
        });
    }
    if !(p.density.is_finite() && p.density > 0.0) {
        return Err(bad("density", "a finite L/l_c > 0", p.density));
    }
    if !(p.merge_tolerance.is_finite() && p.merge_tolerance >= 0.0) {
        return Err(bad(
            "merge_tolerance",
            "a finite length >= 0",
            p.merge_tolerance,
        ));
    }
    if p.merge_tolerance >= 0.01 * p.length {
        return Err(bad(
            "merge_tolerance",
            "a length well below L (< 0.01 L)",
            p.merge_tolerance,
        ));
    }
    if p.midpoints > MAX_MIDPOINTS {
        return Err(GenerateError::Invalid {
            key: "midpoints",
            expected: "at most 64 midpoints per segment (the observables converge by m = 4, \
                       Fig. 9; finer networks take hours to build and cannot be sheared)",
            got: p.midpoints.to_string(),
        });
    }
    let (n_fil, nodes) = estimated_size(p);
    // ~ 300 bytes a node over the generator's tables, the network and its CSV text.
    let bytes = 300.0 * nodes + 200.0 * n_fil;
    if bytes > MEMORY_LIMIT_BYTES {
        let gib = 1024.0f64.powi(3);
        return Err(GenerateError::TooLarge {
            estimated_gib: bytes / gib,
            nodes,
            limit_gib: MEMORY_LIMIT_BYTES / gib,
        });
    }
    Ok(())
}
