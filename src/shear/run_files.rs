//! The files of a shear run, written as the run goes so that an interrupted run keeps its
//! steps and can be resumed:
//!
//! - `RUN.csv`: one row per finished step (`observe::Row`), rewritten atomically after each.
//! - `RUN.toml`: metadata (`RunMeta`); its `steps_done` is the commit point of a resume.
//! - `RUN.state.csv`: `dof,u,u_prev`, the relaxed non-affine displacements after the last
//!   step and the step before it (the secant predictor needs both).
//! - `RUN.states/state-<step>.csv` (+ `.toml`): node positions `id,x,y` at saved strains,
//!   the step counted from 1 as in the progress lines (step 27 of 40: `state-027.csv`).

use super::observe::{g_aff, g_affine_measured, g_affine_stretch, rows, Row};
use super::{ShearParams, Step};
use crate::energy::NetworkEnergy;
use crate::hash::write_atomic;
use crate::network::io::StoredNetwork;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Metadata of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunMeta {
    pub tool_version: String,
    pub network_sha256: String,
    pub width: f64,
    pub length: f64,
    pub l_c: f64,
    pub measured_density: f64,
    /// The strains of the run, in order.
    pub schedule: Vec<f64>,
    /// (pi/16)(mu/L)(L/l_c + 2 l_c/L - 3) with this network's measured l_c.
    pub g_aff: f64,
    /// Modulus of the purely affine shear of this network: an exact upper bound on G0.
    pub g_affine_measured: f64,
    /// Its stretch part alone (see `observe::g_affine_stretch`).
    pub g_affine_stretch: f64,
    /// sigma_s / gamma at the smallest strain (if that step converged).
    pub g0: Option<f64>,
    pub steps_done: usize,
    pub complete: bool,
    /// Wall time of all steps so far, in seconds.
    pub seconds: f64,
    /// Strain and shear stress of the saved state, and the strain of the one before it
    /// (for a resume).
    pub state_gamma: f64,
    pub state_sigma_s: Option<f64>,
    pub state_prev_gamma: Option<f64>,
    pub params: ShearParams,
}

/// Paths of a run's files, derived from the CSV path.
#[derive(Clone, Debug)]
pub struct RunPaths {
    pub csv: PathBuf,
    pub meta: PathBuf,
    pub state: PathBuf,
    /// The sha256 of `state`, written with it and checked on `--resume`.
    pub state_sha256: PathBuf,
    /// The state of a step being written and its sha256, renamed over `state` and
    /// `state_sha256` once run.toml records the step (`write_progress`).
    pub state_next: PathBuf,
    pub state_next_sha256: PathBuf,
    pub states_dir: PathBuf,
}

impl RunPaths {
    pub fn new(csv: &Path) -> Self {
        let with = |suffix: &str| {
            let mut s = csv.with_extension("").into_os_string();
            s.push(suffix);
            PathBuf::from(s)
        };
        RunPaths {
            csv: csv.to_path_buf(),
            meta: with(".toml"),
            state: with(".state.csv"),
            state_sha256: with(".state.sha256"),
            state_next: with(".state.next.csv"),
            state_next_sha256: with(".state.next.sha256"),
            states_dir: with(".states"),
        }
    }

    /// Every file of the run that a new run at this path would write over.
    pub fn existing(&self) -> Vec<&Path> {
        [
            &self.csv,
            &self.meta,
            &self.state,
            &self.state_sha256,
            &self.state_next,
            &self.state_next_sha256,
            &self.states_dir,
        ]
        .into_iter()
        .map(PathBuf::as_path)
        .filter(|p| p.exists())
        .collect()
    }

    /// Hold the run's lock (`.RUN.lock` beside run.csv, named like the run's other files
    /// from the CSV's stem, an exclusive OS lock) for as long as the returned file lives: a
    /// second `mikado shear` on the same run is refused, rather than writing its steps over
    /// the first's. The lock file stays, as the cache's do.
    pub fn lock(&self) -> Result<std::fs::File, RunFileError> {
        let stem = self
            .meta
            .file_stem()
            .map_or("run".into(), |n| n.to_string_lossy());
        let path = self.csv.with_file_name(format!(".{stem}.lock"));
        match crate::hash::lock_file(&path, false).map_err(io_err(&path))? {
            Some(file) => Ok(file),
            None => Err(RunFileError::Format {
                path: self.csv.clone(),
                msg: format!(
                    "another process is writing this run (it holds {}): wait for it, or use another --out",
                    path.display()
                ),
            }),
        }
    }

