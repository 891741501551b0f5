//! `shear`: one network sheared along a strain grid, into a run directory.

use crate::*;
use mikado::pipeline::cost::{dof, paper_dof};

/// `shear --out`: the run's paths, and its lock, held while the run is written. Refused: a
/// path that is not a CSV or not in a folder, a run another process writes, a run already
/// there without --resume or --force, and under --force a record that is not a run's.
pub(crate) fn run_out(
    out: &std::path::Path,
    resume: bool,
    force: bool,
) -> Result<(mikado::shear::run_files::RunPaths, std::fs::File)> {
    use mikado::shear::run_files::RunPaths;
    // The run's CSV: its other files (RUN.toml, RUN.state.csv, RUN.states/) are named from
    // it, so another extension could name one of them (--out run.toml) or a network's file.
    // ".csv" alone is a hidden file's name without an extension: it names no run.
    anyhow::ensure!(
        out.file_name().is_none_or(|n| n != ".csv"),
        "--out {}: expected a run's name before .csv (RUN.csv: RUN.toml, RUN.state.csv and RUN.states/ are named from it)",
        out.display()
    );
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
    // Not into the cache or a published folder, whose files the tool vouches for (the
    // battery's x08: --force replaced a cache artifact's run).
    if let Some(o) =
        mikado::pipeline::store::owned_by_tool(folder.unwrap_or(std::path::Path::new(".")))
    {
        anyhow::bail!(
            "--out {}: {}; a run is written outside the tool's own folders",
            out.display(),
            o.what
        );
    }
    // A run already there is kept unless replaced on purpose (or resumed); --force replaces a
    // run, nothing else (not a network's network.toml or nodes.csv, nor a table of the
    // user's). Checked before the lock is taken, so that a refusal leaves no lock file in the
    // user's folder, and again under it (one process per run).
    let refusal = || -> Option<String> {
        let existing = paths.existing();
        if !(existing.is_empty() || resume || force) {
            // Only a run's files can be continued or replaced: for anything else (a network's
            // nodes.csv, a table of the user's) neither flag would help (the battery's s43).
            let advice = match paths.not_a_run() {
                None => "--resume continues the run, --force replaces it".to_string(),
                Some(why) => format!(
                    "{why}, which neither --resume nor --force writes over: choose another --out"
                ),
            };
            return Some(format!(
                "--out {}: expected a path without a run, but {} {} there ({advice})",
                out.display(),
                existing
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                if existing.len() == 1 { "is" } else { "are" }
            ));
        }
        force
            .then(|| paths.not_a_run())
            .flatten()
            .map(|why| format!("--force: {why}, and is kept"))
    };
    if let Some(why) = refusal() {
        anyhow::bail!(why);
    }
    let lock = paths.lock()?;
    if let Some(why) = refusal() {
        anyhow::bail!(why);
    }
    Ok((paths, lock))
}

/// `mikado shear`.
pub(crate) fn shear(a: ShearArgs) -> Result<()> {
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
            "gamma_max" => format!(
                " (--gamma-min is {})",
                super::flags::shown(params.gamma_min)
            ),
            _ => String::new(),
        };
        // The ratio of two flags names both (the battery's `--mu 1e300` blamed --kappa).
        let flag = match e.key {
            "kappa_over_mu" => "--kappa with --mu".to_string(),
            key => format!("--{}", key.replace('_', "-")),
        };
        anyhow::anyhow!("{flag}: expected {}, got {}{bound}", e.expected, e.got)
    })?;
    // The last strain the run reaches: --gamma-max, or the window's end (the battery's s85:
    // a strain beyond the window saved nothing and said nothing).
    let (grid, window) = (params.grid(), params.schedule().len());
    let last = grid
        .get(window.wrapping_sub(1))
        .copied()
        .unwrap_or(params.gamma_max);
    for &g in &save_states {
        anyhow::ensure!(
            g.is_finite() && g >= params.gamma_min && g <= params.gamma_max,
            "--save-states {}: expected strains of the schedule, from --gamma-min {} to --gamma-max {} (a state is saved at the step nearest each)",
            super::flags::shown(g),
            super::flags::shown(params.gamma_min),
            super::flags::shown(params.gamma_max)
        );
        // Placed on the whole grid, as the run places it.
        let nearest = mikado::shear::run_files::nearest_steps(&grid, &[g]);
        anyhow::ensure!(
            nearest.iter().all(|&i| i < window),
            "--save-states {}: expected a strain the run reaches, up to {last:.4e} (its last, --window {window}), not beyond",
            super::flags::shown(g)
        );
    }
    let stored = super::network::read_network(&network)?;
    // The model prices an iteration by the network's dof at m = 1: this network's own,
    // scaled by the planner's estimate of the two.
    let meta = &stored.meta;
    let g = mikado::network::generate::GenerateParams {
        width: meta.width,
        length: meta.length,
        density: meta.target_density,
        seed: meta.seed,
        midpoints: meta.midpoints,
        merge_tolerance: meta.merge_tolerance,
    };
    let dof_paper = 2.0 * stored.net.nodes.len() as f64 * paper_dof(&g) / dof(&g).max(1.0);
    let seconds = CostModel::builtin().run_seconds(
        dof_paper,
        stored.meta.midpoints,
        params.kappa / params.mu,
        &params.schedule(),
    );
    let hours = seconds / 3600.0;
    anyhow::ensure!(
        yes || hours <= WORK_BOUND_CORE_HOURS,
        "--steps {}: an estimated {hours:.1} core-hours on this network (the cost model), above the bound of {WORK_BOUND_CORE_HOURS} that `run` also has; add --yes to go ahead",
        params.steps,
    );
    // A resume prices nothing: its cost is what is left, known only once its rows are read.
    if !resume {
        tell!("{}", cost_line(&params, seconds));
    }
    // Only now, with every input checked: a refused run removes nothing.
    if force {
        paths.remove_saved_states()?;
    }
    run_to_files_recorded(&stored, &params, &save_states, resume, &out, |m| {
        tell!("{m}")
    })?;
    Ok(())
}

/// What the run costs, said before its first strain (a slow `--solver cg` run is no silent
/// minutes): the cost model's time for Newton; for the other minimizers their iteration
/// cap, the model pricing Newton only.
fn cost_line(params: &mikado::shear::ShearParams, seconds: f64) -> String {
    let strains = params.schedule().len();
    let solver = mikado::choice::Choice::name(params.solver);
    if params.solver.is_newton() {
        return format!(
            "{strains} strains, {solver}: {} by the cost model",
            duration(seconds)
        );
    }
    let cap = match params.max_iter {
        0 => mikado::shear::OTHER_MAX_ITER,
        n => n,
    };
    format!(
        "{strains} strains, {solver}: at most {cap} iterations per minimization (--max-iter; each halving of a step is another); the cost model prices Newton at {}, and {solver} is slower by orders of magnitude on soft networks (docs/benchmarks.md); a line a minute tells a strain still minimizing",
        duration(seconds)
    )
}

/// "under a second", or about as long as `status` says ("about 12 s", "about 1 h 05 min").
fn duration(seconds: f64) -> String {
    if seconds < 1.0 {
        "under a second".to_string()
    } else {
        format!("about {}", mikado::pipeline::status::hours(seconds))
    }
}
