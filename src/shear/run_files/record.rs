//! A run's record: its metadata (`RUN.toml`), the paths of its files, writing a step's
//! progress (the CSV, the state and then the metadata, the commit point) and reading a run
//! back.

use crate::energy::NetworkEnergy;
use crate::hash::write_atomic;
use crate::network::io::StoredNetwork;
use crate::shear::observe::{g_aff, g_affine_measured, g_affine_stretch, rows, Row};
use crate::shear::{ShearParams, Step};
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
    /// While the run is partial, and once complete for a run of `mikado shear`: the sha256
    /// of each of its files as it wrote them (`record_of`), checked on `--resume`, so that
    /// an edit of a row, of this file or of a saved state is refused rather than carried on.
    /// None for a complete run of the pipeline (its bytes are those of a run written before
    /// records; the cache's manifest vouches for them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record: Option<Record>,
}

/// The sha256 of each file of a partial run, by its part: `csv` (the rows of the steps
/// done), `toml` (this metadata without its record), `state` (the state it resumes from)
/// and `states/state-NNN.csv` and `.toml` (each state saved at a step done).
pub type Record = std::collections::BTreeMap<String, String>;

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
    /// Keep the record (`RunMeta::record`) once the run is complete: `mikado shear`'s runs,
    /// whose files nothing else vouches for.
    pub record_complete: bool,
}

impl RunPaths {
    /// The state saved at step `step` (counted from 1, as the progress lines count them).
    pub fn saved_state(&self, step: usize) -> PathBuf {
        self.states_dir.join(format!("state-{step:03}.csv"))
    }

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
            record_complete: false,
        }
    }

    /// The run's files beside its CSV (the CSV included; not RUN.states/).
    fn files(&self) -> [&PathBuf; 6] {
        [
            &self.csv,
            &self.meta,
            &self.state,
            &self.state_sha256,
            &self.state_next,
            &self.state_next_sha256,
        ]
    }

    /// Every file of the run that a new run at this path would write over.
    pub fn existing(&self) -> Vec<&Path> {
        self.files()
            .into_iter()
            .chain([&self.states_dir])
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
            Some(file) => {
                self.remove_stale_temps()?;
                Ok(file)
            }
            None => Err(RunFileError::Format {
                path: self.csv.clone(),
                msg: format!(
                    "another process is writing this run (it holds {}): wait for it, or use another --out",
                    path.display()
                ),
            }),
        }
    }

    /// The temporary files a killed write of this run left (`.run.csv.tmp.PID` beside
    /// run.csv, any in RUN.states/): under the run's lock they are nobody's. Other files of
    /// the folder (another run's, the user's) are not touched.
    fn remove_stale_temps(&self) -> Result<(), RunFileError> {
        let mine: Vec<String> = self
            .files()
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        let dir = self
            .csv
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        crate::hash::remove_stale_temps(dir, &|name| mine.iter().any(|m| m == name))
            .map_err(io_err(dir))?;
        crate::hash::remove_stale_temps(&self.states_dir, &|_| true)
            .map_err(io_err(&self.states_dir))?;
        Ok(())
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
            let saved = saved_state_step(file).is_some();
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

pub(super) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunFileError + '_ {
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
            record: None,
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
    let bytes = csv_bytes(paths, steps)?;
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
    meta.seconds = seconds_of(steps);
    meta.g0 = g0_of(steps);
    // The state is the last relaxed one, which after a failed step is not the last row's.
    meta.state_gamma = relaxed.0;
    meta.state_sigma_s = relaxed.1;
    meta.record = None;
    if !meta.complete || paths.record_complete {
        meta.record = Some(record_of(paths, meta, steps, state.as_bytes())?);
    }
    let text = meta_text(paths, meta)?;
    write_atomic(&paths.meta, text.as_bytes()).map_err(io_err(&paths.meta))?;
    promote_next_state(paths)
}

/// G0 of a run: sigma_S / gamma at its first strain, where that step converged.
pub(super) fn g0_of(steps: &[Step]) -> Option<f64> {
    steps
        .first()
        .filter(|s| s.converged)
        .map(|s| s.sigma_s / s.gamma)
}

/// The minimization seconds of a run, its steps' in order.
pub(super) fn seconds_of(steps: &[Step]) -> f64 {
    steps.iter().map(|s| s.seconds).sum()
}

