//! Saved states: node positions at the strains asked for (`--save-states`), each with its
//! strain, kappa and network in a `.toml` beside it (Fig. 1 draws one).

use super::record::{io_err, read_run, RunFileError, RunPaths};
use crate::energy::NetworkEnergy;
use crate::geom::Vec2;
use crate::hash::write_atomic;
use crate::network::io::StoredNetwork;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Indices of the schedule nearest each requested strain (by |log|, sign ignored).
pub fn nearest_steps(schedule: &[f64], wanted: &[f64]) -> Vec<usize> {
    let mut out: Vec<usize> = wanted
        .iter()
        .filter_map(|&w| {
            (0..schedule.len()).min_by(|&a, &b| {
                log_distance(schedule[a], w).total_cmp(&log_distance(schedule[b], w))
            })
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// How far apart two strains are on the log-spaced schedule: |ln|a| - ln|b||.
pub(super) fn log_distance(a: f64, b: f64) -> f64 {
    (a.abs().ln() - b.abs().ln()).abs()
}

/// Metadata of a saved state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateMeta {
    pub gamma: f64,
    pub kappa: f64,
    pub network_sha256: String,
}

/// Save node positions at strain step `step` (counted from 1, as the progress lines count
/// them) into the states directory, as `state-<step>.csv`.
pub fn save_state(
    paths: &RunPaths,
    step: usize,
    energy: &NetworkEnergy,
    gamma: f64,
    u: &[f64],
    network_sha256: &str,
) -> Result<PathBuf, RunFileError> {
    std::fs::create_dir_all(&paths.states_dir).map_err(io_err(&paths.states_dir))?;
    let csv_path = paths.saved_state(step);
    let mut text = String::from("id,x,y\n");
    for (i, p) in energy.positions(gamma, u).iter().enumerate() {
        text.push_str(&format!("{i},{:?},{:?}\n", p.x, p.y));
    }
    write_atomic(&csv_path, text.as_bytes()).map_err(io_err(&csv_path))?;
    let meta = StateMeta {
        gamma,
        kappa: energy.kappa,
        network_sha256: network_sha256.to_string(),
    };
    let meta_path = csv_path.with_extension("toml");
    let t = toml::to_string(&meta).map_err(|e| RunFileError::Format {
        path: meta_path.clone(),
        msg: e.to_string(),
    })?;
    write_atomic(&meta_path, t.as_bytes()).map_err(io_err(&meta_path))?;
    Ok(csv_path)
}

/// Read a saved state: its metadata and the node positions.
pub fn read_state(
    csv_path: &Path,
    n_nodes: usize,
) -> Result<(StateMeta, Vec<crate::geom::Vec2>), RunFileError> {
    // The file asked for first, so that a wrong name is reported as given, with the states
    // that are there.
    let text = std::fs::read_to_string(csv_path).map_err(|err| {
        let mut saved: Vec<String> = csv_path
            .parent()
            .and_then(|d| std::fs::read_dir(d).ok())
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with("state-") && n.ends_with(".csv"))
            .collect();
        saved.sort();
        RunFileError::Format {
            path: csv_path.to_path_buf(),
            msg: if saved.is_empty() {
                err.to_string()
            } else {
                format!("{err}; saved states there: {}", saved.join(", "))
            },
        }
    })?;
    let meta_path = csv_path.with_extension("toml");
    // A run's resume state (RUN.state.csv) or any other CSV is no saved state: say so
    // rather than ask for a .toml it never had.
    if !meta_path.exists() && saved_state_of(csv_path).is_none() {
        return Err(RunFileError::Format {
            path: csv_path.to_path_buf(),
            msg: "not a state saved by `shear --save-states` (those are RUN.states/state-NNN.csv, each with its .toml; RUN.state.csv is the state a run resumes from)".into(),
        });
    }
    let t = std::fs::read_to_string(&meta_path).map_err(|err| RunFileError::Format {
        path: meta_path.clone(),
        msg: format!(
            "the metadata of the state {} cannot be read: {err}",
            csv_path.display()
        ),
    })?;
    let meta: StateMeta = toml::from_str(&t).map_err(|e| RunFileError::Format {
        path: meta_path.clone(),
        msg: format!(
            "{} is not a state saved by `shear --save-states` (those are RUN.states/state-NNN.csv, each with its .toml): {}",
            csv_path.display(),
            e.message()
        ),
    })?;
    let mut pos = Vec::with_capacity(n_nodes);
    for (i, line) in text.lines().enumerate().skip(1) {
        let bad = |msg: String| RunFileError::Format {
            path: csv_path.to_path_buf(),
            msg: format!("line {}: {msg}", i + 1),
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 3 || f[0].parse::<usize>().ok() != Some(pos.len()) {
            return Err(bad(format!("expected `{},x,y`, got {line:?}", pos.len())));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("expected a finite number, got {s:?}")))
        };
        pos.push(crate::geom::Vec2::new(num(f[1])?, num(f[2])?));
    }
    if pos.len() != n_nodes {
        return Err(RunFileError::Format {
            path: csv_path.to_path_buf(),
            msg: format!("{} nodes, the network has {n_nodes}", pos.len()),
        });
    }
    Ok((meta, pos))
}

