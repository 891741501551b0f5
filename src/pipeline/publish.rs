//! Publishing an executed plan into a figures folder: all or nothing. Every file is staged
//! beside its place (`.NAME.publish.PID`), then each is renamed in with the old one kept
//! aside (`.NAME.old.PID`) until all are in, the audit manifest last; a failure puts the old
//! set back. One publish at a time per folder (an OS lock on `.publish.lock`), and under that
//! lock what a killed publish left is swept first (`sweep_stale`).

use super::config::Profile;
use super::plan::{Plan, StageId};
use super::store::Store;
use super::{audit, gallery, Outcome, PathError};
use crate::hash::{write_atomic, write_toml, FileError};
use std::path::{Path, PathBuf};

/// Why nothing was published (the folder is left as it was).
#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    #[error("{failed} artifacts failed or were skipped: nothing published, {out} left as it was")]
    Failed { failed: usize, out: String },
    /// A file of the folder or of the cache that could not be read or written.
    #[error(transparent)]
    File(#[from] super::PathError),
    #[error(transparent)]
    Manifest(#[from] FileError),
    #[error("{0}: a directory where the figure file goes; nothing published")]
    DirectoryInTheWay(String),
    #[error("{0}: a README.md that is not this tool's gallery; nothing published (publish into another --out, or move it)")]
    ForeignReadme(String),
    /// A file where this publish would write that the tool cannot prove it wrote.
    #[error("{path}: {why}, where this publish writes; nothing published (publish into another --out, or move it)")]
    NotOurs { path: String, why: String },
    /// A rename into place failed; every file already placed was put back.
    #[error("{path}: {err}; nothing published, {out} left as it was")]
    Placing {
        path: String,
        err: std::io::Error,
        out: String,
    },
    #[error("{path}: its figures {left} were computed with another configuration of profile `{profile}`; publishing {figures} alone would leave them beside a manifest that does not describe them. Run every figure (no --figure), or publish elsewhere (--out)")]
    Unaudited {
        path: String,
        left: String,
        profile: String,
        figures: String,
    },
    /// A run of every figure the configuration declares, into a folder holding figures it no
    /// longer declares.
    #[error("{path}: its figures {left} were computed with another configuration of profile `{profile}`, which declared them; this configuration does not, so this run cannot redraw them, and publishing would leave them beside a manifest that does not describe them. Publish into a new folder (--out), or move {out} away first")]
    Undeclared {
        path: String,
        left: String,
        profile: String,
        out: String,
    },
}

/// The folder's publish lock, beside the figures.
pub const PUBLISH_LOCK: &str = ".publish.lock";

/// Where `file` is staged by the publish of process `pid`.
fn staged_name(file: &str, pid: u32) -> String {
    format!(".{file}.publish.{pid}")
}

/// Where the old `file` is kept aside while the publish of process `pid` renames.
fn aside_name(file: &str, pid: u32) -> String {
    format!(".{file}.old.{pid}")
}

/// What a publish killed part way (kill -9, a power cut) left in `out`: its staged files
/// (and their temporaries) and the old files it had set aside, by process. Only names a
/// publish makes, of files a publish writes (SVG, PDF, CSV, Markdown, TOML), count.
#[derive(Debug, Default)]
struct Leftovers {
    /// Staged files (and their temporaries): the process, the file's name in `out`.
    staged: Vec<(u32, String)>,
    /// Old files set aside: the process, the published file's name.
    aside: Vec<(u32, String)>,
}

impl Leftovers {
    fn is_empty(&self) -> bool {
        self.staged.is_empty() && self.aside.is_empty()
    }
}

fn leftovers(out: &Path) -> Leftovers {
    let mut found = Leftovers::default();
    let Ok(entries) = std::fs::read_dir(out) else {
        return found;
    };
    let published = |f: &str| {
        [".svg", ".pdf", ".csv", ".md", ".toml"]
            .iter()
            .any(|x| f.len() > x.len() && f.ends_with(x))
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        // A staged file's own temporary (`..NAME.publish.PID.tmp.PID`) is its staged name.
        let base = name.split_once(".tmp.").map_or(name.as_str(), |(b, _)| b);
        let Some((stem, pid)) = base.strip_prefix('.').and_then(|b| b.rsplit_once('.')) else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if pid == me {
            continue;
        }
        if let Some(file) = stem.strip_suffix(".publish").filter(|f| published(f)) {
            if base.len() == name.len() || base == staged_name(file, pid) {
                found.staged.push((pid, name.clone()));
            }
        } else if let Some(file) = stem.strip_suffix(".old").filter(|f| published(f)) {
            if base.len() == name.len() {
                found.aside.push((pid, file.to_string()));
            }
        }
    }
    found.staged.sort();
    found.aside.sort();
    found
}

/// A publish into `out` that was killed part way, described with how to finish it; None
/// when there is none.
pub fn interrupted_publish(out: &Path) -> Option<String> {
    let l = leftovers(out);
    if l.is_empty() {
        return None;
    }
    // A publish that holds the folder's lock is running, not stopped (the lock file exists
    // wherever a publish ran: trying it writes nothing).
    let lock = out.join(PUBLISH_LOCK);
    if lock.is_file() && matches!(crate::hash::lock_file(&lock, false), Ok(None)) {
        return Some(format!(
            "a publish is running in {}: its files are staged, not yet in place",
            out.display()
        ));
    }
    Some(describe(out, &l))
}

/// What a killed publish left, and how to finish it.
fn describe(out: &Path, l: &Leftovers) -> String {
    let mut pids: Vec<u32> = l.aside.iter().chain(&l.staged).map(|(p, _)| *p).collect();
    pids.sort_unstable();
    pids.dedup();
    let set_aside: Vec<&str> = l.aside.iter().map(|(_, f)| f.as_str()).collect();
    format!(
        "interrupted publish in {}: process {} was stopped with {} files staged and {} set aside ({}); the folder may be half replaced. Any `mikado run` or `mikado verify` into it finishes or undoes that publish first, whatever its profile or figures",
        out.display(),
        pids.iter().map(u32::to_string).collect::<Vec<_>>().join(", "),
        l.staged.len(),
        l.aside.len(),
        if set_aside.is_empty() {
            "none".to_string()
        } else {
            set_aside.join(", ")
        }
    )
}

/// Finish or undo what a killed publish left in `out`, under the folder's lock (so that no
/// publish is running); returns what was found, None when nothing was.
pub fn repair_publish(out: &Path) -> Result<Option<String>, PublishError> {
    if leftovers(out).is_empty() {
        return Ok(None);
    }
    // The lock first (a running publish is waited for, and leaves nothing to repair), then
    // what is left.
    let lock = out.join(PUBLISH_LOCK);
    let _lock = crate::hash::lock_file(&lock, true).map_err(PathError::at(lock.display()))?;
    let l = leftovers(out);
    if l.is_empty() {
        return Ok(None);
    }
    sweep_stale(out, &l);
    Ok(Some(describe(out, &l)))
}

/// Sweep what a killed publish left, while holding the folder's lock. A publish whose
/// manifest is still staged had not finished: every file it had set aside goes back over
/// its new one, so the old set and its manifest stand. One whose manifest was in place had:
/// its set-aside files are removed. Staged files, and their temporaries, are removed.
fn sweep_stale(out: &Path, l: &Leftovers) {
    let Leftovers { staged, aside } = l;
    let unfinished = |pid: u32| out.join(staged_name("audit.toml", pid)).exists();
    for (pid, file) in aside {
        let from = out.join(aside_name(file, *pid));
        // (A file is never lost: one whose new copy is not there goes back in any case.)
        if unfinished(*pid) || !out.join(file).exists() {
            let _ = std::fs::rename(&from, out.join(file));
        } else {
            let _ = std::fs::remove_file(&from);
        }
    }
    for (_, name) in staged {
        let _ = std::fs::remove_file(out.join(name));
    }
}

/// Copy the figures of an executed plan into `out` and write the audit manifest beside them.
pub fn publish(
    profile_name: &str,
    profile: &Profile,
    plan: &Plan,
    outcome: &Outcome,
    store: &Store,
    out: &Path,
) -> Result<PathBuf, PublishError> {
    // All or nothing: a run with a failed artifact leaves the published outputs as they
    // were, and the files of a good one are staged first, then renamed into place, the
    // audit manifest last.
    if outcome.failed() > 0 {
        return Err(PublishError::Failed {
            failed: outcome.failed(),
            out: out.display().to_string(),
        });
    }
    // One publish at a time into `out`; what a killed one left is swept first, then the
    // folder is checked again (another run may have published into it meanwhile).
    std::fs::create_dir_all(out).map_err(PathError::at(out.display()))?;
    let lock = out.join(PUBLISH_LOCK);
    let _lock = crate::hash::lock_file(&lock, true).map_err(PathError::at(lock.display()))?;
    sweep_stale(out, &leftovers(out));
    check_publish(profile_name, profile, plan, out)?;
    let mut staged = stage_figures(plan, outcome, store, out)?;
    let path = out.join("audit.toml");
    if let Err(e) = stage_gallery_and_manifest(
        profile_name,
        profile,
        plan,
        outcome,
        store,
        out,
        &mut staged,
    ) {
        unstage(&staged);
        return Err(e);
    }
    place(&staged, out)?;
    Ok(path)
}

/// Remove the staged copies of `staged`.
fn unstage(staged: &[(PathBuf, PathBuf)]) {
    for (tmp, _) in staged {
        let _ = std::fs::remove_file(tmp);
    }
}

/// Every file of the plot and verify artifacts copied beside its place in `out` under a
/// staged name: (the staged copy, its place). On a failure nothing staged is left.
fn stage_figures(
    plan: &Plan,
    outcome: &Outcome,
    store: &Store,
    out: &Path,
) -> Result<Vec<(PathBuf, PathBuf)>, PublishError> {
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    for (t, m) in plan.tasks.iter().zip(&outcome.manifests) {
        if !matches!(t.stage, StageId::Plot | StageId::Verify) {
            continue;
        }
        let Some(m) = m else { continue };
        let dir = store.dir(t.stage.name(), &m.key);
        for name in m.outputs.keys() {
            let dest = out.join(name);
            let tmp = out.join(staged_name(name, std::process::id()));
            let staged_one = (|| {
                if dest.is_dir() {
                    return Err(PublishError::DirectoryInTheWay(dest.display().to_string()));
                }
                let bytes = std::fs::read(dir.join(name)).map_err(PathError::at(name))?;
                Ok(write_atomic(&tmp, &bytes).map_err(PathError::at(tmp.display()))?)
            })();
            if let Err(e) = staged_one {
                unstage(&staged);
                let _ = std::fs::remove_file(&tmp);
                return Err(e);
            }
            staged.push((tmp, dest));
        }
    }
    Ok(staged)
}

/// The gallery (README.md) and the audit manifest staged after the figures, the manifest
/// last. The manifest is merged with the one there (the figures published before by another
/// run of the same profile stay audited); the gallery shows the folder's figures after this
/// publish, each caption from the files staged now, else from the folder. A README.md that
/// is not a gallery is the user's, and refused.
fn stage_gallery_and_manifest(
    profile_name: &str,
    profile: &Profile,
    plan: &Plan,
    outcome: &Outcome,
    store: &Store,
    out: &Path,
    staged: &mut Vec<(PathBuf, PathBuf)>,
) -> Result<(), PublishError> {
    let path = out.join("audit.toml");
    let manifest = audit::AuditManifest::new(profile_name, profile, plan, outcome, store);
    let manifest = match audit::AuditManifest::load(&path) {
        Ok(old) => old.merged(manifest),
        Err(_) => manifest,
    };
    check_readme(out)?;
    let caption = |f: &str| -> Option<String> {
        let dest = out.join(gallery::caption_file(f));
        let from = staged
            .iter()
            .find(|(_, d)| *d == dest)
            .map_or(dest.clone(), |(tmp, _)| tmp.clone());
        std::fs::read_to_string(from).ok()
    };
    let text = gallery::gallery(
        profile_name,
        &profile.description,
        &manifest.figures,
        &caption,
    );
    let manifest = audit::AuditManifest {
        gallery: Some(crate::hash::sha256_hex(text.as_bytes())),
        ..manifest
    };
    let tmp = out.join(staged_name("README.md", std::process::id()));
    write_atomic(&tmp, text.as_bytes()).map_err(PathError::at(tmp.display()))?;
    staged.push((tmp, out.join("README.md")));
    let tmp = out.join(staged_name("audit.toml", std::process::id()));
    write_toml(&tmp, &manifest)?;
    staged.push((tmp, path));
    Ok(())
}

/// The staged files renamed into place, each old file kept aside until every new one is in:
/// a failure puts the old set back and removes what is still staged.
fn place(staged: &[(PathBuf, PathBuf)], out: &Path) -> Result<(), PublishError> {
    let mut placed: Vec<(PathBuf, Option<PathBuf>)> = Vec::new();
    for (i, (tmp, dest)) in staged.iter().enumerate() {
        let name = dest
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let aside = dest.with_file_name(aside_name(&name, std::process::id()));
        let moved = if dest.exists() {
            std::fs::rename(dest, &aside).map(|_| Some(aside))
        } else {
            Ok(None)
        };
        let r = moved.and_then(|old| {
            std::fs::rename(tmp, dest)
                .map(|_| old.clone())
                .map_err(|e| {
                    if let Some(o) = &old {
                        let _ = std::fs::rename(o, dest);
                    }
                    e
                })
        });
        match r {
            Ok(old) => placed.push((dest.clone(), old)),
            Err(e) => {
                for (d, old) in placed.iter().rev() {
                    let _ = std::fs::remove_file(d);
                    if let Some(o) = old {
                        let _ = std::fs::rename(o, d);
                    }
                }
                unstage(&staged[i..]);
                return Err(PublishError::Placing {
                    path: dest.display().to_string(),
                    err: e,
                    out: out.display().to_string(),
                });
            }
        }
    }
    for (_, old) in &placed {
        if let Some(o) = old {
            let _ = std::fs::remove_file(o);
        }
    }
    Ok(())
}

/// A README.md in `out` that is not this tool's gallery (another text, a directory, a link)
/// is the user's: nothing is published there.
fn check_readme(out: &Path) -> Result<(), PublishError> {
    let readme = out.join("README.md");
    let foreign = match std::fs::symlink_metadata(&readme) {
        Err(_) => false,
        Ok(m) if !m.is_file() => true,
        Ok(_) => !std::fs::read_to_string(&readme).is_ok_and(|t| t.starts_with(gallery::HEADING)),
    };
    match foreign {
        true => Err(PublishError::ForeignReadme(readme.display().to_string())),
        false => Ok(()),
    }
}

/// Whether a file name is one the figures of `plan` publish: a figure's own files
/// (`fig2.svg`, `fig10_moves.csv`, `claims.md`) and the claims table's `mirror.csv` and
/// `networks.csv`.
fn may_write(name: &str, plan: &Plan) -> bool {
    let own = plan.figures.iter().any(|f| {
        name.strip_prefix(f.as_str())
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('_'))
    });
    own || [crate::verify::MIRROR_CSV, crate::verify::NETWORKS_CSV].contains(&name)
}

