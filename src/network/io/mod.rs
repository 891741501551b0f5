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
use crate::stage::{Built, Stage};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod checks;
mod read;
mod rows;

pub use read::read_dir;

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

impl StoredNetwork {
    /// The network generated again from its own record (`generate` with network.toml's
    /// width, length, target density, seed, midpoints and merge tolerance) is this one, and
    /// so is the record: the check of what no CSV can tell (the seed, the crossings and
    /// merges counted, the merge tolerance). At most a few tenths of a second (W = 7, L = 2,
    /// L/l_c = 60: 0.3 s), so `shear` and `draw` make it on every network they are given.
    pub fn check_regenerates(&self, dir: &Path) -> Result<(), NetworkIoError> {
        let m = &self.meta;
        let p = GenerateParams {
            width: m.width,
            length: m.length,
            density: m.target_density,
            seed: m.seed,
            midpoints: m.midpoints,
            merge_tolerance: m.merge_tolerance,
        };
        let path = dir.join("network.toml");
        let refuse = |msg: String| NetworkIoError::Meta {
            path: path.clone(),
            msg,
        };
        let (net, report) = generate(&p)
            .map_err(|e| refuse(format!("its record does not generate a network: {e}")))?;
        let mut again = NetworkMeta::new(&p, &report, &net);
        again.sha256 = m.sha256.clone();
        if net == self.net && again == *m {
            return Ok(());
        }
        let table = |meta: &NetworkMeta| toml::Table::try_from(meta).unwrap_or_default();
        let (was, now) = (table(m), table(&again));
        let keys: Vec<String> = was
            .iter()
            .filter(|(k, v)| now.get(*k) != Some(*v))
            .map(|(k, v)| match now.get(k) {
                Some(n) => format!("`{k}` = {v}, generating gives {n}"),
                None => format!("`{k}` = {v}"),
            })
            .collect();
        // The same record: the first CSV row that is not the one generating writes.
        fn first_other<T: PartialEq>(file: &str, read: &[T], made: &[T]) -> Option<String> {
            let row = (0..read.len().max(made.len())).find(|&i| read.get(i) != made.get(i))?;
            Some(format!(
                "{file} line {} is not the one generating writes",
                row + 2
            ))
        }
        let what = if keys.is_empty() {
            first_other("nodes.csv", &self.net.nodes, &net.nodes)
                .or_else(|| first_other("segments.csv", &self.net.segments, &net.segments))
                .or_else(|| first_other("bends.csv", &self.net.bends, &net.bends))
                .unwrap_or_else(|| "the same record but another network".to_string())
        } else {
            keys.join("; ")
        };
        Err(refuse(format!(
            "generating again with its own record (seed {}, W = {}, L = {}, L/l_c = {}, {} midpoints, merge tolerance {:e}) gives another network: {what}; network.toml or the CSVs were edited, or the network was made by another version of the generator",
            m.seed, m.width, m.length, m.target_density, m.midpoints, m.merge_tolerance
        )))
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

/// A `generate` artifact that could not be built.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Generate(#[from] GenerateError),
    #[error(transparent)]
    Io(#[from] NetworkIoError),
}

/// The `generate` stage: a network of the seeded model written into its artifact.
pub struct GenerateStage;

impl Stage for GenerateStage {
    const NAME: &'static str = "generate";
    const VERSION: u32 = 2;
    type Params = GenerateParams;
    type Error = BuildError;
    /// The network of `p` written into `out` (no inputs).
    fn build(
        p: &GenerateParams,
        _inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, BuildError> {
        build(p, out)
    }
}

fn build(p: &GenerateParams, out: &Path) -> Result<String, BuildError> {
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
