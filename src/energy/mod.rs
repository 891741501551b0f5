//! The network's elastic energy (paper Eqs. 1 and 2) over the free nodes, with its exact
//! gradient, exact sparse Hessian, energy split and plate stresses.
//!
//! E = sum_segments (mu/2) (l - l0)^2 / l0 + sum_bends (kappa/2) (theta - theta0)^2 / l'.
//!
//! State: the shear strain gamma and the non-affine displacement `u` of every free node. A
//! node's position is `R + (gamma R_y, 0) + u`, with `u = 0` on both plates, so the bottom
//! plate stays fixed and the top plate moves by (gamma W, 0). A segment vector is evaluated as
//! `D + (gamma D_y, 0) + (u_b - u_a)`, with D the exact reference vector, so round-off scales
//! with the segment and not with the box.
//!
//! Stresses (force per length, since the model is 2D): sigma_s = (1/W) sum_top dE/dx,
//! sigma_n = -(1/W) sum_top dE/dy (negative: the network pulls the plates together). The
//! virial route, (1/W^2) sum_terms d_y (dE/dd)_x and -(1/W^2) sum_terms d_y (dE/dd)_y, equals
//! them at mechanical equilibrium.

pub mod forms;

use crate::geom::{Planar, Vec2};
use crate::minimize::{HessianPattern, Objective, SparseHessian, Value, ROUND_OFF};
use crate::network::{Network, Role};
use forms::{bend, bend_hessian, stretch};
use std::sync::OnceLock;

const NOT_FREE: u32 = u32::MAX;

/// Energy parts of a state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyParts {
    pub stretch: f64,
    pub bend: f64,
    /// Stretch energy of the segments under compression (l < l0), for the buckling
    /// parameter B.
    pub compress: f64,
}

impl EnergyParts {
    pub fn total(&self) -> f64 {
        self.stretch + self.bend
    }
}

/// Plate stresses of a state by two routes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stresses {
    /// From the plate forces.
    pub sigma_s: f64,
    pub sigma_n: f64,
    /// From the virial of all segments and bends.
    pub virial_s: f64,
    pub virial_n: f64,
    /// Mean magnitude of the force on a plate node: the force scale of the state.
    pub plate_force: f64,
}

/// The energy of one network with stiffnesses mu and kappa.
pub struct NetworkEnergy<'a> {
    pub net: &'a Network,
    /// Stretching stiffness mu (paper Eq. 1).
    pub mu: f64,
    /// Bending stiffness kappa (paper Eq. 2).
    pub kappa: f64,
    seg_ref: Vec<Vec2>,
    bend_ref: Vec<[Vec2; 2]>,
    /// theta0 of each bend: the angle of its reference vectors, computed with the energy's
    /// own formula, so the reference state is stress-free to the last bit. It equals the
    /// stored `rest_angle` up to round-off (~1e-11 rad for the shortest segments, where
    /// wrapping x into [0, W) rounds positions on the scale of W, not of the segment); a
    /// zero instead would leave ~kappa eps W / s^2 spurious forces, comparable to the plate
    /// forces at gamma = 1e-3.
    bend_rest: Vec<f64>,
    /// Node -> index of its x dof (y is the next one), or NOT_FREE.
    dof: Vec<u32>,
    /// Node -> index among plate nodes, or NOT_FREE.
    plate_index: Vec<u32>,
    n_plate: usize,
    n_dof: usize,
    /// Per dof: the longest rest length among the node's segments (for the round-off floor).
    dof_length: Vec<f64>,
    hessian: OnceLock<HessianLayout>,
}

/// The Hessian's pattern and, per term, where each of its entries goes.
struct HessianLayout {
    pattern: HessianPattern,
    /// 16 slots per segment ((2 nodes x 2)^2), then 36 per bend, NOT_FREE where skipped.
    seg_slots: Vec<u32>,
    bend_slots: Vec<u32>,
}

