//! The network's open on-disk format: a directory with `nodes.csv`, `segments.csv`,
//! `bends.csv`, `network.toml` (metadata, with the sha256 of each CSV) and `network.sha256`
//! (the sha256 of `network.toml`; in the cache, the artifact's manifest records it instead).
//!
//! Floats are written with Rust's shortest round-trip representation, so reading and writing
//! again gives identical bytes. Readers reject malformed input with the file, the line and
//! what was expected.

use super::generate::{generate, GenerateError, GenerateParams, GenerateReport};
use super::{Bend, Network, Node, Role, Segment};
use crate::geom::{Planar, Vec2};
use crate::hash::{sha256_hex, write_atomic};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub const FORMAT_VERSION: u32 = 1;
pub const NODES_HEADER: &str = "id,x,y,role";
pub const SEGMENTS_HEADER: &str = "filament,a,b,shift,rest_length";
pub const BENDS_HEADER: &str = "filament,a,b,c,shift_ab,shift_bc,rest_length,rest_angle";

/// `network.toml`: how the network was made and what it holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkMeta {
    pub format_version: u32,
    pub width: f64,
    pub length: f64,
    pub target_density: f64,
    /// L/l_c measured at the end of deposition.
    pub measured_density: f64,
    pub l_c: f64,
    pub seed: u64,
    pub midpoints: u32,
    pub merge_tolerance: f64,
    pub shortest_segment: f64,
    pub filaments_deposited: u64,
    pub filaments_kept: u64,
    pub filaments_removed_dangling: u64,
    pub filaments_removed_disconnected: u64,
    pub crossings: u64,
    pub crosslinks: u64,
    pub merges: u64,
    pub nodes: u64,
    pub segments: u64,
    pub bends: u64,
    /// sha256 of each CSV file, by file name.
    pub sha256: BTreeMap<String, String>,
}

impl NetworkMeta {
    pub fn new(p: &GenerateParams, r: &GenerateReport, net: &Network) -> Self {
        NetworkMeta {
            format_version: FORMAT_VERSION,
            width: p.width,
            length: p.length,
            target_density: p.density,
            measured_density: r.measured_density,
            l_c: r.l_c,
            seed: p.seed,
            midpoints: p.midpoints,
            merge_tolerance: p.merge_tolerance,
            shortest_segment: r.shortest_segment,
            filaments_deposited: r.filaments_deposited,
            filaments_kept: r.filaments_kept,
            filaments_removed_dangling: r.filaments_removed_dangling,
            filaments_removed_disconnected: r.filaments_removed_disconnected,
            crossings: r.crossings,
            crosslinks: r.crosslinks,
            merges: r.merges,
            nodes: net.nodes.len() as u64,
            segments: net.segments.len() as u64,
            bends: net.bends.len() as u64,
            sha256: BTreeMap::new(),
        }
    }
}

/// An error reading or writing a network directory.
#[derive(Debug, thiserror::Error)]
pub enum NetworkIoError {
    // The OS error is part of the message, not a chained source: printed once.
    #[error("{path}: {err}")]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{path}:{line}: {msg}")]
    Malformed {
        path: PathBuf,
        line: u64,
        msg: String,
    },
    #[error("{path}: sha256 is {found}, but network.toml says {expected}: the file was changed or truncated")]
    Hash {
        path: PathBuf,
        expected: String,
        found: String,
    },
    #[error("{path}: {msg}")]
    Meta { path: PathBuf, msg: String },
}

/// A network with its metadata, as stored in a directory.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredNetwork {
    pub net: Network,
    pub meta: NetworkMeta,
}

impl StoredNetwork {
    /// Content hash of the network: sha256 of its `network.toml` text (which holds the hash
    /// of every CSV).
    pub fn digest(&self) -> String {
        let mut meta = self.meta.clone();
        meta.sha256 = csv_texts(&self.net)
            .iter()
            .map(|(n, t)| (n.to_string(), sha256_hex(t.as_bytes())))
            .collect();
        sha256_hex(
            toml::to_string(&meta)
                .expect("metadata serializes")
                .as_bytes(),
        )
    }
}

