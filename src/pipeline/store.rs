//! The content-addressed cache: `<root>/<stage>/<key>/` holds an artifact's files and its
//! `manifest.toml` (stage, version, key, parameters, input keys, the sha256 of every output
//! file, timings, tool version). An artifact is built in `<root>/<stage>/.<key>.partial/` and
//! renamed into place when complete, so a reader never sees half an artifact; a present
//! artifact whose files do not match their recorded hashes is reported corrupt and rebuilt.

use crate::hash::{sha256_hex, write_atomic};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const MANIFEST: &str = "manifest.toml";

/// The evidence kept beside each artifact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub stage: String,
    pub version: u32,
    pub key: String,
    pub label: String,
    pub tool_version: String,
    /// The stage's canonical parameters (TOML, in the struct's field order).
    pub params: String,
    /// Keys of the artifacts this one was computed from.
    pub inputs: Vec<String>,
    /// sha256 of each output file, by path relative to the artifact directory.
    pub outputs: BTreeMap<String, String>,
    pub seconds: f64,
    /// One line on how it went (converged steps, failures).
    pub summary: String,
}

/// What the cache holds for a key.
#[derive(Clone, Debug, PartialEq)]
pub enum Lookup {
    Cached(Manifest),
    Missing,
    /// Present but unusable: why.
    Corrupt(String),
}

/// A file where the cache keeps a folder (its root, or a stage's artifacts).
#[derive(Debug, thiserror::Error)]
#[error("{}: a file where the cache keeps a folder (the cache itself, or one stage's artifacts): move it, or give another --cache", .0.display())]
pub struct LayoutError(pub PathBuf);

/// The cache directory.
#[derive(Clone, Debug)]
pub struct Store {
    pub root: PathBuf,
}

/// The key of an artifact: sha256 of the stage name, its version, its canonical parameters
/// and the keys of its inputs.
pub fn artifact_key(stage: &str, version: u32, params: &str, inputs: &[String]) -> String {
    let mut text = format!("stage {stage}\nversion {version}\nparams\n{params}\ninputs\n");
    for k in inputs {
        text.push_str(k);
        text.push('\n');
    }
    sha256_hex(text.as_bytes())
}

/// A folder of the tool's own, found at or above a path (`owned_by_tool`).
#[derive(Clone, Debug, PartialEq)]
pub struct Owned {
    /// The folder: a cache artifact's, a cache's root, or a published folder.
    pub at: PathBuf,
    pub cache_root: bool,
    /// What it is, for a message.
    pub what: String,
}

/// Whose folder `dir` is, if the tool's own: a cache artifact's (its `manifest.toml` names a
/// stage), a cache's root (a stage folder holding artifacts), or a published folder's (its
/// `audit.toml`), at `dir` or above it (from the nearest folder of it that exists). What a
/// command writing a user's files there (a network, a run, a drawing) must refuse: it would
/// change what the cache or the audit vouches for.
pub fn owned_by_tool(dir: &Path) -> Option<Owned> {
    let stages = [
        "generate", "shear", "observe", "collapse", "bench", "plot", "verify",
    ];
    let start = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let start = start.ancestors().find_map(|a| {
        let a = if a.as_os_str().is_empty() {
            Path::new(".")
        } else {
            a
        };
        a.canonicalize().ok()
    })?;
    for d in start.ancestors() {
        let owned = |cache_root: bool, what: String| Owned {
            at: d.to_path_buf(),
            cache_root,
            what: format!("{} is {what}", d.display()),
        };
        if let Ok(text) = std::fs::read_to_string(d.join(MANIFEST)) {
            if let Ok(m) = toml::from_str::<Manifest>(&text) {
                return Some(owned(
                    false,
                    format!("a cache artifact (stage {}, {})", m.stage, m.label),
                ));
            }
        }
        if d.join("audit.toml").is_file() {
            return Some(owned(
                false,
                "a published folder (it holds audit.toml)".into(),
            ));
        }
        let holds_artifacts = |s: &str| {
            std::fs::read_dir(d.join(s))
                .is_ok_and(|mut e| e.any(|e| e.is_ok_and(|e| e.path().join(MANIFEST).is_file())))
        };
        if stages.iter().any(|s| holds_artifacts(s)) {
            return Some(owned(
                true,
                "a cache (its stage folders hold artifacts)".into(),
            ));
        }
    }
    None
}

/// sha256 of every file under `dir` except the manifest, by relative path ('/'-separated).
pub fn hash_tree(dir: &Path) -> std::io::Result<BTreeMap<String, String>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d)? {
            let entry = entry?;
            let path = entry.path();
            if entry.file_type()?.is_dir() {
                stack.push(path);
                continue;
            }
            let rel = path
                .strip_prefix(dir)
                .expect("under dir")
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            if rel == MANIFEST || rel.contains(".tmp.") {
                continue;
            }
            out.insert(rel, sha256_hex(&std::fs::read(&path)?));
        }
    }
    Ok(out)
}

