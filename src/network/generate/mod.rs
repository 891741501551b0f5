//! Seeded construction of a 2D Mikado network (paper: "We construct model networks as
//! follows").
//!
//! # Exact recipe (for independent reimplementation)
//! 1. RNG: `rand_chacha::ChaCha20Rng::from_seed(key)` with `key[0..8] = seed.to_le_bytes()`,
//!    the other 24 bytes zero, on the stream `set_stream(density.to_bits())` (the IEEE-754
//!    bits of the target L/l_c): each (seed, density) pair draws its own filaments, so the
//!    networks of one seed at different densities are independent samples. A uniform number
//!    is `u = (next_u64() >> 11) * 2^-53`, in [0, 1).
//! 2. Filament k (k = 0, 1, ...) draws, in this order, `cx = W u`, `cy = W u`, `theta = pi u`.
//!    Its points are `c + s (cos theta, sin theta)`, `s` in [-L/2, L/2]. x is periodic.
//! 3. The part with `0 <= y <= W` is kept; an end cut at y = 0 (y = W) is a bottom (top) plate
//!    node. Every crossing with an earlier filament (any periodic image) is a crosslink.
//! 4. After each filament, `L/l_c = 2 L n_crossings / total_length_inside`. Deposition stops
//!    after the first filament with `L/l_c >= target`.
//! 5. Merging (`super::merge`): along each filament, consecutive anchors (crosslinks, plate
//!    nodes) closer than `merge_tolerance` (an absolute length) become one node, transitively.
//!    Then passes, until a pass merges nothing: (a) place every cluster: one with plate
//!    points at the mean of its plate points; one of crossings only at the point minimizing
//!    sum_f w_f dist(point, line_f)^2 over the filaments f through it, w_f = a^-3 + b^-3 with
//!    a, b the arc distances from the cluster's first and last anchor on f to the previous
//!    and next cluster on f (a missing neighbour adds nothing), unless that point is farther
//!    from the mean of the cluster's crossings than the cluster's largest distance from its
//!    root's point, or is not finite: then the mean; (b) list the bonds (consecutive distinct
//!    clusters on a filament) shorter than `merge::DOUBLE_BOND_REACH` tolerances in arc
//!    length, as (lower root, higher root, filament), sorted; each pair of equal bonds of two
//!    filaments merges its two clusters when the distance between their placed positions
//!    plus both clusters' extents is below the same reach and neither cluster has merged in
//!    this pass. A cluster's root is its smallest point id. Along a filament, a merged node
//!    sits at the arc length of its position's projection on the filament's line. Bends
//!    touching a merged node get the reference angle as `rest_angle`; all others get 0.
//! 6. Pruning, repeated until nothing changes: a node is an anchor of a filament when it is a
//!    plate node or is shared with another surviving filament; a filament keeps only its
//!    anchors, and one with fewer than two is removed. Then only the connected components
//!    holding both a bottom and a top node are kept.
//! 7. Refinement: `midpoints` equally spaced nodes (in arc length, on the filament's line)
//!    between consecutive anchors. Node ids are given in order of first appearance, filaments
//!    in deposition order, each from its start (lowest y) to its end.
//!
//! Crossings are found with a uniform cell list of cells at least L wide (expected O(N)).

use super::merge::{merge, Anchor, Merged};
use super::rod::Rod;
use super::{Network, Role};
use crate::geom::{wrap, Planar, Vec2};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod params;
mod prune;
mod refine;

pub use params::{
    check_params, estimated_size, GenerateError, GenerateParams, LENGTH_RANGE, MAX_MIDPOINTS,
    MEMORY_LIMIT_BYTES,
};