    /// Why a file at these paths is not a run's, if one is not: a RUN.toml that is not a
    /// run's record, a RUN.csv or RUN.state.csv whose first line is not a run's header (a
    /// network's nodes.csv, a table of the user's). An empty file is a run killed before
    /// its first step.
    pub fn not_a_run(&self) -> Option<String> {
        let read = |p: &Path| std::fs::read_to_string(p).ok();
        if let Some(record) = read(&self.meta) {
            if toml::from_str::<RunMeta>(&record).is_err() {
                return Some(format!(
                    "{} is not the record of a run",
                    self.meta.display()
                ));
            }
        }
        for (file, header) in [(&self.csv, "gamma,sigma_s,"), (&self.state, "dof,u,u_prev")] {
            let first = read(file).map(|t| t.lines().next().unwrap_or("").to_string());
            if first.is_some_and(|l| !l.is_empty() && !l.starts_with(header)) {
                return Some(format!(
                    "{} is not a run's file (its first line is not `{header}...`)",
                    file.display()
                ));
            }
        }
        None
    }

    /// Remove the saved states (`--force`): the states directory holds `state-NNN.csv` and
    /// their `.toml`, and a file of any other name there is refused rather than deleted.
    pub fn remove_saved_states(&self) -> Result<(), RunFileError> {
        let dir = &self.states_dir;
        match std::fs::symlink_metadata(dir) {
            Err(_) => return Ok(()),
            Ok(m) if !m.is_dir() => {
                // A link (to another run's states, say) or a file: not followed, not removed.
                return Err(RunFileError::Format {
                    path: dir.clone(),
                    msg: "not a directory of saved states (a link or a file): --force removes only those; move it first".into(),
                });
            }
            Ok(_) => {}
        }
        let mut ours = Vec::new();
        for e in std::fs::read_dir(dir).map_err(io_err(dir))? {
            let e = e.map_err(io_err(dir))?;
            let name = e.file_name().to_string_lossy().into_owned();
            // state-NNN.csv and .toml, and the temporary file of one whose write was killed.
            let file = name
                .strip_prefix('.')
                .and_then(|n| n.split_once(".tmp.").map(|(f, _)| f))
                .unwrap_or(&name);
            let saved = file
                .strip_prefix("state-")
                .and_then(|n| n.strip_suffix(".csv").or_else(|| n.strip_suffix(".toml")))
                .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
            if !saved || !e.file_type().map_err(io_err(dir))?.is_file() {
                return Err(RunFileError::Format {
                    path: e.path(),
                    msg: "not a state saved by `shear --save-states`: --force removes only those; move it first".into(),
                });
            }
            ours.push(e.path());
        }
        for p in &ours {
            std::fs::remove_file(p).map_err(io_err(p))?;
        }
        std::fs::remove_dir(dir).map_err(io_err(dir))
    }
}

/// An error with a run's files.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    // The OS error is part of the message, not a chained source: printed once.
    #[error("{path}: {err}")]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{path}: {msg}")]
    Format { path: PathBuf, msg: String },
    #[error("{path}: cannot resume: {msg}")]
    Mismatch { path: PathBuf, msg: String },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunFileError + '_ {
    move |err| RunFileError::Io {
        path: path.to_path_buf(),
        err,
    }
}

impl RunMeta {
    pub fn new(stored: &StoredNetwork, energy: &NetworkEnergy, params: &ShearParams) -> Self {
        let m = &stored.meta;
        RunMeta {
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            network_sha256: stored.digest(),
            width: m.width,
            length: m.length,
            l_c: m.l_c,
            measured_density: m.measured_density,
            schedule: params.schedule(),
            g_aff: g_aff(params.mu, m.length, m.l_c),
            g_affine_measured: g_affine_measured(energy),
            g_affine_stretch: g_affine_stretch(energy),
            g0: None,
            steps_done: 0,
            complete: false,
            seconds: 0.0,
            state_gamma: 0.0,
            state_sigma_s: None,
            state_prev_gamma: None,
            params: params.clone(),
        }
    }
}