fn csv_texts(net: &Network) -> [(&'static str, String); 3] {
    let mut nodes = String::with_capacity(48 * net.nodes.len() + 16);
    nodes.push_str(NODES_HEADER);
    nodes.push('\n');
    for (i, n) in net.nodes.iter().enumerate() {
        let _ = writeln!(nodes, "{i},{:?},{:?},{}", n.pos.x, n.pos.y, n.role.as_str());
    }
    let mut segs = String::with_capacity(40 * net.segments.len() + 40);
    segs.push_str(SEGMENTS_HEADER);
    segs.push('\n');
    for s in &net.segments {
        let _ = writeln!(
            segs,
            "{},{},{},{},{:?}",
            s.filament, s.a, s.b, s.shift, s.rest_length
        );
    }
    let mut bends = String::with_capacity(56 * net.bends.len() + 64);
    bends.push_str(BENDS_HEADER);
    bends.push('\n');
    for b in &net.bends {
        let _ = writeln!(
            bends,
            "{},{},{},{},{},{},{:?},{:?}",
            b.filament, b.a, b.b, b.c, b.shift_ab, b.shift_bc, b.rest_length, b.rest_angle
        );
    }
    [
        ("nodes.csv", nodes),
        ("segments.csv", segs),
        ("bends.csv", bends),
    ]
}

/// Write the network directory (created if missing); every file atomically.
pub fn write_dir(dir: &Path, net: &Network, meta: &NetworkMeta) -> Result<(), NetworkIoError> {
    let text = write_files(dir, net, meta)?;
    let path = dir.join(META_SHA256);
    write_atomic(&path, sha256_hex(text.as_bytes()).as_bytes())
        .map_err(|err| NetworkIoError::Io { path, err })
}

/// `network.sha256`: the sha256 of `network.toml`, which holds the hashes of the CSVs, so that
/// every file of the directory is covered by a hash.
pub const META_SHA256: &str = "network.sha256";

/// The network's metadata, with the hashes of its CSVs.
pub const META_FILE: &str = "network.toml";

/// Every file [`write_dir`] writes into a network directory.
pub const NETWORK_FILES: [&str; 5] = [
    "nodes.csv",
    "segments.csv",
    "bends.csv",
    META_FILE,
    META_SHA256,
];

/// The CSVs and `network.toml` (returned) of `write_dir`, without `network.sha256`.
fn write_files(dir: &Path, net: &Network, meta: &NetworkMeta) -> Result<String, NetworkIoError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |err| NetworkIoError::Io { path, err }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut meta = meta.clone();
    meta.nodes = net.nodes.len() as u64;
    meta.segments = net.segments.len() as u64;
    meta.bends = net.bends.len() as u64;
    meta.sha256.clear();
    for (name, text) in csv_texts(net) {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
        meta.sha256
            .insert(name.to_string(), sha256_hex(text.as_bytes()));
    }
    let path = dir.join("network.toml");
    let text = toml::to_string(&meta).map_err(|e| NetworkIoError::Meta {
        path: path.clone(),
        msg: e.to_string(),
    })?;
    write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
    Ok(text)
}

/// The hash `network.sha256` holds: 64 hex digits alone (what `write_dir` writes) or as
/// `sha256sum network.toml` prints them (`HASH  network.toml`, `HASH *network.toml`).
fn sealed_hash(text: &str, path: &Path) -> Result<String, NetworkIoError> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let hash = match words[..] {
        [h] => Some(h),
        [h, name] if name.trim_start_matches('*') == META_FILE => Some(h),
        _ => None,
    };
    match hash {
        Some(h) if h.len() == 64 && h.bytes().all(|b| b.is_ascii_hexdigit()) => {
            Ok(h.to_ascii_lowercase())
        }
        _ => Err(NetworkIoError::Meta {
            path: path.to_path_buf(),
            msg: format!(
                "expected the sha256 of {META_FILE}: 64 hex digits, alone or as `sha256sum {META_FILE}` prints them"
            ),
        }),
    }
}

