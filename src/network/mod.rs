//! The network: nodes (crosslinks, midpoints, plate attachments), segments and bends.
//!
//! A `Network` is the reference (unstrained, stress-free) state of paper's model. It is built
//! by [`generate`] and read and written by [`io`]. Lengths in the user's unit (the paper's
//! L = 1); angles in radians.
//!
//! Invariants (checked by `Network::validate`, relied on by `energy`):
//! - node ids are `0..nodes.len()`; every segment and bend names existing nodes;
//! - a segment vector is `(x_b + shift * W, y_b) - (x_a, y_a)`, `shift` in {-1, 0, 1};
//! - a bend `(a, b, c)` joins consecutive segments `a -> b` and `b -> c` of one filament;
//! - with `rest_length` and `rest_angle` taken from the reference geometry, the reference
//!   state has zero energy and zero force.

pub mod generate;
pub mod io;
mod merge;
mod rod;

use crate::geom::{signed_angle, Planar, Vec2};
use serde::{Deserialize, Serialize};

/// What a node is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A crosslink or midpoint whose position is an unknown of the minimization.
    Free,
    /// Rigidly attached to the bottom plate (y = 0): never moves.
    Bottom,
    /// Rigidly attached to the top plate (y = W): moves with the plate.
    Top,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Free => "free",
            Role::Bottom => "bottom",
            Role::Top => "top",
        }
    }
    pub fn parse(s: &str) -> Option<Role> {
        match s {
            "free" => Some(Role::Free),
            "bottom" => Some(Role::Bottom),
            "top" => Some(Role::Top),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub pos: Vec2,
    pub role: Role,
}

/// Consecutive nodes `a -> b` along one filament (paper Eq. 1 acts on it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub filament: u32,
    pub a: u32,
    pub b: u32,
    /// Periodic image of `b` relative to `a`, in units of W.
    pub shift: i8,
    /// l0, the reference length.
    pub rest_length: f64,
}

/// Consecutive segments `a -> b -> c` along one filament (paper Eq. 2 acts on it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bend {
    pub filament: u32,
    pub a: u32,
    pub b: u32,
    pub c: u32,
    pub shift_ab: i8,
    pub shift_bc: i8,
    /// l', the mean rest length of the two segments.
    pub rest_length: f64,
    /// theta0, the reference angle (nonzero only at a merged crosslink, see `generate`).
    pub rest_angle: f64,
}

/// A network in its reference state.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    /// W: box width (x period) and plate separation.
    pub width: f64,
    pub nodes: Vec<Node>,
    pub segments: Vec<Segment>,
    pub bends: Vec<Bend>,
}

/// A violated invariant of a network (`Network::validate`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InvalidNetwork {
    #[error("width must be finite and > 0, got {0}")]
    Width(f64),
    #[error("node {0} has a non-finite position")]
    NodePosition(usize),
    #[error("segment {0} names a node that does not exist")]
    SegmentNode(usize),
    #[error("segment {0} has rest length {1}")]
    SegmentLength(usize, f64),
    #[error("bend {0} names a node that does not exist")]
    BendNode(usize),
    #[error("bend {0} has invalid rest length or angle")]
    BendRest(usize),
}

impl Network {
    /// Reference vector of a segment `a -> b` with image `shift`.
    pub fn ref_vector(&self, a: u32, b: u32, shift: i8) -> Vec2 {
        let pa = self.nodes[a as usize].pos;
        let pb = self.nodes[b as usize].pos;
        Vec2::new(pb.x + f64::from(shift) * self.width - pa.x, pb.y - pa.y)
    }

    /// Number of nodes of each role: (free, bottom, top).
    pub fn role_counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for n in &self.nodes {
            match n.role {
                Role::Free => c.0 += 1,
                Role::Bottom => c.1 += 1,
                Role::Top => c.2 += 1,
            }
        }
        c
    }

    /// The shortest segment rest length (infinite for an empty network).
    pub fn shortest_segment(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.rest_length)
            .fold(f64::INFINITY, f64::min)
    }

    /// Check the structural invariants listed in the module docs; the first violation.
    pub fn validate(&self) -> Result<(), InvalidNetwork> {
        let n = self.nodes.len() as u32;
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(InvalidNetwork::Width(self.width));
        }
        for (i, node) in self.nodes.iter().enumerate() {
            if !(node.pos.x.is_finite() && node.pos.y.is_finite()) {
                return Err(InvalidNetwork::NodePosition(i));
            }
        }
        for (i, s) in self.segments.iter().enumerate() {
            if s.a >= n || s.b >= n {
                return Err(InvalidNetwork::SegmentNode(i));
            }
            if !(s.rest_length.is_finite() && s.rest_length > 0.0) {
                return Err(InvalidNetwork::SegmentLength(i, s.rest_length));
            }
        }
        for (i, b) in self.bends.iter().enumerate() {
            if b.a >= n || b.b >= n || b.c >= n {
                return Err(InvalidNetwork::BendNode(i));
            }
            if !(b.rest_length.is_finite() && b.rest_length > 0.0 && b.rest_angle.is_finite()) {
                return Err(InvalidNetwork::BendRest(i));
            }
        }
        Ok(())
    }

    /// Strain (l - l0)/l0 of every segment for node positions `pos` (x not wrapped).
    pub fn segment_strains_at(&self, pos: &[Vec2]) -> Vec<f64> {
        self.segments
            .iter()
            .map(|s| {
                let (a, b) = (pos[s.a as usize], pos[s.b as usize]);
                let d = Vec2::new(b.x + f64::from(s.shift) * self.width - a.x, b.y - a.y);
                d.length() / s.rest_length - 1.0
            })
            .collect()
    }

    /// Reference angle of the bend `a -> b -> c` computed from the node positions.
    pub fn ref_angle(&self, b: &Bend) -> f64 {
        signed_angle(
            self.ref_vector(b.a, b.b, b.shift_ab),
            self.ref_vector(b.b, b.c, b.shift_bc),
        )
    }
}