/// Write the CSV of `steps` (with derived columns), the state (`u` relaxed at `relaxed.0` with
/// shear stress `relaxed.1`) and then the metadata, each atomically; the metadata last, so a crash leaves the previous consistent set.
pub fn write_progress(
    paths: &RunPaths,
    meta: &mut RunMeta,
    steps: &[Step],
    relaxed: (f64, Option<f64>),
    u: &[f64],
    previous: Option<(f64, &[f64])>,
) -> Result<(), RunFileError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows(steps) {
        w.serialize(&r).map_err(|e| RunFileError::Format {
            path: paths.csv.clone(),
            msg: e.to_string(),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| RunFileError::Format {
        path: paths.csv.clone(),
        msg: e.to_string(),
    })?;
    write_atomic(&paths.csv, &bytes).map_err(io_err(&paths.csv))?;
    let mut state = String::from("dof,u,u_prev\n");
    for (i, v) in u.iter().enumerate() {
        let p = previous.map_or(0.0, |(_, up)| up[i]);
        state.push_str(&format!("{i},{v:?},{p:?}\n"));
    }
    meta.state_prev_gamma = previous.map(|(g, _)| g);
    // A kill at any point leaves a run that resumes: run.csv first (rows beyond run.toml's
    // count are dropped on resume), the state beside the current one, run.toml (the
    // commit), then the state renamed over the current one, its sha256 first (a resume
    // finishes the renames when run.toml records the next state, else discards it).
    let (next, next_sha) = (&paths.state_next, &paths.state_next_sha256);
    write_atomic(next, state.as_bytes()).map_err(io_err(next))?;
    let sha = crate::hash::sha256_hex(state.as_bytes());
    write_atomic(next_sha, sha.as_bytes()).map_err(io_err(next_sha))?;
    meta.steps_done = steps.len();
    meta.complete = steps.len() == meta.schedule.len();
    meta.seconds = steps.iter().map(|s| s.seconds).sum();
    meta.g0 = steps
        .first()
        .filter(|s| s.converged)
        .map(|s| s.sigma_s / s.gamma);
    // The state is the last relaxed one, which after a failed step is not the last row's.
    meta.state_gamma = relaxed.0;
    meta.state_sigma_s = relaxed.1;
    let text = toml::to_string(meta).map_err(|e| RunFileError::Format {
        path: paths.meta.clone(),
        msg: e.to_string(),
    })?;
    write_atomic(&paths.meta, text.as_bytes()).map_err(io_err(&paths.meta))?;
    promote_next_state(paths)
}

/// The committed next state over the current one: its sha256 first, so that a kill between
/// the two renames leaves the next state to be found and finished by a resume.
fn promote_next_state(paths: &RunPaths) -> Result<(), RunFileError> {
    let (next, next_sha) = (&paths.state_next, &paths.state_next_sha256);
    if next_sha.exists() {
        std::fs::rename(next_sha, &paths.state_sha256).map_err(io_err(next_sha))?;
    }
    std::fs::rename(next, &paths.state).map_err(io_err(next))
}

/// What a resume starts from.
pub struct Resumed {
    pub meta: RunMeta,
    pub steps: Vec<Step>,
    pub u: Vec<f64>,
    pub previous: Option<(f64, Vec<f64>)>,
}

/// Read a partial run back, checking that it is the same network and parameters, that its
/// derived columns are what its steps give, and that its state is the one it recorded
/// (`check_state`).
pub fn read_progress(
    paths: &RunPaths,
    expect: &RunMeta,
    energy: &NetworkEnergy,
) -> Result<Resumed, RunFileError> {
    let (meta, rows) = read_rows(paths)?;
    let mismatch = |msg: String| RunFileError::Mismatch {
        path: paths.meta.clone(),
        msg,
    };
    if meta.network_sha256 != expect.network_sha256 {
        return Err(mismatch(
            "it was run on another network (network_sha256 differs)".into(),
        ));
    }
    if meta.params != expect.params {
        return Err(mismatch(format!(
            "its parameters differ: {}",
            param_differences(&meta.params, &expect.params)
        )));
    }
    let mut steps: Vec<Step> = rows.iter().map(Row::step).collect();
    // The derived columns are what the steps give (the run writes them from the steps, in
    // full precision): a stress edited into run.csv is refused, not carried on.
    for (i, (read, derived)) in rows.iter().zip(super::observe::rows(&steps)).enumerate() {
        // Bit for bit, but a NaN read back ("NaN") is any NaN computed (0/0 where a ratio's
        // denominator is zero: B before any compression energy).
        let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            (a, b) => a.is_none() && b.is_none(),
        };
        let columns = [
            ("g", Some(read.g), Some(derived.g)),
            ("neg_ratio", Some(read.neg_ratio), Some(derived.neg_ratio)),
            ("k", read.k, derived.k),
            ("b", read.b, derived.b),
        ];
        if let Some((name, a, b)) = columns.into_iter().find(|(_, a, b)| !same(*a, *b)) {
            let show = |v: Option<f64>| v.map_or("empty".to_string(), |v| format!("{v:e}"));
            return Err(RunFileError::Mismatch {
                path: paths.csv.clone(),
                msg: format!(
                    "line {}: {name} is {}, but the steps give {}: the run was edited after it was written",
                    i + 2,
                    show(a),
                    show(b)
                ),
            });
        }
    }
    // Rows beyond run.toml's count are a step whose record a kill interrupted (run.csv is
    // written first): dropped, and the step is computed again.
    if rows.len() < meta.steps_done {
        return Err(RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!(
                "{} rows but {} says {} steps are done",
                rows.len(),
                paths.meta.display(),
                meta.steps_done
            ),
        });
    }
    steps.truncate(meta.steps_done);
    // The state is the last relaxed one of the steps done: at the last converged step's
    // strain, or (halvings of a failed step relax part of its increment) between it and the
    // last step's; the reference (0) before any. A `steps_done` lowered by hand would
    // resume later steps from a state past them.
    let relaxed = steps
        .iter()
        .rev()
        .find(|s| s.converged)
        .map_or(0.0, |s| s.gamma);
    let last = steps.last().map_or(0.0, |s| s.gamma);
    let g = meta.state_gamma;
    let between = relaxed.abs() <= g.abs() && g.abs() <= last.abs();
    if !between || (g != 0.0 && (g > 0.0) != (last > 0.0)) {
        return Err(mismatch(format!(
            "steps_done = {}, whose last relaxed strain is {relaxed:e} (last step {last:e}), but the state it records is at gamma {g:e}: run.toml was edited after the run wrote it",
            meta.steps_done
        )));
    }
    // The state run.toml records: a next state it records is finished (renamed in), one it
    // does not record (a kill before run.toml was written) discarded.
    if paths.state_next.exists() {
        let sha = if paths.state_next_sha256.exists() {
            &paths.state_next_sha256
        } else {
            &paths.state_sha256
        };
        let next = read_state_file(&paths.state_next, sha, energy.n_dof())
            .map(|(u, u_prev)| resumed(&meta, &steps, u, u_prev))
            .and_then(|r| check_state(paths, energy, &r).map(|_| r));
        if let Ok(r) = next {
            promote_next_state(paths)?;
            return Ok(r);
        }
        for p in [&paths.state_next, &paths.state_next_sha256] {
            let _ = std::fs::remove_file(p);
        }
    }
    let (u, u_prev) = read_state_file(&paths.state, &paths.state_sha256, energy.n_dof())?;
    let r = resumed(&meta, &steps, u, u_prev);
    check_state(paths, energy, &r)?;
    Ok(r)
}

