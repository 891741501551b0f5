//! What an audit checks without recomputing: the published files against the manifest's
//! hashes, the gallery against the manifest's header, the tool's version, and every entry of
//! the manifest against what its own configuration plans.

use super::{AuditEntry, AuditLine, AuditManifest};
use crate::pipeline::plan::Plan;
use std::collections::BTreeMap;
use std::path::Path;

/// Check the published files (figures, their CSV data and captions, the claims) in `dir`,
/// the manifest's folder, against the hashes the manifest lists for the plot and verify
/// artifacts they were copied from (of `figure`, or all). No recomputation.
pub fn check_published(
    manifest: &AuditManifest,
    dir: &Path,
    figure: Option<&str>,
) -> Vec<AuditLine> {
    manifest
        .artifacts
        .iter()
        .filter(|a| publishes(a))
        .filter(|a| figure.is_none_or(|f| a.figures.iter().any(|g| g == f)))
        .map(|a| {
            let diffs: Vec<String> = a
                .outputs
                .iter()
                .filter_map(|(file, sha)| match publishers(manifest, file) {
                    n if n > 1 => Some(format!(
                        "{file}: {n} entries of the manifest publish it (one is stale)"
                    )),
                    _ => published_difference(dir, file, sha),
                })
                .collect();
            AuditLine {
                stage: "published".into(),
                label: a.label.clone(),
                matched: diffs.is_empty(),
                detail: if diffs.is_empty() {
                    format!("{} files, hashes match", a.outputs.len())
                } else {
                    diffs.join("; ")
                },
            }
        })
        .chain(manifest.gallery.as_ref().map(|sha| {
            // The gallery is written from the captions: while one of them differs from the
            // manifest (its own line says so), the header cannot be told from it.
            let caption_changed = manifest.artifacts.iter().filter(|a| publishes(a)).any(|a| {
                a.outputs.iter().any(|(file, sha)| {
                    file.ends_with(".md") && published_difference(dir, file, sha).is_some()
                })
            });
            let detail = published_difference(dir, "README.md", sha).or_else(|| {
                (!caption_changed)
                    .then(|| header_difference(manifest, dir, sha))
                    .flatten()
            });
            AuditLine {
                stage: "published".into(),
                label: "gallery".into(),
                matched: detail.is_none(),
                detail: detail.unwrap_or_else(|| if caption_changed {
                    "1 file, hash matches; the manifest's header is not checked against it while a caption differs (above)".into()
                } else {
                    "1 file, hash matches; the manifest's profile, description and figures are the ones it was written from".into()
                }),
            }
        }))
        .chain(std::iter::once(entries_line(manifest, figure)))
        .chain(std::iter::once(version_line(manifest)))
        .chain(crate::pipeline::interrupted_publish(dir).map(|detail| AuditLine {
            stage: "published".into(),
            label: "interrupted publish".into(),
            matched: false,
            detail,
        }))
        .collect()
}

