//! `mikado cost`: the cost model's calibration (`assets/cost.toml`), refitted from the shear
//! runs of a cache, and how well it predicts each of them.

use anyhow::{Context, Result};
use mikado::pipeline::cost::saved::{read_runs, write_runs};
use mikado::pipeline::cost::{measured_runs, CostModel, MeasuredRun};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CostArgs {
    /// The cache whose complete shear runs are read (one per network, kappa and direction).
    #[arg(long, default_value = "cache")]
    pub cache: PathBuf,
    /// Read the runs from a file that --save-runs wrote, instead of a cache.
    #[arg(long, value_name = "CSV", conflicts_with = "cache")]
    pub runs: Option<PathBuf>,
    /// Also write the runs read (one row per strain step: the network's size, kappa/mu, the
    /// strain, its iterations and seconds) to this CSV, which --runs reads back: the
    /// measurements outlive the cache.
    #[arg(long, value_name = "CSV")]
    pub save_runs: Option<PathBuf>,
    /// Fit the model to the cache's runs and write it to --out (otherwise the shipped
    /// calibration is compared with them).
    #[arg(long)]
    pub fit: bool,
    /// Where --fit writes the calibration (the tool ships assets/cost.toml; rebuild to use it).
    #[arg(long, default_value = "assets/cost.toml")]
    pub out: PathBuf,
    /// The date written into the fitted calibration (YYYY-MM-DD).
    #[arg(long, requires = "fit")]
    pub date: Option<String>,
    /// Only the runs of networks of this box width W and filament length L (e.g. 7,2: the
    /// paper's size), whose iterations the calibration is to price.
    #[arg(long, value_name = "W,L", value_delimiter = ',')]
    pub size: Option<Vec<f64>>,
    /// With --fit: keep the seconds of a Newton iteration (and their exponent of the degrees
    /// of freedom) of this earlier calibration, refitting only the iterations: for a cache
    /// whose runs were timed on a shared machine, where the iteration counts hold but the
    /// seconds were slowed by other work.
    #[arg(long, requires = "fit", value_name = "CALIBRATION")]
    pub seconds_from: Option<PathBuf>,
    /// With --fit: keep the iterations (the table by kappa and strain, and the step's and
    /// the midpoints' exponents) of this earlier calibration, refitting only the seconds of
    /// an iteration: for runs timed on an idle machine that are too few to fit the table.
    #[arg(
        long,
        requires = "fit",
        conflicts_with = "seconds_from",
        value_name = "CALIBRATION"
    )]
    pub iterations_from: Option<PathBuf>,
}

/// The calibration at `path` (`flag` names it in an error).
fn read_calibration(flag: &str, path: &std::path::Path) -> Result<CostModel> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("{flag} {}", path.display()))?;
    toml::from_str::<CostModel>(&text).map_err(|e| {
        anyhow::anyhow!(
            "{flag} {}: expected a cost calibration (as --fit writes): {e}",
            path.display()
        )
    })
}

