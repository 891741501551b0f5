//! The `mikado` command line. Errors are reported with their full chain; exit code 1.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{read_dir, write_dir, NetworkMeta};
use mikado::pipeline::audit::{audit, check_published, AuditLine, AuditManifest, Sample};
use mikado::pipeline::config::{PipelineFile, Profile};
use mikado::pipeline::cost::CostModel;
use mikado::pipeline::plan::{Plan, WORK_BOUND_CORE_HOURS};
use mikado::pipeline::status::Status;
use mikado::pipeline::store::Store;
use mikado::pipeline::{execute, publish, Fate};
use mikado::plot::network::draw_state;
use mikado::scene::CLAIMS;
use mikado::shear::run_files::{read_state, run_to_files};
use mikado::verify::{read_claims, Verdict};
use std::path::PathBuf;

/// A line to stderr that a closed pipe (`2>&1 | head`) cannot turn into a panic: the
/// remaining lines are dropped and the work goes on.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

/// A line to stdout, likewise.
macro_rules! tell {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod cli;

#[derive(Parser)]
#[command(
    name = "mikado",
    version,
    about = "Crosslinked stiff-filament networks under shear (Conti & MacKintosh 2009)",
    long_about = "Crosslinked stiff-filament (Mikado) networks under simple shear, after Conti & MacKintosh, PRL 2009. Units: the stretching stiffness mu = 1 unless given; lengths (W, L, merge tolerance) in any unit, the same for all; kappa in mu times length squared."
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Where `mikado run` builds the artifacts.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Executor {
    /// In this process, -j artifacts at a time.
    Local,
    /// Submitted to SLURM with sbatch.
    Slurm,
}

#[derive(Subcommand)]
enum Cmd {
    /// Build a seeded 2D Mikado network and write it as a CSV directory.
    Generate(GenerateArgs),
    /// Benchmarks: network generation, speed against accuracy of the minimizers on one
    /// strain step, and whole shear runs solver against solver (`--only shear`).
    Bench(cli::bench::BenchArgs),
    /// Shear a network stepwise and write the stresses, energies, moduli and B per step.
    Shear(ShearArgs),
    /// Run the pipeline of pipeline.toml: compute what the selected figures need (cached
    /// artifacts are reused) and write the figures and their audit manifest.
    Run {
        #[command(flatten)]
        args: PipelineArgs,
        /// Independent artifacts built at once (default: all cores).
        #[arg(short, long, value_parser = jobs_flag())]
        jobs: Option<usize>,
        /// Where the artifacts are built: here, or on a SLURM cluster (one job array per
        /// stage, a task per missing artifact, then a job that publishes; the command
        /// submits them, prints the job ids and returns).
        #[arg(long, value_enum, default_value_t = Executor::Local)]
        executor: Executor,
        /// With --executor slurm: an argument passed to every sbatch (repeatable), e.g.
        /// --sbatch-arg=--partition=short --sbatch-arg=--time=2:00:00.
        #[arg(long = "sbatch-arg", allow_hyphen_values = true)]
        sbatch_args: Vec<String>,
    },
    /// Build one artifact of a profile's plan into the cache (what each task of a SLURM job
    /// array runs): line --index of the key file --keys.
    BuildArtifact(cli::slurm::BuildArgs),
    /// Judge the paper's claims on the profile's data: run the pipeline of every figure the
    /// claims need (cached artifacts are reused), write claims.md, claims.csv and mirror.csv
    /// beside the figures (a failed claim is a result: exit 0 unless --strict).
    Verify {
        #[command(flatten)]
        args: PipelineArgs,
        /// Independent artifacts built at once (default: all cores).
        #[arg(short, long, value_parser = jobs_flag())]
        jobs: Option<usize>,
        /// Exit with status 1 when a registered reading on the paper's model fails (for CI
        /// that gates on the verdicts). Without it a failed claim is a result, reported with
        /// status 0; only an error exits non-zero.
        #[arg(long)]
        strict: bool,
    },
    /// List the artifacts of a profile's figures: cached, stale, corrupt or missing, and a
    /// summary line (only the summary with --quiet; --out is where the last run's audit
    /// manifest is looked for, to tell stale from missing).
    Status {
        #[command(flatten)]
        args: PipelineArgs,
        /// The jobs the wall-time estimate assumes (default: all cores).
        #[arg(short, long, value_parser = jobs_flag())]
        jobs: Option<usize>,
    },
    /// Check the published files beside an audit manifest against its hashes, then recompute
    /// the artifacts it lists (all, one figure's, or a random sample) from their seeds in a
    /// scratch cache and compare them with the manifest, artifact by artifact.
    Audit(AuditArgs),
    /// Draw a network as SVG: the reference state, or a saved strained state coloured by
    /// segment strain (red stretched, blue compressed).
    Draw(DrawArgs),
    /// The cost model of `status`: its calibration against the shear runs of a cache, or
    /// refitted to them (--fit).
    Cost(cli::cost::CostArgs),
}

/// The flags of `mikado audit`.
#[derive(clap::Args)]
struct AuditArgs {
    /// The audit manifest of a profile's outputs (figures/<profile>/audit.toml).
    manifest: PathBuf,
    /// Only this figure's artifacts (and what they need).
    #[arg(long)]
    figure: Option<String>,
    /// The cache the manifest was made from (for float differences).
    #[arg(long, default_value = "cache")]
    cache: PathBuf,
    /// Scratch cache (default: a new temporary directory, removed afterwards).
    #[arg(long)]
    scratch: Option<PathBuf>,
    /// Only check the published files beside the manifest against its hashes (seconds,
    /// no recomputation).
    #[arg(long)]
    files_only: bool,
    /// Recompute only K artifacts drawn at random (with what they need), instead of all.
    #[arg(long, value_name = "K", conflicts_with = "files_only")]
    sample: Option<usize>,
    /// The seed of the sample's draw (the same seed draws the same artifacts).
    #[arg(long = "seed", default_value_t = 1, requires = "sample")]
    sample_seed: u64,
    /// Independent artifacts recomputed at once (default: all cores).
    #[arg(short, long, value_parser = jobs_flag())]
    jobs: Option<usize>,
}

/// The flags of `mikado generate`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct GenerateArgs {
    /// W: box width and plate separation (the same length unit as L).
    #[arg(allow_hyphen_values = true, long)]
    width: f64,
    /// L: filament length.
    #[arg(allow_hyphen_values = true, long, default_value_t = 1.0)]
    length: f64,
    /// Target L/l_c.
    #[arg(allow_hyphen_values = true, long)]
    density: f64,
    /// Seed of the random deposition (ChaCha20): the same seed and parameters give the
    /// same bytes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Midpoints between consecutive crosslinks.
    #[arg(long, default_value_t = 1)]
    midpoints: u32,
    /// Merge anchors closer than this along a filament (absolute length) [default: 5e-5 L].
    #[arg(allow_hyphen_values = true, long, value_name = "LENGTH")]
    merge_tolerance: Option<f64>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Replace a network already in --out.
    #[arg(long)]
    force: bool,
}