/// `network.toml` must be covered by a hash, as the CSVs are by it: `network.sha256` beside
/// it (what `write_dir` writes), or, in a cache, the artifact's `manifest.toml`, whose
/// `outputs` table holds the sha256 of every file of the artifact.
fn check_meta_hash(dir: &Path, meta_path: &Path, text: &str) -> Result<(), NetworkIoError> {
    let found = sha256_hex(text.as_bytes());
    let io = |path: PathBuf| move |err| NetworkIoError::Io { path, err };
    let sealed = dir.join(META_SHA256);
    let manifest = dir.join("manifest.toml");
    let (expected, by) = if sealed.exists() {
        let t = std::fs::read_to_string(&sealed).map_err(io(sealed.clone()))?;
        (sealed_hash(&t, &sealed)?, sealed)
    } else if manifest.exists() {
        // The one thing this module knows of the cache: an artifact's manifest.toml has an
        // `outputs` table of the sha256 of each file (pipeline::store::Manifest; its other
        // keys are left to it).
        #[derive(Deserialize)]
        struct Outputs {
            outputs: BTreeMap<String, String>,
        }
        let t = std::fs::read_to_string(&manifest).map_err(io(manifest.clone()))?;
        let recorded = toml::from_str::<Outputs>(&t)
            .ok()
            .and_then(|m| m.outputs.get("network.toml").cloned());
        match recorded {
            Some(sha) => (sha, manifest),
            None => return Err(NetworkIoError::Meta {
                path: manifest,
                msg: "expected the cache manifest's `outputs` to record the sha256 of network.toml"
                    .into(),
            }),
        }
    } else {
        return Err(NetworkIoError::Meta {
            path: meta_path.to_path_buf(),
            msg: format!(
                "no hash covers it: expected {META_SHA256} beside it (written by `mikado generate`) or a cache manifest.toml; generate the network again (the same parameters give the same network)"
            ),
        });
    };
    if found != expected {
        return Err(NetworkIoError::Meta {
            path: meta_path.to_path_buf(),
            msg: format!(
                "sha256 is {found}, but {} says {expected}: the file was changed",
                by.display()
            ),
        });
    }
    Ok(())
}

