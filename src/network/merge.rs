//! Merging of near-coincident anchors (step 5 of the recipe in [`super::generate`]).
//!
//! Two anchors closer than the merge tolerance along a filament become one node: a segment
//! of length d has stretching stiffness mu/d, and a few segments of 1e-9 would make the
//! Hessian too ill-conditioned to factor. The filaments through a merged node leave their
//! straight lines by up to about the tolerance, and the reference state keeps those kinks as
//! rest angles. A kink of angle theta next to a segment of rest length l' bends under the
//! affine shear at a cost ~ kappa theta^2 / l': harmless where the next anchor is ~l_c away
//! (theta ~ 1e-3), not where it is a few tolerances away. Two things keep such kinks out:
//! - where a merge leaves two filaments running side by side from the merged node to the same
//!   next node, a double bond (the third crossing of a near-triple point, a few tolerances
//!   away), that node joins the merged one, repeatedly, for bonds shorter than
//!   [`DOUBLE_BOND_REACH`] tolerances;
//! - a merged node of crossings is placed where its kinks cost least (see `place`), so that
//!   a filament with a close neighbour keeps its line and one with far neighbours bends.
//!
//! Placing merged nodes at the mean of their crossings instead (the first version) left kinks
//! of 0.6 rad next to segments of 3e-5 that raised the measured affine modulus of a W = 3
//! network by 2,500 kappa; on the paper's networks (W = 7, L = 2, L/l_c = 7 to 40, 8 seeds)
//! it now stays within 0.4% of its stretch part up to kappa = 0.1 (docs/network.md, "Merged
//! crosslinks").

use super::rod::Rod;
use super::Role;
use crate::geom::{wrap, Mat2, Vec2};

/// Double bonds shorter than this many merge tolerances (along both filaments) are merged.
/// Near-triple points leave them at a few tolerances; longer ones are two nearly parallel
/// filaments that meet again farther on, a sound geometry.
pub const DOUBLE_BOND_REACH: f64 = 20.0;

/// Union-find with path halving; the root of a set is its smallest member.
pub(super) struct Dsu(Vec<u32>);

impl Dsu {
    pub(super) fn new(n: usize) -> Self {
        Dsu((0..n as u32).collect())
    }
    pub(super) fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = p;
            x = p;
        }
        x
    }
    pub(super) fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.0[hi as usize] = lo;
        true
    }
}

/// One anchor point along a rod: arc length and the point id (crossing ids first, then one
/// id per plate end).
#[derive(Clone, Copy)]
pub(super) struct Anchor {
    pub(super) s: f64,
    pub(super) point: u32,
}

/// The merged anchors: clusters, their sizes and positions.
pub(super) struct Merged {
    pub(super) dsu: Dsu,
    /// Members per cluster root (0 for points that are not roots).
    pub(super) cluster_size: Vec<u32>,
    /// Position and role of each cluster root of two or more points.
    pos: Vec<Option<(Vec2, Role)>>,
    /// Per cluster root: the largest distance of a member point from the root's point.
    extent: Vec<f64>,
    points: Vec<(Vec2, Role)>,
    /// Anchor pairs merged (each merge removes one node).
    pub(super) merges: u64,
}

impl Merged {
    /// Position and role of a cluster root.
    pub(super) fn point_of(&self, root: usize) -> (Vec2, Role) {
        self.pos[root].unwrap_or(self.points[root])
    }
    /// Arc length along `rod` of the projection of a cluster root's position; `s` (that of
    /// one of its anchors on the rod) for a point that was not merged.
    pub(super) fn arc_length_on(&self, rod: &Rod, root: u32, s: f64, w: f64) -> f64 {
        if self.cluster_size[root as usize] < 2 {
            return s;
        }
        let on = rod.point(s);
        let p = self.point_of(root as usize).0;
        let mut d = Vec2::new(p.x - on.x, p.y - on.y);
        d.x -= (d.x / w).round() * w;
        s + rod.dir.dot(&d)
    }
}

/// Merge the anchors of every rod (`anchors[f]` sorted by arc length) that are closer than
/// `tolerance` along it, then the double bonds this leaves (module docs).
pub(super) fn merge(
    points: Vec<(Vec2, Role)>,
    anchors: &[Vec<Anchor>],
    rods: &[Rod],
    tolerance: f64,
    w: f64,
) -> Merged {
    let mut dsu = Dsu::new(points.len());
    let mut merges = 0u64;
    for a in anchors {
        for pair in a.windows(2) {
            if pair[1].s - pair[0].s < tolerance && dsu.union(pair[0].point, pair[1].point) {
                merges += 1;
            }
        }
    }
    let mut m = Merged {
        dsu,
        cluster_size: Vec::new(),
        pos: Vec::new(),
        extent: Vec::new(),
        points,
        merges,
    };
    let reach = DOUBLE_BOND_REACH * tolerance;
    loop {
        place(&mut m, rods, anchors, w);
        let more = merge_double_bonds(&mut m, anchors, reach, w);
        if more == 0 {
            return m;
        }
        m.merges += more;
    }
}