/// The flags of `mikado shear`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct ShearArgs {
    /// The network directory (written by `generate`).
    #[arg(long)]
    network: PathBuf,
    #[command(flatten)]
    params: cli::flags::ShearFlags,
    /// Save node positions at the steps nearest these strains (comma separated).
    #[arg(allow_hyphen_values = true, long, value_delimiter = ',')]
    save_states: Vec<f64>,
    /// Continue an interrupted run with the same network and parameters.
    #[arg(long)]
    resume: bool,
    /// The run CSV; RUN.toml, RUN.state.csv and RUN.states/ are written beside it.
    #[arg(long)]
    out: PathBuf,
    /// Replace a run already at --out (its saved states included) instead of refusing.
    #[arg(long, conflicts_with = "resume")]
    force: bool,
    /// Go ahead even when the run's estimated cost (the cost model) is above the bound `run`
    /// has (24 core-hours).
    #[arg(long)]
    yes: bool,
}

/// The flags of `mikado draw`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct DrawArgs {
    /// The network directory (written by `generate`).
    #[arg(long)]
    network: PathBuf,
    /// A state saved by `shear --save-states` (RUN.states/state-NNN.csv).
    #[arg(long)]
    state: Option<PathBuf>,
    /// The SVG file to write.
    #[arg(long)]
    out: PathBuf,
    /// Picture size in pixels (16 to 20,000).
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u32).range(16..=20_000))]
    size: u32,
}

