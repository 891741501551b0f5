//! `mikado bench`: the three benchmarks and their tables.

use anyhow::{Context, Result};
use mikado::bench::{
    bench_generate, measure_costs, peak_rss_bytes, run_bench, run_shear_bench, BenchParams,
    RowMark, ShearBenchParams, GENERATE_SIZES,
};
use mikado::minimize::newton::Ordering;
use mikado::minimize::Solver;
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::Network;
use mikado::shear::{Predictor, ShearParams};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchPart {
    /// Network generation at three sizes.
    Generate,
    /// Speed against accuracy of the minimizers on one strain step (gamma 0.0100 -> 0.0125).
    Minimize,
    /// Whole shear runs (`mikado shear`'s default schedule: 40 strains from 1e-3 to gamma = 2),
    /// solver against solver.
    Shear,
    /// The cost of each counted operation (energy, Hessian, factorization, solve, product)
    /// in gradient evaluations: the weights of the work unit of the minimize part and Fig. 6.
    Costs,
    /// Fill-reducing orderings of the Hessian against each other: faer's AMD and nested
    /// dissection from the node coordinates (W = 7, L = 2, L/l_c = 15, 20, 40, 60).
    Ordering,
}

/// Flags of `mikado bench`. Network and stiffness defaults depend on the part: one strain
/// step on W = 7, L = 1, L/l_c = 15 at kappa = 1e-3, 1e-5, 1e-7 for every minimizer; shear
/// runs on W = 7, L = 2, L/l_c = 20 at kappa = 1e-5 for newton-ls and newton.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct BenchArgs {
    /// Run only one part (default: generate and minimize).
    #[arg(long, value_enum)]
    only: Option<BenchPart>,
    /// Box width W, in the length unit of L [default: 7].
    #[arg(allow_hyphen_values = true, long)]
    width: Option<f64>,
    /// Filament length L [default: 1; shear and ordering: 2].
    #[arg(allow_hyphen_values = true, long)]
    length: Option<f64>,
    /// Target density L/l_c [default: 15; shear: 20; ordering: 15, 20, 40 and 60].
    #[arg(allow_hyphen_values = true, long)]
    density: Option<f64>,
    /// Seed of the network.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Bending stiffnesses, comma separated [default: 1e-3,1e-5,1e-7; shear: 1e-5, one value;
    /// costs: 1e-5].
    #[arg(allow_hyphen_values = true, long, value_delimiter = ',')]
    kappa: Vec<f64>,
    /// Minimizers, comma separated [default: all; shear: newton-ls,newton].
    #[arg(long, value_delimiter = ',', value_parser = super::flags::choice::<Solver>())]
    solvers: Vec<Solver>,
    /// Work budget of each one-step run, in gradient-evaluation equivalents (minimize part).
    #[arg(allow_hyphen_values = true, long, default_value_t = 1e5)]
    work_limit: f64,
    /// Wall-clock cap on each one-step run, in seconds, besides the work budget (minimize part).
    #[arg(allow_hyphen_values = true, long)]
    time_limit: Option<f64>,
    /// Shear part: run only the first N strains of the 40-step schedule.
    #[arg(long)]
    steps: Option<usize>,
    /// Shear part: fill-reducing orderings of the factorization, comma separated; every
    /// solver runs with each [default: auto].
    #[arg(long, value_delimiter = ',', value_parser = super::flags::choice::<Ordering>())]
    orderings: Vec<Ordering>,
    /// Shear part: the initial guess of each strain step.
    #[arg(long, value_parser = super::flags::choice::<Predictor>(), default_value = "affine")]
    predictor: Predictor,
    /// Write the table (of the minimize or shear part) as CSV.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace a file at --out that is not a table of this benchmark part.
    #[arg(long)]
    force: bool,
}

/// Nothing of the user's is replaced: a file at `--out` is one of this part's tables (it
/// reads as rows `T`), unless `--force`. Checked before the benchmark runs.
fn check_out<T: serde::de::DeserializeOwned>(a: &BenchArgs, part: &str) -> Result<()> {
    // Never into the cache or a published folder, whose tables are the tool's artifacts.
    if let Some(out) = &a.out {
        let folder = out.parent().unwrap_or(Path::new("."));
        if let Some(o) = mikado::pipeline::store::owned_by_tool(folder) {
            anyhow::bail!(
                "--out {}: {}; a benchmark table is written outside the tool's own folders",
                out.display(),
                o.what
            );
        }
    }
    let Some(out) = a.out.as_deref().filter(|o| !a.force && o.exists()) else {
        return Ok(());
    };
    let ours = csv::Reader::from_path(out).is_ok_and(|mut r| {
        let rows: Vec<Result<T, _>> = r.deserialize().collect();
        !rows.is_empty() && rows.iter().all(|r| r.is_ok())
    });
    anyhow::ensure!(
        ours,
        "--out {}: expected a path without a file, or a table of `bench --only {part}` to replace, got another file (--force replaces it)",
        out.display()
    );
    Ok(())
}