impl Store {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Store { root: root.into() }
    }

    pub fn dir(&self, stage: &str, key: &str) -> PathBuf {
        self.root.join(stage).join(key)
    }

    /// Where an artifact is built before it is committed. Kept across interruptions, so a
    /// long stage can resume from it.
    pub fn partial_dir(&self, stage: &str, key: &str) -> PathBuf {
        self.root.join(stage).join(format!(".{key}.partial"))
    }

    /// The manifest the cache records for an artifact, read without verifying its files
    /// (`lookup` does that): None where there is none or it does not parse or name this key.
    pub fn recorded(&self, stage: &str, key: &str) -> Option<Manifest> {
        let text = std::fs::read_to_string(self.dir(stage, key).join(MANIFEST)).ok()?;
        let m: Manifest = toml::from_str(&text).ok()?;
        (m.key == key && m.stage == stage).then_some(m)
    }

    /// Look up and verify an artifact: its manifest parses, names this key, and every output
    /// file exists with the recorded hash.
    pub fn lookup(&self, stage: &str, key: &str) -> Lookup {
        let dir = self.dir(stage, key);
        if !dir.exists() {
            return Lookup::Missing;
        }
        let mpath = dir.join(MANIFEST);
        let text = match std::fs::read_to_string(&mpath) {
            Ok(t) => t,
            Err(e) => return Lookup::Corrupt(format!("{}: {e}", mpath.display())),
        };
        let m: Manifest = match toml::from_str(&text) {
            Ok(m) => m,
            Err(e) => {
                return Lookup::Corrupt(format!("{}: {}", mpath.display(), e.message()));
            }
        };
        if m.key != key || m.stage != stage {
            return Lookup::Corrupt(format!(
                "{}: records {}/{}, expected {stage}/{key}",
                mpath.display(),
                m.stage,
                m.key
            ));
        }
        let found = match hash_tree(&dir) {
            Ok(h) => h,
            Err(e) => return Lookup::Corrupt(format!("{}: {e}", dir.display())),
        };
        for (file, sha) in &m.outputs {
            match found.get(file) {
                None => return Lookup::Corrupt(format!("{file}: missing")),
                Some(s) if s != sha => {
                    return Lookup::Corrupt(format!(
                        "{file}: sha256 {} differs from the manifest's {}",
                        &s[..12],
                        &sha[..12]
                    ))
                }
                _ => {}
            }
        }
        Lookup::Cached(m)
    }

    /// The cache's layout before anything is built: the root and the place of each of
    /// `stages` in it are folders where they exist (a file there failed every artifact of
    /// the stage with "File exists" on its lock).
    pub fn check_layout(&self, stages: &[&str]) -> Result<(), LayoutError> {
        let places =
            std::iter::once(self.root.clone()).chain(stages.iter().map(|s| self.root.join(s)));
        for p in places {
            if p.exists() && !p.is_dir() {
                return Err(LayoutError(p));
            }
        }
        Ok(())
    }

    /// Hold the artifact's build lock: an exclusive OS lock on `<stage>/.<key>.lock`,
    /// waited for while another process (or a job of a scheduler sharing the cache) builds
    /// the same artifact, and released when the returned file is dropped or the process
    /// dies. The lock file itself stays; it holds nothing.
    pub fn lock(&self, stage: &str, key: &str) -> std::io::Result<std::fs::File> {
        let dir = self.root.join(stage);
        std::fs::create_dir_all(&dir)?;
        let f = crate::hash::lock_file(&dir.join(format!(".{key}.lock")), true)?;
        Ok(f.expect("a waited-for lock is held"))
    }

    /// Record that the artifact `key` of `stage` is the beginning of `lineage` to `points`
    /// strains (`<stage>/.lineage/<lineage>/<points>`, holding the key), so that a longer
    /// run of the same lineage can continue it.
    pub fn record_lineage(
        &self,
        stage: &str,
        lineage: &str,
        points: usize,
        key: &str,
    ) -> std::io::Result<()> {
        let dir = self.root.join(stage).join(".lineage").join(lineage);
        std::fs::create_dir_all(&dir)?;
        // A killed writer's temporary entry (the battery's lin1) goes with the next write.
        crate::hash::remove_dead_temps(&dir, &|_| true)?;
        write_atomic(&dir.join(format!("{points:08}")), key.as_bytes())
    }

    /// The longest cached (and verified) artifact of `lineage` with fewer than `points`
    /// strains: (its strains, its directory).
    pub fn longest_before(
        &self,
        stage: &str,
        lineage: &str,
        points: usize,
    ) -> Option<(usize, PathBuf)> {
        let dir = self.root.join(stage).join(".lineage").join(lineage);
        let mut found: Vec<(usize, String)> = std::fs::read_dir(&dir)
            .ok()?
            .filter_map(|e| {
                let e = e.ok()?;
                let n: usize = e.file_name().to_str()?.parse().ok()?;
                let key = std::fs::read_to_string(e.path()).ok()?;
                (n < points).then(|| (n, key.trim().to_string()))
            })
            .collect();
        found.sort();
        found.into_iter().rev().find_map(|(n, key)| {
            matches!(self.lookup(stage, &key), Lookup::Cached(_))
                .then(|| (n, self.dir(stage, &key)))
        })
    }

    /// Commit a built artifact: hash its files into the manifest, write the manifest, and
    /// rename the partial directory into place (replacing a corrupt one).
    pub fn commit(&self, partial: &Path, mut manifest: Manifest) -> std::io::Result<Manifest> {
        // A killed build's temporary files (`.NAME.tmp.PID`, never outputs) do not go into
        // the cache with it: the artifact's lock is held, so they are nobody's now.
        let mut dirs = vec![partial.to_path_buf()];
        while let Some(d) = dirs.pop() {
            crate::hash::remove_stale_temps(&d, &|_| true)?;
            for e in std::fs::read_dir(&d)? {
                let e = e?;
                if e.file_type()?.is_dir() {
                    dirs.push(e.path());
                }
            }
        }
        manifest.outputs = hash_tree(partial)?;
        let text = toml::to_string(&manifest).map_err(std::io::Error::other)?;
        write_atomic(&partial.join(MANIFEST), text.as_bytes())?;
        let dir = self.dir(&manifest.stage, &manifest.key);
        // What was there is corrupt (it was looked up first): a directory, or a file or link
        // in its place.
        match std::fs::symlink_metadata(&dir) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(&dir)?,
            Ok(_) => std::fs::remove_file(&dir)?,
            Err(_) => {}
        }
        std::fs::rename(partial, &dir)?;
        Ok(manifest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mikado-store-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn manifest(key: &str) -> Manifest {
        Manifest {
            stage: "observe".into(),
            version: 1,
            key: key.into(),
            label: "test".into(),
            tool_version: "0".into(),
            params: "a = 1\n".into(),
            inputs: vec![],
            outputs: BTreeMap::new(),
            seconds: 0.0,
            summary: String::new(),
        }
    }

    #[test]
    fn keys_change_with_every_part() {
        let k = artifact_key("shear", 1, "kappa = 1e-5\n", &["abc".into()]);
        assert_ne!(
            k,
            artifact_key("shear", 2, "kappa = 1e-5\n", &["abc".into()])
        );
        assert_ne!(
            k,
            artifact_key("shear", 1, "kappa = 1e-6\n", &["abc".into()])
        );
        assert_ne!(
            k,
            artifact_key("shear", 1, "kappa = 1e-5\n", &["abd".into()])
        );
        assert_ne!(
            k,
            artifact_key("observe", 1, "kappa = 1e-5\n", &["abc".into()])
        );
        assert_eq!(
            k,
            artifact_key("shear", 1, "kappa = 1e-5\n", &["abc".into()])
        );
    }

    #[test]
    fn a_committed_artifact_is_found_and_an_altered_one_is_corrupt() {
        let store = Store::new(scratch("commit"));
        let key = "k1";
        assert_eq!(store.lookup("observe", key), Lookup::Missing);
        let partial = store.partial_dir("observe", key);
        std::fs::create_dir_all(partial.join("sub")).unwrap();
        std::fs::write(partial.join("a.csv"), "x\n1\n").unwrap();
        std::fs::write(partial.join("sub/b.csv"), "y\n2\n").unwrap();
        // A killed build's temporary files are not taken into the cache.
        std::fs::write(partial.join(".a.csv.tmp.4000001"), "half").unwrap();
        std::fs::write(partial.join("sub/.b.csv.tmp.4000002"), "half").unwrap();
        let m = store.commit(&partial, manifest(key)).unwrap();
        assert_eq!(m.outputs.len(), 2);
        assert!(!partial.exists());
        let dir = store.dir("observe", key);
        assert!(!dir.join(".a.csv.tmp.4000001").exists());
        assert!(!dir.join("sub/.b.csv.tmp.4000002").exists());
        match store.lookup("observe", key) {
            Lookup::Cached(found) => assert_eq!(found, m),
            other => panic!("expected cached, got {other:?}"),
        }
        // Truncate one output: detected by its hash.
        std::fs::write(store.dir("observe", key).join("sub/b.csv"), "y\n").unwrap();
        assert!(matches!(store.lookup("observe", key), Lookup::Corrupt(_)));
        // Remove one: detected too.
        std::fs::remove_file(store.dir("observe", key).join("sub/b.csv")).unwrap();
        assert!(matches!(store.lookup("observe", key), Lookup::Corrupt(_)));
        // A garbled manifest.
        std::fs::write(store.dir("observe", key).join(MANIFEST), "stage = [").unwrap();
        assert!(matches!(store.lookup("observe", key), Lookup::Corrupt(_)));
        // A file where the artifact's directory goes: corrupt, and replaced by a commit.
        std::fs::remove_dir_all(store.dir("observe", key)).unwrap();
        std::fs::write(store.dir("observe", key), "not an artifact").unwrap();
        assert!(matches!(store.lookup("observe", key), Lookup::Corrupt(_)));
        std::fs::create_dir_all(&partial).unwrap();
        std::fs::write(partial.join("a.csv"), "x\n1\n").unwrap();
        store.commit(&partial, manifest(key)).unwrap();
        assert!(matches!(store.lookup("observe", key), Lookup::Cached(_)));
        let _ = std::fs::remove_dir_all(&store.root);
    }
}