/// Where the pipeline reads its declaration and keeps its cache.
#[derive(clap::Args)]
struct PipelineArgs {
    /// The profile of pipeline.toml to use.
    #[arg(long, default_value = "paper")]
    profile: String,
    /// Only these figures (and what they need); repeatable. Default: every declared figure.
    #[arg(long = "figure")]
    figures: Vec<String>,
    /// The pipeline declaration (profiles and the figures they need).
    #[arg(long, default_value = "pipeline.toml")]
    config: PathBuf,
    /// The content-addressed cache of artifacts (created if missing).
    #[arg(long, default_value = "cache")]
    cache: PathBuf,
    /// Where the figures and the audit manifest go (default: figures/<profile>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// run and verify: go ahead even when the estimated cost of a cold run's shear runs is
    /// above 24 core-hours (the cost model; about 2 times the paper profile).
    #[arg(long)]
    yes: bool,
    /// Only the summary. Without it, run and verify write a progress line per artifact
    /// built, and a line a minute naming what is still being built, to stderr (a terminal or
    /// a log file alike); status lists every artifact.
    #[arg(long, short)]
    quiet: bool,
}

impl PipelineArgs {
    fn quiet(&self) -> bool {
        self.quiet
    }
}

fn main() {
    if let Err(e) = try_main() {
        say!("error: {e:#}");
        std::process::exit(1);
    }
}

/// Print the audit's lines; an error when any differs.
fn report_audit(lines: &[AuditLine]) -> Result<()> {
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

/// `-j`: at least one job (and no absurd number of threads).
fn jobs_flag() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024)
}

fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The progress of a recomputation, as for `run`.
fn log_line(m: &str) {
    say!("{m}");
}

fn load_profile(args: &PipelineArgs) -> Result<(PipelineFile, Profile)> {
    let file = PipelineFile::load(&args.config)?;
    let profile = file.profile(&args.profile, &args.config)?.clone();
    Ok((file, profile))
}

/// The plan's estimated core-seconds (the cost model), refused above
/// `WORK_BOUND_CORE_HOURS` unless --yes was given.
fn check_work(args: &PipelineArgs, plan: &Plan) -> Result<f64> {
    let seconds = plan.estimated_seconds(&CostModel::builtin());
    let hours = seconds / 3600.0;
    anyhow::ensure!(
        hours <= WORK_BOUND_CORE_HOURS || args.yes,
        "profile {}: the estimated work, {hours:.1} core-hours of shear runs, is above the \
         bound of {WORK_BOUND_CORE_HOURS} core-hours (about 2 times the paper profile); check \
         the profile, or pass --yes to run it",
        args.profile
    );
    Ok(seconds)
}