impl<'a> NetworkEnergy<'a> {
    pub fn new(net: &'a Network, mu: f64, kappa: f64) -> Self {
        let mut dof = vec![NOT_FREE; net.nodes.len()];
        let mut plate_index = vec![NOT_FREE; net.nodes.len()];
        let (mut n_dof, mut n_plate) = (0usize, 0usize);
        for (i, n) in net.nodes.iter().enumerate() {
            if n.role == Role::Free {
                dof[i] = n_dof as u32;
                n_dof += 2;
            } else {
                plate_index[i] = n_plate as u32;
                n_plate += 1;
            }
        }
        let seg_ref = net
            .segments
            .iter()
            .map(|s| net.ref_vector(s.a, s.b, s.shift))
            .collect();
        let bend_ref = net
            .bends
            .iter()
            .map(|b| {
                [
                    net.ref_vector(b.a, b.b, b.shift_ab),
                    net.ref_vector(b.b, b.c, b.shift_bc),
                ]
            })
            .collect::<Vec<[Vec2; 2]>>();
        let bend_rest = bend_ref
            .iter()
            .map(|&[d1, d2]| forms::bend_angle(d1, d2))
            .collect();
        let mut dof_length = vec![0.0f64; n_dof];
        for sg in &net.segments {
            for v in [sg.a, sg.b] {
                let k = dof[v as usize];
                if k != NOT_FREE {
                    let l = dof_length[k as usize].max(sg.rest_length);
                    dof_length[k as usize] = l;
                    dof_length[k as usize + 1] = l;
                }
            }
        }
        NetworkEnergy {
            dof_length,
            bend_rest,
            net,
            mu,
            kappa,
            seg_ref,
            bend_ref,
            dof,
            plate_index,
            n_plate,
            n_dof,
            hessian: OnceLock::new(),
        }
    }

    /// Number of unknowns: 2 per free node.
    pub fn n_dof(&self) -> usize {
        self.n_dof
    }

    /// The reference position of the node of each unknown (x and y dofs alike), for
    /// geometric orderings of the Hessian.
    pub fn dof_positions(&self) -> Vec<[f64; 2]> {
        let mut out = vec![[0.0; 2]; self.n_dof];
        for (node, &k) in self.dof.iter().enumerate() {
            if k != NOT_FREE {
                let p = self.net.nodes[node].pos;
                out[k as usize] = [p.x, p.y];
                out[k as usize + 1] = [p.x, p.y];
            }
        }
        out
    }

    /// The inverse of `positions`: the non-affine displacements of the free nodes at strain
    /// `gamma` from every node's position, and the largest distance of a plate node from its
    /// affine place (zero for positions `positions` wrote, up to round-off).
    pub fn displacements(&self, gamma: f64, pos: &[Vec2]) -> (Vec<f64>, f64) {
        let mut u = vec![0.0; self.n_dof];
        let mut off_plate = 0.0_f64;
        for (node, (n, p)) in self.net.nodes.iter().zip(pos).enumerate() {
            let d = Vec2::new(p.x - n.pos.x - gamma * n.pos.y, p.y - n.pos.y);
            match self.dof[node] {
                NOT_FREE => off_plate = off_plate.max(d.x.hypot(d.y)),
                k => {
                    u[k as usize] = d.x;
                    u[k as usize + 1] = d.y;
                }
            }
        }
        (u, off_plate)
    }

    fn disp(&self, node: u32, u: &[f64]) -> Vec2 {
        let k = self.dof[node as usize];
        if k == NOT_FREE {
            Vec2::default()
        } else {
            Vec2::new(u[k as usize], u[k as usize + 1])
        }
    }

    /// Affinely deformed reference vector plus the relative non-affine displacement.
    fn vector(&self, d: Vec2, gamma: f64, a: u32, b: u32, u: &[f64]) -> Vec2 {
        let du = self.disp(b, u) - self.disp(a, u);
        Vec2::new(d.x + gamma * d.y + du.x, d.y + du.y)
    }

    /// The affine predictor for a strain increment: every free node moves by
    /// (dgamma * y, 0) with y its current height, and the top plate by dgamma W. Positions are
    /// R + gamma (R_y, 0) + u, so in terms of u this is u_x += dgamma u_y.
    pub fn affine_predict(&self, u: &[f64], dgamma: f64) -> Vec<f64> {
        let mut out = u.to_vec();
        for pair in out.chunks_exact_mut(2) {
            pair[0] += dgamma * pair[1];
        }
        out
    }

