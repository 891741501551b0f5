//! The `mikado` command line. Errors are reported with their full chain; exit code 1.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{read_dir, write_dir, NetworkMeta};
use mikado::plot::network::{draw_network, NetworkPicture};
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
    /// Draw a network (reference state) as SVG.
    Draw {
        #[arg(long)]
        network: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Picture size in pixels.
        #[arg(long, default_value_t = 600)]
        size: u32,
    },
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
        Cmd::Draw { network, out, size } => {
            let stored = read_dir(&network)
                .with_context(|| format!("reading network {}", network.display()))?;
            let m = &stored.meta;
            let pic = NetworkPicture {
                net: &stored.net,
                positions: None,
                gamma: 0.0,
                segment_strain: None,
                strain_scale: 1.0,
                title: format!(
                    "W = {}, L = {}, L/l_c = {:.2}, seed {}",
                    m.width, m.length, m.measured_density, m.seed
                ),
            };
            draw_network(&pic, &out, size)?;
            println!("drawn to {}", out.display());
        }
    }
    Ok(())
}
