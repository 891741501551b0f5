//! The manifest's entries against the cache it was made from, where that cache is at hand:
//! the artifact stored at each entry's key must be the one the entry describes (its output
//! hashes and its summary). This reads the cache's own records, computes nothing, and so
//! catches in seconds what only a recomputation would catch without the cache: an output
//! hash or a summary edited in the manifest, with or without the published file.

use super::diff::{timing_free_sha256, timing_free_summary};
use super::{AuditLine, AuditManifest};
use crate::pipeline::store::Store;

/// One line: how many entries (of `figure`, or all) the cache holds at their keys, and every
/// one whose record there disagrees with the entry. None when the cache holds none of them
/// (another machine's manifest, a fresh clone).
pub fn check_against_cache(
    manifest: &AuditManifest,
    figure: Option<&str>,
    cache: &Store,
) -> Option<AuditLine> {
    let mut held = 0;
    let mut faults: Vec<String> = Vec::new();
    let mut rebuilt: std::collections::BTreeSet<String> = Default::default();
    for a in manifest
        .artifacts
        .iter()
        .filter(|a| figure.is_none_or(|f| a.figures.iter().any(|g| g == f)))
    {
        let Some(m) = cache.recorded(&a.stage, &a.key) else {
            continue;
        };
        held += 1;
        let dir = cache.dir(&a.stage, &a.key);
        let mut differ: Vec<String> = Vec::new();
        // The cached copy's hash without its wall-clock fields, for the files that have
        // them (a run's, a benchmark's): what the entry's `content` must say.
        let timing_free = |file: &str| {
            std::fs::read_to_string(dir.join(file))
                .ok()
                .and_then(|t| timing_free_sha256(file, &t))
        };
        let timed = matches!(a.stage.as_str(), "shear" | "bench");
        for (file, sha) in &a.outputs {
            let content_checked = timed && (file.ends_with(".csv") || file.ends_with(".toml"));
            match m.outputs.get(file) {
                None => differ.push(format!("{file} (not in the cache's artifact)")),
                Some(s) if s == sha => {
                    if content_checked && timing_free(file).as_ref() != a.content.get(file) {
                        differ.push(format!("{file} (its timing-free hash)"));
                    }
                }
                // Another build of the same artifact: its wall-clock fields differ, and
                // only they, if the entry's timing-free hash is the copy's (the cache entry
                // was rebuilt since it was published, or the profile recomputed into this
                // cache; or the manifest's hash of the file with wall times was edited,
                // which vouches for nothing the timing-free hash does not). Told, not a
                // fault.
                Some(_) => {
                    let same = a
                        .content
                        .get(file)
                        .is_some_and(|want| timing_free(file).as_ref() == Some(want));
                    if same {
                        rebuilt.insert(format!("{} {}", a.stage, a.label));
                    } else {
                        differ.push(file.clone());
                    }
                }
            }
        }
        if a.content.keys().any(|f| !a.outputs.contains_key(f)) {
            differ.push("a timing-free hash of no output".into());
        }
        if m.outputs.keys().any(|f| !a.outputs.contains_key(f)) {
            differ.push("the list of outputs".into());
        }
        if timing_free_summary(&m.summary) != timing_free_summary(&a.summary) {
            differ.push("summary".into());
        }
        if !differ.is_empty() {
            faults.push(format!("{} {}: {}", a.stage, a.label, differ.join(", ")));
        }
    }
    if held == 0 {
        return None;
    }
    let root = cache.root.display();
    Some(AuditLine {
        stage: "cache".into(),
        label: "entries".into(),
        matched: faults.is_empty(),
        detail: if faults.is_empty() {
            let other = match rebuilt.len() {
                0 => String::new(),
                n => format!("; {n} of them another build (the same content, other wall-clock fields: rebuilt since they were published), e.g. {}", rebuilt.iter().next().expect("one")),
            };
            format!("{held} entries are the artifacts the cache at {root} holds at their keys (hashes and summaries){other}")
        } else {
            const SHOWN: usize = 3;
            let more = faults.len().saturating_sub(SHOWN);
            let mut shown = faults[..faults.len().min(SHOWN)].join("; ");
            if more > 0 {
                shown.push_str(&format!("; and {more} more"));
            }
            format!(
                "{} of the {held} entries the cache at {root} holds differ from its artifact at their key (the manifest or the cache was edited): {shown}",
                faults.len()
            )
        },
    })
}