pub fn run(a: BenchArgs) -> Result<()> {
    anyhow::ensure!(
        a.kappa.iter().all(|k| k.is_finite() && *k > 0.0),
        "--kappa: expected positive finite values, got {:?}",
        a.kappa
    );
    anyhow::ensure!(
        a.time_limit
            .is_none_or(|t| t.is_finite() && t > 0.0 && t <= mikado::shear::MAX_STEP_SECONDS),
        "--time-limit: expected a positive number of seconds, at most 3.2e7 (a year), got {}",
        super::flags::shown(a.time_limit.unwrap_or(f64::NAN))
    );
    anyhow::ensure!(
        a.work_limit.is_finite() && a.work_limit >= 1.0,
        "--work-limit: expected a number of gradient evaluations >= 1, got {}",
        a.work_limit
    );
    anyhow::ensure!(
        a.out.is_none() || !matches!(a.only, Some(BenchPart::Costs | BenchPart::Ordering)),
        "--out: the costs and ordering parts print their table only (--out is for the minimize and shear parts)"
    );
    // The generate part times its fixed sizes (GENERATE_SIZES): a network flag would be
    // ignored (the battery's `--only generate --width 1e6`).
    if a.only == Some(BenchPart::Generate) {
        let given = [
            ("--width", a.width.is_some(), "minimize, shear and ordering"),
            (
                "--length",
                a.length.is_some(),
                "minimize, shear and ordering",
            ),
            (
                "--density",
                a.density.is_some(),
                "minimize, shear and ordering",
            ),
            ("--kappa", !a.kappa.is_empty(), "minimize, shear and costs"),
            ("--solvers", !a.solvers.is_empty(), "minimize and shear"),
            ("--steps", a.steps.is_some(), "shear"),
            ("--out", a.out.is_some(), "minimize and shear"),
        ];
        if let Some((flag, _, parts)) = given.iter().find(|(_, g, _)| *g) {
            let sizes: Vec<String> = mikado::bench::GENERATE_SIZES
                .iter()
                .map(|(w, d)| format!("W = {w}, L/l_c = {d}"))
                .collect();
            anyhow::bail!(
                "{flag}: the generate part times its own networks ({}; L = 1) and writes no table; {flag} is for the {parts} part{}",
                sizes.join("; "),
                if parts.contains(" and ") { "s" } else { "" }
            );
        }
    }
    match a.only {
        Some(BenchPart::Shear) => check_out::<mikado::bench::ShearBenchRow>(&a, "shear")?,
        Some(BenchPart::Minimize) | None => check_out::<mikado::bench::BenchRow>(&a, "minimize")?,
        _ => {}
    }
    match a.only {
        Some(BenchPart::Shear) => return shear(&a),
        Some(BenchPart::Costs) => return costs(&a),
        Some(BenchPart::Ordering) => return ordering(&a),
        _ => {}
    }
    if a.only != Some(BenchPart::Minimize) {
        generation()?;
    }
    if a.only != Some(BenchPart::Generate) {
        minimize(&a)?;
    }
    Ok(())
}

