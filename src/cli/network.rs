//! `generate` and `draw`: a seeded network written, and a network or a saved state drawn.

use crate::*;

/// `mikado generate`.
pub(crate) fn generate_cmd(a: GenerateArgs) -> Result<()> {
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
    // Not into the cache or a published folder (the battery's x04, x06).
    if let Some(o) = mikado::pipeline::store::owned_by_tool(&out) {
        anyhow::bail!(
            "--out {}: {}; a network is written outside the tool's own folders",
            out.display(),
            o.what
        );
    }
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
    // What a killed generate left of the network's files (the battery's kG1: it survived a
    // later --force), if the process that wrote it is gone.
    let ours = |name: &str| mikado::network::io::NETWORK_FILES.contains(&name);
    mikado::hash::remove_dead_temps(&out, &ours)
        .with_context(|| format!("--out {}", out.display()))?;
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

/// `mikado draw`.
/// A network given to `shear` or `draw`: read with every check, then generated again from
/// its record and compared (`StoredNetwork::check_regenerates`).
pub(crate) fn read_network(dir: &std::path::Path) -> Result<mikado::network::io::StoredNetwork> {
    let reading = || format!("reading network {}", dir.display());
    let stored = read_dir(dir).with_context(reading)?;
    stored.check_regenerates(dir).with_context(reading)?;
    Ok(stored)
}

pub(crate) fn draw(a: DrawArgs) -> Result<()> {
    let DrawArgs {
        network,
        state,
        out,
        size,
        force,
    } = a;
    // Not into the cache or a published folder (the battery's x01 drew over a published
    // figure).
    let folder = out.parent().unwrap_or(std::path::Path::new("."));
    if let Some(o) = mikado::pipeline::store::owned_by_tool(folder) {
        anyhow::bail!(
            "--out {}: {}; a drawing is written outside the tool's own folders",
            out.display(),
            o.what
        );
    }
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
        // An SVG of someone else's (a published figure, a drawing of another network) is
        // not replaced without being asked.
        anyhow::ensure!(
            force,
            "--out {}: an SVG is there already; draw replaces it only with --force",
            out.display()
        );
    }
    let stored = super::network::read_network(&network)?;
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
            mikado::shear::run_files::check_saved_state(path, &stored, &sm, &pos)?;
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
