//! Scalar forms of one segment and one bend (paper Eqs. 1 and 2): energy, gradient and
//! exact Hessian with respect to the segment vectors. Dimensionless up to the stiffnesses:
//! mu is a force (stretch modulus), kappa a force times length squared.

use crate::geom::{Mat2, Mat4, Planar, Vec2};

/// Paper Eq. 1: e = (mu/2) (l - l0)^2 / l0 for a segment vector `d` of length l.
/// Returns (e, de/dd, d2e/dd2).
pub fn stretch(d: Vec2, l0: f64, mu: f64) -> (f64, Vec2, Mat2) {
    let l = d.length();
    let k = mu / l0;
    let e = 0.5 * k * (l - l0) * (l - l0);
    let n = (1.0 / l) * d;
    let t = k * (l - l0);
    let h = stretch_matrix(k, n, (l - l0) / l);
    (e, t * n, h)
}

/// The positive semidefinite part of the stretch Hessian (paper Eq. 1): k n n^T plus the
/// transverse term k ((l - l0)/l) (I - n n^T) only when the segment is stretched.
pub fn stretch_hessian_psd(d: Vec2, l0: f64, mu: f64) -> Mat2 {
    let l = d.length();
    stretch_matrix(mu / l0, (1.0 / l) * d, ((l - l0) / l).max(0.0))
}

/// k [n n^T + c (I - n n^T)]: the stretch Hessian with transverse factor c = (l - l0)/l.
fn stretch_matrix(k: f64, n: Vec2, c: f64) -> Mat2 {
    let off = k * (1.0 - c) * n.x * n.y;
    Mat2::new(
        k * (n.x * n.x + c * (1.0 - n.x * n.x)),
        off,
        off,
        k * (n.y * n.y + c * (1.0 - n.y * n.y)),
    )
}

/// Gradient of the direction angle phi = atan2(d.y, d.x) with respect to d.
fn dphi(d: Vec2) -> Vec2 {
    let r2 = d.dot(&d);
    Vec2::new(-d.y / r2, d.x / r2)
}

/// Hessian of phi = atan2(d.y, d.x) with respect to d.
fn d2phi(d: Vec2) -> Mat2 {
    let r4 = d.dot(&d) * d.dot(&d);
    let xy = 2.0 * d.x * d.y / r4;
    let off = (d.y * d.y - d.x * d.x) / r4;
    Mat2::new(xy, off, off, -xy)
}

/// Bend of two consecutive segment vectors d1 (a -> b) and d2 (b -> c).
pub struct BendForm {
    pub energy: f64,
    /// theta - theta0.
    pub dtheta: f64,
    /// de/dd1, de/dd2.
    pub grad: [Vec2; 2],
}

/// The signed angle from d1 to d2, exact at large angles (atan2 of cross and dot).
pub fn bend_angle(d1: Vec2, d2: Vec2) -> f64 {
    d1.cross2(d2).atan2(d1.dot(&d2))
}

/// Paper Eq. 2: e = (kappa/2) (theta - theta0)^2 / l', theta the signed angle from d1 to d2.
pub fn bend(d1: Vec2, d2: Vec2, theta0: f64, l_prime: f64, kappa: f64) -> BendForm {
    let theta = bend_angle(d1, d2);
    let dtheta = theta - theta0;
    let k = kappa / l_prime;
    // theta = phi(d2) - phi(d1)
    let g1 = -1.0 * dphi(d1);
    let g2 = dphi(d2);
    BendForm {
        energy: 0.5 * k * dtheta * dtheta,
        dtheta,
        grad: [(k * dtheta) * g1, (k * dtheta) * g2],
    }
}

