//! Refinement (recipe step 7): the surviving filaments' nodes numbered in order of first
//! appearance, `m` midpoints between consecutive anchors, and their segments and bends.

use super::super::merge::{Anchor, Merged};
use super::super::rod::Rod;
use super::super::{Bend, Node, Role, Segment};
use crate::geom::{wrap, Planar, Vec2};

/// The refined filaments.
pub(super) struct Refined {
    pub(super) nodes: Vec<Node>,
    pub(super) segments: Vec<Segment>,
    pub(super) bends: Vec<Bend>,
    /// The bends touching a merged node, whose rest angle is the reference angle.
    pub(super) kinked_bends: Vec<usize>,
    /// How many surviving filaments pass through each cluster root.
    pub(super) shares: Vec<u32>,
}

/// Number the nodes of the surviving filaments (`alive`) from their chains of cluster
/// roots, `m` equally spaced midpoints (in arc length, on the rod's line) between
/// consecutive anchors, each filament from its start; its segments (rest length: the
/// reference distance, across the periodic image) and the bends between consecutive ones
/// (rest angle 0, set later for the kinked ones).
pub(super) fn refine(
    chains: &[Vec<Anchor>],
    alive: &[bool],
    rods: &[Rod],
    merged: &Merged,
    n_points: usize,
    m: usize,
    w: f64,
) -> Refined {
    let mut node_of = vec![u32::MAX; n_points];
    let mut nodes: Vec<Node> = Vec::new();
    let mut segments: Vec<Segment> = Vec::new();
    let mut bends: Vec<Bend> = Vec::new();
    let mut merged_node = Vec::new();
    let mut shares = vec![0u32; n_points];
    let mut kinked_bends = Vec::new();
    for (f, chain) in chains.iter().enumerate() {
        if !alive[f] {
            continue;
        }
        let rod = &rods[f];
        // (node id, unwrapped x along this rod) for the filament's nodes in order.
        let mut path: Vec<(u32, f64)> = Vec::with_capacity(chain.len() * (m + 1));
        for (k, a) in chain.iter().enumerate() {
            let root = a.point as usize;
            shares[root] += 1;
            if node_of[root] == u32::MAX {
                let (pos, role) = merged.point_of(root);
                node_of[root] = nodes.len() as u32;
                nodes.push(Node { pos, role });
                merged_node.push(merged.cluster_size[root] >= 2);
            }
            path.push((node_of[root], rod.point(a.s).x));
            if k + 1 < chain.len() {
                let (s0, s1) = (a.s, chain[k + 1].s);
                for q in 1..=m {
                    let s = s0 + (s1 - s0) * q as f64 / (m + 1) as f64;
                    let pt = rod.point(s);
                    path.push((nodes.len() as u32, pt.x));
                    nodes.push(Node {
                        pos: Vec2::new(wrap(pt.x, w), pt.y),
                        role: Role::Free,
                    });
                    merged_node.push(false);
                }
            }
        }
        // Image of each path node relative to the rod's frame.
        let image = |(id, xu): (u32, f64)| ((xu - nodes[id as usize].pos.x) / w).round() as i64;
        let seg_start = segments.len();
        for pair in path.windows(2) {
            let shift = (image(pair[1]) - image(pair[0])) as i8;
            let (a, b) = (pair[0].0, pair[1].0);
            let pa = nodes[a as usize].pos;
            let pb = nodes[b as usize].pos;
            let v = Vec2::new(pb.x + f64::from(shift) * w - pa.x, pb.y - pa.y);
            segments.push(Segment {
                filament: f as u32,
                a,
                b,
                shift,
                rest_length: v.length(),
            });
        }
        for k in seg_start + 1..segments.len() {
            let (s1, s2) = (segments[k - 1], segments[k]);
            let kinked = merged_node[s1.a as usize]
                || merged_node[s1.b as usize]
                || merged_node[s2.b as usize];
            if kinked {
                kinked_bends.push(bends.len());
            }
            bends.push(Bend {
                filament: f as u32,
                a: s1.a,
                b: s1.b,
                c: s2.b,
                shift_ab: s1.shift,
                shift_bc: s2.shift,
                rest_length: 0.5 * (s1.rest_length + s2.rest_length),
                rest_angle: 0.0,
            });
        }
    }
    Refined {
        nodes,
        segments,
        bends,
        kinked_bends,
        shares,
    }
}