/// Read a network directory written by `write_dir`, checking every value and hash.
pub fn read_dir(dir: &Path) -> Result<StoredNetwork, NetworkIoError> {
    let meta_path = dir.join("network.toml");
    let meta_text = std::fs::read_to_string(&meta_path).map_err(|err| NetworkIoError::Io {
        path: meta_path.clone(),
        err,
    })?;
    let meta: NetworkMeta = toml::from_str(&meta_text).map_err(|e| NetworkIoError::Meta {
        path: meta_path.clone(),
        msg: e.to_string(),
    })?;
    let meta_err = |msg: String| NetworkIoError::Meta {
        path: meta_path.clone(),
        msg,
    };
    if meta.format_version != FORMAT_VERSION {
        return Err(meta_err(format!(
            "format_version {} is not {FORMAT_VERSION}",
            meta.format_version
        )));
    }
    if !(meta.width.is_finite() && meta.width > 0.0) {
        return Err(meta_err(format!(
            "width must be finite and > 0, got {}",
            meta.width
        )));
    }
    if !(meta.length > 0.0 && (meta.l_c * meta.measured_density / meta.length - 1.0).abs() < 1e-9) {
        return Err(meta_err(format!(
            "l_c = {} is not length / measured_density = {} / {}",
            meta.l_c, meta.length, meta.measured_density
        )));
    }
    let w = meta.width;
    let load = |name: &str| -> Result<(PathBuf, String), NetworkIoError> {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).map_err(|err| NetworkIoError::Io {
            path: path.clone(),
            err,
        })?;
        Ok((path, text))
    };
    let check_hash = |path: &Path, name: &str, text: &str| -> Result<(), NetworkIoError> {
        let found = sha256_hex(text.as_bytes());
        let expected = meta
            .sha256
            .get(name)
            .cloned()
            .unwrap_or_else(|| "nothing".into());
        if found != expected {
            return Err(NetworkIoError::Hash {
                path: path.to_path_buf(),
                expected,
                found,
            });
        }
        Ok(())
    };

    let (path, text) = load("nodes.csv")?;
    let mut nodes = Vec::new();
    for_rows(&path, &text, NODES_HEADER, |row| {
        let id: u32 = row.int(0, "node id")?;
        if id as usize != nodes.len() {
            return Err(RowError(format!(
                "expected node id {}, found {id} (ids are 0, 1, 2, ... in order)",
                nodes.len()
            )));
        }
        let x = row.float(1, "x")?;
        let y = row.float(2, "y")?;
        if !(0.0..w).contains(&x) {
            return Err(RowError(format!("x = {x} is outside [0, W = {w})")));
        }
        if !(0.0..=w).contains(&y) {
            return Err(RowError(format!("y = {y} is outside [0, W = {w}]")));
        }
        let role = Role::parse(row.field(3)).ok_or_else(|| {
            RowError(format!(
                "role `{}` is not one of free, bottom, top",
                row.field(3)
            ))
        })?;
        // The plates are the lines y = 0 and y = W: a width in network.toml that is not the
        // plate separation of nodes.csv is refused here.
        match role {
            // A node on a plate line is the plate's: a free one there would not be held.
            Role::Free if y == 0.0 || y == w => {
                return Err(RowError(format!(
                    "a node on a plate (y = {y}) must be that plate's (bottom or top), found free"
                )))
            }
            Role::Bottom if y != 0.0 => {
                return Err(RowError(format!(
                    "a bottom-plate node must have y = 0, found y = {y}"
                )))
            }
            Role::Top if y != w => {
                return Err(RowError(format!(
                    "a top-plate node must have y = W = {w} (network.toml's width), found y = {y}"
                )))
            }
            _ => {}
        }
        nodes.push(Node {
            pos: Vec2::new(x, y),
            role,
        });
        Ok(())
    })?;
    check_hash(&path, "nodes.csv", &text)?;
    let n = nodes.len() as u32;
    let node = |row: &Row, i: usize, what: &str| -> Result<u32, RowError> {
        let id: u32 = row.int(i, what)?;
        if id >= n {
            return Err(RowError(format!(
                "{what} = {id} is not a node id (nodes.csv has {n} nodes)"
            )));
        }
        Ok(id)
    };

    let (path, text) = load("segments.csv")?;
    let mut segments: Vec<Segment> = Vec::new();
    // Each segment by its nodes (the lower id first, the shift from it), with its filament
    // and line: duplicates are refused, and every bend must run along two of them.
    let mut by_nodes: BTreeMap<(u32, u32, i8), (u32, usize, f64)> = BTreeMap::new();
    for_rows(&path, &text, SEGMENTS_HEADER, |row| {
        let s = Segment {
            filament: row.int(0, "filament")?,
            a: node(row, 1, "a")?,
            b: node(row, 2, "b")?,
            shift: row.shift(3, "shift")?,
            rest_length: row.positive(4, "rest_length")?,
        };
        if s.a == s.b {
            return Err(RowError(format!(
                "expected two different nodes a and b, found a = b = {}",
                s.a
            )));
        }
        let (pa, pb) = (nodes[s.a as usize].pos, nodes[s.b as usize].pos);
        let l = Vec2::new(pb.x + f64::from(s.shift) * w - pa.x, pb.y - pa.y).length();
        if (l / s.rest_length - 1.0).abs() > REST_TOLERANCE {
            return Err(RowError(format!(
                "rest_length = {} but nodes {} and {} are {l} apart: the reference state must be stress-free (rest length = distance within {REST_TOLERANCE:e})",
                s.rest_length, s.a, s.b
            )));
        }
        let line = segments.len() + 2;
        if let Some((_, first, _)) = by_nodes.insert(
            segment_key(s.a, s.b, s.shift),
            (s.filament, line, s.rest_length),
        ) {
            return Err(RowError(format!(
                "the segment {} -> {} (shift {}) is already on line {first}",
                s.a, s.b, s.shift
            )));
        }
        segments.push(s);
        Ok(())
    })?;
    check_hash(&path, "segments.csv", &text)?;

    let (path, text) = load("bends.csv")?;
    let mut bends = Vec::new();
    // Each bend by its filament, middle node and outer nodes (in either order): a joint
    // has one bend.
    let mut joints: BTreeMap<(u32, u32, u32, u32), usize> = BTreeMap::new();
    for_rows(&path, &text, BENDS_HEADER, |row| {
        let b = Bend {
            filament: row.int(0, "filament")?,
            a: node(row, 1, "a")?,
            b: node(row, 2, "b")?,
            c: node(row, 3, "c")?,
            shift_ab: row.shift(4, "shift_ab")?,
            shift_bc: row.shift(5, "shift_bc")?,
            rest_length: row.positive(6, "rest_length")?,
            rest_angle: row.float(7, "rest_angle")?,
        };
        let mut lengths = [0.0; 2];
        for (k, (x, y, shift)) in [(b.a, b.b, b.shift_ab), (b.b, b.c, b.shift_bc)]
            .into_iter()
            .enumerate()
        {
            match by_nodes.get(&segment_key(x, y, shift)) {
                Some(&(f, _, l)) if f == b.filament => lengths[k] = l,
                _ => {
                    return Err(RowError(format!(
                        "no segment {x} -> {y} (shift {shift}) of filament {} in segments.csv: a bend joins two consecutive segments of its filament",
                        b.filament
                    )))
                }
            }
        }
        // Derived columns: the bend's length is the mean of its segments' (the length Eq. 2
        // divides by), its rest angle the reference angle between them (0 on a straight
        // filament, the kink at a merged crosslink).
        let mean = 0.5 * (lengths[0] + lengths[1]);
        if (b.rest_length / mean - 1.0).abs() > REST_TOLERANCE {
            return Err(RowError(format!(
                "rest_length = {} but its segments' rest lengths average {mean}: a bend's rest length is the mean of its two segments' (within {REST_TOLERANCE:e})",
                b.rest_length
            )));
        }
        let v = |x: u32, y: u32, shift: i8| {
            let (px, py) = (nodes[x as usize].pos, nodes[y as usize].pos);
            Vec2::new(py.x + f64::from(shift) * w - px.x, py.y - px.y)
        };
        let angle = crate::geom::signed_angle(v(b.a, b.b, b.shift_ab), v(b.b, b.c, b.shift_bc));
        if (b.rest_angle - angle).abs() > ANGLE_TOLERANCE {
            return Err(RowError(format!(
                "rest_angle = {} but its segments meet at {angle} rad in the reference state: the reference state must be free of bending stress (within {ANGLE_TOLERANCE:e} rad)",
                b.rest_angle
            )));
        }
        let line = bends.len() + 2;
        let key = (b.filament, b.b, b.a.min(b.c), b.a.max(b.c));
        if let Some(first) = joints.insert(key, line) {
            return Err(RowError(format!(
                "the bend of filament {} at node {} (between {} and {}) is already on line {first}: a joint has one bend",
                b.filament, b.b, b.a, b.c
            )));
        }
        bends.push(b);
        Ok(())
    })?;
    check_hash(&path, "bends.csv", &text)?;
    // Every free node is on a segment: one on none has no stiffness at all, a singular
    // direction no minimizer can fix (its unknowns have no entry in the Hessian).
    let mut touched = vec![false; nodes.len()];
    for s in &segments {
        touched[s.a as usize] = true;
        touched[s.b as usize] = true;
    }
    if let Some(i) = (0..nodes.len()).find(|&i| nodes[i].role == Role::Free && !touched[i]) {
        return Err(NetworkIoError::Malformed {
            path: dir.join("nodes.csv"),
            line: i as u64 + 2,
            msg: format!(
                "free node {i} is on no segment of segments.csv: it has nothing to hold it"
            ),
        });
    }
    for role in [Role::Bottom, Role::Top] {
        if !nodes.iter().any(|n| n.role == role) {
            return Err(NetworkIoError::Meta {
                path: dir.join("nodes.csv"),
                msg: format!(
                    "no {}-plate node: no filament is held by that plate, so the shear cannot reach the network",
                    role.as_str()
                ),
            });
        }
    }
    if !nodes.iter().any(|n| n.role == Role::Free) {
        return Err(NetworkIoError::Meta {
            path: dir.join("nodes.csv"),
            msg:
                "no free node: the network has nothing to relax (no filament path joins the plates)"
                    .into(),
        });
    }
    let ends = filament_ends(&segments);
    check_joints(&dir.join("bends.csv"), &ends, &joints)?;
    check_midpoints(&meta_path, meta.midpoints, &nodes, segments.len(), &ends)?;

    let net = Network {
        width: w,
        nodes,
        segments,
        bends,
    };
    for (what, got, want) in [
        ("nodes", net.nodes.len() as u64, meta.nodes),
        ("segments", net.segments.len() as u64, meta.segments),
        ("bends", net.bends.len() as u64, meta.bends),
    ] {
        if got != want {
            return Err(meta_err(format!(
                "`{what}` = {want}, but the CSV holds {got}"
            )));
        }
    }
    check_meta_hash(dir, &meta_path, &meta_text)?;
    Ok(StoredNetwork { net, meta })
}