/// Every entry of the manifest (of `figure`, or all) against the plan of the manifest's own
/// configuration and figures, which this tool makes without computing anything: each entry's
/// key is a planned artifact's, with that artifact's stage, label and parameters, and its
/// figures among the artifact's; and each planned artifact has its entry. An edited
/// parameter, label, key or configuration, or a deleted entry, shows here: only the output
/// hashes need a recomputation to be trusted.
fn entries_line(manifest: &AuditManifest, figure: Option<&str>) -> AuditLine {
    let line = |matched: bool, detail: String| AuditLine {
        stage: "header".into(),
        label: "entries".into(),
        matched,
        detail,
    };
    let plan = match Plan::new(&manifest.profile, &manifest.config, &manifest.figures) {
        Ok(p) => p,
        Err(e) => {
            return line(
                false,
                format!("the manifest's configuration does not plan with this tool: {e}"),
            )
        }
    };
    let of_figure = |figures: &[String]| figure.is_none_or(|f| figures.iter().any(|g| g == f));
    let planned: BTreeMap<&str, &crate::pipeline::plan::Task> =
        plan.tasks.iter().map(|t| (t.key.as_str(), t)).collect();
    let names: std::collections::BTreeSet<(&str, &str)> = plan
        .tasks
        .iter()
        .map(|t| (t.stage.name(), t.label.as_str()))
        .collect();
    let listed: BTreeMap<&str, &AuditEntry> = manifest
        .artifacts
        .iter()
        .map(|a| (a.key.as_str(), a))
        .collect();
    let mut f = Faults::default();
    let mut split_into: std::collections::BTreeSet<String> = Default::default();
    let mut checked = 0;
    let mut seen: std::collections::BTreeSet<(&str, &str)> = Default::default();
    for a in manifest.artifacts.iter().filter(|a| of_figure(&a.figures)) {
        checked += 1;
        let name = format!("{} {}", a.stage, a.label);
        if !seen.insert((a.stage.as_str(), a.key.as_str())) {
            f.repeated.push(name);
            continue;
        }
        let Some(t) = planned.get(a.key.as_str()) else {
            // The same artifact at another key: the tool's stage versions or canonical
            // parameters moved since the entry was written (a key edited alone reads so too).
            // Or as several artifacts, each its label and more (Figs. 6 and 8, one per kappa
            // since 2026-12-24): the tool plans the same work otherwise.
            let parts: Vec<String> = names
                .iter()
                .filter(|(stage, label)| {
                    *stage == a.stage
                        && label
                            .strip_prefix(a.label.as_str())
                            .is_some_and(|r| r.starts_with(' '))
                })
                .map(|(stage, label)| format!("{stage} {label}"))
                .collect();
            if names.contains(&(a.stage.as_str(), a.label.as_str())) {
                f.moved.push(name);
            } else if !parts.is_empty() {
                f.split.push(name);
                split_into.extend(parts);
            } else {
                f.unplanned.push(name);
            }
            continue;
        };
        let differ = differing_fields(a, t);
        if !differ.is_empty() {
            f.edited.push(format!("{name} ({})", differ.join(", ")));
        }
    }
    // A planned artifact at a key no entry has, unless an entry holds it at its old key.
    for t in plan.tasks.iter().filter(|t| of_figure(&t.figures)) {
        let name = format!("{} {}", t.stage.name(), t.label);
        if !listed.contains_key(t.key.as_str())
            && !f.moved.contains(&name)
            && !split_into.contains(&name)
        {
            f.missing.push(name);
        }
    }
    if f.kinds().iter().all(|(v, _)| v.is_empty()) {
        return line(
            true,
            format!("{checked} entries, each the artifact its configuration plans at its key, none missing"),
        );
    }
    line(false, f.describe(checked))
}

/// Each kind of fault of the entries, with the labels it was found at.
#[derive(Default)]
struct Faults {
    edited: Vec<String>,
    unplanned: Vec<String>,
    missing: Vec<String>,
    moved: Vec<String>,
    split: Vec<String>,
    repeated: Vec<String>,
}

/// The fields of entry `a` that are not those its key is planned with (`t`).
fn differing_fields(a: &AuditEntry, t: &crate::pipeline::plan::Task) -> Vec<&'static str> {
    let mut differ = Vec::new();
    if a.stage != t.stage.name() {
        differ.push("stage");
    }
    if a.label != t.label {
        differ.push("label");
    }
    if a.params != t.params {
        differ.push("params");
    }
    if a.figures.is_empty() || !a.figures.iter().all(|f| t.figures.contains(f)) {
        differ.push("figures");
    }
    differ
}

