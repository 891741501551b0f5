//! Plane geometry of the simulation box: 2-vectors and the periodic x direction.
//!
//! Lengths are in units of the filament length scale chosen by the user (the paper uses
//! L = 1); the box is `0 <= x < W` (periodic) by `0 <= y <= W` (plates at y = 0 and y = W).

/// A 2-vector: nalgebra's stack-allocated `Vector2` (`.x`, `.y`, `+`, `-`, `f64 *`, `dot`,
/// with the dot product summed as x1 x2 + y1 y2).
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 2x2 matrix (the stretch Hessian of one segment).
pub type Mat2 = nalgebra::Matrix2<f64>;
/// A 4x4 matrix (the bend Hessian with respect to its two segment vectors).
pub type Mat4 = nalgebra::Matrix4<f64>;

/// What the plane geometry needs beyond nalgebra's vector operations.
pub trait Planar {
    /// z component of the 3D cross product.
    fn cross2(self, o: Self) -> f64;
    /// The length, as `hypot` (no overflow or underflow in the squares; nalgebra's `norm` is
    /// the square root of the sum of squares and rounds differently).
    fn length(self) -> f64;
}

impl Planar for Vec2 {
    fn cross2(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    fn length(self) -> f64 {
        self.x.hypot(self.y)
    }
}

/// Wrap `x` into `[0, w)`.
pub fn wrap(x: f64, w: f64) -> f64 {
    let r = x - (x / w).floor() * w;
    // (x / w).floor() * w can round so that r == w; fold that back.
    if r >= w {
        r - w
    } else if r < 0.0 {
        0.0
    } else {
        r
    }
}

/// Signed angle from `a` to `b` in (-pi, pi], exact at large angles (atan2 of cross and dot).
pub fn signed_angle(a: Vec2, b: Vec2) -> f64 {
    a.cross2(b).atan2(a.dot(&b))
}