/// `mikado run`: execute the plan of the selected figures, publish them and their audit
/// manifest; returns the output directory.
fn run_pipeline(args: &PipelineArgs, jobs: Option<usize>) -> Result<PathBuf> {
    anyhow::ensure!(
        !args.cache.exists() || args.cache.is_dir(),
        "--cache {}: expected a cache directory (or none yet), got a file",
        args.cache.display()
    );
    let (_, profile) = load_profile(args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    let work = check_work(args, &plan)?;
    let out = checked_out(args, &profile, &plan)?;
    let store = Store::new(&args.cache);
    let jobs = jobs.unwrap_or_else(default_jobs).max(1);
    say!(
        "profile {}: {} artifacts for {}; {jobs} jobs; cache {}; estimated cold cost {:.1} core-hours of shear runs",
        args.profile,
        plan.tasks.len(),
        if args.figures.is_empty() {
            "every figure".to_string()
        } else {
            args.figures.join(", ")
        },
        args.cache.display(),
        work / 3600.0
    );
    let quiet = args.quiet();
    let outcome = execute(&plan, &store, jobs, &|m: &str| {
        // Failures and corrupt copies are always told.
        if !quiet || m.contains("FAILED") || m.contains("corrupt") {
            say!("{m}");
        }
    });
    for (t, f) in plan.tasks.iter().zip(&outcome.fates) {
        if let Fate::Failed(e) = f {
            say!("failed: {} {}: {e}", t.stage.name(), t.label);
        }
    }
    let manifest = publish(&args.profile, &profile, &plan, &outcome, &store, &out)
        .map_err(anyhow::Error::msg)?;
    if outcome.count(|f| matches!(f, Fate::Computed { .. })) == 0 && outcome.failed() == 0 {
        say!("nothing to recompute: every artifact was cached");
    }
    say!("{}", outcome.summary());
    say!(
        "figures in {}, audit manifest {}",
        out.display(),
        manifest.display()
    );
    anyhow::ensure!(
        outcome.failed() == 0,
        "{} artifacts failed or were skipped",
        outcome.failed()
    );
    Ok(out)
}

/// `mikado run --executor slurm`: check the plan as a local run would, then submit it.
/// Where a run publishes (`--out`, default `figures/<profile>`), refused when publishing
/// the plan there would leave figures unaudited (`pipeline::check_publish`).
fn checked_out(args: &PipelineArgs, profile: &Profile, plan: &Plan) -> Result<PathBuf> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("figures").join(&args.profile));
    anyhow::ensure!(
        !out.exists() || out.is_dir(),
        "--out {}: expected a folder for the figures (or none yet), got a file",
        out.display()
    );
    mikado::pipeline::check_publish(&args.profile, profile, plan, &out)
        .map_err(anyhow::Error::msg)?;
    Ok(out)
}

fn submit_slurm(args: &PipelineArgs, sbatch_args: &[String]) -> Result<()> {
    let (_, profile) = load_profile(args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    check_work(args, &plan)?;
    let out = checked_out(args, &profile, &plan)?;
    cli::slurm::submit(args, &plan, &out, sbatch_args)
}

fn try_main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Run {
            args,
            jobs,
            executor: Executor::Local,
            ..
        } => {
            run_pipeline(&args, jobs)?;
        }
        Cmd::Run {
            args, sbatch_args, ..
        } => submit_slurm(&args, &sbatch_args)?,
        Cmd::BuildArtifact(b) => cli::slurm::build(b)?,
        Cmd::Verify { args, jobs, strict } => verify(args, jobs, strict)?,
        Cmd::Status { args, jobs } => status(args, jobs)?,
        Cmd::Audit(a) => audit_cmd(a)?,
        Cmd::Generate(a) => generate_cmd(a)?,
        Cmd::Bench(args) => cli::bench::run(args)?,
        Cmd::Shear(a) => shear(a)?,
        Cmd::Draw(a) => draw(a)?,
        Cmd::Cost(a) => cli::cost::run(a)?,
    }
    Ok(())
}