/// How many segments of each filament end at each node: (filament, node) -> count.
fn filament_ends(segments: &[Segment]) -> BTreeMap<(u32, u32), u32> {
    let mut ends: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for s in segments {
        *ends.entry((s.filament, s.a)).or_default() += 1;
        *ends.entry((s.filament, s.b)).or_default() += 1;
    }
    ends
}

/// Every node where two segments of one filament meet is a joint with its bend (Eq. 2
/// acts there): a bend row deleted leaves a hinge the energy does not see.
fn check_joints(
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
fn check_midpoints(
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

/// Largest relative difference between a segment's rest length and the distance of its
/// nodes: the rest lengths are the reference geometry (a stress-free reference state); the
/// shortest round-trip floats of the positions agree with them to ~1e-11.
const REST_TOLERANCE: f64 = 1e-6;

/// Largest difference (rad) between a bend's rest angle and the reference angle between its
/// segments: a straight filament's joints are collinear to round-off (~1e-12 rad for
/// segments down to 1e-4 L), and a merged crosslink's kink is stored as its angle.
const ANGLE_TOLERANCE: f64 = 1e-6;

/// A segment's nodes in a fixed order: the lower id first, the shift measured from it.
fn segment_key(a: u32, b: u32, shift: i8) -> (u32, u32, i8) {
    if a < b {
        (a, b, shift)
    } else {
        (b, a, -shift)
    }
}

/// What is wrong with one record of a network file: reported as the file's
/// [`NetworkIoError::Malformed`] at the record's line.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct RowError(String);

/// One CSV record with typed accessors whose errors say which column and what was expected.
struct Row<'a> {
    rec: &'a csv::StringRecord,
    header: &'a [&'a str],
}

