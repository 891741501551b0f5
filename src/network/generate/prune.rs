//! Pruning (recipe step 6): dangling ends, cascading, then every connected component that
//! does not hold both a bottom and a top node.

use super::super::merge::{Anchor, Dsu};
use super::super::Role;

/// Remove, until nothing changes, every anchor of a filament that is neither a plate node
/// nor shared with another surviving filament, and every filament left with fewer than two
/// anchors. `role`: that of a cluster root. Returns which filaments survive and how many
/// were removed.
pub(super) fn dangling(
    chains: &mut [Vec<Anchor>],
    n_points: usize,
    role: impl Fn(u32) -> Role,
) -> (Vec<bool>, u64) {
    let mut alive: Vec<bool> = chains.iter().map(|c| c.len() >= 2).collect();
    let mut removed_dangling = alive.iter().filter(|a| !**a).count() as u64;
    let mut count = vec![0u32; n_points];
    loop {
        count.iter_mut().for_each(|c| *c = 0);
        for (f, c) in chains.iter().enumerate() {
            if alive[f] {
                for a in c {
                    count[a.point as usize] += 1;
                }
            }
        }
        let mut changed = false;
        for f in 0..chains.len() {
            if !alive[f] {
                continue;
            }
            let before = chains[f].len();
            chains[f].retain(|a| count[a.point as usize] >= 2 || role(a.point) != Role::Free);
            if chains[f].len() != before {
                changed = true;
            }
            if chains[f].len() < 2 {
                alive[f] = false;
                removed_dangling += 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    (alive, removed_dangling)
}

/// Remove the surviving filaments of every connected component that does not touch both
/// plates. Returns how many were removed.
pub(super) fn not_spanning(
    chains: &[Vec<Anchor>],
    alive: &mut [bool],
    n_points: usize,
    role: impl Fn(u32) -> Role,
) -> u64 {
    let mut comp = Dsu::new(n_points);
    for (f, c) in chains.iter().enumerate() {
        if alive[f] {
            for pair in c.windows(2) {
                comp.union(pair[0].point, pair[1].point);
            }
        }
    }
    let mut touches = vec![(false, false); n_points];
    for (f, c) in chains.iter().enumerate() {
        if alive[f] {
            for a in c {
                let plate = role(a.point);
                let r = comp.find(a.point) as usize;
                touches[r].0 |= plate == Role::Bottom;
                touches[r].1 |= plate == Role::Top;
            }
        }
    }
    let mut removed_disconnected = 0u64;
    for (f, c) in chains.iter().enumerate() {
        if alive[f] {
            let r = comp.find(c[0].point) as usize;
            if touches[r] != (true, true) {
                alive[f] = false;
                removed_disconnected += 1;
            }
        }
    }
    removed_disconnected
}