    /// Current position of every node (x not wrapped) for the state (gamma, u).
    pub fn positions(&self, gamma: f64, u: &[f64]) -> Vec<Vec2> {
        self.net
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let d = self.disp(i as u32, u);
                Vec2::new(n.pos.x + gamma * n.pos.y + d.x, n.pos.y + d.y)
            })
            .collect()
    }

    /// The one pass over all terms: energy parts, optionally the gradient over free dofs, the
    /// force on each plate node and the virial sums (sum d_y f_x, sum d_y f_y).
    fn accumulate(
        &self,
        gamma: f64,
        u: &[f64],
        mut grad: Option<&mut [f64]>,
        mut plate: Option<&mut [Vec2]>,
    ) -> (EnergyParts, [f64; 2]) {
        let mut parts = EnergyParts::default();
        let mut virial = [0.0; 2];
        if let Some(g) = grad.as_deref_mut() {
            g.iter_mut().for_each(|v| *v = 0.0);
        }
        if let Some(p) = plate.as_deref_mut() {
            p.iter_mut().for_each(|v| *v = Vec2::default());
        }
        let mut add = |node: u32, f: Vec2| {
            let k = self.dof[node as usize];
            if k != NOT_FREE {
                if let Some(g) = grad.as_deref_mut() {
                    g[k as usize] += f.x;
                    g[k as usize + 1] += f.y;
                }
            } else if let Some(p) = plate.as_deref_mut() {
                let q = &mut p[self.plate_index[node as usize] as usize];
                *q = *q + f;
            }
        };
        for (s, &dref) in self.net.segments.iter().zip(&self.seg_ref) {
            let d = self.vector(dref, gamma, s.a, s.b, u);
            let (e, g, _) = stretch(d, s.rest_length, self.mu);
            parts.stretch += e;
            if d.length() < s.rest_length {
                parts.compress += e;
            }
            add(s.a, -1.0 * g);
            add(s.b, g);
            virial[0] += d.y * g.x;
            virial[1] += d.y * g.y;
        }
        if self.kappa != 0.0 {
            for ((b, dref), &theta0) in self
                .net
                .bends
                .iter()
                .zip(&self.bend_ref)
                .zip(&self.bend_rest)
            {
                let d1 = self.vector(dref[0], gamma, b.a, b.b, u);
                let d2 = self.vector(dref[1], gamma, b.b, b.c, u);
                let f = bend(d1, d2, theta0, b.rest_length, self.kappa);
                parts.bend += f.energy;
                add(b.a, -1.0 * f.grad[0]);
                add(b.b, f.grad[0] - f.grad[1]);
                add(b.c, f.grad[1]);
                virial[0] += d1.y * f.grad[0].x + d2.y * f.grad[1].x;
                virial[1] += d1.y * f.grad[0].y + d2.y * f.grad[1].y;
            }
        }
        (parts, virial)
    }

    /// d g / d gamma at fixed u (g the gradient over the free dofs): the force that a strain
    /// increment puts on the relaxed state, for the tangent predictor. Central difference
    /// with step 1e-6 (1 + |gamma|): truncation ~1e-12, round-off ~eps |g| / 1e-6 relative.
    pub fn gradient_strain_derivative(&self, gamma: f64, u: &[f64]) -> Vec<f64> {
        let h = 1e-6 * (1.0 + gamma.abs());
        let mut plus = vec![0.0; self.n_dof];
        let mut minus = vec![0.0; self.n_dof];
        self.accumulate(gamma + h, u, Some(&mut plus), None);
        self.accumulate(gamma - h, u, Some(&mut minus), None);
        plus.iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect()
    }

    /// The first segment shorter than `COLLAPSE_RATIO` of its rest length in the state
    /// (gamma, u), if any.
    pub fn collapsed_segment(&self, gamma: f64, u: &[f64]) -> Option<usize> {
        self.net
            .segments
            .iter()
            .zip(&self.seg_ref)
            .position(|(s, &dref)| {
                self.vector(dref, gamma, s.a, s.b, u).length() < COLLAPSE_RATIO * s.rest_length
            })
    }

    /// Energy parts of the state (gamma, u).
    pub fn parts(&self, gamma: f64, u: &[f64]) -> EnergyParts {
        self.accumulate(gamma, u, None, None).0
    }

    /// Plate stresses of the state, by the plate forces and by the virial.
    pub fn stresses(&self, gamma: f64, u: &[f64]) -> Stresses {
        let mut plate = vec![Vec2::default(); self.n_plate];
        let (_, virial) = self.accumulate(gamma, u, None, Some(&mut plate));
        let w = self.net.width;
        let mut top = Vec2::default();
        for (i, n) in self.net.nodes.iter().enumerate() {
            if n.role == Role::Top {
                top = top + plate[self.plate_index[i] as usize];
            }
        }
        Stresses {
            sigma_s: top.x / w,
            sigma_n: -top.y / w,
            virial_s: virial[0] / (w * w),
            virial_n: -virial[1] / (w * w),
            plate_force: mean_norm(&plate),
        }
    }

    /// The objective for a fixed strain gamma.
    pub fn at(&self, gamma: f64) -> AtStrain<'_> {
        AtStrain {
            energy: self,
            gamma,
        }
    }

    fn layout(&self) -> &HessianLayout {
        self.hessian.get_or_init(|| self.build_layout())
    }

    fn build_layout(&self) -> HessianLayout {
        let n = self.n_dof;
        let mut cols: Vec<Vec<u32>> = vec![Vec::new(); n];
        let dofs_of = |nodes: &[u32]| -> Vec<u32> {
            nodes
                .iter()
                .flat_map(|&v| {
                    let k = self.dof[v as usize];
                    if k == NOT_FREE {
                        [NOT_FREE, NOT_FREE]
                    } else {
                        [k, k + 1]
                    }
                })
                .collect()
        };
        let mut visit = |dofs: &[u32]| {
            for &p in dofs {
                for &q in dofs {
                    if p != NOT_FREE && q != NOT_FREE && p >= q {
                        cols[q as usize].push(p);
                    }
                }
            }
        };
        let seg_nodes: Vec<[u32; 2]> = self.net.segments.iter().map(|s| [s.a, s.b]).collect();
        let bend_nodes: Vec<[u32; 3]> = self.net.bends.iter().map(|b| [b.a, b.b, b.c]).collect();
        for s in &seg_nodes {
            visit(&dofs_of(s));
        }
        if self.kappa != 0.0 {
            for b in &bend_nodes {
                visit(&dofs_of(b));
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0usize);
        for c in cols.iter_mut() {
            c.sort_unstable();
            c.dedup();
            row_idx.extend(c.iter().map(|&r| r as usize));
            col_ptr.push(row_idx.len());
        }
        drop(cols);
        let pattern = HessianPattern {
            n,
            col_ptr,
            row_idx,
        };
        let mut seg_slots = Vec::with_capacity(16 * seg_nodes.len());
        let mut bend_slots = Vec::new();
        let fill = |dofs: &[u32], out: &mut Vec<u32>| {
            for &p in dofs {
                for &q in dofs {
                    let keep = p != NOT_FREE && q != NOT_FREE && p >= q;
                    out.push(if keep {
                        pattern.slot(p as usize, q as usize)
                    } else {
                        NOT_FREE
                    });
                }
            }
        };
        for s in &seg_nodes {
            fill(&dofs_of(s), &mut seg_slots);
        }
        if self.kappa != 0.0 {
            bend_slots.reserve(36 * bend_nodes.len());
            for b in &bend_nodes {
                fill(&dofs_of(b), &mut bend_slots);
            }
        }
        HessianLayout {
            pattern,
            seg_slots,
            bend_slots,
        }
    }

    /// Lower triangle of the exact Hessian over the free dofs, in the layout's pattern.
    ///
    /// `projected`: make every term's block positive semidefinite instead (Eq. 1: drop the
    /// negative transverse stiffness of a compressed segment; Eq. 2: keep the Gauss-Newton
    /// part k g g^T of the bend). The sum is then positive semidefinite: Newton's fallback
    /// where the exact Hessian is indefinite (Teran et al. 2005 style per-term projection).
    fn hessian_values(&self, gamma: f64, u: &[f64], values: &mut [f64], projected: bool) {
        let lay = self.layout();
        values.iter_mut().for_each(|v| *v = 0.0);
        // Segment: d = r_b - r_a, coefficients (-1, +1) on the nodes.
        const SEG_C: [f64; 2] = [-1.0, 1.0];
        for (k, (s, &dref)) in self.net.segments.iter().zip(&self.seg_ref).enumerate() {
            let d = self.vector(dref, gamma, s.a, s.b, u);
            let h = if projected {
                forms::stretch_hessian_psd(d, s.rest_length, self.mu)
            } else {
                stretch(d, s.rest_length, self.mu).2
            };
            let slots = &lay.seg_slots[16 * k..16 * k + 16];
            for p in 0..4 {
                for q in 0..4 {
                    let slot = slots[4 * p + q];
                    if slot != NOT_FREE {
                        values[slot as usize] += SEG_C[p / 2] * SEG_C[q / 2] * h[(p % 2, q % 2)];
                    }
                }
            }
        }
        if self.kappa == 0.0 {
            return;
        }
        // Bend: d1 = r_b - r_a, d2 = r_c - r_b; C[vector][node].
        const BEND_C: [[f64; 3]; 2] = [[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]];
        for (k, ((b, dref), &theta0)) in self
            .net
            .bends
            .iter()
            .zip(&self.bend_ref)
            .zip(&self.bend_rest)
            .enumerate()
        {
            let d1 = self.vector(dref[0], gamma, b.a, b.b, u);
            let d2 = self.vector(dref[1], gamma, b.b, b.c, u);
            let f = bend(d1, d2, theta0, b.rest_length, self.kappa);
            let h = bend_hessian(
                d1,
                d2,
                if projected { 0.0 } else { f.dtheta },
                b.rest_length,
                self.kappa,
            );
            let slots = &lay.bend_slots[36 * k..36 * k + 36];
            for p in 0..6 {
                for q in 0..6 {
                    let slot = slots[6 * p + q];
                    if slot == NOT_FREE {
                        continue;
                    }
                    let (np, cp, nq, cq) = (p / 2, p % 2, q / 2, q % 2);
                    let mut v = 0.0;
                    for a in 0..2 {
                        for c in 0..2 {
                            let w = BEND_C[a][np] * BEND_C[c][nq];
                            if w != 0.0 {
                                v += w * h[(2 * a + cp, 2 * c + cq)];
                            }
                        }
                    }
                    values[slot as usize] += v;
                }
            }
        }
    }
}

