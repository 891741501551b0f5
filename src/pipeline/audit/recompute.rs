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
    // The manifest's whole plan, then one figure's part of it: a figure planned alone could
    // take its runs to other windows than the union of the manifest's figures did.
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
    let plan = match sample {
        Some(s) => plan.restricted(&s.pick(plan.tasks.len())),
        None => plan,
    };
    let listed: BTreeMap<&str, &AuditEntry> = manifest
        .artifacts
        .iter()
        .map(|a| (a.key.as_str(), a))
        .collect();
    let outcome = crate::pipeline::execute(&plan, scratch, jobs, log);
    let mut lines = Vec::new();
    for (i, (t, m)) in plan.tasks.iter().zip(&outcome.manifests).enumerate() {
        let stage = t.stage.name().to_string();
        let Some(entry) = listed.get(t.key.as_str()) else {
            lines.push(AuditLine {
                stage,
                label: t.label.clone(),
                matched: false,
                detail: "not in the manifest: this tool plans another key (a stage version or parameter changed)".into(),
            });
            continue;
        };
        let Some(m) = m else {
            lines.push(AuditLine {
                stage,
                label: t.label.clone(),
                matched: false,
                detail: format!("recomputation failed: {:?}", outcome.fates[i]),
            });
            continue;
        };
        let mut diffs = Vec::new();
        let mut only_timing = true;
        for (file, sha) in &entry.outputs {
            match m.outputs.get(file) {
                Some(s) if s == sha => {}
                None => {
                    only_timing = false;
                    diffs.push(format!("{file}: not produced"));
                }
                Some(_) => {
                    let new = scratch.dir(&stage, &t.key).join(file);
                    // The cached copy is evidence only if it is the one the manifest was
                    // made from (its hash): a corrupt or other copy is left out, and the
                    // manifest alone decides, as on a fresh clone.
                    let old = original.map(|o| o.dir(&stage, &t.key).join(file));
                    let old_text = old
                        .and_then(|p| std::fs::read_to_string(p).ok())
                        .filter(|a| &crate::hash::sha256_hex(a.as_bytes()) == sha);
                    let new_text = std::fs::read_to_string(&new).ok();
                    match (old_text, new_text, file.ends_with(".csv")) {
                        (Some(a), Some(b), true) => match csv_difference(&a, &b) {
                            Ok(cols) if cols.is_empty() => {
                                // Same content as the cached copy, yet not the manifest's
                                // hash: the manifest and the cache disagree.
                                only_timing = false;
                                diffs.push(format!(
                                    "{file}: the values of the manifest's copy in other bytes (sha256 {}, the manifest's {})",
                                    &crate::hash::sha256_hex(b.as_bytes())[..12],
                                    &sha[..12]
                                ));
                            }
                            Ok(cols) => {
                                let parts: Vec<String> = cols
                                    .iter()
                                    .map(|(c, (d, r))| {
                                        if !is_timing_column(c) {
                                            only_timing = false;
                                        }
                                        format!("{c} max |diff| {d:.3e} (relative {r:.3e})")
                                    })
                                    .collect();
                                diffs.push(format!("{file}: {}", parts.join(", ")));
                            }
                            Err(e) => {
                                only_timing = false;
                                diffs.push(format!("{file}: differs ({e})"));
                            }
                        },
                        (Some(a), Some(b), false) if file.ends_with(".toml") => {
                            match toml_difference(&a, &b) {
                                Ok(keys) if keys.is_empty() => {
                                    diffs.push(format!("{file}: only timing fields differ"));
                                }
                                Ok(keys) => {
                                    only_timing = false;
                                    diffs.push(format!("{file}: {} differ", keys.join(", ")));
                                }
                                Err(e) => {
                                    only_timing = false;
                                    diffs.push(format!("{file}: differs ({e})"));
                                }
                            }
                        }
                        // No cached copy to compare field by field (an auditor's fresh
                        // clone): the manifest's timing-free hash decides.
                        (None, Some(b), _) if entry.content.contains_key(file) => {
                            if timing_free_sha256(file, &b).as_ref() == entry.content.get(file) {
                                diffs.push(format!(
                                    "{file}: only timing fields differ (the content without them has the manifest's hash)"
                                ));
                            } else {
                                only_timing = false;
                                diffs.push(format!(
                                    "{file}: differs from the manifest beyond its timing fields"
                                ));
                            }
                        }
                        _ => {
                            only_timing = false;
                            diffs.push(format!("{file}: sha256 differs"));
                        }
                    }
                }
            }
        }
        // A file with wall-clock fields is the recomputation's up to them only if the
        // entry's timing-free hash of it says so (an edited or deleted one is a difference,
        // though every other value agrees).
        for (file, sha) in &entry.outputs {
            let Some(b) = std::fs::read_to_string(scratch.dir(&stage, &t.key).join(file))
                .ok()
                .and_then(|b| timing_free_sha256(file, &b))
            else {
                continue;
            };
            if m.outputs.get(file) != Some(sha) && entry.content.get(file) != Some(&b) {
                only_timing = false;
                diffs.push(format!(
                    "{file}: the manifest's timing-free hash of it is not the recomputation's"
                ));
            }
        }
        // The summary is the entry's account of its outputs (steps converged, verdicts
        // counted): it must be the recomputed one's, up to wall-clock times.
        if timing_free_summary(&entry.summary) != timing_free_summary(&m.summary) {
            only_timing = false;
            diffs.push(format!(
                "summary: the manifest says {:?}, the recomputation {:?}",
                entry.summary, m.summary
            ));
        }
        let matched = diffs.is_empty();
        let detail = if matched {
            format!("{} files, hashes match", entry.outputs.len())
        } else if only_timing {
            format!("only wall-clock timings differ: {}", diffs.join("; "))
        } else {
            diffs.join("; ")
        };
        lines.push(AuditLine {
            stage,
            label: t.label.clone(),
            matched: matched || only_timing,
            detail,
        });
    }
    Ok(lines)
}
