//! The `mikado` command line. Errors are reported with their full chain; exit code 1.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mikado::bench::{bench_generate, peak_rss_bytes, run_bench, BenchParams, GENERATE_SIZES};
use mikado::minimize::Solver;
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{read_dir, write_dir, NetworkMeta};
use mikado::plot::network::{draw_network, NetworkPicture};
use mikado::shear::run_files::{read_state, run_to_files};
use mikado::shear::ShearParams;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "mikado",
    version,
    about = "Crosslinked stiff-filament networks under shear (Conti & MacKintosh 2009)"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Build a seeded 2D Mikado network and write it as a CSV directory.
    Generate {
        /// W: box width and plate separation.
        #[arg(long)]
        width: f64,
        /// L: filament length.
        #[arg(long, default_value_t = 1.0)]
        length: f64,
        /// Target L/l_c.
        #[arg(long)]
        density: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Midpoints between consecutive crosslinks.
        #[arg(long, default_value_t = 1)]
        midpoints: u32,
        /// Merge anchors closer than this along a filament (absolute length; default 5e-5 L).
        #[arg(long)]
        merge_tolerance: Option<f64>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Benchmarks: network generation (sizes of issue 2) and speed against accuracy of the
    /// minimizers on one strain step (issue 3).
    Bench {
        /// Run only one part.
        #[arg(long, value_enum)]
        only: Option<BenchPart>,
        #[arg(long, default_value_t = 7.0)]
        width: f64,
        #[arg(long, default_value_t = 1.0)]
        length: f64,
        #[arg(long, default_value_t = 15.0)]
        density: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Bending stiffnesses, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1e-3, 1e-5, 1e-7])]
        kappa: Vec<f64>,
        /// Minimizers, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = Solver::ALL.to_vec())]
        solvers: Vec<Solver>,
        /// Cap on each run, in seconds.
        #[arg(long, default_value_t = 30.0)]
        time_limit: f64,
        /// Write the table as CSV.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Shear a network stepwise and write the stresses, energies, moduli and B per step.
    Shear {
        #[arg(long)]
        network: PathBuf,
        #[command(flatten)]
        params: ShearParams,
        /// Save node positions at the steps nearest these strains (comma separated).
        #[arg(long, value_delimiter = ',')]
        save_states: Vec<f64>,
        /// Continue an interrupted run with the same network and parameters.
        #[arg(long)]
        resume: bool,
        /// The run CSV; RUN.toml, RUN.state.csv and RUN.states/ are written beside it.
        #[arg(long)]
        out: PathBuf,
    },
    /// Draw a network as SVG: the reference state, or a saved strained state coloured by
    /// segment strain (red stretched, blue compressed).
    Draw {
        #[arg(long)]
        network: PathBuf,
        /// A state saved by `shear --save-states` (RUN.states/state-NNN.csv).
        #[arg(long)]
        state: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// Picture size in pixels.
        #[arg(long, default_value_t = 600)]
        size: u32,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BenchPart {
    Generate,
    Minimize,
}

fn main() {
    if let Err(e) = try_main() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn try_main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Generate {
            width,
            length,
            density,
            seed,
            midpoints,
            merge_tolerance,
            out,
        } => {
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
            println!(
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
            println!("written to {}", out.display());
        }
        Cmd::Bench {
            only,
            width,
            length,
            density,
            seed,
            kappa,
            solvers,
            time_limit,
            out,
        } => {
            anyhow::ensure!(
                kappa.iter().all(|k| k.is_finite() && *k > 0.0),
                "--kappa: expected positive finite values, got {kappa:?}"
            );
            anyhow::ensure!(
                time_limit.is_finite() && time_limit > 0.0,
                "--time-limit: expected a positive number of seconds, got {time_limit}"
            );
            if only != Some(BenchPart::Minimize) {
                let scratch =
                    std::env::temp_dir().join(format!("mikado-bench-{}", std::process::id()));
                let timings = bench_generate(&GENERATE_SIZES, &scratch)
                    .map_err(|e| anyhow::anyhow!("generate benchmark: {e}"))?;
                println!("generate (L = 1, seed 1; peak memory is the process's so far):");
                println!(
                    "{:>5} {:>6} {:>9} {:>9} {:>10} {:>8} {:>9}",
                    "W", "L/l_c", "filaments", "nodes", "generate_s", "write_s", "peak_MB"
                );
                for t in &timings {
                    println!(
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
            }
            if only == Some(BenchPart::Generate) {
                return Ok(());
            }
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
            println!(
                "network W={width} L={length} L/l_c={:.3} seed={seed}: {} nodes, {} dofs, \
                 shortest segment {:.2e}, generated in {:.2} s",
                report.measured_density,
                net.nodes.len(),
                2 * free,
                report.shortest_segment,
                t.elapsed().as_secs_f64()
            );
            let bp = BenchParams {
                kappas: kappa,
                solvers,
                time_limit: std::time::Duration::from_secs_f64(time_limit),
                ..BenchParams::default()
            };
            let (rows, refs) = run_bench(&net, &bp, |msg| eprintln!("{msg}"));
            for r in &refs {
                println!(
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
            println!(
                "{:<7} {:>7} {:>9} {:>9} {:>10} {:>10} {:>6} {:>9} {:>11} {}",
                "solver",
                "kappa",
                "tolerance",
                "seconds",
                "energy",
                "gradient",
                "fact",
                "residual",
                "sigma_s_err",
                "converged"
            );
            for r in &rows {
                println!(
                    "{:<7} {:>7.0e} {:>9.0e} {:>9.3} {:>10} {:>10} {:>6} {:>9.2e} {:>11.2e} {}",
                    r.solver,
                    r.kappa,
                    r.tolerance,
                    r.seconds,
                    r.energy_evals,
                    r.gradient_evals,
                    r.factorizations,
                    r.residual,
                    r.sigma_s_error,
                    r.converged
                );
            }
            if let Some(mb) = peak_rss_bytes() {
                println!("peak resident memory: {:.0} MB", mb as f64 / 1e6);
            }
            if let Some(out) = out {
                let mut w = csv::Writer::from_writer(Vec::new());
                for r in &rows {
                    w.serialize(r)?;
                }
                let bytes = w.into_inner().context("CSV buffer")?;
                mikado::hash::write_atomic(&out, &bytes)
                    .with_context(|| format!("writing {}", out.display()))?;
                println!("written to {}", out.display());
            }
        }
        Cmd::Shear {
            network,
            params,
            save_states,
            resume,
            out,
        } => {
            params.validate()?;
            let stored = read_dir(&network)
                .with_context(|| format!("reading network {}", network.display()))?;
            run_to_files(&stored, &params, &save_states, resume, &out, None, |m| {
                println!("{m}")
            })?;
        }
        Cmd::Draw {
            network,
            state,
            out,
            size,
        } => {
            let stored = read_dir(&network)
                .with_context(|| format!("reading network {}", network.display()))?;
            let m = &stored.meta;
            let title = format!(
                "W = {}, L = {}, L/l_c = {:.2}, seed {}",
                m.width, m.length, m.measured_density, m.seed
            );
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
            let strains = loaded
                .as_ref()
                .map(|(_, pos)| stored.net.segment_strains_at(pos));
            let scale = strains.as_ref().map_or(1.0, |s| {
                let mut a: Vec<f64> = s.iter().map(|v| v.abs()).collect();
                a.sort_by(|x, y| x.total_cmp(y));
                // Saturate the colour at the 95th percentile of |strain|.
                a.get(a.len() * 95 / 100).copied().unwrap_or(1.0).max(1e-12)
            });
            let pic = NetworkPicture {
                net: &stored.net,
                positions: loaded.as_ref().map(|(_, p)| p.as_slice()),
                gamma: loaded.as_ref().map_or(0.0, |(m, _)| m.gamma),
                segment_strain: strains.as_deref(),
                strain_scale: scale,
                title: match &loaded {
                    Some((sm, _)) => {
                        format!("{title}, kappa = {:e}, gamma = {:.4}", sm.kappa, sm.gamma)
                    }
                    None => title,
                },
            };
            draw_network(&pic, &out, size)?;
            println!("drawn to {}", out.display());
        }
    }
    Ok(())
}