fn mean_norm(v: &[Vec2]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.iter().map(|f| f.length()).sum::<f64>() / v.len() as f64
}

/// The energy at a fixed strain, as a function of the free-node displacements: what the
/// minimizers see.
pub struct AtStrain<'a> {
    pub energy: &'a NetworkEnergy<'a>,
    pub gamma: f64,
}

/// Floor of the force scale, in units of mu: below it the residual is judged absolutely.
pub const FORCE_SCALE_FLOOR: f64 = 1e-14;

/// A segment shorter than this fraction of its rest length has collapsed.
///
/// Eq. 1's compressive force mu (l0 - l)/l0 is bounded by mu, reached at l = 0: a segment
/// that must carry more compression than mu, and is too short to buckle first (Euler's
/// force pi^2 kappa / l^2 above mu), has no equilibrium. The minimizer then drives l to
/// zero, where the segment's direction, and with it the bend angles of Eq. 2 at its ends,
/// is undefined and the bend forces grow as 1/l: no method converges. Measured on
/// W = 3, L = 1, L/l_c = 9, kappa = 1e-3 sheared in 200 steps: a 8.5e-5 half segment
/// between two close crosslinks is compressed continuously through l/l0 = 0.5, 0.1, 0.003
/// in converged states up to gamma = 0.45, then collapses. Converged states keep l/l0
/// above 3e-3 there; 1e-4 leaves a margin of 30.
pub const COLLAPSE_RATIO: f64 = 1e-4;