/// How closely a saved state's recomputed energy must match its step's row: the positions
/// are written in shortest round-trip form, so only the subtraction of the reference loses
/// digits, and at a minimum those move the energy at first order only by the residual
/// gradient; a moved node raises it at second order, far above that. (The shear stress is
/// not compared: it is the plate nodes' forces, which the round-off of their neighbours'
/// positions moves at first order, by about 1e-11 whatever the strain, so relatively by
/// up to 1e-3 in linear response.)
const SAVED_MATCH: f64 = 1e-9;

/// A saved state (`RUN.states/state-NNN.csv`, read by `read_state`) checked against the run
/// it belongs to (`RUN.csv` beside the states folder): the same network and kappa, the
/// strain of step NNN, the plate nodes where the strain puts them, and, where that step
/// converged, the energy its row records, recomputed from the positions.
/// A saved state's step and its run's CSV, from its path: RUN.states/state-NNN.csv is
/// step NNN of RUN.csv; None for any other name.
fn saved_state_of(path: &Path) -> Option<(usize, std::path::PathBuf)> {
    let name = path.file_name().and_then(|n| n.to_str())?;
    let step = name
        .strip_prefix("state-")
        .and_then(|n| n.strip_suffix(".csv"))
        .and_then(|n| n.parse().ok())?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let stem = dir
        .file_name()
        .and_then(|d| d.to_str())?
        .strip_suffix(".states")?;
    Some((step, dir.with_file_name(format!("{stem}.csv"))))
}

pub fn check_saved_state(
    csv_path: &Path,
    stored: &StoredNetwork,
    meta: &StateMeta,
    pos: &[Vec2],
) -> Result<(), RunFileError> {
    let edited = |msg: String| RunFileError::Format {
        path: csv_path.to_path_buf(),
        msg: format!("{msg}: the state was edited after the run wrote it"),
    };
    let Some((step, run)) = saved_state_of(csv_path) else {
        return Err(RunFileError::Format {
            path: csv_path.to_path_buf(),
            msg: "not a state saved by `shear --save-states` (RUN.states/state-NNN.csv)".into(),
        });
    };
    let (record, rows) = read_run(&run)?;
    if meta.network_sha256 != record.network_sha256 || meta.network_sha256 != stored.digest() {
        return Err(edited(format!(
            "its network_sha256 is not that of its run ({}) and of the network",
            run.display()
        )));
    }
    let row = rows.get(step.wrapping_sub(1)).ok_or_else(|| {
        edited(format!(
            "step {step}, but {} has {} steps",
            run.display(),
            rows.len()
        ))
    })?;
    if meta.gamma.to_bits() != row.gamma.to_bits() || meta.kappa != record.params.kappa {
        return Err(edited(format!(
            "gamma {:e} and kappa {:e} in its .toml, but step {step} of {} is at gamma {:e} with kappa {:e}",
            meta.gamma,
            meta.kappa,
            run.display(),
            row.gamma,
            record.params.kappa
        )));
    }
    let energy = NetworkEnergy::new(&stored.net, record.params.mu, record.params.kappa);
    let (u, off_plate) = energy.displacements(meta.gamma, pos);
    if off_plate > SAVED_MATCH * stored.net.width {
        return Err(edited(format!(
            "a plate node is {off_plate:e} from where the strain puts it"
        )));
    }
    // The energy sees every node: a moved one raises it at second order.
    if row.converged {
        let e = energy.parts(meta.gamma, &u).total();
        if (e - row.energy).abs() > SAVED_MATCH * e.abs().max(row.energy.abs()) {
            return Err(edited(format!(
                "its energy is {e:e}, but step {step} of {} records {:e}",
                run.display(),
                row.energy
            )));
        }
    }
    Ok(())
}
