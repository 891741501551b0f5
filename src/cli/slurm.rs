//! `mikado run --executor slurm`: the plan submitted to a SLURM cluster, one job array per
//! stage, each array waiting for the arrays of the stages it reads (`--dependency=afterok`),
//! and a last job, after all of them, that publishes the figures. An array task builds a bundle of missing artifacts (about
//! `--bundle-seconds` of estimated work, `pipeline::bundle`) into the shared cache under the
//! per-artifact locks (`mikado build-artifact`); each array asks for the time and memory its
//! longest bundle and largest network need. Submits and returns (`--dry-run`: prints the
//! `sbatch` lines instead); `mikado status` shows the progress from the cache, and a rerun
//! submits only what is still missing.

use crate::PipelineArgs;
use anyhow::{Context, Result};
use mikado::pipeline::bundle::{self, Sizing};
use mikado::pipeline::cost::CostModel;
use mikado::pipeline::plan::{Plan, StageId};
use mikado::pipeline::store::{Lookup, Store};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The flags of `mikado run` for `--executor slurm`.
#[derive(clap::Args)]
pub struct SlurmArgs {
    /// With --executor slurm: an argument passed to every sbatch (repeatable), e.g.
    /// --sbatch-arg=--partition=short. A --time or --mem given here replaces the plan's.
    #[arg(long = "sbatch-arg", allow_hyphen_values = true)]
    pub sbatch_args: Vec<String>,
    /// With --executor slurm: the estimated core-seconds of work of one array task (the cost
    /// model); short artifacts are bundled up to it, a longer one is a task alone.
    #[arg(long, default_value_t = Sizing::default().target_seconds, value_parser = positive)]
    pub bundle_seconds: f64,
    /// With --executor slurm: each array's --time is its longest task's estimate times this,
    /// plus 10 minutes.
    #[arg(long, default_value_t = Sizing::default().time_factor, value_parser = time_factor)]
    pub time_factor: f64,
    /// With --executor slurm: print the sbatch command lines, each array with its tasks,
    /// their longest estimate, time and memory; submit nothing and write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

impl SlurmArgs {
    /// The SLURM flags are refused without `--executor slurm`: a `--dry-run` would otherwise
    /// compute and publish the whole profile here.
    pub fn refuse_without_slurm(&self) -> Result<()> {
        let d = Sizing::default();
        let given = [
            (self.dry_run, "--dry-run"),
            (!self.sbatch_args.is_empty(), "--sbatch-arg"),
            (self.bundle_seconds != d.target_seconds, "--bundle-seconds"),
            (self.time_factor != d.time_factor, "--time-factor"),
        ];
        match given.iter().find(|(set, _)| *set) {
            Some((_, flag)) => anyhow::bail!(
                "{flag}: a flag of --executor slurm, given to the local executor (add --executor slurm, or leave it out); nothing was run"
            ),
            None => Ok(()),
        }
    }
}

/// A value of a SLURM flag out of its range, in clap's error line.
#[derive(Debug, thiserror::Error)]
enum FlagValue {
    #[error("expected a factor from 1 to 100, not {0:?}")]
    Factor(String),
    #[error("expected a positive number, not {0:?}")]
    Positive(String),
}

/// A safety factor on the estimated time of a task: at least 1, at most 100 (beyond it the
/// `--time` of a long task overflows what sbatch takes).
fn time_factor(s: &str) -> std::result::Result<f64, FlagValue> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && (1.0..=100.0).contains(&x) => Ok(x),
        _ => Err(FlagValue::Factor(s.to_string())),
    }
}

/// A finite number above 0.
fn positive(s: &str) -> std::result::Result<f64, FlagValue> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(FlagValue::Positive(s.to_string())),
    }
}