impl Faults {
    /// Each kind with what it means, in the order the line gives them.
    fn kinds(&self) -> [(&Vec<String>, &'static str); 6] {
        [
            (
                &self.repeated,
                "entries that repeat an earlier entry's stage and key (a manifest lists each artifact once: an entry was copied)",
            ),
            (
                &self.edited,
                "entries whose fields are not those their key is planned with (the entry was edited)",
            ),
            (
                &self.unplanned,
                "entries that the manifest's configuration does not plan (an entry, its key or the configuration was edited)",
            ),
            (
                &self.missing,
                "planned artifacts not in the manifest (a build failed when it was published, or an entry was removed)",
            ),
            (
                &self.moved,
                "entries this tool plans at another key (a stage version moved since they were published: republish with this tool, or audit with the one that wrote them; or the key was edited)",
            ),
            (
                &self.split,
                "entries this tool plans as several artifacts, one per kappa (published before Figs. 6 and 8 were split by kappa: republish with this tool, or audit with the one that wrote them)",
            ),
        ]
    }

    /// The entries line of `checked` entries: each kind found, the first few of its labels
    /// named.
    fn describe(&self, checked: usize) -> String {
        let kinds = self.kinds();
        const SHOWN: usize = 3;
        let parts: Vec<String> = kinds
            .iter()
            .filter(|(v, _)| !v.is_empty())
            .map(|(v, what)| {
                let more = v.len().saturating_sub(SHOWN);
                let mut shown = v[..v.len().min(SHOWN)].join(", ");
                if more > 0 {
                    shown.push_str(&format!(" and {more} more"));
                }
                format!("{} {what}: {shown}", v.len())
            })
            .collect();
        format!("of {checked} entries: {}", parts.join("; "))
    }
}

/// The tool that wrote the manifest against this one: an audit by another version is no
/// audit of it (its stages may plan other keys, its figures other bytes).
fn version_line(manifest: &AuditManifest) -> AuditLine {
    let here = env!("CARGO_PKG_VERSION");
    let matched = manifest.tool_version == here;
    AuditLine {
        stage: "header".into(),
        label: "tool_version".into(),
        matched,
        detail: if matched {
            format!("mikado {here}, this tool")
        } else {
            format!(
                "the manifest says mikado {}, this is mikado {here}: audit with the version that wrote it",
                manifest.tool_version
            )
        },
    }
}

/// Whether the manifest's header (its profile's name and description, its figures) is the
/// one its gallery was written from: the gallery regenerated from them and the folder's
/// captions, against the manifest's hash of it (`sha`, which the published README.md has).
fn header_difference(manifest: &AuditManifest, dir: &Path, sha: &str) -> Option<String> {
    use crate::pipeline::gallery::{caption_file, gallery};
    let caption = |f: &str| std::fs::read_to_string(dir.join(caption_file(f))).ok();
    let text = gallery(
        &manifest.profile,
        &manifest.config.description,
        &manifest.figures,
        &caption,
    );
    (crate::hash::sha256_hex(text.as_bytes()) != sha).then(|| {
        format!(
            "the manifest's header (profile `{}`, its description or its figures) is not the one README.md was written from: the manifest was edited",
            manifest.profile
        )
    })
}

/// Whether the outputs of `a` are copied into the published folder (the figures, their data
/// and captions, the claims).
/// How a published file differs from the manifest's hash of it, if it does.
fn published_difference(dir: &Path, file: &str, sha: &str) -> Option<String> {
    match std::fs::read(dir.join(file)) {
        Err(e) => Some(format!("{file}: cannot be read ({e})")),
        Ok(bytes) if crate::hash::sha256_hex(&bytes) != sha => Some(format!(
            "{file}: sha256 differs from the manifest (the published file was changed)"
        )),
        Ok(_) => None,
    }
}

pub(super) fn publishes(a: &AuditEntry) -> bool {
    a.stage == "plot" || a.stage == "verify"
}

/// How many entries of `manifest` publish `file`.
fn publishers(manifest: &AuditManifest, file: &str) -> usize {
    manifest
        .artifacts
        .iter()
        .filter(|a| publishes(a) && a.outputs.contains_key(file))
        .count()
}