impl Row<'_> {
    fn field(&self, i: usize) -> &str {
        self.rec.get(i).unwrap_or("")
    }
    fn int<T: std::str::FromStr>(&self, i: usize, what: &str) -> Result<T, RowError> {
        let s = self.field(i);
        s.parse().map_err(|_| {
            RowError(format!(
                "column `{}`: expected a non-negative integer ({what}), found `{s}`",
                self.header[i]
            ))
        })
    }
    fn float(&self, i: usize, what: &str) -> Result<f64, RowError> {
        let s = self.field(i);
        let v: f64 = s.parse().map_err(|_| {
            RowError(format!(
                "column `{}`: expected a number ({what}), found `{s}`",
                self.header[i]
            ))
        })?;
        if !v.is_finite() {
            return Err(RowError(format!(
                "column `{}`: expected a finite number ({what}), found `{s}`",
                self.header[i]
            )));
        }
        Ok(v)
    }
    fn positive(&self, i: usize, what: &str) -> Result<f64, RowError> {
        let v = self.float(i, what)?;
        if v <= 0.0 {
            return Err(RowError(format!(
                "column `{}`: expected {what} > 0, found {v}",
                self.header[i]
            )));
        }
        Ok(v)
    }
    fn shift(&self, i: usize, what: &str) -> Result<i8, RowError> {
        let s = self.field(i);
        match s.parse::<i8>() {
            Ok(v) if (-1..=1).contains(&v) => Ok(v),
            _ => Err(RowError(format!(
                "column `{}`: expected {what} in -1, 0, 1, found `{s}`",
                self.header[i]
            ))),
        }
    }
}

/// Parse `text` as CSV with exactly the columns of `header`, calling `f` on each record.
fn for_rows(
    path: &Path,
    text: &str,
    header: &str,
    mut f: impl FnMut(&Row) -> Result<(), RowError>,
) -> Result<(), NetworkIoError> {
    let malformed = |line: u64, msg: String| NetworkIoError::Malformed {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let cols: Vec<&str> = header.split(',').collect();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rec = csv::StringRecord::new();
    let mut first = true;
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                return Err(malformed(line, format!("unreadable CSV: {e}")));
            }
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if first {
            first = false;
            let got: Vec<&str> = rec.iter().collect();
            if got != cols {
                return Err(malformed(
                    line,
                    format!("expected the header `{header}`, found `{}`", got.join(",")),
                ));
            }
            continue;
        }
        if rec.len() != cols.len() {
            return Err(malformed(
                line,
                format!(
                    "expected {} columns ({header}), found {}",
                    cols.len(),
                    rec.len()
                ),
            ));
        }
        f(&Row {
            rec: &rec,
            header: &cols,
        })
        .map_err(|e| malformed(line, e.0))?;
    }
    if first {
        return Err(malformed(
            1,
            format!("empty file: expected the header `{header}`"),
        ));
    }
    Ok(())
}

/// A `generate` artifact that could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Generate(#[from] GenerateError),
    #[error(transparent)]
    Io(#[from] NetworkIoError),
}

/// The `generate` stage's artifact: the network of `p` written into `out`.
pub fn build(p: &GenerateParams, out: &Path) -> Result<String, BuildError> {
    let (net, report) = generate(p)?;
    let meta = NetworkMeta::new(p, &report, &net);
    // No network.sha256 in the cache: the artifact's manifest.toml covers network.toml, and
    // the files stay those of every earlier build of the key.
    write_files(out, &net, &meta)?;
    let (free, _, _) = net.role_counts();
    Ok(format!(
        "L/l_c {:.3}, {} nodes, {} dofs",
        report.measured_density,
        net.nodes.len(),
        2 * free
    ))
}