pub fn run(a: CostArgs) -> Result<()> {
    if let Some(d) = &a.date {
        anyhow::ensure!(
            mikado::scene::check::is_calendar_date(d),
            "--date {d}: expected a date of the calendar, YYYY-MM-DD"
        );
    }
    // The saved runs replace only saved runs, never another file of the user's.
    if let Some(p) = a.save_runs.as_ref().filter(|p| p.exists()) {
        anyhow::ensure!(
            p.is_file() && read_runs(p).is_ok(),
            "--save-runs {}: a file that is not a table of saved runs is there; --save-runs writes only a new path or over saved runs",
            p.display()
        );
    }
    // The calibration replaces only a calibration (the shipped one, an earlier fit), never
    // another file of the user's.
    if a.fit && a.out.exists() {
        let text = std::fs::read_to_string(&a.out).unwrap_or_default();
        anyhow::ensure!(
            a.out.is_file() && toml::from_str::<CostModel>(&text).is_ok(),
            "--out {}: a file that is not a cost calibration is there; --fit writes only a new path or over a calibration",
            a.out.display()
        );
    }
    if let Some(size) = &a.size {
        anyhow::ensure!(
            size.len() == 2,
            "--size: expected W,L (two numbers), got {} values",
            size.len()
        );
        anyhow::ensure!(
            size.iter().all(|v| v.is_finite() && *v > 0.0),
            "--size {},{}: expected W,L, the box width and filament length, two finite numbers > 0",
            super::flags::shown(size[0]),
            super::flags::shown(size[1])
        );
    }
    let kept = match &a.seconds_from {
        None => None,
        Some(p) => Some(read_calibration("--seconds-from", p)?),
    };
    let kept_iterations = match &a.iterations_from {
        None => None,
        Some(p) => Some(read_calibration("--iterations-from", p)?),
    };
    let (mut runs, source) = match &a.runs {
        Some(p) => (read_runs(p)?, format!("--runs {}", p.display())),
        None => (
            measured_runs(&a.cache),
            format!("--cache {}", a.cache.display()),
        ),
    };
    if let Some(size) = &a.size {
        runs.retain(|r| r.size == (size[0], size[1]));
    }
    anyhow::ensure!(
        !runs.is_empty(),
        "{source}: expected complete shear runs{}, found none",
        a.size
            .as_ref()
            .map_or(String::new(), |s| format!(" of W = {}, L = {}", s[0], s[1]))
    );
    let model = if a.fit {
        let date = a.date.clone().unwrap_or_else(|| "undated".into());
        let iterations: u64 = runs.iter().flat_map(|r| &r.iterations).sum();
        let m = CostModel::fit(
            &runs,
            &format!(
                "{date}: {} runs{}, {iterations} Newton iterations, of {}",
                runs.len(),
                a.size
                    .as_ref()
                    .map_or(String::new(), |s| format!(" of W = {}, L = {}", s[0], s[1])),
                match &a.runs {
                    Some(p) => format!("the saved runs {}", p.display()),
                    None => format!("cache {}", a.cache.display()),
                }
            ),
        )
        .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        let m = match (&kept, &kept_iterations) {
            (Some(k), _) => m.with_iteration_time_of(k),
            (None, Some(k)) => k.clone().with_iteration_time_of(&m),
            (None, None) => m,
        };
        let text = toml::to_string(&m).context("writing the calibration")?;
        let header = "# The cost model's calibration (src/pipeline/cost.rs), written by `mikado cost --fit`;\n# refit from a cache with `mikado cost --fit --cache CACHE --size 7,2 --date YYYY-MM-DD`.\n";
        let kept_note = if kept.is_some() {
            "# The seconds of an iteration are an earlier calibration's (--seconds-from): see `fitted`.\n"
        } else if kept_iterations.is_some() {
            "# The iterations are an earlier calibration's (--iterations-from), the seconds of an iteration refitted: see `fitted`.\n"
        } else {
            ""
        };
        std::fs::write(&a.out, format!("{header}{kept_note}{text}"))
            .with_context(|| format!("--out {}", a.out.display()))?;
        println!("wrote {}", a.out.display());
        m
    } else {
        CostModel::builtin()
    };
    if let Some(p) = &a.save_runs {
        write_runs(p, &runs)?;
        println!("wrote {} runs to {}", runs.len(), p.display());
    }
    report(&model, &runs);
    Ok(())
}

/// The model against each run, and in total.
fn report(m: &CostModel, runs: &[MeasuredRun]) {
    println!(
        "calibration: {}; {:.4} s per Newton iteration at 1e4 degrees of freedom, x (dof/1e4)^{:.3}; iterations x ((m + 1)/2)^{:.2} at m midpoints",
        m.fitted, m.seconds_per_iteration, m.dof_exponent, m.midpoints_exponent
    );
    println!(
        "{:>9} {:>8} {:>6} {:>10} {:>10} {:>9} {:>9} {:>6}  run",
        "dof", "kappa/mu", "steps", "iter est", "iter meas", "s est", "s meas", "ratio"
    );
    let (mut est, mut meas) = (0.0, 0.0);
    let mut ratios = Vec::new();
    for r in runs {
        let it_est = m.run_iterations(r.kappa_over_mu, r.midpoints, &r.gammas);
        let s_est = m.run_seconds(r.dof_paper, r.midpoints, r.kappa_over_mu, &r.gammas);
        let it: u64 = r.iterations.iter().sum();
        let s: f64 = r.seconds.iter().fold(0.0, |a, b| a + b);
        est += s_est;
        meas += s;
        if s > 0.0 {
            ratios.push(s_est / s);
        }
        println!(
            "{:>9.0} {:>8.0e} {:>6} {:>10.0} {:>10} {:>9.1} {:>9.1} {:>6.2}  {}",
            r.dof,
            r.kappa_over_mu,
            r.gammas.len(),
            it_est,
            it,
            s_est,
            s,
            s_est / s,
            r.label
        );
    }
    ratios.sort_by(f64::total_cmp);
    let q = |f: f64| ratios[((ratios.len() - 1) as f64 * f).round() as usize];
    if !ratios.is_empty() {
        println!(
            "{} runs: estimated {est:.0} core-s against measured {meas:.0} (ratio {:.2}); per run, estimated/measured: median {:.2}, 10% {:.2}, 90% {:.2}",
            runs.len(),
            est / meas,
            q(0.5),
            q(0.1),
            q(0.9)
        );
    }
}
