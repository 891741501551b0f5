//! The audit manifest written beside the figures (profile, seeds, parameters, tool version,
//! the key and output hashes of every artifact) and `mikado audit`, which recomputes the
//! listed artifacts from the seeds in a scratch cache and compares them file by file.

use super::config::Profile;
use super::plan::Plan;
use super::store::Store;
use super::Outcome;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditEntry {
    pub stage: String,
    pub key: String,
    pub label: String,
    pub figures: Vec<String>,
    pub params: String,
    pub summary: String,
    pub outputs: BTreeMap<String, String>,
    /// For each output that records wall-clock times: the sha256 of its content with those
    /// fields blanked (`timing_free_sha256`), so that an auditor without the original cache
    /// can tell a recomputation that differs in its timings alone.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub content: BTreeMap<String, String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditManifest {
    pub profile: String,
    pub tool_version: String,
    pub figures: Vec<String>,
    /// The profile the figures were computed with (seeds and every parameter).
    pub config: Profile,
    pub artifacts: Vec<AuditEntry>,
    /// The sha256 of the folder's gallery, `README.md` (written with the figures, from their
    /// captions and the claims table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gallery: Option<String>,
}

impl AuditManifest {
    /// The manifest of `outcome`, whose artifacts are in `store`.
    pub fn new(
        name: &str,
        profile: &Profile,
        plan: &Plan,
        outcome: &Outcome,
        store: &Store,
    ) -> Self {
        let artifacts = plan
            .tasks
            .iter()
            .zip(&outcome.manifests)
            .filter_map(|(t, m)| {
                let m = m.as_ref()?;
                let dir = store.dir(t.stage.name(), &m.key);
                let content = m
                    .outputs
                    .keys()
                    .filter_map(|f| {
                        let text = std::fs::read_to_string(dir.join(f)).ok()?;
                        Some((f.clone(), timing_free_sha256(f, &text)?))
                    })
                    .collect();
                Some(AuditEntry {
                    stage: t.stage.name().to_string(),
                    key: t.key.clone(),
                    label: t.label.clone(),
                    figures: t.figures.clone(),
                    params: t.params.clone(),
                    summary: m.summary.clone(),
                    outputs: m.outputs.clone(),
                    content,
                })
            })
            .collect();
        AuditManifest {
            profile: name.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            figures: plan.figures.clone(),
            config: profile.clone(),
            artifacts,
            gallery: None,
        }
    }

    pub fn load(path: &Path) -> Result<Self, crate::hash::FileError> {
        crate::hash::read_toml(path)
    }

    /// This manifest with `new` published over it: where both describe the same profile and
    /// configuration, the figures of both (each artifact once, `new`'s entry where both have
    /// it); otherwise `new` alone (`check_publish` refuses a run that would so leave
    /// figures unaudited).
    pub fn merged(self, new: AuditManifest) -> AuditManifest {
        if self.profile != new.profile || self.config != new.config {
            return new;
        }
        let mut figures = self.figures;
        for f in &new.figures {
            if !figures.contains(f) {
                figures.push(f.clone());
            }
        }
        let fresh: std::collections::BTreeSet<&str> =
            new.artifacts.iter().map(|a| a.key.as_str()).collect();
        // The old entries that a figure not redrawn now still needs; an old entry of redrawn
        // figures only, that the new plan no longer has (another stage version), is gone with
        // their files.
        // A published file has one entry: an old one that published a file this run
        // publishes again describes a file that is no longer there.
        let republished: std::collections::BTreeSet<&str> = new
            .artifacts
            .iter()
            .filter(|a| publishes(a))
            .flat_map(|a| a.outputs.keys().map(String::as_str))
            .collect();
        let mut artifacts: Vec<AuditEntry> = self
            .artifacts
            .into_iter()
            .filter(|a| !fresh.contains(a.key.as_str()))
            .filter(|a| a.figures.iter().any(|f| !new.figures.contains(f)))
            .filter(|a| {
                !publishes(a) || a.outputs.keys().all(|f| !republished.contains(f.as_str()))
            })
            .collect();
        artifacts.extend(new.artifacts);
        AuditManifest {
            figures,
            artifacts,
            ..new
        }
    }
}

