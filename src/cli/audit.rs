//! `audit`: a published manifest checked, its files or its artifacts recomputed.

use crate::*;

/// Print the audit's lines; an error when any differs.
pub(crate) fn report_audit(lines: &[AuditLine]) -> Result<()> {
    let bad = lines.iter().filter(|l| !l.matched).count();
    for l in lines {
        tell!(
            "{:<9} {:<70} {} {}",
            l.stage,
            l.label,
            if l.matched { "OK  " } else { "DIFF" },
            l.detail
        );
    }
    tell!("{} checked, {bad} differ", lines.len());
    anyhow::ensure!(bad == 0, "{bad} do not match the manifest");
    Ok(())
}

/// `mikado audit`.
pub(crate) fn audit_cmd(a: AuditArgs) -> Result<()> {
    let AuditArgs {
        manifest,
        figure,
        cache,
        scratch,
        files_only,
        sample,
        sample_seed,
        jobs,
    } = a;
    let published_dir = manifest.parent().unwrap_or(std::path::Path::new("."));
    let m = match AuditManifest::load(&manifest) {
        Ok(m) => m,
        Err(e) => match mikado::pipeline::interrupted_publish(published_dir) {
            Some(why) => anyhow::bail!("{e}\n{why}"),
            None => return Err(e.into()),
        },
    };
    // Refused before anything is checked: an audit that checks nothing is no audit.
    refuse_bad_audit_args(&m, &manifest, figure.as_deref(), sample, &cache)?;
    let mut lines = check_published(&m, published_dir, figure.as_deref());
    let original = Store::new(&cache);
    let at_hand = check_against_cache(&m, figure.as_deref(), &original);
    if files_only && at_hand.is_none() {
        // Said, so that a clean result is not read for more than it checked.
        tell!(
            "(the cache at {} holds none of the manifest's artifacts: the published files are checked against their hashes and the entries against their plan; the artifacts themselves only by recomputing them, without --files-only)",
            cache.display()
        );
    }
    lines.extend(at_hand);
    if files_only {
        return report_audit(&lines);
    }
    // The recomputation goes into an empty cache: a scratch that already holds artifacts
    // would pass them unrecomputed.
    if let Some(d) = &scratch {
        let empty = std::fs::read_dir(d).map(|mut e| e.next().is_none());
        anyhow::ensure!(
            !d.exists() || matches!(empty, Ok(true)),
            "--scratch {}: expected a new or empty directory to recompute into, found {}",
            d.display(),
            if d.is_dir() {
                "one that holds files"
            } else {
                "a file"
            }
        );
    }
    sweep_killed_audits();
    let temp = scratch.is_none();
    let scratch = scratch.unwrap_or_else(|| {
        std::env::temp_dir().join(format!("mikado-audit-{}", std::process::id()))
    });
    lines.extend(
        audit(
            &m,
            figure.as_deref(),
            sample.map(|count| Sample {
                count,
                seed: sample_seed,
            }),
            &Store::new(&scratch),
            cache.exists().then_some(&original),
            jobs.unwrap_or_else(default_jobs).max(1),
            &log_line,
        )
        .map_err(anyhow::Error::msg)?,
    );
    if temp {
        let _ = std::fs::remove_dir_all(&scratch);
    }
    report_audit(&lines)?;
    Ok(())
}

/// The arguments of an audit that would check nothing (a figure the manifest does not
/// list, a sample of none) or the wrong thing (a --cache that is a file).
fn refuse_bad_audit_args(
    m: &AuditManifest,
    manifest: &std::path::Path,
    figure: Option<&str>,
    sample: Option<usize>,
    cache: &std::path::Path,
) -> Result<()> {
    if let Some(f) = figure {
        anyhow::ensure!(
            m.figures.iter().any(|g| g == f),
            "--figure {f}: expected a figure of {} ({}), got one it does not list",
            manifest.display(),
            m.figures.join(", ")
        );
    }
    anyhow::ensure!(
        sample != Some(0),
        "--sample 0: expected a number of artifacts to recompute, at least 1 (--files-only checks the published files alone)"
    );
    // The cache compared with (where it is): a folder, or nothing to compare with.
    anyhow::ensure!(
        !cache.exists() || cache.is_dir(),
        "--cache {}: expected the cache folder the manifest was made from (or a path that does not exist), found a file",
        cache.display()
    );
    Ok(())
}

/// Remove the scratch caches of audits that were killed (the battery's au3), whose process
/// is gone.
fn sweep_killed_audits() {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(pid) = name.strip_prefix("mikado-audit-") {
            if pid.chars().all(|c| c.is_ascii_digit()) && mikado::hash::process_gone(pid) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}
