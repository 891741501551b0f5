//! Reading a network directory: every file checked against its hash (network.toml's CSV
//! hashes, network.sha256 or the cache manifest's record of network.toml), every row parsed
//! strictly, and the network's invariants checked (`checks.rs`) before it is returned.

use super::checks::*;
use super::rows::*;
use super::*;

/// The hash `network.sha256` holds: 64 hex digits alone (what `write_dir` writes) or as
/// `sha256sum network.toml` prints them (`HASH  network.toml`, `HASH *network.toml`).
pub(super) fn sealed_hash(text: &str, path: &Path) -> Result<String, NetworkIoError> {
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
/// `outputs` table holds the sha256 of every file of the artifact (and so must agree with
/// network.toml's hashes of the CSVs: `csv_hashes`).
pub(super) fn check_meta_hash(
    dir: &Path,
    meta_path: &Path,
    text: &str,
    csv_hashes: &BTreeMap<String, String>,
) -> Result<(), NetworkIoError> {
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
        let outputs = toml::from_str::<Outputs>(&t).ok().map(|m| m.outputs);
        // The manifest's record of each CSV is network.toml's: an entry edited alone is
        // refused, as the store would refuse it.
        for (name, sha) in outputs.iter().flatten() {
            if let Some(own) = csv_hashes.get(name).filter(|own| *own != sha) {
                return Err(NetworkIoError::Meta {
                    path: manifest.clone(),
                    msg: format!(
                        "its outputs record {name} as sha256 {sha}, but network.toml as {own}: the manifest was edited"
                    ),
                });
            }
        }
        let recorded = outputs.and_then(|o| o.get("network.toml").cloned());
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

/// Read a network directory written by `write_dir`, checking every value and hash: its
/// network.toml, each CSV in turn (rows, then its hash), the network's invariants, and last
/// the hash that covers network.toml.
pub fn read_dir(dir: &Path) -> Result<StoredNetwork, NetworkIoError> {
    let meta_path = dir.join("network.toml");
    let (meta, meta_text) = read_meta(&meta_path)?;
    let files = Files { dir, meta: &meta };
    let nodes = read_nodes(&files)?;
    let (segments, by_nodes) = read_segments(&files, &nodes)?;
    let (bends, joints) = read_bends(&files, &nodes, &by_nodes)?;
    check_held(dir, &nodes, &segments)?;
    let ends = filament_ends(&segments);
    check_joints(&dir.join("bends.csv"), &ends, &joints)?;
    check_midpoints(&meta_path, meta.midpoints, &nodes, segments.len(), &ends)?;
    check_counts(&meta_path, &meta, &ends)?;

    let net = Network {
        width: meta.width,
        nodes,
        segments,
        bends,
    };
    // The shortest rest length, written from the same segments: exact. (The generation's
    // other records, `seed`, `crossings`, `merges` and `merge_tolerance`, enter no
    // computation and are told only by generating again: `check_regenerates`, which
    // `shear` and `draw` make.)
    let shortest = net.shortest_segment();
    if shortest.to_bits() != meta.shortest_segment.to_bits() {
        return Err(NetworkIoError::Meta {
            path: meta_path.clone(),
            msg: format!(
                "`shortest_segment` = {:e}, but the shortest rest length in segments.csv is {shortest:e}",
                meta.shortest_segment
            ),
        });
    }
    for (what, got, want) in [
        ("nodes", net.nodes.len() as u64, meta.nodes),
        ("segments", net.segments.len() as u64, meta.segments),
        ("bends", net.bends.len() as u64, meta.bends),
    ] {
        if got != want {
            return Err(NetworkIoError::Meta {
                path: meta_path.clone(),
                msg: format!("`{what}` = {want}, but the CSV holds {got}"),
            });
        }
    }
    check_meta_hash(dir, &meta_path, &meta_text, &meta.sha256)?;
    Ok(StoredNetwork { net, meta })
}

/// network.toml, parsed, with the checks that need no CSV: its format version, a positive
/// width, and l_c = length / measured_density. Also its text, for the hash that covers it.
fn read_meta(meta_path: &Path) -> Result<(NetworkMeta, String), NetworkIoError> {
    let meta_text = std::fs::read_to_string(meta_path).map_err(|err| NetworkIoError::Io {
        path: meta_path.to_path_buf(),
        err,
    })?;
    let meta: NetworkMeta = toml::from_str(&meta_text).map_err(|e| NetworkIoError::Meta {
        path: meta_path.to_path_buf(),
        msg: e.to_string(),
    })?;
    let meta_err = |msg: String| NetworkIoError::Meta {
        path: meta_path.to_path_buf(),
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
    Ok((meta, meta_text))
}

/// The CSV files of a network directory and the hashes network.toml records for them.
struct Files<'a> {
    dir: &'a Path,
    meta: &'a NetworkMeta,
}

impl Files<'_> {
    /// The text of file `name` of the directory, and its path.
    fn load(&self, name: &str) -> Result<(PathBuf, String), NetworkIoError> {
        let path = self.dir.join(name);
        let text = std::fs::read_to_string(&path).map_err(|err| NetworkIoError::Io {
            path: path.clone(),
            err,
        })?;
        Ok((path, text))
    }

    /// `text` (of `path`) has the sha256 network.toml records for `name`.
    fn check_hash(&self, path: &Path, name: &str, text: &str) -> Result<(), NetworkIoError> {
        let found = sha256_hex(text.as_bytes());
        let expected = self
            .meta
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
    }
}

/// A node id of column `i`, one of the `n` nodes of nodes.csv.
fn node_id(row: &Row, i: usize, what: &str, n: usize) -> Result<u32, RowError> {
    let id: u32 = row.int(i, what)?;
    if id as usize >= n {
        return Err(RowError(format!(
            "{what} = {id} is not a node id (nodes.csv has {n} nodes)"
        )));
    }
    Ok(id)
}

/// nodes.csv: ids in order, positions inside the cell, each plate node on its plate line.
fn read_nodes(files: &Files) -> Result<Vec<Node>, NetworkIoError> {
    let w = files.meta.width;
    let (path, text) = files.load("nodes.csv")?;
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
    files.check_hash(&path, "nodes.csv", &text)?;
    Ok(nodes)
}

/// Each segment by its nodes (the lower id first, the shift from it): its filament, line
/// and rest length.
type SegmentsByNodes = BTreeMap<(u32, u32, i8), (u32, usize, f64)>;

/// segments.csv: two different nodes each, stress-free (rest length = distance), no
/// duplicate; and the segments by their nodes, along which every bend must run.
fn read_segments(
    files: &Files,
    nodes: &[Node],
) -> Result<(Vec<Segment>, SegmentsByNodes), NetworkIoError> {
    let w = files.meta.width;
    let n = nodes.len();
    let node = |row: &Row, i: usize, what: &str| node_id(row, i, what, n);
    let (path, text) = files.load("segments.csv")?;
    let mut segments: Vec<Segment> = Vec::new();
    // Each segment by its nodes (the lower id first, the shift from it), with its filament
    // and line: duplicates are refused, and every bend must run along two of them.
    let mut by_nodes: SegmentsByNodes = BTreeMap::new();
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
    files.check_hash(&path, "segments.csv", &text)?;
    Ok((segments, by_nodes))
}

/// Each bend by its filament, middle node and outer nodes (the lower id first).
type Joints = BTreeMap<(u32, u32, u32, u32), usize>;

/// bends.csv: along two consecutive segments of its filament, its rest length and angle
/// those of the reference state, one bend per joint; and the bends by their joints.
fn read_bends(
    files: &Files,
    nodes: &[Node],
    by_nodes: &SegmentsByNodes,
) -> Result<(Vec<Bend>, Joints), NetworkIoError> {
    let w = files.meta.width;
    let n = nodes.len();
    let node = |row: &Row, i: usize, what: &str| node_id(row, i, what, n);
    let (path, text) = files.load("bends.csv")?;
    let mut bends = Vec::new();
    // Each bend by its filament, middle node and outer nodes (in either order): a joint
    // has one bend.
    let mut joints: Joints = BTreeMap::new();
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
    files.check_hash(&path, "bends.csv", &text)?;
    Ok((bends, joints))
}

/// Every free node on a segment, both plates and the free nodes present.
fn check_held(dir: &Path, nodes: &[Node], segments: &[Segment]) -> Result<(), NetworkIoError> {
    // Every free node is on a segment: one on none has no stiffness at all, a singular
    // direction no minimizer can fix (its unknowns have no entry in the Hessian).
    let mut touched = vec![false; nodes.len()];
    for s in segments {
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
    Ok(())
}