fn generation() -> Result<()> {
    let scratch = std::env::temp_dir().join(format!("mikado-bench-{}", std::process::id()));
    let timings = bench_generate(&GENERATE_SIZES, &scratch)
        .map_err(|e| anyhow::anyhow!("generate benchmark: {e}"))?;
    tell!("generate (L = 1, seed 1; peak memory is the process's so far):");
    tell!(
        "{:>5} {:>6} {:>9} {:>9} {:>10} {:>8} {:>9}",
        "W",
        "L/l_c",
        "filaments",
        "nodes",
        "generate_s",
        "write_s",
        "peak_MB"
    );
    for t in &timings {
        tell!(
            "{:>5} {:>6} {:>9} {:>9} {:>10.3} {:>8.3} {:>9.0}",
            t.width,
            t.density,
            t.filaments,
            t.nodes,
            t.generate_seconds,
            t.write_seconds,
            t.peak_rss_bytes.map_or(f64::NAN, |b| b as f64 / 1e6)
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(())
}

/// Generate the benchmark network and say what it is; returns it with its measured L/l_c.
fn network(width: f64, length: f64, density: f64, seed: u64) -> Result<(Network, f64)> {
    let params = GenerateParams {
        width,
        length,
        density,
        seed,
        midpoints: 1,
        merge_tolerance: GenerateParams::default_merge_tolerance(length),
    };
    let t = std::time::Instant::now();
    let (net, report) = generate(&params)?;
    let (free, _, _) = net.role_counts();
    tell!(
        "network W={width} L={length} L/l_c={:.3} seed={seed}: {} nodes, {} dofs, \
         shortest segment {:.2e}, generated in {:.2} s",
        report.measured_density,
        net.nodes.len(),
        2 * free,
        report.shortest_segment,
        t.elapsed().as_secs_f64()
    );
    Ok((net, report.measured_density))
}

/// The one-step benchmark network (minimize and costs parts): W = 7, L = 1, L/l_c = 15
/// unless the flags say otherwise.
fn step_network(a: &BenchArgs) -> Result<(Network, f64)> {
    network(
        a.width.unwrap_or(7.0),
        a.length.unwrap_or(1.0),
        a.density.unwrap_or(15.0),
        a.seed,
    )
}

fn minimize(a: &BenchArgs) -> Result<()> {
    let (net, _) = step_network(a)?;
    let defaults = BenchParams::default();
    let bp = BenchParams {
        kappas: if a.kappa.is_empty() {
            defaults.kappas.clone()
        } else {
            a.kappa.clone()
        },
        solvers: if a.solvers.is_empty() {
            Solver::ALL.to_vec()
        } else {
            a.solvers.clone()
        },
        work_limit: a.work_limit,
        time_limit: a.time_limit.map(std::time::Duration::from_secs_f64),
        ..defaults
    };
    let (rows, refs) = run_bench(&net, &bp, |msg| say!("{msg}"));
    for r in &refs {
        tell!(
            "reference kappa {:e}: sigma_s {:.12e} (newton, residual {:.1e}, {:.2} s, {})",
            r.kappa,
            r.sigma_s,
            r.residual,
            r.seconds,
            if r.converged {
                "converged"
            } else {
                "NOT converged"
            }
        );
    }
    tell!(
        "{:<9} {:>7} {:>9} {:>10} {:>9} {:>6} {:>7} {:>9} {:>11} {:>11} end",
        "solver",
        "kappa",
        "mark",
        "work",
        "seconds",
        "fact",
        "solves",
        "residual",
        "sigma_s_err",
        "sigma_n_err"
    );
    for r in rows.iter().filter(|r| r.mark != RowMark::Work) {
        let mark = match (r.mark, r.mark_value) {
            (RowMark::Residual, Some(t)) => format!("r<={t:.0e}"),
            (RowMark::NrRule, Some(t)) => format!("nr {t:.0e}"),
            _ => "end".to_string(),
        };
        tell!(
            "{:<9} {:>7.0e} {:>9} {:>10.0} {:>9.3} {:>6} {:>7} {:>9.2e} {:>11.2e} {:>11.2e} {}",
            r.solver.as_str(),
            r.kappa,
            mark,
            r.work,
            r.seconds,
            r.factorizations,
            r.solves,
            r.residual,
            r.sigma_s_error,
            r.sigma_n_error,
            r.termination.as_str()
        );
    }
    if let Some(mb) = peak_rss_bytes() {
        tell!("peak resident memory: {:.0} MB", mb as f64 / 1e6);
    }
    write_csv(a.out.as_deref(), &rows)
}

fn costs(a: &BenchArgs) -> Result<()> {
    let (net, _) = step_network(a)?;
    let kappas = if a.kappa.is_empty() {
        vec![1e-5]
    } else {
        a.kappa.clone()
    };
    tell!(
        "{:>7} {:>12} {:>8} {:>8} {:>13} {:>7} {:>8}",
        "kappa",
        "gradient_ms",
        "energy",
        "hessian",
        "factorization",
        "solve",
        "product"
    );
    for kappa in kappas {
        let (c, seconds) = measure_costs(&net, kappa, 0.0125, 0.3);
        tell!(
            "{:>7.0e} {:>12.3} {:>8.2} {:>8.2} {:>13.1} {:>7.2} {:>8.2}",
            kappa,
            1e3 * seconds,
            c.energy,
            c.hessian,
            c.factorization,
            c.solve,
            c.product
        );
    }
    tell!("(costs in gradient evaluations; gradient_ms: one gradient evaluation)");
    Ok(())
}

fn ordering(a: &BenchArgs) -> Result<()> {
    use mikado::energy::NetworkEnergy;
    use mikado::minimize::newton::ordering::nested_dissection;
    use mikado::minimize::newton::ordering_stats;
    use mikado::minimize::SparseHessian;
    let densities = a.density.map_or(vec![15.0, 20.0, 40.0, 60.0], |d| vec![d]);
    tell!(
        "{:>6} {:>8} {:>10} {:>12} {:>12} {:>8} {:>10} {:>10} {:>7}",
        "L/l_c",
        "dof",
        "nnz(H)",
        "nnz(L) amd",
        "nnz(L) nd",
        "ratio",
        "amd_s",
        "nd_s",
        "speedup"
    );
    for d in densities {
        let length = a.length.unwrap_or(2.0);
        let (net, _) = network(a.width.unwrap_or(7.0), length, d, a.seed)?;
        let e = NetworkEnergy::new(&net, 1.0, a.kappa.first().copied().unwrap_or(1e-5));
        let obj = e.at(0.0);
        let pat = obj.pattern();
        let mut h = vec![0.0; pat.row_idx.len()];
        obj.hessian(&vec![0.0; e.n_dof()], &mut h);
        // The reference Hessian is only semidefinite (floppy bending modes at kappa -> 0):
        // a small shift makes it factorizable; the fill does not depend on the values.
        let top = pat
            .diagonal_slots()
            .iter()
            .fold(0.0f64, |m, &k| m.max(h[k]));
        for k in pat.diagonal_slots() {
            h[k] += 1e-8 * top;
        }
        let t = std::time::Instant::now();
        let order = nested_dissection(pat, &e.dof_positions());
        let nd_order_s = t.elapsed().as_secs_f64();
        let amd = ordering_stats(pat, &h, None, 3).context("AMD factorization")?;
        let nd =
            ordering_stats(pat, &h, Some(&order), 3).context("nested-dissection factorization")?;
        tell!(
            "{:>6} {:>8} {:>10} {:>12} {:>12} {:>8.3} {:>10.4} {:>10.4} {:>7.2}  (orderings: amd {:.3} s incl. symbolic, nd {:.3} s + {:.3} s symbolic)",
            d,
            e.n_dof(),
            pat.row_idx.len(),
            amd.factor_nonzeros,
            nd.factor_nonzeros,
            nd.factor_nonzeros as f64 / amd.factor_nonzeros as f64,
            amd.numeric_seconds,
            nd.numeric_seconds,
            amd.numeric_seconds / nd.numeric_seconds,
            amd.symbolic_seconds,
            nd_order_s,
            nd.symbolic_seconds
        );
    }
    Ok(())
}

fn shear(a: &BenchArgs) -> Result<()> {
    let kappa = match a.kappa.as_slice() {
        [] => 1e-5,
        [k] => *k,
        more => anyhow::bail!("--kappa: expected one value for the shear part, got {more:?}"),
    };
    anyhow::ensure!(
        a.steps.is_none_or(|n| n > 0),
        "--steps: expected at least 1"
    );
    let length = a.length.unwrap_or(2.0);
    let (net, density) = network(
        a.width.unwrap_or(7.0),
        length,
        a.density.unwrap_or(20.0),
        a.seed,
    )?;
    let p = ShearBenchParams {
        kappa,
        solvers: if a.solvers.is_empty() {
            vec![Solver::NewtonLs, Solver::Newton]
        } else {
            a.solvers.clone()
        },
        shear: ShearParams {
            predictor: a.predictor,
            ..ShearParams::default()
        },
        steps: a.steps,
        orderings: if a.orderings.is_empty() {
            vec![Ordering::Auto]
        } else {
            a.orderings.clone()
        },
    };
    tell!(
        "{:<9} {:>4} {:>8} {:>7} {:>6} {:>10} {:>8} {:>10} {:>9} {:>8} {:>8} {:>8}",
        "solver",
        "ord",
        "dof",
        "steps",
        "conv",
        "iterations",
        "fact",
        "seconds",
        "s/step",
        "ms/iter",
        "ms/fact",
        "peak_MiB"
    );
    let rows = run_shear_bench(&net, length, density, &p, |r| {
        tell!(
            "{:<9} {:>4} {:>8} {:>7} {:>6} {:>10} {:>8} {:>10.2} {:>9.3} {:>8} {:>8} {:>8}",
            r.solver.as_str(),
            format!("{:?}", r.ordering).to_lowercase(),
            r.dof,
            r.steps,
            r.converged_steps,
            r.iterations,
            r.factorizations,
            r.seconds,
            r.seconds / r.steps as f64,
            // The whole run's seconds over its iterations and over its factorizations: what
            // one costs, to compare two builds on one machine state, timed in turn, A B A B.
            per_ms(r.seconds, r.iterations),
            per_ms(r.seconds, r.factorizations),
            r.peak_rss_mib.map_or("-".into(), |m| format!("{m:.0}"))
        );
    });
    write_csv(a.out.as_deref(), &rows)
}

/// Milliseconds per count (`-` for none).
fn per_ms(seconds: f64, count: u64) -> String {
    if count == 0 {
        "-".into()
    } else {
        format!("{:.2}", 1e3 * seconds / count as f64)
    }
}

fn write_csv<T: Serialize>(out: Option<&Path>, rows: &[T]) -> Result<()> {
    let Some(out) = out else {
        return Ok(());
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().context("CSV buffer")?;
    mikado::hash::write_atomic(out, &bytes)
        .with_context(|| format!("writing {}", out.display()))?;
    tell!("written to {}", out.display());
    Ok(())
}
