//! A deposited filament: what generation draws and merging measures along.

use super::Role;
use crate::geom::Vec2;

/// Straight filament clipped to the box, in its own unwrapped frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rod {
    pub(super) start: Vec2,
    pub(super) dir: Vec2,
    pub(super) len: f64,
    pub(super) start_plate: Option<Role>,
    pub(super) end_plate: Option<Role>,
}

impl Rod {
    pub(super) fn point(&self, s: f64) -> Vec2 {
        self.start + s * self.dir
    }
}