/// Nothing of the user's is replaced: every file of `out` where this publish may write is
/// one the folder's manifest `old` lists, with the content it has there (not a link, not a
/// table of the user's, not a published file changed since).
fn check_owned(
    out: &Path,
    plan: &Plan,
    old: Option<&audit::AuditManifest>,
) -> Result<(), PublishError> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    // The gallery, where the manifest records it: the user's note added to it is kept.
    let readme = out.join("README.md");
    if let (Some(want), Ok(bytes)) = (old.and_then(|m| m.gallery.as_ref()), std::fs::read(&readme))
    {
        if &crate::hash::sha256_hex(&bytes) != want {
            return Err(PublishError::NotOurs {
                path: readme.display().to_string(),
                why: "the gallery changed since it was published (its sha256 is not the one audit.toml records)".into(),
            });
        }
    }
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.') && may_write(n, plan))
        .collect();
    names.sort();
    for name in names {
        let path = out.join(&name);
        let not_ours = |why: &str| PublishError::NotOurs {
            path: path.display().to_string(),
            why: why.to_string(),
        };
        let meta = std::fs::symlink_metadata(&path).map_err(|_| not_ours("unreadable"))?;
        if meta.is_dir() {
            // Refused before anything is computed or locked (`publish` checks it again).
            return Err(PublishError::DirectoryInTheWay(path.display().to_string()));
        }
        if !meta.is_file() {
            return Err(not_ours(
                "a link or a special file, not one this tool wrote",
            ));
        }
        let recorded = old.and_then(|m| {
            m.artifacts
                .iter()
                .find_map(|a| a.outputs.get(&name).cloned())
        });
        let Some(recorded) = recorded else {
            return Err(not_ours(
                "a file the folder's audit.toml does not list (not published by this tool)",
            ));
        };
        let bytes = std::fs::read(&path).map_err(|_| not_ours("unreadable"))?;
        if crate::hash::sha256_hex(&bytes) != recorded {
            return Err(not_ours(
                "changed since it was published (its sha256 is not the one audit.toml records)",
            ));
        }
    }
    Ok(())
}