/// What generation measured and removed, written to `network.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateReport {
    pub filaments_deposited: u64,
    pub filaments_kept: u64,
    /// Filaments removed for having fewer than two anchors (the dangling-end cascade).
    pub filaments_removed_dangling: u64,
    /// Filaments removed because their piece did not touch both plates.
    pub filaments_removed_disconnected: u64,
    /// Crossings found during deposition.
    pub crossings: u64,
    /// L/l_c measured when deposition stopped.
    pub measured_density: f64,
    /// l_c = total length inside the box / (2 crossings), at deposition stop.
    pub l_c: f64,
    /// Anchor pairs merged (each merge removes one node).
    pub merges: u64,
    /// Crosslink nodes of the final network (nodes shared by two or more filaments).
    pub crosslinks: u64,
    pub shortest_segment: f64,
}

/// A crossing of rods `i < j` at arc lengths `si`, `sj`; `p` is the point, x wrapped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub i: u32,
    pub j: u32,
    pub si: f64,
    pub sj: f64,
    pub p: Vec2,
}

/// Intersection of rod `a` with rod `b` moved by `shift * W` in x: (s_a, s_b, point in a's
/// frame). Parallel rods never cross (a measure-zero event).
fn intersect(a: &Rod, b: &Rod, shift: f64, w: f64) -> Option<(f64, f64, Vec2)> {
    let r = a.len * a.dir;
    let s = b.len * b.dir;
    let denom = r.cross2(s);
    if denom == 0.0 {
        return None;
    }
    let q = Vec2::new(b.start.x + shift * w, b.start.y) - a.start;
    let t = q.cross2(s) / denom;
    let u = q.cross2(r) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        Some((t * a.len, u * b.len, a.point(t * a.len)))
    } else {
        None
    }
}

