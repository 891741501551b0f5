//! `run`, `verify` and `status`: a profile of `pipeline.toml` planned, computed, published
//! and judged, or its state and cost shown; and the SLURM submission of the same plan.

use crate::*;

/// Where a run publishes: `--out`, default `figures/<profile>`.
fn out_dir(args: &PipelineArgs) -> PathBuf {
    args.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("figures").join(&args.profile))
}

/// The pipeline file and the profile `args` names in it.
pub(crate) fn load_profile(args: &PipelineArgs) -> Result<(PipelineFile, Profile)> {
    let file = PipelineFile::load(&args.config)?;
    let profile = file.profile(&args.profile, &args.config)?.clone();
    Ok((file, profile))
}

/// The plan's estimated core-seconds (the cost model), refused above
/// `WORK_BOUND_CORE_HOURS` unless --yes was given.
pub(crate) fn check_work(args: &PipelineArgs, plan: &Plan) -> Result<f64> {
    let seconds = plan.estimated_seconds(&CostModel::builtin());
    let hours = seconds / 3600.0;
    anyhow::ensure!(
        hours <= WORK_BOUND_CORE_HOURS || args.yes,
        "profile {}: the estimated work, {hours:.1} core-hours of shear runs, is above the \
         bound of {WORK_BOUND_CORE_HOURS} core-hours (half a day on 2 cores); check \
         the profile, or pass --yes to run it",
        args.profile
    );
    Ok(seconds)
}

/// `mikado run`: execute the plan of the selected figures, publish them and their audit
/// manifest; returns the output directory.
pub(crate) fn run_pipeline(args: &PipelineArgs, jobs: Option<usize>) -> Result<PathBuf> {
    anyhow::ensure!(
        !args.cache.exists() || args.cache.is_dir(),
        "--cache {}: expected a cache directory (or none yet), got a file",
        args.cache.display()
    );
    // A cache is its own root: not a published folder, nor inside one or inside another
    // cache (the battery's r44 and x05: a published folder filled with stage folders).
    let here = args.cache.canonicalize().ok();
    if let Some(o) = mikado::pipeline::store::owned_by_tool(&args.cache)
        .filter(|o| !(o.cache_root && Some(&o.at) == here.as_ref()))
    {
        anyhow::bail!(
            "--cache {}: {}; a cache is a folder of its own",
            args.cache.display(),
            o.what
        );
    }
    let (_, profile) = load_profile(args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    let work = check_work(args, &plan)?;
    let out = checked_out(args, &profile, &plan, true)?;
    let store = Store::new(&args.cache);
    store.check_layout(&StageId::ALL.map(|s| s.name()))?;
    let jobs = jobs.unwrap_or_else(default_jobs).max(1);
    let quiet = args.quiet();
    // --quiet: one line at the end (and every failure).
    if !quiet {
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
    }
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
    if quiet {
        say!("{}; figures in {}", outcome.summary(), out.display());
    } else {
        if outcome.count(|f| matches!(f, Fate::Computed { .. })) == 0 && outcome.failed() == 0 {
            say!("nothing to recompute: every artifact was cached");
        }
        say!("{}", outcome.summary());
        say!(
            "figures in {}, audit manifest {}",
            out.display(),
            manifest.display()
        );
    }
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
pub(crate) fn checked_out(
    args: &PipelineArgs,
    profile: &Profile,
    plan: &Plan,
    repair: bool,
) -> Result<PathBuf> {
    let out = out_dir(args);
    anyhow::ensure!(
        !out.exists() || out.is_dir(),
        "--out {}: expected a folder for the figures (or none yet), got a file",
        out.display()
    );
    // The figures and the cache apart: a publish among the artifacts would write files
    // the cache does not list, and a cache inside the figures would be published over.
    let absolute = |p: &std::path::Path| {
        std::path::absolute(p)
            .map(|a| a.components().collect::<PathBuf>())
            .unwrap_or_else(|_| p.to_path_buf())
    };
    let (o, c) = (absolute(&out), absolute(&args.cache));
    anyhow::ensure!(
        !o.starts_with(&c) && !c.starts_with(&o),
        "--out {}: expected a folder outside the cache {} (and the cache outside it)",
        out.display(),
        args.cache.display()
    );
    // A publish killed part way is finished or undone before anything else, whatever this
    // run's profile or figures (a dry run only says so).
    if repair {
        if let Some(found) = mikado::pipeline::repair_publish(&out).map_err(anyhow::Error::msg)? {
            say!("{found}: done");
        }
    } else if let Some(found) = mikado::pipeline::interrupted_publish(&out) {
        say!("{found}");
    }
    mikado::pipeline::check_publish(&args.profile, profile, plan, &out)
        .map_err(anyhow::Error::msg)?;
    Ok(out)
}

/// `mikado run --executor slurm`.
pub(crate) fn submit_slurm(args: &PipelineArgs, slurm: &cli::slurm::SlurmArgs) -> Result<()> {
    let (_, profile) = load_profile(args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    check_work(args, &plan)?;
    let out = checked_out(args, &profile, &plan, !slurm.dry_run)?;
    cli::slurm::submit(args, &plan, &out, slurm)
}

/// `mikado verify`.
pub(crate) fn verify(mut args: PipelineArgs, jobs: Option<usize>, strict: bool) -> Result<()> {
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
pub(crate) fn status(args: PipelineArgs, jobs: Option<usize>) -> Result<()> {
    let (_, profile) = load_profile(&args)?;
    let plan = Plan::new(&args.profile, &profile, &args.figures)?;
    anyhow::ensure!(
        !args.cache.exists() || args.cache.is_dir(),
        "--cache {}: expected a cache directory (or none yet), got a file",
        args.cache.display()
    );
    let store = Store::new(&args.cache);
    store.check_layout(&StageId::ALL.map(|s| s.name()))?;
    let out = out_dir(&args);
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
    if let Some(why) = mikado::pipeline::interrupted_publish(&out) {
        let _ = writeln!(stdout, "{why}");
    }
    Ok(())
}