fn resumed(meta: &RunMeta, steps: &[Step], u: Vec<f64>, u_prev: Vec<f64>) -> Resumed {
    Resumed {
        meta: meta.clone(),
        steps: steps.to_vec(),
        u,
        previous: meta.state_prev_gamma.map(|g| (g, u_prev)),
    }
}

/// A run's state file (`dof,u,u_prev`), checked against the sha256 in `sha_path`.
fn read_state_file(
    path: &Path,
    sha_path: &Path,
    n_dof: usize,
) -> Result<(Vec<f64>, Vec<f64>), RunFileError> {
    let mismatch = |msg: String| RunFileError::Mismatch {
        path: path.to_path_buf(),
        msg,
    };
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let recorded = std::fs::read_to_string(sha_path).map_err(|err| {
        if err.kind() == std::io::ErrorKind::NotFound {
            mismatch(format!(
                "{} is missing, so nothing says it is the state the run wrote",
                sha_path.display()
            ))
        } else {
            io_err(sha_path)(err)
        }
    })?;
    // The hash alone, or `sha256sum`'s line (the hash, then the file's name).
    let recorded = recorded.split_whitespace().next().unwrap_or("");
    if crate::hash::sha256_hex(text.as_bytes()) != recorded.to_ascii_lowercase() {
        return Err(mismatch(format!(
            "does not match the sha256 recorded in {}: the state was changed or truncated",
            sha_path.display()
        )));
    }
    let mut u = Vec::with_capacity(n_dof);
    let mut u_prev = Vec::with_capacity(n_dof);
    for (i, line) in text.lines().enumerate().skip(1) {
        let bad = |msg: String| RunFileError::Format {
            path: path.to_path_buf(),
            msg: format!("line {}: {msg}", i + 1),
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 3 || f[0].parse::<usize>().ok() != Some(u.len()) {
            return Err(bad(format!(
                "expected `{},u,u_prev`, got {line:?}",
                u.len()
            )));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("expected a finite number, got {s:?}")))
        };
        u.push(num(f[1])?);
        u_prev.push(num(f[2])?);
    }
    if u.len() != n_dof {
        return Err(RunFileError::Format {
            path: path.to_path_buf(),
            msg: format!("{} dofs, the network has {n_dof}", u.len()),
        });
    }
    Ok((u, u_prev))
}