/// Why two files could not be compared value by value: they differ in shape or in a cell
/// that is not a number (the audit reports such a file as changed).
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    #[error(transparent)]
    Csv(#[from] csv::Error),
    #[error(transparent)]
    Toml(#[from] toml::de::Error),
    #[error("{0} lines against {1}")]
    Lines(usize, usize),
    #[error("line {line}: {a} cells against {b}")]
    Cells { line: usize, a: usize, b: usize },
    #[error("line {line}, column {column}: {a:?} against {b:?}")]
    Cell {
        line: usize,
        column: String,
        a: String,
        b: String,
    },
}

/// An audit that could not start.
#[derive(Debug, thiserror::Error)]
pub enum AuditError {
    /// The manifest's configuration does not plan (this tool refuses it).
    #[error(transparent)]
    Plan(#[from] super::plan::PlanError),
    #[error("--figure {figure}: expected a figure of the manifest ({figures}), got one it does not list")]
    Figure { figure: String, figures: String },
}

/// The largest difference between two CSV files of the same shape: per column name, the
/// largest |a - b| and |a - b| / max(|a|, |b|); cells that are not numbers must be equal.
pub fn csv_difference(a: &str, b: &str) -> Result<BTreeMap<String, (f64, f64)>, DiffError> {
    // Parsed as CSV (quoted labels with commas are one cell), so a difference is reported
    // under its own column.
    let records = |text: &str| -> Result<Vec<csv::StringRecord>, csv::Error> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes())
            .records()
            .collect()
    };
    let (ra, rb) = (records(a)?, records(b)?);
    if ra.len() != rb.len() {
        return Err(DiffError::Lines(ra.len(), rb.len()));
    }
    let header: Vec<String> = ra
        .first()
        .map(|h| h.iter().map(String::from).collect())
        .unwrap_or_default();
    let mut out: BTreeMap<String, (f64, f64)> = BTreeMap::new();
    for (n, (x, y)) in ra.iter().zip(&rb).enumerate().skip(1) {
        if x.len() != y.len() {
            return Err(DiffError::Cells {
                line: n + 1,
                a: x.len(),
                b: y.len(),
            });
        }
        for (c, (p, q)) in x.iter().zip(y.iter()).enumerate() {
            if p == q {
                continue;
            }
            let name = header.get(c).cloned().unwrap_or_else(|| "?".into());
            match (p.parse::<f64>(), q.parse::<f64>()) {
                (Ok(u), Ok(v)) => {
                    let d = (u - v).abs();
                    let r = d / u.abs().max(v.abs()).max(f64::MIN_POSITIVE);
                    let e = out.entry(name).or_insert((0.0, 0.0));
                    e.0 = e.0.max(d);
                    e.1 = e.1.max(r);
                }
                _ => {
                    return Err(DiffError::Cell {
                        line: n + 1,
                        column: name,
                        a: p.to_string(),
                        b: q.to_string(),
                    })
                }
            }
        }
    }
    Ok(out)
}

/// One artifact's audit verdict.
#[derive(Clone, Debug)]
pub struct AuditLine {
    pub stage: String,
    pub label: String,
    pub matched: bool,
    pub detail: String,
}

/// The fields that hold wall-clock times, and only they, may differ between two runs: CSV
/// columns and TOML keys of these names (`seconds` of a run's steps in run.csv, of the
/// benchmark rows in bench.csv and fig6_seconds.csv, and their sums in run.toml).
pub const TIMING_FIELDS: [&str; 1] = ["seconds"];

/// The sha256 of a CSV or TOML file's content with its wall-clock fields (`TIMING_FIELDS`)
/// blanked: CSV cells of those columns emptied, TOML keys of those names removed at any
/// depth. None where the file has no such field (its own sha256 then says everything).
pub fn timing_free_sha256(name: &str, text: &str) -> Option<String> {
    let canonical = if name.ends_with(".csv") {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes());
        let mut records = r.records();
        let header = records.next()?.ok()?;
        let timing: Vec<usize> = (0..header.len())
            .filter(|&i| is_timing_column(&header[i]))
            .collect();
        if timing.is_empty() {
            return None;
        }
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&header).ok()?;
        for rec in records {
            let rec = rec.ok()?;
            let cells: Vec<&str> = (0..rec.len())
                .map(|i| if timing.contains(&i) { "" } else { &rec[i] })
                .collect();
            w.write_record(&cells).ok()?;
        }
        w.into_inner().ok()?
    } else if name.ends_with(".toml") {
        fn strip(v: &mut toml::Value) -> bool {
            let mut any = false;
            match v {
                toml::Value::Table(t) => {
                    let before = t.len();
                    t.retain(|k, _| !is_timing_column(k));
                    any |= t.len() != before;
                    for (_, x) in t.iter_mut() {
                        any |= strip(x);
                    }
                }
                toml::Value::Array(a) => {
                    for x in a {
                        any |= strip(x);
                    }
                }
                _ => {}
            }
            any
        }
        let mut v: toml::Value = toml::from_str(text).ok()?;
        if !strip(&mut v) {
            return None;
        }
        toml::to_string(&v).ok()?.into_bytes()
    } else {
        return None;
    };
    Some(crate::hash::sha256_hex(&canonical))
}

