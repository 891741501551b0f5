//! `mikado run --executor slurm`: the plan submitted to a SLURM cluster, one job array per
//! stage (a task per missing artifact, built into the shared cache under the per-artifact
//! lock by `mikado build-artifact`), each array waiting for the one before it
//! (`--dependency=afterok`), and a last job that publishes the figures. Submits and returns;
//! `mikado status` shows the progress from the cache, and a rerun submits only what is
//! still missing.

use crate::PipelineArgs;
use anyhow::{Context, Result};
use mikado::pipeline::plan::{Plan, Stage};
use mikado::pipeline::store::{Lookup, Store};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Flags of `mikado build-artifact` (what one array task runs).
#[derive(clap::Args)]
pub struct BuildArgs {
    #[command(flatten)]
    pub args: PipelineArgs,
    /// The file of artifact keys, one per line, written by the submitting run.
    #[arg(long)]
    pub keys: PathBuf,
    /// Which line of the key file (from 0; a job array passes $SLURM_ARRAY_TASK_ID).
    #[arg(long)]
    pub index: usize,
}

/// One argument quoted for the POSIX shell.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The shell command that runs `mikado` with `args`.
fn command_line(exe: &Path, args: &[String]) -> String {
    std::iter::once(exe.display().to_string())
        .chain(args.iter().cloned())
        .map(|a| quote(&a))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The flags that select the same profile, figures, declaration and cache in a job.
fn pipeline_flags(args: &PipelineArgs, config: &Path, cache: &Path) -> Vec<String> {
    let mut v = vec![
        "--profile".to_string(),
        args.profile.clone(),
        "--config".into(),
        config.display().to_string(),
        "--cache".into(),
        cache.display().to_string(),
    ];
    for f in &args.figures {
        v.push("--figure".into());
        v.push(f.clone());
    }
    v
}

/// Run `sbatch` with `flags` and the job command `wrap`; returns the job id.
fn sbatch(flags: &[String], wrap: &str) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(flags)
        .arg("--wrap")
        .arg(wrap)
        .output()
        .context("running sbatch (is SLURM installed and on the PATH?)")?;
    anyhow::ensure!(
        out.status.success(),
        "sbatch {}: {}",
        flags.join(" "),
        String::from_utf8_lossy(&out.stderr).trim()
    );
    // --parsable prints "jobid" or "jobid;cluster".
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    anyhow::ensure!(!id.is_empty(), "sbatch printed no job id");
    Ok(id)
}

/// Submit what `plan` still misses in `store`; prints the job ids and returns.
pub fn submit(args: &PipelineArgs, plan: &Plan, out: &Path, sbatch_args: &[String]) -> Result<()> {
    std::fs::create_dir_all(&args.cache)
        .with_context(|| format!("creating the cache {}", args.cache.display()))?;
    let cache = std::fs::canonicalize(&args.cache)?;
    let config = std::fs::canonicalize(&args.config)
        .with_context(|| format!("{}", args.config.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let out = std::fs::canonicalize(out)?;
    let exe = std::env::current_exe().context("the path of this mikado binary")?;
    let store = Store::new(&cache);
    let stamp = format!(
        "{}-{}",
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()),
        std::process::id()
    );
    let dir = cache.join("slurm").join(&stamp);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let flags = pipeline_flags(args, &config, &cache);
    let cwd = std::env::current_dir()?;
    let mut previous: Option<String> = None;
    let mut submitted = 0;
    for stage in Stage::ALL {
        let missing: Vec<&str> = plan
            .tasks
            .iter()
            .filter(|t| t.stage == stage)
            .filter(|t| !matches!(store.lookup(stage.name(), &t.key), Lookup::Cached(_)))
            .map(|t| t.key.as_str())
            .collect();
        if missing.is_empty() {
            continue;
        }
        let keys = dir.join(format!("{}.keys", stage.name()));
        mikado::hash::write_atomic(&keys, (missing.join("\n") + "\n").as_bytes())
            .with_context(|| format!("writing {}", keys.display()))?;
        let mut job = flags.clone();
        job.splice(0..0, ["build-artifact".to_string()]);
        job.extend([
            "--keys".into(),
            keys.display().to_string(),
            "--index".into(),
            "$SLURM_ARRAY_TASK_ID".into(),
        ]);
        // The task index is the shell's to expand: leave it out of the quotes.
        let wrap =
            command_line(&exe, &job).replace("'$SLURM_ARRAY_TASK_ID'", "\"$SLURM_ARRAY_TASK_ID\"");
        let mut sb = vec![
            format!("--job-name=mikado-{}", stage.name()),
            format!("--array=0-{}", missing.len() - 1),
            format!("--chdir={}", cwd.display()),
            format!("--output={}/{}-%A_%a.out", dir.display(), stage.name()),
        ];
        if let Some(p) = &previous {
            sb.push(format!("--dependency=afterok:{p}"));
        }
        sb.extend(sbatch_args.iter().cloned());
        let id = sbatch(&sb, &wrap)?;
        tell!(
            "{}: {} artifacts, job array {id}",
            stage.name(),
            missing.len()
        );
        submitted += missing.len();
        previous = Some(id);
    }
    let mut publish = flags;
    publish.splice(0..0, ["run".to_string()]);
    publish.extend([
        "--out".into(),
        out.display().to_string(),
        "-j".into(),
        "1".into(),
        "--yes".into(),
        "--quiet".into(),
    ]);
    let mut sb = vec![
        "--job-name=mikado-publish".to_string(),
        format!("--chdir={}", cwd.display()),
        format!("--output={}/publish-%j.out", dir.display()),
    ];
    if let Some(p) = &previous {
        sb.push(format!("--dependency=afterok:{p}"));
    }
    sb.extend(sbatch_args.iter().cloned());
    let id = sbatch(&sb, &command_line(&exe, &publish))?;
    tell!(
        "publish: job {id} (figures into {}); {submitted} artifacts submitted; job logs in {}",
        out.display(),
        dir.display()
    );
    Ok(())
}

/// `mikado build-artifact`: build the artifact on line `index` of the key file (its inputs
/// must be cached, or are built too), under the per-artifact lock.
pub fn build(b: BuildArgs) -> Result<()> {
    let (_, profile) = crate::cli::pipeline::load_profile(&b.args)?;
    let plan = Plan::new(&b.args.profile, &profile, &b.args.figures)?;
    let text = std::fs::read_to_string(&b.keys)
        .with_context(|| format!("reading {}", b.keys.display()))?;
    let key = text.lines().nth(b.index).with_context(|| {
        format!(
            "{}: no line {} (the file lists {} keys)",
            b.keys.display(),
            b.index,
            text.lines().count()
        )
    })?;
    let i = plan
        .tasks
        .iter()
        .position(|t| t.key == key)
        .with_context(|| {
            format!(
                "{}: key {key} is not in the plan of profile {}",
                b.keys.display(),
                b.args.profile
            )
        })?;
    let one = plan.restricted(&[i]);
    let store = Store::new(&b.args.cache);
    let outcome = mikado::pipeline::execute(&one, &store, 1, &|m: &str| say!("{m}"));
    say!("{}", outcome.summary());
    anyhow::ensure!(
        outcome.failed() == 0,
        "{} {}: failed",
        plan.tasks[i].stage.name(),
        plan.tasks[i].label
    );
    Ok(())
}