/// `mikado verify`.
fn verify(mut args: PipelineArgs, jobs: Option<usize>, strict: bool) -> Result<()> {
    if !args.figures.is_empty() && !args.figures.iter().any(|f| f == CLAIMS) {
        args.figures.push(CLAIMS.to_string());
    }
    let out = run_pipeline(&args, jobs)?;
    let path = out.join("claims.csv");
    let claims = read_claims(&path).map_err(anyhow::Error::msg)?;
    for c in &claims {
        let reading = if c.reading == "registered" {
            "registered"
        } else {
            "revised"
        };
        tell!(
            "claim {:>2} {reading:<10} m={:<2} {:<12} {}",
            c.id,
            c.midpoints,
            c.verdict.label(),
            c.claim
        );
    }
    // The verdict of record: the registered readings on the paper's model (the first
    // resolution); revised readings and a converged resolution are reported beside.
    let model = claims.first().map_or(1, |c| c.midpoints);
    let registered: Vec<&mikado::verify::Claim> = claims
        .iter()
        .filter(|c| c.reading == "registered" && c.midpoints == model)
        .collect();
    let failed: Vec<String> = registered
        .iter()
        .filter(|c| c.verdict == Verdict::Fail)
        .map(|c| c.id.to_string())
        .collect();
    tell!(
        "table with the numbers: {}",
        out.join("claims.md").display()
    );
    if !failed.is_empty() {
        tell!(
            "{} of {} claims fail (registered readings, m = {model}): {}",
            failed.len(),
            registered.len(),
            failed.join(", ")
        );
    }
    anyhow::ensure!(
        !strict || failed.is_empty(),
        "--strict: {} of {} claims fail (registered readings, m = {model}): {}",
        failed.len(),
        registered.len(),
        failed.join(", ")
    );
    Ok(())
}

/// `mikado status`.
fn status(args: PipelineArgs, jobs: Option<usize>) -> Result<()> {
    let (_, profile) = load_profile(&args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    anyhow::ensure!(
        !args.cache.exists() || args.cache.is_dir(),
        "--cache {}: expected a cache directory (or none yet), got a file",
        args.cache.display()
    );
    let store = Store::new(&args.cache);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("figures").join(&args.profile));
    anyhow::ensure!(
        !out.exists() || out.is_dir(),
        "--out {}: expected the folder of the profile's figures (or none yet), got a file",
        out.display()
    );
    let locked = AuditManifest::load(&out.join("audit.toml")).ok();
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
    let status = Status::of(&plan, &store);
    for (i, t) in plan.tasks.iter().enumerate() {
        let (line, word) = status.line(i, t, locked.as_ref());
        *counts.entry(word).or_default() += 1;
        // A closed pipe (`| head`) ends the listing quietly.
        if !args.quiet && writeln!(stdout, "{line}").is_err() {
            return Ok(());
        }
    }
    let summary: Vec<String> = ["cached", "stale", "corrupt", "missing"]
        .iter()
        .map(|w| format!("{} {w}", counts.get(w).copied().unwrap_or(0)))
        .collect();
    // The per-scene costs, unless --quiet (the summary line alone).
    let model = CostModel::builtin();
    let table = status.cost_table(&plan, &profile, &model, jobs.unwrap_or_else(default_jobs));
    if !args.quiet {
        for line in &table[..table.len() - 2] {
            let _ = writeln!(stdout, "{line}");
        }
        if status.unreadable > 0 {
            let _ = writeln!(
                stdout,
                "({} cached shear runs have a run.csv that cannot be read: their seconds are left out)",
                status.unreadable
            );
        }
        let _ = writeln!(stdout, "{}", table[table.len() - 1]);
    }
    let _ = writeln!(
        stdout,
        "{} artifacts of profile {}: {}; {}",
        plan.tasks.len(),
        args.profile,
        summary.join(", "),
        table[table.len() - 2]
    );
    Ok(())
}

