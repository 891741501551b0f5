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
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
    }
    std::fs::rename(&tmp, path)
}