/// Whether publishing `plan` into `out` would replace the user's README.md, or leave
/// figures there unaudited: an audit manifest of the same profile with another
/// configuration (or another profile) lists figures this plan does not redraw. Checked
/// before computing anything.
pub fn check_publish(
    profile_name: &str,
    profile: &Profile,
    plan: &Plan,
    out: &Path,
) -> Result<(), PublishError> {
    check_readme(out)?;
    let path = out.join("audit.toml");
    let old = match std::fs::symlink_metadata(&path) {
        Err(_) => None,
        Ok(_) => Some(
            audit::AuditManifest::load(&path).map_err(|_| PublishError::NotOurs {
                path: path.display().to_string(),
                why: "not this tool's audit manifest".into(),
            })?,
        ),
    };
    check_owned(out, plan, old.as_ref())?;
    let Some(old) = old else {
        return Ok(());
    };
    if old.profile == profile_name && &old.config == profile {
        return Ok(());
    }
    let left: Vec<&str> = old
        .figures
        .iter()
        .filter(|f| !plan.figures.contains(f))
        .map(|f| f.as_str())
        .collect();
    if left.is_empty() {
        return Ok(());
    }
    // Figures this configuration does not declare: running every figure would not redraw
    // them.
    let declared = Plan::new(profile_name, profile, &[]).map(|all| all.figures);
    let undeclared: Vec<&str> = left
        .iter()
        .copied()
        .filter(|f| declared.as_ref().is_ok_and(|d| !d.iter().any(|g| g == f)))
        .collect();
    if !undeclared.is_empty() {
        return Err(PublishError::Undeclared {
            path: path.display().to_string(),
            left: undeclared.join(", "),
            profile: old.profile,
            out: out.display().to_string(),
        });
    }
    Err(PublishError::Unaudited {
        path: path.display().to_string(),
        left: left.join(", "),
        profile: old.profile,
        figures: plan.figures.join(", "),
    })
}