/// The resumed state must be the one the run recorded, not only the one its `.state.sha256`
/// names (a file anyone can update beside it). The run's own record says what the state is:
/// run.toml its strain and shear stress, run.csv the energy and shear stress of each
/// converged step, and the reference state (gamma = 0) has u = 0. The recorded values are
/// matched to the round-off of recomputing them (`STATE_MATCH`), which the same binary
/// meets exactly. An edit shifts the energy of a relaxed state by its square only, the plate
/// stress to first order only where it moves a node next to a plate: an edit of a free
/// node's u below about 1e-6 can pass, and the minimizer relaxes it away.
fn check_state(paths: &RunPaths, energy: &NetworkEnergy, r: &Resumed) -> Result<(), RunFileError> {
    let edited = |what: String| RunFileError::Mismatch {
        path: paths.state.clone(),
        msg: format!("{what}: the state was edited after the run wrote it"),
    };
    let differs = |a: f64, b: f64| (a - b).abs() > STATE_MATCH * a.abs().max(b.abs());
    let mut states = vec![("state", r.meta.state_gamma, &r.u)];
    if let Some((g, u_prev)) = &r.previous {
        states.push(("previous state", *g, u_prev));
    }
    for (name, gamma, u) in states {
        if gamma == 0.0 {
            if let Some(i) = u.iter().position(|v| *v != 0.0) {
                return Err(edited(format!(
                    "the {name} is the reference state (gamma 0), whose displacements are zero, but dof {i} has u = {:e}",
                    u[i]
                )));
            }
            continue;
        }
        if let Some(row) = r.steps.iter().find(|s| s.gamma == gamma && s.converged) {
            let e = energy.parts(gamma, u).total();
            let s = energy.stresses(gamma, u).sigma_s;
            for (what, got, recorded) in [("energy", e, row.energy), ("sigma_s", s, row.sigma_s)] {
                if differs(got, recorded) {
                    return Err(edited(format!(
                        "the {name} at gamma {gamma:e} has {what} {got:e}, but {} records {recorded:e} for that step",
                        paths.csv.display()
                    )));
                }
            }
        }
    }
    if let Some(recorded) = r.meta.state_sigma_s {
        let s = energy.stresses(r.meta.state_gamma, &r.u).sigma_s;
        if differs(s, recorded) {
            return Err(edited(format!(
                "the state at gamma {:e} has sigma_s {s:e}, but {} records {recorded:e}",
                r.meta.state_gamma,
                paths.meta.display()
            )));
        }
    }
    Ok(())
}