/// Uniform cell list over the box; cells at least L wide, x periodic.
struct Grid {
    nx: i64,
    ny: i64,
    w: f64,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(w: f64, l: f64) -> Self {
        let nx = ((w / l).floor() as i64).max(1);
        Grid {
            nx,
            ny: nx,
            w,
            cells: vec![Vec::new(); (nx * nx) as usize],
        }
    }
    fn ix(&self, x: f64) -> i64 {
        ((x * self.nx as f64 / self.w).floor() as i64).rem_euclid(self.nx)
    }
    fn iy(&self, y: f64) -> i64 {
        ((y * self.ny as f64 / self.w).floor() as i64).clamp(0, self.ny - 1)
    }
    fn cell_of(&self, p: Vec2) -> usize {
        (self.iy(p.y) * self.nx + self.ix(p.x)) as usize
    }
    /// Cells overlapped by the rod's bounding box (slightly enlarged), without repeats.
    fn cells_of(&self, r: &Rod, out: &mut Vec<usize>) {
        out.clear();
        let e = r.start + r.len * r.dir;
        let pad = 1e-9 * self.w;
        let (x0, x1) = (r.start.x.min(e.x) - pad, r.start.x.max(e.x) + pad);
        let (y0, y1) = (r.start.y.min(e.y) - pad, r.start.y.max(e.y) + pad);
        let fx = |x: f64| (x * self.nx as f64 / self.w).floor() as i64;
        let (cx0, cx1) = (fx(x0), fx(x1).min(fx(x0) + self.nx - 1));
        let (cy0, cy1) = (self.iy(y0), self.iy(y1));
        for cy in cy0..=cy1 {
            for cx in cx0..=cx1 {
                out.push((cy * self.nx + cx.rem_euclid(self.nx)) as usize);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// Uniform number in [0, 1) from 53 random bits (see the module docs).
fn uniform(rng: &mut ChaCha20Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The generator of one (seed, target density) pair (step 1 of the recipe).
fn rng_for(seed: u64, density: f64) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    rng.set_stream(density.to_bits());
    rng
}

/// Draw filament number k's rod (the caller draws them in order from one RNG).
fn draw_rod(rng: &mut ChaCha20Rng, w: f64, l: f64) -> Rod {
    let cx = w * uniform(rng);
    let cy = w * uniform(rng);
    let theta = PI * uniform(rng);
    let dir = Vec2::new(theta.cos(), theta.sin());
    let (mut s0, mut s1) = (-0.5 * l, 0.5 * l);
    let (mut start_plate, mut end_plate) = (None, None);
    if dir.y > 0.0 {
        let s_bottom = (0.0 - cy) / dir.y;
        let s_top = (w - cy) / dir.y;
        if s_bottom > s0 {
            s0 = s_bottom;
            start_plate = Some(Role::Bottom);
        }
        if s_top < s1 {
            s1 = s_top;
            end_plate = Some(Role::Top);
        }
    }
    let mut start = Vec2::new(cx, cy) + s0 * dir;
    if start_plate == Some(Role::Bottom) {
        start.y = 0.0;
    }
    Rod {
        start,
        dir,
        len: s1 - s0,
        start_plate,
        end_plate,
    }
}

/// Deposit rods until the target density is reached; returns the rods, the crossings and the
/// measured L/l_c.
fn deposit(p: &GenerateParams) -> (Vec<Rod>, Vec<Crossing>, f64) {
    let mut rng = rng_for(p.seed, p.density);
    let mut grid = Grid::new(p.width, p.length);
    let mut rods: Vec<Rod> = Vec::new();
    let mut crossings = Vec::new();
    let mut total_len = 0.0;
    let mut cells = Vec::new();
    loop {
        let rod = draw_rod(&mut rng, p.width, p.length);
        let j = rods.len() as u32;
        grid.cells_of(&rod, &mut cells);
        for &c in &cells {
            for &i in &grid.cells[c] {
                find_crossings(&rods[i as usize], i, &rod, j, &grid, c, &mut crossings);
            }
        }
        for &c in &cells {
            grid.cells[c].push(j);
        }
        rods.push(rod);
        total_len += rod.len;
        let density = 2.0 * p.length * crossings.len() as f64 / total_len;
        if density >= p.density {
            return (rods, crossings, density);
        }
    }
}

/// Crossings of rods `i < j` (all images) whose point lies in `cell` (so that each crossing
/// is found once, from the cell that owns it).
fn find_crossings(
    a: &Rod,
    i: u32,
    b: &Rod,
    j: u32,
    grid: &Grid,
    cell: usize,
    out: &mut Vec<Crossing>,
) {
    for shift in [-1.0, 0.0, 1.0] {
        if let Some((si, sj, pt)) = intersect(a, b, shift, grid.w) {
            if grid.cell_of(pt) == cell {
                out.push(Crossing {
                    i,
                    j,
                    si,
                    sj,
                    p: Vec2::new(wrap(pt.x, grid.w), pt.y),
                });
            }
        }
    }
}

/// All crossings by testing every pair of rods: the reference the cell list is checked
/// against.
#[cfg(test)]
fn crossings_all_pairs(rods: &[Rod], w: f64) -> Vec<(u32, u32, f64, f64)> {
    let mut out = Vec::new();
    for j in 0..rods.len() {
        for i in 0..j {
            for shift in [-1.0, 0.0, 1.0] {
                if let Some((si, sj, _)) = intersect(&rods[i], &rods[j], shift, w) {
                    out.push((i as u32, j as u32, si, sj));
                }
            }
        }
    }
    out
}

/// Build the network from a seed. Deterministic: the same parameters give the same network.
pub fn generate(p: &GenerateParams) -> Result<(Network, GenerateReport), GenerateError> {
    check_params(p)?;
    let w = p.width;
    let (rods, crossings, measured_density) = deposit(p);
    let (points, anchors) = anchor_points(&rods, &crossings, w);
    let n_points = points.len();
    // Merge near-coincident anchors.
    let mut merged = merge(points, &anchors, &rods, p.merge_tolerance, w);
    let merges = merged.merges;
    let mut chains = chains_of(&anchors, &rods, &mut merged, w);
    let role = |root: u32| merged.point_of(root as usize).1;
    let (mut alive, removed_dangling) = prune::dangling(&mut chains, n_points, role);
    let removed_disconnected = prune::not_spanning(&chains, &mut alive, n_points, role);
    let refined = refine::refine(
        &chains,
        &alive,
        &rods,
        &merged,
        n_points,
        p.midpoints as usize,
        w,
    );
    let crosslinks = refined.shares.iter().filter(|&&s| s >= 2).count() as u64;
    let mut net = Network {
        width: w,
        nodes: refined.nodes,
        segments: refined.segments,
        bends: refined.bends,
    };
    for k in refined.kinked_bends {
        net.bends[k].rest_angle = net.ref_angle(&net.bends[k]);
    }
    let kept = alive.iter().filter(|a| **a).count() as u64;
    let report = GenerateReport {
        filaments_deposited: rods.len() as u64,
        filaments_kept: kept,
        filaments_removed_dangling: removed_dangling,
        filaments_removed_disconnected: removed_disconnected,
        crossings: crossings.len() as u64,
        measured_density,
        l_c: p.length / measured_density,
        merges,
        crosslinks,
        shortest_segment: net.shortest_segment(),
    };
    if !net.nodes.iter().any(|n| n.role == Role::Free) {
        return Err(GenerateError::Empty {
            density: p.density,
            deposited: report.filaments_deposited,
        });
    }
    Ok((net, report))
}

/// The anchor points (recipe step 3): every crossing, then the plate ends of each rod; and
/// each rod's anchors, sorted by arc length (then point).
fn anchor_points(
    rods: &[Rod],
    crossings: &[Crossing],
    w: f64,
) -> (Vec<(Vec2, Role)>, Vec<Vec<Anchor>>) {
    let mut points: Vec<(Vec2, Role)> = crossings.iter().map(|c| (c.p, Role::Free)).collect();
    let mut anchors: Vec<Vec<Anchor>> = vec![Vec::new(); rods.len()];
    for (k, c) in crossings.iter().enumerate() {
        anchors[c.i as usize].push(Anchor {
            s: c.si,
            point: k as u32,
        });
        anchors[c.j as usize].push(Anchor {
            s: c.sj,
            point: k as u32,
        });
    }
    for (f, rod) in rods.iter().enumerate() {
        for (plate, s) in [(rod.start_plate, 0.0), (rod.end_plate, rod.len)] {
            if let Some(role) = plate {
                let mut pt = rod.point(s);
                pt.x = wrap(pt.x, w);
                pt.y = if role == Role::Bottom { 0.0 } else { w };
                anchors[f].push(Anchor {
                    s,
                    point: points.len() as u32,
                });
                points.push((pt, role));
            }
        }
    }
    for a in anchors.iter_mut() {
        a.sort_by(|x, y| x.s.total_cmp(&y.s).then(x.point.cmp(&y.point)));
    }

    (points, anchors)
}

/// The chains of cluster roots along each rod (consecutive equal roots once), at the arc
/// length of the root's position projected on the rod (its anchor's own for an unmerged
/// point).
fn chains_of(
    anchors: &[Vec<Anchor>],
    rods: &[Rod],
    merged: &mut Merged,
    w: f64,
) -> Vec<Vec<Anchor>> {
    anchors
        .iter()
        .zip(rods)
        .map(|(a, rod)| {
            let mut c: Vec<Anchor> = Vec::with_capacity(a.len());
            for x in a {
                let root = merged.dsu.find(x.point);
                if c.last().map(|l| l.point) != Some(root) {
                    c.push(Anchor {
                        s: merged.arc_length_on(rod, root, x.s, w),
                        point: root,
                    });
                }
            }
            c
        })
        .collect()
}

#[cfg(test)]
mod tests;

/// A small network for the tests of the stages above (W = 2, L = 1, L/l_c = 8, seed 1).
#[cfg(test)]
pub(crate) fn test_network() -> Network {
    generate(&GenerateParams {
        width: 2.0,
        length: 1.0,
        density: 8.0,
        seed: 1,
        midpoints: 1,
        merge_tolerance: GenerateParams::default_merge_tolerance(1.0),
    })
    .expect("a network of 8 crossings per filament")
    .0
}