/// Flags of `mikado build-artifact` (what one array task runs).
#[derive(clap::Args)]
pub struct BuildArgs {
    #[command(flatten)]
    pub args: PipelineArgs,
    /// The file of artifact keys written by the submitting run: a line per array task, the
    /// keys of its bundle separated by spaces.
    #[arg(long)]
    pub keys: PathBuf,
    /// Which line of the key file (from 0; a job array passes $SLURM_ARRAY_TASK_ID): its
    /// artifacts are built one after the other.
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

/// The arguments of `sbatch` for `flags` and the job command `wrap` (what `sbatch` runs and
/// `--dry-run` prints).
fn sbatch_args(flags: &[String], wrap: &str) -> Vec<String> {
    let mut v = vec!["--parsable".to_string()];
    v.extend(flags.iter().cloned());
    v.extend(["--wrap".to_string(), wrap.to_string()]);
    v
}

/// Run `sbatch` with `flags` and the job command `wrap`; returns the job id.
fn sbatch(flags: &[String], wrap: &str) -> Result<String> {
    let out = Command::new("sbatch")
        .args(sbatch_args(flags, wrap))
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

/// Whether the user's sbatch arguments set the option `long` (or its short form `short`).
fn user_sets(args: &[String], long: &str, short: Option<&str>) -> bool {
    args.iter().any(|a| {
        a == long
            || a.starts_with(&format!("{long}="))
            || short.is_some_and(|s| a == s || (a.starts_with(s) && !a.starts_with("--")))
    })
}

/// Submit what `plan` still misses in `store` (print it with --dry-run); prints the job ids
/// and returns.
pub fn submit(args: &PipelineArgs, plan: &Plan, out: &Path, slurm: &SlurmArgs) -> Result<()> {
    let sub = Submission::prepare(args, out, slurm)?;
    let store = Store::new(&sub.cache);
    let model = CostModel::builtin();
    let mut arrays: Vec<(StageId, String)> = Vec::new();
    let mut submitted = 0;
    // In the order of the waves (`StageId::WAVES`), each array waiting for the arrays of
    // the stages its artifacts read (`afterok:A:B`; those wait for theirs): the benchmarks
    // beside the shear runs, the observations after the runs alone.
    for &stage in StageId::WAVES.iter().flat_map(|w| w.iter()) {
        let missing: Vec<usize> = plan
            .stage_tasks(stage)
            .into_iter()
            .filter(|&i| {
                !matches!(
                    store.lookup(stage.name(), &plan.tasks[i].key),
                    Lookup::Cached(_)
                )
            })
            .collect();
        if missing.is_empty() {
            continue;
        }
        let read: Vec<StageId> = missing
            .iter()
            .flat_map(|&i| plan.tasks[i].inputs.iter().map(|&j| plan.tasks[j].stage))
            .collect();
        let after: Vec<&str> = arrays
            .iter()
            .filter(|(s, _)| read.contains(s))
            .map(|(_, id)| id.as_str())
            .collect();
        let after = (!after.is_empty()).then(|| after.join(":"));
        let id = sub.submit_stage(plan, &model, stage, &missing, after.as_deref())?;
        submitted += missing.len();
        arrays.push((stage, id));
    }
    // The figures are published once every array has finished.
    let all: Vec<&str> = arrays.iter().map(|(_, id)| id.as_str()).collect();
    let previous = (!all.is_empty()).then(|| all.join(":"));
    sub.submit_publish(previous.as_deref(), submitted)
}

/// What every sbatch of one submission shares: its paths, the pipeline's flags, and which
/// limits the user set.
struct Submission<'a> {
    slurm: &'a SlurmArgs,
    dry: bool,
    cache: PathBuf,
    out: PathBuf,
    exe: PathBuf,
    cwd: PathBuf,
    /// The submission's directory in the cache: key files and job logs.
    dir: PathBuf,
    flags: Vec<String>,
    /// The user gave a --time, or a --mem of any kind (flags, or sbatch's input
    /// environment variables): theirs wins over the plan's.
    own_time: bool,
    own_mem: bool,
}

impl<'a> Submission<'a> {
    /// The absolute paths, and (unless a dry run) the cache, the output folder and the
    /// submission's directory created.
    fn prepare(args: &PipelineArgs, out: &Path, slurm: &'a SlurmArgs) -> Result<Submission<'a>> {
        let dry = slurm.dry_run;
        if !dry {
            std::fs::create_dir_all(&args.cache)
                .with_context(|| format!("creating the cache {}", args.cache.display()))?;
            std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        }
        let absolute = |p: &Path| -> Result<PathBuf> {
            Ok(std::fs::canonicalize(p)
                .or_else(|_| std::env::current_dir().map(|d| d.join(p)))
                .with_context(|| p.display().to_string())?)
        };
        let cache = absolute(&args.cache)?;
        let config = std::fs::canonicalize(&args.config)
            .with_context(|| format!("{}", args.config.display()))?;
        let out = absolute(out)?;
        let exe = std::env::current_exe().context("the path of this mikado binary")?;
        Store::new(&cache).check_layout(&StageId::ALL.map(|s| s.name()))?;
        let stamp = format!(
            "{}-{}",
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            std::process::id()
        );
        let dir = cache.join("slurm").join(&stamp);
        if !dry {
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let env = |v: &[&str]| v.iter().any(|k| std::env::var_os(k).is_some());
        let own_time =
            user_sets(&slurm.sbatch_args, "--time", Some("-t")) || env(&["SBATCH_TIMELIMIT"]);
        let own_mem = ["--mem", "--mem-per-cpu", "--mem-per-gpu"]
            .iter()
            .any(|f| user_sets(&slurm.sbatch_args, f, None))
            || env(&[
                "SBATCH_MEM_PER_NODE",
                "SBATCH_MEM_PER_CPU",
                "SBATCH_MEM_PER_GPU",
            ]);
        let flags = pipeline_flags(args, &config, &cache);
        Ok(Submission {
            slurm,
            dry,
            cache,
            out,
            exe,
            cwd: std::env::current_dir()?,
            dir,
            flags,
            own_time,
            own_mem,
        })
    }

    /// One stage's missing artifacts as a job array of bundles (their keys in
    /// `STAGE.keys`), after the array `previous`; its job id (a placeholder on a dry run).
    fn submit_stage(
        &self,
        plan: &Plan,
        model: &CostModel,
        stage: StageId,
        missing: &[usize],
        previous: Option<&str>,
    ) -> Result<String> {
        let sizing = Sizing {
            target_seconds: self.slurm.bundle_seconds,
            time_factor: self.slurm.time_factor,
        };
        let array = bundle::array(plan, model, missing, sizing);
        let keys = self.dir.join(format!("{}.keys", stage.name()));
        let lines: String = array
            .bundles
            .iter()
            .map(|b| {
                let k: Vec<&str> = b
                    .tasks
                    .iter()
                    .map(|&i| plan.tasks[i].key.as_str())
                    .collect();
                k.join(" ") + "\n"
            })
            .collect();
        if !self.dry {
            mikado::hash::write_atomic(&keys, lines.as_bytes())
                .with_context(|| format!("writing {}", keys.display()))?;
        }
        let mut job = self.flags.clone();
        job.splice(0..0, ["build-artifact".to_string()]);
        job.extend([
            "--keys".into(),
            keys.display().to_string(),
            "--index".into(),
            "$SLURM_ARRAY_TASK_ID".into(),
        ]);
        // The task index is the shell's to expand: leave it out of the quotes.
        let wrap = command_line(&self.exe, &job)
            .replace("'$SLURM_ARRAY_TASK_ID'", "\"$SLURM_ARRAY_TASK_ID\"");
        let mut sb = vec![
            format!("--job-name=mikado-{}", stage.name()),
            format!("--array=0-{}", array.bundles.len() - 1),
            format!("--chdir={}", self.cwd.display()),
            format!("--output={}/{}-%A_%a.out", self.dir.display(), stage.name()),
        ];
        if let (Some(m), false) = (array.minutes, self.own_time) {
            sb.push(format!("--time={m}"));
        }
        if !self.own_mem {
            sb.push(format!("--mem={}M", array.mem_mb));
        }
        if let Some(p) = previous {
            sb.push(format!("--dependency=afterok:{p}"));
        }
        sb.extend(self.slurm.sbatch_args.iter().cloned());
        let sized = match (array.longest, array.minutes) {
            (Some(s), Some(m)) => format!("the longest {s:.0} core-s estimated, --time={m}"),
            _ => "not in the cost model (run under a work budget): no --time from the plan"
                .to_string(),
        };
        let what = format!(
            "{}: {} artifacts in {} task{}, {sized}, --mem={}M",
            stage.name(),
            missing.len(),
            array.bundles.len(),
            if array.bundles.len() == 1 { "" } else { "s" },
            array.mem_mb
        );
        if self.dry {
            println!("# {what}\n{}", sbatch_line(&sb, &wrap));
            Ok(format!("<{}>", stage.name()))
        } else {
            let id = sbatch(&sb, &wrap)?;
            tell!("{what}; job array {id}");
            Ok(id)
        }
    }

    /// The last job, after the array `previous`: `mikado run` publishing the figures (every
    /// artifact then cached).
    fn submit_publish(&self, previous: Option<&str>, submitted: usize) -> Result<()> {
        let mut publish = self.flags.clone();
        publish.splice(0..0, ["run".to_string()]);
        publish.extend([
            "--out".into(),
            self.out.display().to_string(),
            "-j".into(),
            "1".into(),
            "--yes".into(),
            "--quiet".into(),
        ]);
        let mut sb = vec![
            "--job-name=mikado-publish".to_string(),
            format!("--chdir={}", self.cwd.display()),
            format!("--output={}/publish-%j.out", self.dir.display()),
        ];
        if !self.own_time {
            sb.push(format!("--time={PUBLISH_MINUTES}"));
        }
        if let Some(p) = previous {
            sb.push(format!("--dependency=afterok:{p}"));
        }
        sb.extend(self.slurm.sbatch_args.iter().cloned());
        if self.dry {
            println!(
                "# publish: the figures into {}\n{}",
                self.out.display(),
                sbatch_line(&sb, &command_line(&self.exe, &publish))
            );
            tell!("dry run: {submitted} artifacts, nothing submitted, nothing written");
            return Ok(());
        }
        let id = sbatch(&sb, &command_line(&self.exe, &publish))?;
        tell!(
            "publish: job {id} (figures into {}); {submitted} artifacts submitted; job logs in {}",
            self.out.display(),
            self.dir.display()
        );
        Ok(())
    }
}

/// The time limit of the publishing job, in minutes: it finds every artifact cached, copies
/// the figures and writes the audit manifest.
const PUBLISH_MINUTES: u64 = 30;

/// The `sbatch` command line of `flags` and `wrap`, for the shell.
fn sbatch_line(flags: &[String], wrap: &str) -> String {
    std::iter::once("sbatch".to_string())
        .chain(sbatch_args(flags, wrap).iter().map(|a| quote(a)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `mikado build-artifact`: build the artifacts on line `index` of the key file (their
/// inputs must be cached, or are built too), one at a time, each under its per-artifact lock.
pub fn build(b: BuildArgs) -> Result<()> {
    let (_, profile) = crate::cli::pipeline::load_profile(&b.args)?;
    let plan = Plan::new(&b.args.profile, &profile, &b.args.figures)?;
    let text = std::fs::read_to_string(&b.keys)
        .with_context(|| format!("reading {}", b.keys.display()))?;
    let line = text.lines().nth(b.index).with_context(|| {
        format!(
            "{}: no line {} (the file lists {} tasks)",
            b.keys.display(),
            b.index,
            text.lines().count()
        )
    })?;
    let mut keep = Vec::new();
    for key in line.split_whitespace() {
        let i = plan
            .tasks
            .iter()
            .position(|t| t.key == key)
            .with_context(|| {
                format!(
                    "{} line {}: key {key} is not in the plan of profile {}",
                    b.keys.display(),
                    b.index + 1,
                    b.args.profile
                )
            })?;
        keep.push(i);
    }
    anyhow::ensure!(
        !keep.is_empty(),
        "{} line {}: no artifact key",
        b.keys.display(),
        b.index + 1
    );
    let some = plan.restricted(&keep);
    let store = Store::new(&b.args.cache);
    let outcome = mikado::pipeline::execute(&some, &store, 1, &|m: &str| say!("{m}"));
    say!("{}", outcome.summary());
    anyhow::ensure!(
        outcome.failed() == 0,
        "{} line {}: {} of {} artifacts failed",
        b.keys.display(),
        b.index + 1,
        outcome.failed(),
        keep.len()
    );
    Ok(())
}