/// Relative agreement asked of a resumed state's recomputed energy and stress with the
/// values the run recorded for it: far below any edit's trace, far above the round-off of
/// one evaluation (1e-16 per term).
const STATE_MATCH: f64 = 1e-12;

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
fn log_distance(a: f64, b: f64) -> f64 {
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
    let csv_path = paths.states_dir.join(format!("state-{step:03}.csv"));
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

/// Run (or resume) the schedule of `params` on `stored`, writing the run's files after every
/// step. `stop_after` ends the run early after that many steps in total (an interruption, for
/// tests); `log` is told about each step. Returns the metadata as last written.
pub fn run_to_files(
    stored: &StoredNetwork,
    params: &ShearParams,
    save_states: &[f64],
    resume: bool,
    out: &Path,
    stop_after: Option<usize>,
    mut log: impl FnMut(&str),
) -> Result<RunMeta, RunFileError> {
    let paths = RunPaths::new(out);
    if let Some(bad) = save_states.iter().find(|g| !(g.is_finite() && **g != 0.0)) {
        return Err(RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!("save_states: expected finite nonzero strains, got {bad}"),
        });
    }
    let mut shear = super::Shear::new(&stored.net, params.clone());
    let mut meta = RunMeta::new(stored, &shear.energy, params);
    let mut steps: Vec<Step> = Vec::new();
    // A run.csv of no step (its header alone) is what a kill before the first run.toml
    // leaves: nothing was computed, and the run starts.
    let has_steps = |p: &Path| {
        std::fs::read_to_string(p).map_or(true, |t| t.lines().skip(1).any(|l| !l.is_empty()))
    };
    let orphan = [&paths.csv, &paths.state]
        .into_iter()
        .find(|p| p.exists() && (*p != &paths.csv || has_steps(p)));
    if let Some(found) = orphan.filter(|_| resume && !paths.meta.exists()) {
        // The steps (or a state) are there but not the record they are resumed from:
        // refused rather than started again over them.
        return Err(RunFileError::Format {
            path: paths.meta.clone(),
            msg: format!(
                "missing, but {} is there: the run's record is gone, so it cannot be resumed; remove {} to start again",
                found.display(),
                found.display()
            ),
        });
    }
    if resume && paths.meta.exists() {
        let r = read_progress(&paths, &meta, &shear.energy)?;
        if r.steps.len() == meta.schedule.len() {
            log(&format!(
                "the run is complete ({} of {} steps): nothing to resume; G0 {}",
                r.steps.len(),
                meta.schedule.len(),
                r.meta
                    .g0
                    .map_or("n/a (first step not converged)".to_string(), |g| format!(
                        "{g:.4e}"
                    ))
            ));
            return Ok(r.meta);
        }
        // The states saved at the steps done are there: a resume would not save them again.
        for i in nearest_steps(&params.grid(), save_states) {
            let csv = paths.states_dir.join(format!("state-{:03}.csv", i + 1));
            if i < r.steps.len() && !(csv.is_file() && csv.with_extension("toml").is_file()) {
                return Err(RunFileError::Mismatch {
                    path: csv,
                    msg: format!(
                        "the state saved at step {} (of the {} done) is missing, with or without its .toml: a resume does not compute it again (run afresh with --force)",
                        i + 1,
                        r.steps.len()
                    ),
                });
            }
        }
        log(&format!(
            "resuming after {} of {} steps",
            r.steps.len(),
            meta.schedule.len()
        ));
        shear = super::Shear::resume(
            &stored.net,
            params.clone(),
            r.meta.state_gamma,
            r.u,
            r.meta.state_sigma_s,
            r.previous,
        );
        steps = r.steps;
    }
    if steps.is_empty() {
        // Written before the first step, so a path that cannot be written fails now, not
        // after the first minimization (and a resume from here starts afresh).
        write_progress(&paths, &mut meta, &steps, (0.0, None), &shear.u, None)?;
    }
    // The saved strains are placed on the whole grid, so that a window has the states of
    // the longer run it begins (and no state nearest a strain beyond its end).
    let save_at: Vec<usize> = nearest_steps(&params.grid(), save_states)
        .into_iter()
        .filter(|&i| i < meta.schedule.len())
        .collect();
    let schedule = meta.schedule.clone();
    for (i, &gamma) in schedule.iter().enumerate().skip(steps.len()) {
        if stop_after.is_some_and(|n| steps.len() >= n) {
            break;
        }
        let step = shear.step_to(gamma);
        log(&format!(
            "step {:>3}/{}: gamma {:.4e} sigma_s {:.4e} sigma_n {:.4e} {} ({} it, {:.2} s{})",
            i + 1,
            schedule.len(),
            step.gamma,
            step.sigma_s,
            step.sigma_n,
            step.termination.as_str(),
            step.iterations,
            step.seconds,
            if step.retries > 0 {
                format!(", {} halvings", step.retries)
            } else {
                String::new()
            }
        ));
        steps.push(step);
        if save_at.contains(&i) {
            let p = save_state(
                &paths,
                i + 1,
                &shear.energy,
                gamma,
                &shear.u,
                &meta.network_sha256,
            )?;
            let asked = save_states
                .iter()
                .min_by(|a, b| log_distance(gamma, **a).total_cmp(&log_distance(gamma, **b)))
                .copied()
                .unwrap_or(gamma);
            log(&format!(
                "state at gamma {gamma:.4} (the step nearest {asked}) saved to {}",
                p.display()
            ));
        }
        let state = (shear.gamma, shear.last_sigma());
        write_progress(&paths, &mut meta, &steps, state, &shear.u, shear.previous())?;
    }
    let failed = steps.iter().filter(|s| !s.converged).count();
    log(&format!(
        "{} steps, {failed} not converged, {:.1} s; G_AFF {:.4e}, affine modulus {:.4e}, G0 {}; written to {}",
        steps.len(),
        meta.seconds,
        meta.g_aff,
        meta.g_affine_measured,
        meta.g0.map_or("n/a (first step not converged)".to_string(), |g| format!("{g:.4e}")),
        paths.csv.display()
    ));
    Ok(meta)
}

