//! The network's invariants, checked on what was read: filaments joined end to end, bends
//! over consecutive segments with their rest angles, midpoints where the geometry puts them.

use super::*;

/// How many segments of each filament end at each node: (filament, node) -> count.
pub(super) fn filament_ends(segments: &[Segment]) -> BTreeMap<(u32, u32), u32> {
    let mut ends: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for s in segments {
        *ends.entry((s.filament, s.a)).or_default() += 1;
        *ends.entry((s.filament, s.b)).or_default() += 1;
    }
    ends
}

/// Every node where two segments of one filament meet is a joint with its bend (Eq. 2
/// acts there): a bend row deleted leaves a hinge the energy does not see.
pub(super) fn check_joints(
    path: &Path,
    ends: &BTreeMap<(u32, u32), u32>,
    joints: &BTreeMap<(u32, u32, u32, u32), usize>,
) -> Result<(), NetworkIoError> {
    let bent: std::collections::BTreeSet<(u32, u32)> =
        joints.keys().map(|&(f, b, _, _)| (f, b)).collect();
    match ends
        .iter()
        .find(|&(k, &n)| n == 2 && !bent.contains(k))
    {
        Some((&(f, node), _)) => Err(NetworkIoError::Meta {
            path: path.to_path_buf(),
            msg: format!(
                "two segments of filament {f} meet at node {node}, but no bend joins them: every joint of a filament has its bend (a row was deleted?)"
            ),
        }),
        None => Ok(()),
    }
}

/// `midpoints` against the geometry: each crosslink-to-crosslink piece is cut into
/// `midpoints + 1` segments (`generate`), so the midpoints (free nodes on exactly two
/// segments, of one filament) number `midpoints` per piece.
pub(super) fn check_midpoints(
    path: &Path,
    midpoints: u32,
    nodes: &[Node],
    segments: usize,
    ends: &BTreeMap<(u32, u32), u32>,
) -> Result<(), NetworkIoError> {
    let mut degree = vec![0u32; nodes.len()];
    for (&(_, node), &count) in ends {
        degree[node as usize] += count;
    }
    // A node on two segments of one filament and on no other; a plate node inside a
    // filament (its crossing merged with another filament's plate end) is an anchor, not a
    // midpoint.
    let inner = ends
        .iter()
        .filter(|&(&(_, node), &count)| {
            count == 2 && degree[node as usize] == 2 && nodes[node as usize].role == Role::Free
        })
        .count() as u64;
    let (m, n) = (u64::from(midpoints), segments as u64);
    if n % (m + 1) == 0 && inner == m * (n / (m + 1)) {
        return Ok(());
    }
    Err(NetworkIoError::Meta {
        path: path.to_path_buf(),
        msg: format!(
            "`midpoints` = {midpoints}, but the {n} segments have {inner} nodes inside a crosslink-to-crosslink piece: {midpoints} per piece would be {} pieces of {} segments",
            n as f64 / (m + 1) as f64,
            m + 1
        ),
    })
}

/// What `network.toml` counts that the segments show: the filaments kept (those with a
/// segment), the crosslinks (nodes on two filaments or more), and the filaments deposited,
/// each either kept or removed (dangling or disconnected).
pub(super) fn check_counts(
    path: &Path,
    meta: &NetworkMeta,
    ends: &BTreeMap<(u32, u32), u32>,
) -> Result<(), NetworkIoError> {
    let filaments: std::collections::BTreeSet<u32> = ends.keys().map(|&(f, _)| f).collect();
    let mut on: BTreeMap<u32, u32> = BTreeMap::new();
    for &(_, node) in ends.keys() {
        *on.entry(node).or_default() += 1;
    }
    let crosslinks = on.values().filter(|&&n| n >= 2).count() as u64;
    let err = |msg: String| {
        Err(NetworkIoError::Meta {
            path: path.to_path_buf(),
            msg,
        })
    };
    for (what, want, got) in [
        (
            "filaments_kept",
            meta.filaments_kept,
            filaments.len() as u64,
        ),
        ("crosslinks", meta.crosslinks, crosslinks),
    ] {
        if want != got {
            let of = if what == "crosslinks" {
                "nodes on two filaments or more"
            } else {
                "filaments"
            };
            return err(format!(
                "`{what}` = {want}, but segments.csv has {got} {of}"
            ));
        }
    }
    let removed = meta
        .filaments_removed_dangling
        .saturating_add(meta.filaments_removed_disconnected);
    if meta.filaments_deposited != meta.filaments_kept.saturating_add(removed) {
        return err(format!(
            "`filaments_deposited` = {}, but the filaments kept and removed add up to {}",
            meta.filaments_deposited,
            meta.filaments_kept.saturating_add(removed)
        ));
    }
    Ok(())
}

/// Largest relative difference between a segment's rest length and the distance of its
/// nodes: the rest lengths are the reference geometry (a stress-free reference state); the
/// shortest round-trip floats of the positions agree with them to ~1e-11.
pub(super) const REST_TOLERANCE: f64 = 1e-6;

/// Largest difference (rad) between a bend's rest angle and the reference angle between its
/// segments: a straight filament's joints are collinear to round-off (~1e-12 rad for
/// segments down to 1e-4 L), and a merged crosslink's kink is stored as its angle.
pub(super) const ANGLE_TOLERANCE: f64 = 1e-6;

/// A segment's nodes in a fixed order: the lower id first, the shift measured from it.
pub(super) fn segment_key(a: u32, b: u32, shift: i8) -> (u32, u32, i8) {
    if a < b {
        (a, b, shift)
    } else {
        (b, a, -shift)
    }
}
