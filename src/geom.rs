//! Plane geometry of the simulation box: 2-vectors and the periodic x direction.
//!
//! Lengths are in units of the filament length scale chosen by the user (the paper uses
//! L = 1); the box is `0 <= x < W` (periodic) by `0 <= y <= W` (plates at y = 0 and y = W).

use std::ops::{Add, Mul, Sub};

/// A 2-vector.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the 3D cross product.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl Mul<Vec2> for f64 {
    type Output = Vec2;
    fn mul(self, v: Vec2) -> Vec2 {
        Vec2::new(self * v.x, self * v.y)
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
    a.cross(b).atan2(a.dot(b))
}