/// `mikado audit`.
fn audit_cmd(a: AuditArgs) -> Result<()> {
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
    let m = AuditManifest::load(&manifest)?;
    // Refused before anything is checked: an audit that checks nothing is no audit.
    if let Some(f) = &figure {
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
    let published_dir = manifest.parent().unwrap_or(std::path::Path::new("."));
    let mut lines = check_published(&m, published_dir, figure.as_deref());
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
    let temp = scratch.is_none();
    let scratch = scratch.unwrap_or_else(|| {
        std::env::temp_dir().join(format!("mikado-audit-{}", std::process::id()))
    });
    let original = Store::new(&cache);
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

/// `mikado generate`.
fn generate_cmd(a: GenerateArgs) -> Result<()> {
    let GenerateArgs {
        width,
        length,
        density,
        seed,
        midpoints,
        merge_tolerance,
        out,
        force,
    } = a;
    // As a profile does (`midpoints` at least 1): without a midpoint a segment between two
    // crosslinks bends only at its ends and cannot buckle; the paper refines every segment.
    anyhow::ensure!(
        midpoints >= 1,
        "--midpoints 0: expected at least 1 (without a midpoint a segment between two crosslinks \
         cannot buckle; the paper adds midpoints between consecutive crosslinks)"
    );
    // Any file the network would replace (a user's own nodes.csv as much as a network's).
    let existing: Vec<String> = mikado::network::io::NETWORK_FILES
        .iter()
        .filter(|f| out.join(f).exists())
        .map(|f| f.to_string())
        .collect();
    anyhow::ensure!(
        force || existing.is_empty(),
        "--out {}: expected a directory without the files a network is written to, got one \
         with {}; --force replaces them (other files stay)",
        out.display(),
        existing.join(", ")
    );
    let params = GenerateParams {
        width,
        length,
        density,
        seed,
        midpoints,
        merge_tolerance: merge_tolerance
            .unwrap_or_else(|| GenerateParams::default_merge_tolerance(length)),
    };
    let (net, report) = generate(&params)?;
    let meta = NetworkMeta::new(&params, &report, &net);
    write_dir(&out, &net, &meta)?;
    let (free, bottom, top) = net.role_counts();
    tell!(
            "network: L/l_c = {:.4} (target {}), l_c = {:.6}; {} filaments deposited, {} kept \
             ({} removed as dangling, {} not connected to both plates); {} crossings, {} crosslinks, \
             {} merged; nodes {} (free {free}, bottom {bottom}, top {top}), segments {}, bends {}; \
             shortest segment {:.3e}",
            report.measured_density,
            params.density,
            report.l_c,
            report.filaments_deposited,
            report.filaments_kept,
            report.filaments_removed_dangling,
            report.filaments_removed_disconnected,
            report.crossings,
            report.crosslinks,
            report.merges,
            net.nodes.len(),
            net.segments.len(),
            net.bends.len(),
            report.shortest_segment
        );
    tell!("written to {}", out.display());
    Ok(())
}

/// `shear --out`: the run's paths, and its lock, held while the run is written. Refused: a
/// path that is not a CSV or not in a folder, a run another process writes, a run already
/// there without --resume or --force, and under --force a record that is not a run's.
fn run_out(
    out: &std::path::Path,
    resume: bool,
    force: bool,
) -> Result<(mikado::shear::run_files::RunPaths, std::fs::File)> {
    use mikado::shear::run_files::RunPaths;
    // The run's CSV: its other files (RUN.toml, RUN.state.csv, RUN.states/) are named from
    // it, so another extension could name one of them (--out run.toml) or a network's file.
    anyhow::ensure!(
        out.extension().is_some_and(|x| x == "csv"),
        "--out {}: expected a path ending in .csv (the run's CSV; RUN.toml, RUN.state.csv and RUN.states/ are written beside it)",
        out.display()
    );
    let paths = RunPaths::new(out);
    let folder = out.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = folder.filter(|d| !d.is_dir()) {
        anyhow::bail!(
            "--out {}: expected a path in an existing folder, but {} is not one",
            out.display(),
            d.display()
        );
    }
    // One process per run, then a run already there is kept unless replaced on purpose (or
    // resumed).
    let lock = paths.lock()?;
    let existing = paths.existing();
    anyhow::ensure!(
        existing.is_empty() || resume || force,
        "--out {}: expected a path without a run, but {} {} there (--resume continues the run, --force replaces it)",
        out.display(),
        existing
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        if existing.len() == 1 { "is" } else { "are" }
    );
    // --force replaces a run, nothing else (not a network's network.toml or nodes.csv, nor a
    // table of the user's).
    if let Some(why) = force.then(|| paths.not_a_run()).flatten() {
        anyhow::bail!("--force: {why}, and is kept");
    }
    Ok((paths, lock))
}

/// `mikado shear`.
fn shear(a: ShearArgs) -> Result<()> {
    let ShearArgs {
        network,
        params,
        save_states,
        resume,
        out,
        force,
        yes,
    } = a;
    let (paths, _lock) = run_out(&out, resume, force)?;
    let params = params.params();
    // Named as the flag the user typed, with the bound a relative check compares against.
    params.validate().map_err(|e| {
        let bound = match e.key {
            "gamma_max" => format!(" (--gamma-min is {})", params.gamma_min),
            _ => String::new(),
        };
        anyhow::anyhow!(
            "--{}: expected {}, got {}{bound}",
            e.key.replace('_', "-"),
            e.expected,
            e.got
        )
    })?;
    for &g in &save_states {
        anyhow::ensure!(
            g.is_finite() && g >= params.gamma_min && g <= params.gamma_max,
            "--save-states {g}: expected strains of the schedule, from --gamma-min {} to --gamma-max {} (a state is saved at the step nearest each)",
            params.gamma_min,
            params.gamma_max
        );
    }
    let stored =
        read_dir(&network).with_context(|| format!("reading network {}", network.display()))?;
    let seconds = CostModel::builtin().run_seconds(
        2.0 * stored.net.nodes.len() as f64,
        params.kappa / params.mu,
        &params.schedule(),
    );
    let hours = seconds / 3600.0;
    anyhow::ensure!(
        yes || hours <= WORK_BOUND_CORE_HOURS,
        "--steps {}: an estimated {hours:.1} core-hours on this network (the cost model), above the bound of {WORK_BOUND_CORE_HOURS} that `run` also has; add --yes to go ahead",
        params.steps,
    );
    // Only now, with every input checked: a refused run removes nothing.
    if force {
        paths.remove_saved_states()?;
    }
    run_to_files(&stored, &params, &save_states, resume, &out, None, |m| {
        tell!("{m}")
    })?;
    Ok(())
}

/// `mikado draw`.
fn draw(a: DrawArgs) -> Result<()> {
    let DrawArgs {
        network,
        state,
        out,
        size,
    } = a;
    // An SVG, and never over a file that is not one (a network's nodes.csv, a run).
    anyhow::ensure!(
        out.extension().is_some_and(|x| x == "svg"),
        "--out {}: expected a path ending in .svg",
        out.display()
    );
    if out.exists() {
        let head = std::fs::read(&out).unwrap_or_default();
        let text = String::from_utf8_lossy(&head[..head.len().min(256)]).into_owned();
        anyhow::ensure!(
            out.is_file()
                && (text.trim_start().starts_with("<svg")
                    || text.trim_start().starts_with("<?xml")),
            "--out {}: expected a new path or an SVG to replace, found a file that is not an SVG",
            out.display()
        );
    }
    let stored =
        read_dir(&network).with_context(|| format!("reading network {}", network.display()))?;
    let loaded = match &state {
        Some(path) => {
            let (sm, pos) = read_state(path, stored.net.nodes.len())?;
            anyhow::ensure!(
                sm.network_sha256 == stored.digest(),
                "{}: the state belongs to another network (network_sha256 {} differs from {})",
                path.display(),
                sm.network_sha256,
                stored.digest()
            );
            Some((sm, pos))
        }
        None => None,
    };
    draw_state(
        &stored,
        loaded.as_ref().map(|(m, p)| (m, p.as_slice())),
        &out,
        size,
    )?;
    tell!("drawn to {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn every_flag_and_argument_of_every_subcommand_is_described() {
        let cli = Cli::command();
        let mut missing = Vec::new();
        for sub in cli.get_subcommands() {
            assert!(
                sub.get_about().is_some(),
                "{} has no description",
                sub.get_name()
            );
            for arg in sub.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                if arg.get_help().is_none() && arg.get_long_help().is_none() {
                    missing.push(format!("{} {id}", sub.get_name()));
                }
            }
        }
        assert!(missing.is_empty(), "undescribed: {missing:?}");
    }
}
