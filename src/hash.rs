//! Content hashes (sha256, lower-case hex) and atomic file writes.

use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::Path;

/// sha256 of `bytes` as 64 lower-case hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then renamed
/// over the target, so a reader never sees a half-written file. No fsync: it cost 0.5 s of
/// the 1.1 s of writing a W = 7, L/l_c = 60 network, and what it guards against (a power
/// loss between write-back and rename) is caught anyway by the sha256 every reader checks.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes))
        .and_then(|_| std::fs::rename(&tmp, path));
    if written.is_err() {
        // Nothing left behind: the temporary file goes with the failure (a full disk, a
        // directory where the file goes).
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Remove the temporary files `write_atomic` leaves when it is killed between its write and
/// its rename (`.NAME.tmp.PID`) in `dir`, where `of(NAME)` says the file is the caller's
/// and the PID is not this process's. Only under a lock that keeps every other writer of
/// those files away (a run's, an artifact's): a live writer's temporary file has its PID too.
pub fn remove_stale_temps(dir: &Path, of: &dyn Fn(&str) -> bool) -> std::io::Result<usize> {
    remove_temps(dir, of, &|_| true)
}

/// `remove_stale_temps` where no lock keeps other writers away: only the temporary files of
/// processes that are gone (a killed `generate`, a killed lineage write).
pub fn remove_dead_temps(dir: &Path, of: &dyn Fn(&str) -> bool) -> std::io::Result<usize> {
    remove_temps(dir, of, &process_gone)
}

/// Whether process `pid` is gone: true only where /proc says so (on a system without /proc
/// every process counts as alive, and nothing is removed for it).
pub fn process_gone(pid: &str) -> bool {
    Path::new("/proc/self").exists() && !Path::new("/proc").join(pid).exists()
}

fn remove_temps(
    dir: &Path,
    of: &dyn Fn(&str) -> bool,
    gone: &dyn Fn(&str) -> bool,
) -> std::io::Result<usize> {
    let own = std::process::id().to_string();
    let mut removed = 0;
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((target, pid)) = name.strip_prefix('.').and_then(|n| n.rsplit_once(".tmp."))
        else {
            continue;
        };
        let stale = !pid.is_empty()
            && pid.chars().all(|c| c.is_ascii_digit())
            && pid != own
            && of(target)
            && gone(pid);
        if stale && entry.file_type()?.is_file() {
            std::fs::remove_file(entry.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// An exclusive OS lock on `path` (created if missing and never removed: it holds nothing),
/// held for as long as the returned file lives and released when the process dies. `wait`:
/// block until it is free; otherwise `None` while another process holds it.
pub fn lock_file(path: &Path, wait: bool) -> std::io::Result<Option<std::fs::File>> {
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)?;
    if wait {
        f.lock()?;
        return Ok(Some(f));
    }
    match f.try_lock() {
        Ok(()) => Ok(Some(f)),
        Err(std::fs::TryLockError::WouldBlock) => Ok(None),
        Err(std::fs::TryLockError::Error(e)) => Err(e),
    }
}

/// A file (a CSV table, a TOML record) that could not be written or read: the file, the line
/// (counted from 1, a CSV header included) where known, and what went wrong.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {msg}", path.display(), line.map_or(String::new(), |l| format!(": line {l}")))]
pub struct FileError {
    pub path: std::path::PathBuf,
    pub line: Option<usize>,
    pub msg: String,
}

fn file_err(path: &Path, line: Option<usize>) -> impl FnOnce(String) -> FileError + '_ {
    move |msg| FileError {
        path: path.to_path_buf(),
        line,
        msg,
    }
}

/// Serialize `v` as TOML to `path`, atomically.
pub fn write_toml<T: serde::Serialize>(path: &Path, v: &T) -> Result<(), FileError> {
    let text = toml::to_string(v).map_err(|e| file_err(path, None)(e.to_string()))?;
    write_atomic(path, text.as_bytes()).map_err(|e| file_err(path, None)(e.to_string()))
}

/// Read the TOML record at `path` (toml's message names the line and the key).
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, FileError> {
    let text = std::fs::read_to_string(path).map_err(|e| file_err(path, None)(e.to_string()))?;
    toml::from_str(&text).map_err(|e| file_err(path, None)(e.to_string().trim_end().to_string()))
}

/// Serialize `rows` as CSV (header from the struct) to `path`, atomically.
pub fn write_rows<T: serde::Serialize>(path: &Path, rows: &[T]) -> Result<(), FileError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for (i, r) in rows.iter().enumerate() {
        w.serialize(r)
            .map_err(|e| file_err(path, Some(i + 2))(e.to_string()))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| file_err(path, None)(e.to_string()))?;
    write_atomic(path, &bytes).map_err(|e| file_err(path, None)(e.to_string()))
}

/// Read the CSV rows of `path`, naming the line of a bad one.
pub fn read_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, FileError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| file_err(path, None)(e.to_string()))?;
    let mut rows = Vec::new();
    for (i, row) in r.deserialize().enumerate() {
        rows.push(row.map_err(|e| file_err(path, Some(i + 2))(e.to_string()))?);
    }
    Ok(rows)
}