/// Whether a CSV column or TOML key holds a wall-clock time (`TIMING_FIELDS`).
pub fn is_timing_column(name: &str) -> bool {
    TIMING_FIELDS.contains(&name)
}

/// The keys (dotted paths) at which two TOML documents differ, timing fields left out;
/// Err if either does not parse.
pub fn toml_difference(a: &str, b: &str) -> Result<Vec<String>, DiffError> {
    fn walk(path: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
        match (a, b) {
            (toml::Value::Table(x), toml::Value::Table(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    if is_timing_column(k) {
                        continue;
                    }
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    match (x.get(k), y.get(k)) {
                        (Some(u), Some(v)) => walk(&p, u, v, out),
                        _ => out.push(p),
                    }
                }
            }
            _ if a == b => {}
            _ => out.push(path.to_string()),
        }
    }
    let pa: toml::Value = toml::from_str(a)?;
    let pb: toml::Value = toml::from_str(b)?;
    let mut out = Vec::new();
    walk("", &pa, &pb, &mut out);
    Ok(out)
}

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
            let detail = published_difference(dir, "README.md", sha)
                .or_else(|| header_difference(manifest, dir, sha));
            AuditLine {
                stage: "published".into(),
                label: "gallery".into(),
                matched: detail.is_none(),
                detail: detail.unwrap_or_else(|| {
                    "1 file, hash matches; the manifest's profile, description and figures are the ones it was written from".into()
                }),
            }
        }))
        .chain(std::iter::once(version_line(manifest)))
        .chain(super::interrupted_publish(dir).map(|detail| AuditLine {
            stage: "published".into(),
            label: "interrupted publish".into(),
            matched: false,
            detail,
        }))
        .collect()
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
    use super::gallery::{caption_file, gallery};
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

fn publishes(a: &AuditEntry) -> bool {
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

/// A random sample of the artifacts to recompute (with their inputs): `count` of them,
/// drawn by ChaCha20 from `seed`, so that a sampled audit can be repeated exactly.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub count: usize,
    pub seed: u64,
}

impl Sample {
    /// `count` distinct indices below `n` (all of them if count >= n), in ascending order.
    pub fn pick(&self, n: usize) -> Vec<usize> {
        use rand_chacha::rand_core::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(self.seed);
        let mut all: Vec<usize> = (0..n).collect();
        // Partial Fisher-Yates: the first `count` places are the sample.
        let k = self.count.min(n);
        for i in 0..k {
            let j = i + (rng.next_u64() % (n - i) as u64) as usize;
            all.swap(i, j);
        }
        let mut picked = all[..k].to_vec();
        picked.sort_unstable();
        picked
    }
}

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
    let outcome = super::execute(&plan, scratch, jobs, log);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_difference_measures_floats_and_refuses_other_changes() {
        let a = "gamma,seconds,x\n0.1,1.5,2\n0.2,1.0,3\n";
        let b = "gamma,seconds,x\n0.1,1.7,2\n0.2,1.0,3.003\n";
        let d = csv_difference(a, b).unwrap();
        assert!((d["seconds"].0 - 0.2).abs() < 1e-12);
        assert!((d["x"].1 - 0.003 / 3.003).abs() < 1e-12);
        assert!(!d.contains_key("gamma"));
        assert!(csv_difference(a, "gamma,seconds,x\n0.1,1.5,2\n").is_err());
        assert!(csv_difference("a\ntrue\n", "a\nfalse\n").is_err());
        // A quoted label with a comma is one cell: a change in y is reported under y.
        let f = "panel,curve,x,y,y_std\na,\"sigma_S, kappa = 1e-3\",1e-3,2e-3,0e0\n";
        let d = csv_difference(f, &f.replace("2e-3", "3e-3")).unwrap();
        assert_eq!(d.keys().collect::<Vec<_>>(), vec!["y"]);
    }

    #[test]
    fn toml_difference_ignores_only_the_timing_fields() {
        let a = "g0 = 1.5\nseconds = 3.0\n[x]\nseconds = 1.0\nk = 2\n";
        assert!(toml_difference(a, &a.replace("3.0", "4.5"))
            .unwrap()
            .is_empty());
        assert!(toml_difference(a, &a.replace("= 1.0", "= 9.0"))
            .unwrap()
            .is_empty());
        assert_eq!(
            toml_difference(a, &a.replace("g0 = 1.5", "g0 = 123")).unwrap(),
            vec!["g0".to_string()]
        );
        assert_eq!(
            toml_difference(a, &a.replace("k = 2", "k = 3")).unwrap(),
            vec!["x.k".to_string()]
        );
    }
}