impl Objective for AtStrain<'_> {
    fn dim(&self) -> usize {
        self.energy.n_dof
    }
    fn collapsed(&self, x: &[f64]) -> bool {
        self.energy.collapsed_segment(self.gamma, x).is_some()
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.energy.parts(self.gamma, x).total()
    }
    fn value_grad(&self, x: &[f64], g: &mut [f64]) -> Value {
        let mut plate = vec![Vec2::default(); self.energy.n_plate];
        let (parts, _) = self
            .energy
            .accumulate(self.gamma, x, Some(g), Some(&mut plate));
        let scale = mean_norm(&plate).max(FORCE_SCALE_FLOOR * self.energy.mu);
        Value {
            energy: parts.total(),
            force_scale: scale,
        }
    }
    /// Round-off floor of the gradient. A term sees its segment vectors with a rounding
    /// error up to ~eps (|d| + |u|): from forming D + gamma D_y + (u_b - u_a) and from the
    /// stored displacements. Through the term's stiffness that moves g_i by up to
    /// sum_j |H_ij| eps (l_j + |u_j|), with l_j the longest segment at node j. Short segments
    /// make H stiff (a bend across two segments of length s costs ~kappa/s^3), so near merged
    /// crosslinks this floor can exceed a tight tolerance although the state is as exact as
    /// double precision allows.
    fn gradient_floor(&self, x: &[f64], floor: &mut [f64]) -> bool {
        let pat = &self.energy.layout().pattern;
        let mut values = vec![0.0; pat.row_idx.len()];
        self.energy
            .hessian_values(self.gamma, x, &mut values, false);
        let ax: Vec<f64> = x
            .iter()
            .zip(&self.energy.dof_length)
            .map(|(v, l)| v.abs() + l)
            .collect();
        pat.abs_mul(&values, &ax, floor);
        floor.iter_mut().for_each(|f| *f *= ROUND_OFF);
        true
    }
}

impl SparseHessian for AtStrain<'_> {
    fn pattern(&self) -> &HessianPattern {
        &self.energy.layout().pattern
    }
    fn hessian(&self, x: &[f64], values: &mut [f64]) {
        self.energy.hessian_values(self.gamma, x, values, false)
    }
    fn dof_positions(&self) -> Option<Vec<[f64; 2]>> {
        Some(self.energy.dof_positions())
    }
    fn hessian_projected(&self, x: &[f64], values: &mut [f64]) -> bool {
        self.energy.hessian_values(self.gamma, x, values, true);
        true
    }
}