/// The `shear` stage's artifact: the run of `params` on the network in `net`, its files in
/// the directory `out` (`run.csv` and the rest). A partial run left there (interrupted, or
/// begun by [`continue_from`]) is resumed; one that cannot be resumed (damaged, or another
/// version's) is discarded, never trusted, and the run starts again from the first strain.
/// The resume state stays: a longer window continues from it. `log` hears of resumes.
pub fn build_run(
    net: &Path,
    params: &ShearParams,
    save_states: &[f64],
    out: &Path,
    log: &dyn Fn(&str),
) -> Result<String, RunFileError> {
    let stored = crate::network::io::read_dir(net).map_err(|e| RunFileError::Format {
        path: net.to_path_buf(),
        msg: e.to_string(),
    })?;
    let csv = out.join("run.csv");
    let resume = RunPaths::new(&csv).meta.exists();
    // A step line at most once a minute (the pipeline's log names the run on each).
    let last = std::cell::Cell::new(std::time::Instant::now());
    let attempt = |resume: bool| {
        run_to_files(&stored, params, save_states, resume, &csv, None, |m| {
            let due = last.get().elapsed() >= std::time::Duration::from_secs(60);
            if m.starts_with("resuming") || (due && m.starts_with("step")) {
                last.set(std::time::Instant::now());
                log(m);
            }
        })
    };
    let meta = match attempt(resume) {
        // Only a partial run that is not this run's (another network, parameters or
        // version) or is damaged; an I/O error (a full disk) keeps it for the next try.
        Err(e @ (RunFileError::Mismatch { .. } | RunFileError::Format { .. })) if resume => {
            log(&format!("partial run not resumable ({e}); starting again"));
            std::fs::remove_dir_all(out).map_err(io_err(out))?;
            std::fs::create_dir_all(out).map_err(io_err(out))?;
            attempt(false)
        }
        other => other,
    }?;
    let (_, rows) = read_run(&csv)?;
    let failed = rows.iter().filter(|r| !r.converged).count();
    Ok(format!(
        "{} steps, {} not converged, {:.1} s of minimization",
        rows.len(),
        failed,
        meta.seconds
    ))
}