/// Exact Hessian of the bend energy with respect to (d1.x, d1.y, d2.x, d2.y).
pub fn bend_hessian(d1: Vec2, d2: Vec2, dtheta: f64, l_prime: f64, kappa: f64) -> Mat4 {
    let k = kappa / l_prime;
    let g1 = -1.0 * dphi(d1);
    let g2 = dphi(d2);
    let g = nalgebra::Vector4::new(g1.x, g1.y, g2.x, g2.y);
    // k g g^T (written element by element: k * g_i * g_j, in this order), then the curvature
    // of each direction angle on its diagonal block.
    let mut h = Mat4::from_fn(|i, j| k * g[i] * g[j]);
    let (h1, h2) = (d2phi(d1), d2phi(d2));
    for i in 0..2 {
        for j in 0..2 {
            h[(i, j)] -= k * dtheta * h1[(i, j)];
            h[(2 + i, 2 + j)] += k * dtheta * h2[(i, j)];
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        // Stretched by 10% along x: e = 0.5 * mu * 0.01 * l0.
        let (e, g, h) = stretch(Vec2::new(1.1, 0.0), 1.0, 2.0);
        assert!((e - 0.01).abs() < 1e-15);
        assert!((g.x - 0.2).abs() < 1e-15 && g.y == 0.0);
        assert!((h[(0, 0)] - 2.0).abs() < 1e-15);
        assert!((h[(1, 1)] - 2.0 * 0.1 / 1.1).abs() < 1e-15);
        // A right angle bend: theta = pi/2.
        let b = bend(Vec2::new(1.0, 0.0), Vec2::new(0.0, 2.0), 0.0, 1.5, 3.0);
        let expect = 0.5 * 3.0 / 1.5 * std::f64::consts::FRAC_PI_2.powi(2);
        assert!((b.energy - expect).abs() < 1e-14);
        // Near 180 degrees the atan2 form stays exact on both sides of the cut.
        let b = bend(Vec2::new(1.0, 0.0), Vec2::new(-1.0, 1e-9), 0.0, 1.0, 1.0);
        assert!((b.dtheta - (std::f64::consts::PI - 1e-9)).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let vs = [
            (Vec2::new(0.3, -0.2), Vec2::new(0.1, 0.45)),
            (Vec2::new(1.0, 0.01), Vec2::new(-0.98, 0.2)),
            (Vec2::new(-0.2, 0.7), Vec2::new(0.69, 0.21)),
        ];
        let h = 1e-6;
        for (d1, d2) in vs {
            let (_, g, hs) = stretch(d1, 0.4, 1.3);
            for i in 0..2 {
                let e = |s: f64| {
                    let mut d = d1;
                    if i == 0 {
                        d.x += s
                    } else {
                        d.y += s
                    }
                    stretch(d, 0.4, 1.3)
                };
                let fd = (e(h).0 - e(-h).0) / (2.0 * h);
                let gi = if i == 0 { g.x } else { g.y };
                assert!((fd - gi).abs() < 1e-7 * (1.0 + gi.abs()));
                let fdg = (e(h).1 - e(-h).1).x / (2.0 * h);
                assert!((fdg - hs[(i, 0)]).abs() < 1e-6 * (1.0 + hs[(i, 0)].abs()));
            }
            let f = bend(d1, d2, 0.1, 0.5, 0.7);
            let hb = bend_hessian(d1, d2, f.dtheta, 0.5, 0.7);
            for i in 0..4 {
                let shifted = |s: f64| {
                    let mut v = [d1.x, d1.y, d2.x, d2.y];
                    v[i] += s;
                    bend(Vec2::new(v[0], v[1]), Vec2::new(v[2], v[3]), 0.1, 0.5, 0.7)
                };
                let (p, m) = (shifted(h), shifted(-h));
                let fd = (p.energy - m.energy) / (2.0 * h);
                let g = [f.grad[0].x, f.grad[0].y, f.grad[1].x, f.grad[1].y];
                assert!(
                    (fd - g[i]).abs() < 1e-7 * (1.0 + g[i].abs()),
                    "bend grad {i}"
                );
                let gp = [p.grad[0].x, p.grad[0].y, p.grad[1].x, p.grad[1].y];
                let gm = [m.grad[0].x, m.grad[0].y, m.grad[1].x, m.grad[1].y];
                for j in 0..4 {
                    let fdh = (gp[j] - gm[j]) / (2.0 * h);
                    assert!(
                        (fdh - hb[(i, j)]).abs() < 1e-6 * (1.0 + hb[(i, j)].abs()),
                        "bend hessian {i} {j}"
                    );
                }
            }
        }
    }
}