/// Cluster sizes and the position of every cluster of two or more points. A cluster with
/// plate points sits at their mean. A cluster of crossings sits where the kinks it leaves cost
/// least under the affine shear: a filament whose line passes at distance delta from the node,
/// with its next anchors at arc distances a and b, is kinked by about delta/a and delta/b
/// next to segments of a/2 and b/2, at a bending cost ~ delta^2 (1/a^3 + 1/b^3); the position
/// minimizing the sum over the node's filaments is a 2x2 least-squares problem. Where its
/// lines are too close to parallel to fix a point (it would land farther from the mean of the
/// crossings than the cluster's largest distance from its root's point), the mean.
fn place(m: &mut Merged, rods: &[Rod], anchors: &[Vec<Anchor>], w: f64) {
    let n = m.points.len();
    m.cluster_size = vec![0; n];
    for k in 0..n as u32 {
        m.cluster_size[m.dsu.find(k) as usize] += 1;
    }
    m.pos = vec![None; n];
    m.extent = vec![0.0; n];
    if m.merges == 0 {
        return;
    }
    // The minimum image of `x` next to the root's point.
    let near = |r: usize, x: f64, m: &Merged| {
        let dx = x - m.points[r].0.x;
        m.points[r].0.x + dx - (dx / w).round() * w
    };
    // Per root: sum of x, sum of y, count and role; and the farthest member from the root.
    let mut acc: Vec<(f64, f64, f64, Role)> = vec![(0.0, 0.0, 0.0, Role::Free); n];
    for k in 0..n {
        let r = m.dsu.find(k as u32) as usize;
        if m.cluster_size[r] < 2 {
            continue;
        }
        let (pt, role) = m.points[k];
        let is_plate = role != Role::Free;
        let e = &mut acc[r];
        if is_plate && e.3 == Role::Free {
            *e = (0.0, 0.0, 0.0, role); // plate points override crossing points
        }
        let x = near(r, pt.x, m);
        m.extent[r] = m.extent[r].max((x - m.points[r].0.x).hypot(pt.y - m.points[r].0.y));
        if is_plate || e.3 == Role::Free {
            e.0 += x;
            e.1 += pt.y;
            e.2 += 1.0;
        }
    }
    // Normal equations A x = b of the weighted distances to the filament lines.
    let mut lsq = vec![(Mat2::zeros(), Vec2::zeros()); n];
    for (rod, a) in rods.iter().zip(anchors) {
        // Runs of one root along the rod: (root, first arc length, last arc length).
        let mut runs: Vec<(u32, f64, f64)> = Vec::new();
        for x in a {
            let root = m.dsu.find(x.point);
            match runs.last_mut() {
                Some(last) if last.0 == root => last.2 = x.s,
                _ => runs.push((root, x.s, x.s)),
            }
        }
        for (k, &(root, s0, s1)) in runs.iter().enumerate() {
            let r = root as usize;
            if m.cluster_size[r] < 2 || acc[r].3 != Role::Free {
                continue;
            }
            let mut weight = 0.0;
            if k > 0 {
                weight += (s0 - runs[k - 1].2).powi(-3);
            }
            if let Some(next) = runs.get(k + 1) {
                weight += (next.1 - s1).powi(-3);
            }
            let on = rod.point(0.5 * (s0 + s1));
            let p = Vec2::new(near(r, on.x, m), on.y);
            let nrm = Vec2::new(-rod.dir.y, rod.dir.x);
            let c = nrm.dot(&p);
            let (a, b) = &mut lsq[r];
            a[(0, 0)] += weight * nrm.x * nrm.x;
            a[(0, 1)] += weight * nrm.x * nrm.y;
            a[(1, 1)] += weight * nrm.y * nrm.y;
            b.x += weight * nrm.x * c;
            b.y += weight * nrm.y * c;
        }
    }
    for r in 0..n {
        if m.cluster_size[r] < 2 || m.dsu.find(r as u32) as usize != r {
            continue;
        }
        let e = acc[r];
        let mean = Vec2::new(e.0 / e.2, e.1 / e.2);
        // Cramer's rule on the symmetric A (its upper triangle).
        let (a, b) = lsq[r];
        let (a11, a12, a22) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
        let det = a11 * a22 - a12 * a12;
        let best = Vec2::new((a22 * b.x - a12 * b.y) / det, (a11 * b.y - a12 * b.x) / det);
        let dist = (best.x - mean.x).hypot(best.y - mean.y);
        let pos = if e.3 == Role::Free && dist.is_finite() && dist <= m.extent[r] {
            best
        } else {
            mean
        };
        m.pos[r] = Some((Vec2::new(wrap(pos.x, w), pos.y), e.3));
    }
}

/// Merge the two ends of every short pair of consecutive clusters that two filaments share:
/// after a merge at a near-triple point, the two filaments through the third crossing both
/// run from the merged node to it.
fn merge_double_bonds(m: &mut Merged, anchors: &[Vec<Anchor>], reach: f64, w: f64) -> u64 {
    // (lower root, higher root, filament) of every bond shorter than `reach` along its filament
    let mut bonds: Vec<(u32, u32, usize)> = Vec::new();
    for (f, a) in anchors.iter().enumerate() {
        let mut prev: Option<(u32, f64)> = None;
        for x in a {
            let root = m.dsu.find(x.point);
            if let Some((p, s)) = prev.filter(|p| p.0 != root) {
                if x.s - s < reach {
                    bonds.push((p.min(root), p.max(root), f));
                }
            }
            prev = Some((root, x.s));
        }
    }
    bonds.sort_unstable();
    let mut merges = 0;
    // A cluster merges once per pass, so that its extent is known when it merges again.
    let mut grown = vec![false; m.points.len()];
    for pair in bonds.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if (a.0, a.1) == (b.0, b.1) && a.2 != b.2 && !grown[a.0 as usize] && !grown[a.1 as usize] {
            let (ra, rb) = (a.0, a.1);
            let (pa, pb) = (m.point_of(ra as usize).0, m.point_of(rb as usize).0);
            let mut dx = pb.x - pa.x;
            dx -= (dx / w).round() * w;
            let size = dx.hypot(pb.y - pa.y) + m.extent[ra as usize] + m.extent[rb as usize];
            if size < reach && m.dsu.union(ra, rb) {
                grown[ra as usize] = true;
                grown[rb as usize] = true;
                merges += 1;
            }
        }
    }
    merges
}