/// Start the files of a run at `out` (the run's CSV path) from a finished run at `from`
/// whose schedule is the beginning of this one's (the same parameters but a shorter
/// `window`): its files are copied, with this run's parameters written into the metadata,
/// so that `run_to_files(.., resume = true, ..)` continues it. The continued run is the same
/// bytes as one computed in one go (the resume state holds everything the next step needs).
pub fn continue_from(from: &Path, out: &Path, params: &ShearParams) -> Result<(), RunFileError> {
    let src = RunPaths::new(from);
    let dst = RunPaths::new(out);
    let (mut meta, _) = read_run(&src.csv)?;
    let mismatch = |msg: String| RunFileError::Mismatch {
        path: src.meta.clone(),
        msg,
    };
    let shorter = ShearParams {
        window: meta.params.window,
        ..params.clone()
    };
    if meta.params != shorter {
        return Err(mismatch(format!(
            "not the beginning of this run: {}",
            param_differences(&meta.params, &shorter)
        )));
    }
    let grid = params.schedule();
    if !meta.complete
        || meta.schedule.len() >= grid.len()
        || grid[..meta.schedule.len()] != meta.schedule[..]
    {
        return Err(mismatch(format!(
            "its {} strains are not fewer than, and the first of, this run's {}",
            meta.schedule.len(),
            grid.len()
        )));
    }
    for (a, b) in [
        (&src.csv, &dst.csv),
        (&src.state, &dst.state),
        (&src.state_sha256, &dst.state_sha256),
    ] {
        let bytes = std::fs::read(a).map_err(io_err(a))?;
        write_atomic(b, &bytes).map_err(io_err(b))?;
    }
    if src.states_dir.is_dir() {
        std::fs::create_dir_all(&dst.states_dir).map_err(io_err(&dst.states_dir))?;
        let entries = std::fs::read_dir(&src.states_dir).map_err(io_err(&src.states_dir))?;
        for e in entries {
            let e = e.map_err(io_err(&src.states_dir))?;
            let to = dst.states_dir.join(e.file_name());
            let bytes = std::fs::read(e.path()).map_err(io_err(&to))?;
            write_atomic(&to, &bytes).map_err(io_err(&to))?;
        }
    }
    // The metadata last: it is the commit point of the resume.
    meta.params = params.clone();
    meta.schedule = grid;
    meta.complete = false;
    let text = toml::to_string(&meta).map_err(|e| RunFileError::Format {
        path: dst.meta.clone(),
        msg: e.to_string(),
    })?;
    write_atomic(&dst.meta, text.as_bytes()).map_err(io_err(&dst.meta))
}

/// The parameters that differ between a saved run and this one, as `key: saved A, now B`.
fn param_differences(saved: &ShearParams, now: &ShearParams) -> String {
    let table = |p: &ShearParams| match toml::Value::try_from(p) {
        Ok(toml::Value::Table(t)) => t,
        _ => toml::value::Table::new(),
    };
    let (a, b) = (table(saved), table(now));
    // Keys of either side: a key one side leaves out (a window of None) differs too.
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let show = |v: Option<&toml::Value>| v.map_or("none".to_string(), |x| x.to_string());
    let diffs: Vec<String> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            format!(
                "{k}: run.toml has {}, this run {}",
                show(a.get(k)),
                show(b.get(k))
            )
        })
        .collect();
    diffs.join("; ")
}

/// Read a finished or partial run: its metadata and CSV rows (every float finite or empty).
pub fn read_run(csv: &Path) -> Result<(RunMeta, Vec<Row>), RunFileError> {
    let paths = RunPaths::new(csv);
    let (meta, rows) = read_rows(&paths)?;
    if rows.len() != meta.steps_done {
        return Err(RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!(
                "{} rows but the metadata says {} steps are done",
                rows.len(),
                meta.steps_done
            ),
        });
    }
    Ok((meta, rows))
}

/// run.toml and the rows of run.csv, however many.
fn read_rows(paths: &RunPaths) -> Result<(RunMeta, Vec<Row>), RunFileError> {
    let text = std::fs::read_to_string(&paths.meta).map_err(io_err(&paths.meta))?;
    let meta: RunMeta = toml::from_str(&text).map_err(|e| RunFileError::Format {
        path: paths.meta.clone(),
        msg: e.to_string(),
    })?;
    let mut rdr = csv::Reader::from_path(&paths.csv).map_err(|e| RunFileError::Format {
        path: paths.csv.clone(),
        msg: e.to_string(),
    })?;
    let mut rows = Vec::new();
    for (i, r) in rdr.deserialize::<Row>().enumerate() {
        let bad = |msg: String| RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!("line {}: {msg}", i + 2),
        };
        let row = r.map_err(|e| bad(e.to_string()))?;
        let floats = [
            row.gamma,
            row.sigma_s,
            row.sigma_n,
            row.energy,
            row.g,
            row.neg_ratio,
        ];
        if floats
            .iter()
            .chain(row.k.iter())
            .chain(row.b.iter())
            .any(|v| !v.is_finite())
            && row.converged
        {
            return Err(bad("a converged row with a value that is not finite".into()));
        }
        rows.push(row);
    }
    Ok((meta, rows))
}