/// run.csv's bytes for `steps`: each row with its derived columns.
pub(super) fn csv_bytes(paths: &RunPaths, steps: &[Step]) -> Result<Vec<u8>, RunFileError> {
    let format = |e: &dyn std::fmt::Display| RunFileError::Format {
        path: paths.csv.clone(),
        msg: e.to_string(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows(steps) {
        w.serialize(&r).map_err(|e| format(&e))?;
    }
    w.into_inner().map_err(|e| format(&e))
}

/// run.toml's text for `meta`.
pub(super) fn meta_text(paths: &RunPaths, meta: &RunMeta) -> Result<String, RunFileError> {
    toml::to_string(meta).map_err(|e| RunFileError::Format {
        path: paths.meta.clone(),
        msg: e.to_string(),
    })
}

/// The record of a partial run (`RunMeta::record`) whose metadata is `meta` (its own record
/// aside), whose steps done are `steps` and whose state is `state`, with the states saved in
/// its states folder at those steps. The rows are recorded as the steps write them, their
/// wall times aside (which carry no physics; the audit's content hashes leave them out too).
pub(super) fn record_of(
    paths: &RunPaths,
    meta: &RunMeta,
    steps: &[Step],
    state: &[u8],
) -> Result<Record, RunFileError> {
    let sha = crate::hash::sha256_hex;
    let bare = RunMeta {
        record: None,
        ..meta.clone()
    };
    let timeless: Vec<Step> = steps
        .iter()
        .map(|s| Step {
            seconds: 0.0,
            ..s.clone()
        })
        .collect();
    let mut r = Record::new();
    r.insert("csv".into(), sha(&csv_bytes(paths, &timeless)?));
    r.insert("toml".into(), sha(meta_text(paths, &bare)?.as_bytes()));
    r.insert("state".into(), sha(state));
    for (name, path) in saved_states_done(paths, meta.steps_done)? {
        let bytes = std::fs::read(&path).map_err(io_err(&path))?;
        r.insert(format!("states/{name}"), sha(&bytes));
    }
    Ok(r)
}

/// The files of the states folder saved at steps up to `done` (`state-NNN.csv` and its
/// `.toml`), by name, in order.
fn saved_states_done(
    paths: &RunPaths,
    done: usize,
) -> Result<Vec<(String, PathBuf)>, RunFileError> {
    Ok(saved_state_files(paths)?
        .into_iter()
        .filter(|(step, _, _)| *step <= done)
        .map(|(_, name, path)| (name, path))
        .collect())
}

/// Remove the saved states of steps beyond `done`: a step whose record a kill interrupted
/// (it is computed again, and saves its state again), or a file no step of the run wrote;
/// none may reach the finished run unchecked.
pub(super) fn remove_states_after(paths: &RunPaths, done: usize) -> Result<(), RunFileError> {
    for (_, _, path) in saved_state_files(paths)?
        .into_iter()
        .filter(|(step, _, _)| *step > done)
    {
        std::fs::remove_file(&path).map_err(io_err(&path))?;
    }
    Ok(())
}

/// Every saved state's file in the states folder (`state-NNN.csv` and its `.toml`): its
/// step, name and path, by name.
pub(super) fn saved_state_files(
    paths: &RunPaths,
) -> Result<Vec<(usize, String, PathBuf)>, RunFileError> {
    let dir = &paths.states_dir;
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let e = e.map_err(io_err(dir))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(step) = saved_state_step(&name) {
            out.push((step, name, e.path()));
        }
    }
    out.sort_by(|a, b| a.1.cmp(&b.1));
    Ok(out)
}

/// The committed next state over the current one: its sha256 first, so that a kill between
/// the two renames leaves the next state to be found and finished by a resume.
pub(super) fn promote_next_state(paths: &RunPaths) -> Result<(), RunFileError> {
    let (next, next_sha) = (&paths.state_next, &paths.state_next_sha256);
    if next_sha.exists() {
        std::fs::rename(next_sha, &paths.state_sha256).map_err(io_err(next_sha))?;
    }
    std::fs::rename(next, &paths.state).map_err(io_err(next))
}

/// The parameters that differ between a saved run and this one, as `key: saved A, now B`.
pub(super) fn param_differences(saved: &ShearParams, now: &ShearParams) -> String {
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
pub(super) fn read_rows(paths: &RunPaths) -> Result<(RunMeta, Vec<Row>), RunFileError> {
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

/// The step of a saved state's file name (`state-NNN.csv` or `state-NNN.toml`, NNN digits);
/// None for any other name.
fn saved_state_step(name: &str) -> Option<usize> {
    name.strip_prefix("state-")
        .and_then(|n| n.strip_suffix(".csv").or_else(|| n.strip_suffix(".toml")))
        .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
        .and_then(|n| n.parse().ok())
}
