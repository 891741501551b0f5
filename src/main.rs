//! The `mikado` command line. Errors are reported with their full chain; exit code 1.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{read_dir, write_dir, NetworkMeta};
use mikado::pipeline::audit::{
    audit, check_against_cache, check_published, AuditLine, AuditManifest, Sample,
};
use mikado::pipeline::config::{PipelineFile, Profile};
use mikado::pipeline::cost::CostModel;
use mikado::pipeline::plan::{Plan, StageId, WORK_BOUND_CORE_HOURS};
use mikado::pipeline::status::Status;
use mikado::pipeline::store::Store;
use mikado::pipeline::{execute, publish, Fate};
use mikado::plot::network::draw_state;
use mikado::scene::CLAIMS;
use mikado::shear::run_files::{read_state, run_to_files_recorded};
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
        /// stage, its tasks bundles of missing artifacts, then a job that publishes; the
        /// command submits them, prints the job ids and returns).
        #[arg(long, value_enum, default_value_t = Executor::Local)]
        executor: Executor,
        #[command(flatten)]
        slurm: cli::slurm::SlurmArgs,
    },
    /// Build artifacts of a profile's plan into the cache (what each task of a SLURM job
    /// array runs): the keys on line --index of the key file --keys, one after the other.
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
    /// List the artifacts of a profile's figures: cached, stale, corrupt or missing, what
    /// each scene costs (estimated cold, and measured on what is cached), and a summary line.
    #[command(
        mut_arg("out", |a| a.help(
            "Where the last run's audit manifest is looked for, to tell stale artifacts \
             (published at another key) from missing ones (default: figures/<profile>)"
        )),
        mut_arg("quiet", |a| a.help(
            "Only the summary line (the artifacts' counts and the wall time of the work, cold and \
             still to compute), without the line per artifact and the table per scene"
        )),
        mut_arg("yes", |a| a.hide(true)),
        mut_arg("cache", |a| a.help(
            "The content-addressed cache of artifacts, read only (status creates nothing)"
        ))
    )]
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
    /// Replace an SVG already at --out (never a file of another kind).
    #[arg(long)]
    force: bool,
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
    /// above 24 core-hours (the cost model; half a day on 2 cores).
    #[arg(long)]
    yes: bool,
    /// Only the summary: run writes one line at the end (and every failure). Without it, run and verify write a progress line per artifact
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

fn try_main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Run {
            args,
            jobs,
            executor: Executor::Local,
            slurm,
        } => {
            slurm.refuse_without_slurm()?;
            cli::pipeline::run_pipeline(&args, jobs)?;
        }
        Cmd::Run { args, slurm, .. } => cli::pipeline::submit_slurm(&args, &slurm)?,
        Cmd::BuildArtifact(b) => cli::slurm::build(b)?,
        Cmd::Verify { args, jobs, strict } => cli::pipeline::verify(args, jobs, strict)?,
        Cmd::Status { args, jobs } => cli::pipeline::status(args, jobs)?,
        Cmd::Audit(a) => cli::audit::audit_cmd(a)?,
        Cmd::Generate(a) => cli::network::generate_cmd(a)?,
        Cmd::Bench(args) => cli::bench::run(args)?,
        Cmd::Shear(a) => cli::shear::shear(a)?,
        Cmd::Draw(a) => cli::network::draw(a)?,
        Cmd::Cost(a) => cli::cost::run(a)?,
    }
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

    /// `status` builds nothing: its help offers no `--yes`, and its `--out` and `--quiet`
    /// speak of what status does with them, not of `run`'s figures and progress lines.
    #[test]
    fn status_help_describes_status_not_run() {
        let mut cli = Cli::command();
        let status = cli.find_subcommand_mut("status").unwrap();
        let help = status.render_help().to_string();
        assert!(!help.contains("--yes"), "{help}");
        for arg in status.get_arguments().filter(|a| !a.is_hide_set()) {
            let text = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            for word in ["run ", "run:", "verify", "progress"] {
                assert!(!text.contains(word), "status --{}: {text}", arg.get_id());
            }
        }
    }
}
