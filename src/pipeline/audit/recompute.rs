//! The recomputation: the manifest's artifacts (all, one figure's, or a sample with their
//! inputs) built again in a scratch cache and compared with the manifest, file by file.

use super::diff::{
    csv_difference, is_timing_column, timing_free_sha256, timing_free_summary, toml_difference,
};
use super::{AuditEntry, AuditError, AuditLine, AuditManifest, Sample};
use crate::pipeline::plan::Plan;
use crate::pipeline::store::Store;
use std::collections::BTreeMap;

/// Recompute the manifest's artifacts (of `figure`, or all, or a `sample` of them with
/// their inputs) in `scratch` and compare.
/// `original` is the cache the manifest was made from, if still present (for float
/// differences; without it only hashes are compared).
pub fn audit(
    manifest: &AuditManifest,
    figure: Option<&str>,
    sample: Option<Sample>,
    scratch: &Store,
    original: Option<&Store>,
    jobs: usize,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Vec<AuditLine>, AuditError> {
    let plan = audited_plan(manifest, figure, sample)?;
    let listed: BTreeMap<&str, &AuditEntry> = manifest
        .artifacts
        .iter()
        .map(|a| (a.key.as_str(), a))
        .collect();
    let outcome = crate::pipeline::execute(&plan, scratch, jobs, log);
    let mut lines = Vec::new();
    for (i, (t, m)) in plan.tasks.iter().zip(&outcome.manifests).enumerate() {
        let stage = t.stage.name().to_string();
        let line = |matched: bool, detail: String| AuditLine {
            stage: stage.clone(),
            label: t.label.clone(),
            matched,
            detail,
        };
        let Some(entry) = listed.get(t.key.as_str()) else {
            lines.push(line(false, "not in the manifest: this tool plans another key (a stage version or parameter changed)".into()));
            continue;
        };
        let Some(m) = m else {
            lines.push(line(
                false,
                format!("recomputation failed: {:?}", outcome.fates[i]),
            ));
            continue;
        };
        let copies = Copies {
            new: scratch.dir(&stage, &t.key),
            old: original.map(|o| o.dir(&stage, &t.key)),
        };
        let d = compare(entry, m, &copies);
        let matched = d.list.is_empty();
        let detail = if matched {
            format!("{} files, hashes match", entry.outputs.len())
        } else if d.only_timing {
            format!("only wall-clock timings differ: {}", d.list.join("; "))
        } else {
            d.list.join("; ")
        };
        lines.push(line(matched || d.only_timing, detail));
    }
    Ok(lines)
}

/// The manifest's whole plan, then one figure's part of it (a figure planned alone could
/// take its runs to other windows than the union of the manifest's figures did), then a
/// sample of that.
fn audited_plan(
    manifest: &AuditManifest,
    figure: Option<&str>,
    sample: Option<Sample>,
) -> Result<Plan, AuditError> {
    let plan = Plan::new(&manifest.profile, &manifest.config, &manifest.figures)?;
    if let Some(f) = figure.filter(|f| !manifest.figures.iter().any(|g| g == f)) {
        return Err(AuditError::Figure {
            figure: f.to_string(),
            figures: manifest.figures.join(", "),
        });
    }
    let plan = match figure {
        Some(f) => {
            let mine: Vec<usize> = (0..plan.tasks.len())
                .filter(|&i| plan.tasks[i].figures.iter().any(|g| g == f))
                .collect();
            plan.restricted(&mine)
        }
        None => plan,
    };
    Ok(match sample {
        Some(s) => plan.restricted(&s.pick(plan.tasks.len())),
        None => plan,
    })
}

/// Where an artifact's files are: recomputed, and in the original cache if at hand.
struct Copies {
    new: std::path::PathBuf,
    old: Option<std::path::PathBuf>,
}

/// What differs between an entry and its recomputation, and whether only wall-clock
/// timings do.
struct Differences {
    list: Vec<String>,
    only_timing: bool,
}

impl Differences {
    /// A difference beyond the timings.
    fn real(&mut self, s: String) {
        self.only_timing = false;
        self.list.push(s);
    }
    /// A difference of timing fields only.
    fn timing(&mut self, s: String) {
        self.list.push(s);
    }
}

/// An entry of the manifest against its recomputation's manifest `m`: each file, the
/// timing-free hashes, the summary.
fn compare(
    entry: &AuditEntry,
    m: &crate::pipeline::store::Manifest,
    copies: &Copies,
) -> Differences {
    let mut d = Differences {
        list: Vec::new(),
        only_timing: true,
    };
    for (file, sha) in &entry.outputs {
        match m.outputs.get(file) {
            Some(s) if s == sha => {}
            None => d.real(format!("{file}: not produced")),
            Some(_) => file_difference(&mut d, entry, file, sha, copies),
        }
    }
    // A file with wall-clock fields is the recomputation's up to them only if the entry's
    // timing-free hash of it says so (an edited or deleted one is a difference, though
    // every other value agrees).
    for (file, sha) in &entry.outputs {
        let Some(b) = std::fs::read_to_string(copies.new.join(file))
            .ok()
            .and_then(|b| timing_free_sha256(file, &b))
        else {
            continue;
        };
        if m.outputs.get(file) != Some(sha) && entry.content.get(file) != Some(&b) {
            d.real(format!(
                "{file}: the manifest's timing-free hash of it is not the recomputation's"
            ));
        }
    }
    // The summary is the entry's account of its outputs (steps converged, verdicts
    // counted): it must be the recomputed one's, up to wall-clock times.
    if timing_free_summary(&entry.summary) != timing_free_summary(&m.summary) {
        d.real(format!(
            "summary: the manifest says {:?}, the recomputation {:?}",
            entry.summary, m.summary
        ));
    }
    d
}

/// One file whose recomputed hash is not the manifest's `sha`: column by column (CSV) or
/// key by key (TOML) against the original cache's copy where it is the manifest's, else by
/// the manifest's timing-free hash.
fn file_difference(
    d: &mut Differences,
    entry: &AuditEntry,
    file: &str,
    sha: &str,
    copies: &Copies,
) {
    // The cached copy is evidence only if it is the one the manifest was made from (its
    // hash): a corrupt or other copy is left out, and the manifest alone decides, as on a
    // fresh clone.
    let old_text = copies
        .old
        .as_ref()
        .and_then(|p| std::fs::read_to_string(p.join(file)).ok())
        .filter(|a| crate::hash::sha256_hex(a.as_bytes()) == sha);
    let new_text = std::fs::read_to_string(copies.new.join(file)).ok();
    match (old_text, new_text, file.ends_with(".csv")) {
        (Some(a), Some(b), true) => match csv_difference(&a, &b) {
            // Same content as the cached copy, yet not the manifest's hash: the manifest
            // and the cache disagree.
            Ok(cols) if cols.is_empty() => d.real(format!(
                "{file}: the values of the manifest's copy in other bytes (sha256 {}, the manifest's {})",
                &crate::hash::sha256_hex(b.as_bytes())[..12],
                &sha[..12]
            )),
            Ok(cols) => {
                let parts: Vec<String> = cols
                    .iter()
                    .map(|(c, (x, r))| format!("{c} max |diff| {x:.3e} (relative {r:.3e})"))
                    .collect();
                let text = format!("{file}: {}", parts.join(", "));
                if cols.keys().all(|c| is_timing_column(c)) {
                    d.timing(text)
                } else {
                    d.real(text)
                }
            }
            Err(e) => d.real(format!("{file}: differs ({e})")),
        },
        (Some(a), Some(b), false) if file.ends_with(".toml") => match toml_difference(&a, &b) {
            Ok(keys) if keys.is_empty() => d.timing(format!("{file}: only timing fields differ")),
            Ok(keys) => d.real(format!("{file}: {} differ", keys.join(", "))),
            Err(e) => d.real(format!("{file}: differs ({e})")),
        },
        // No cached copy to compare field by field (an auditor's fresh clone): the
        // manifest's timing-free hash decides.
        (None, Some(b), _) if entry.content.contains_key(file) => {
            if timing_free_sha256(file, &b).as_ref() == entry.content.get(file) {
                d.timing(format!(
                    "{file}: only timing fields differ (the content without them has the manifest's hash)"
                ))
            } else {
                d.real(format!(
                    "{file}: differs from the manifest beyond its timing fields"
                ))
            }
        }
        _ => d.real(format!("{file}: sha256 differs")),
    }
}
