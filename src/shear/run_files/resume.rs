//! Resuming a run: its record read back and checked against the network, the parameters,
//! its own rows and its state (recomputed energy and stress), so that an edited or
//! half-written run is refused, never carried on.

use super::record::{
    g0_of, io_err, param_differences, promote_next_state, read_rows, record_of,
    remove_states_after, saved_state_files, seconds_of, RunFileError, RunMeta, RunPaths,
};
use super::states::{check_saved_state, read_state};
use crate::energy::NetworkEnergy;
use crate::network::io::StoredNetwork;
use crate::shear::observe::Row;
use crate::shear::Step;
use std::path::Path;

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
    // The strains are a function of the parameters: a schedule that is not theirs was
    // edited into run.toml.
    if meta.schedule != expect.schedule {
        return Err(mismatch(format!(
            "its schedule of {} strains is not the {} its parameters give: run.toml was edited after the run wrote it",
            meta.schedule.len(),
            expect.schedule.len()
        )));
    }
    check_rows(paths, &meta, &rows)?;
    let mut steps: Vec<Step> = rows.iter().map(Row::step).collect();
    check_derived(paths, &rows, &steps)?;
    // Rows beyond run.toml's count are a step whose record a kill interrupted (run.csv is
    // written first): dropped, and the step is computed again.
    steps.truncate(meta.steps_done);
    check_state_strain(paths, &meta, &steps)?;
    let r = load_state(paths, &meta, &steps, energy)?;
    check_record(paths, &meta, &steps)?;
    if !meta.complete {
        remove_states_after(paths, meta.steps_done)?;
    }
    Ok(r)
}

/// A complete run without a record (`RunMeta::record`: a pipeline's run; a run of
/// `mikado shear` keeps its record): what its own rows and states can tell is checked
/// before "nothing to resume". Its metadata is what its rows give (G0, the seconds), each
/// row's `converged` is its termination's, and each saved state is at its step's strain and
/// energy (`check_saved_state`). What no row or state can tell (a row's iterations or
/// halvings, a tolerance loosened in run.toml and on the command line alike) the cache's
/// hashes cover.
pub(super) fn check_complete(
    paths: &RunPaths,
    stored: &StoredNetwork,
    r: &Resumed,
) -> Result<(), RunFileError> {
    let edited = |path: &Path, msg: String| RunFileError::Mismatch {
        path: path.to_path_buf(),
        msg: format!("{msg}: the run was edited after it was written"),
    };
    let meta = &r.meta;
    let g0 = g0_of(&r.steps);
    let same = |a: Option<f64>, b: Option<f64>| a.map(f64::to_bits) == b.map(f64::to_bits);
    if !same(meta.g0, g0) {
        let show = |g: Option<f64>| {
            g.map_or("none (the first step did not converge)".to_string(), |g| {
                format!("{g:.4e}")
            })
        };
        return Err(edited(
            &paths.meta,
            format!(
                "g0 = {}, but its first step gives {}",
                show(meta.g0),
                show(g0)
            ),
        ));
    }
    let seconds = seconds_of(&r.steps);
    if meta.seconds.to_bits() != seconds.to_bits() {
        return Err(edited(
            &paths.meta,
            format!(
                "seconds = {}, but the seconds of its steps in {} add up to {seconds}",
                meta.seconds,
                paths.csv.display()
            ),
        ));
    }
    if let Some((i, s)) = r
        .steps
        .iter()
        .enumerate()
        .find(|(_, s)| s.converged != s.termination.converged())
    {
        return Err(edited(
            &paths.csv,
            format!(
                "line {}: converged = {} with termination {}",
                i + 2,
                s.converged,
                s.termination.as_str()
            ),
        ));
    }
    // Every state saved, whatever the --save-states of this resume (a resume may ask for
    // others, or none: run.toml does not record which it saved).
    for (_, _, path) in saved_state_files(paths)? {
        if path.extension().is_some_and(|e| e == "csv") {
            let (state_meta, pos) = read_state(&path, stored.net.nodes.len())?;
            check_saved_state(&path, stored, &state_meta, &pos)?;
        }
    }
    Ok(())
}

/// A partial run's files are the ones its record (`RunMeta::record`) says it wrote: the rows
/// of the steps done (as those steps write them), run.toml without its record, the state it
/// resumes from, and every state saved at a step done. What the other checks cannot see (a
/// row's iterations or termination, a looser ftol, a saved state's positions) is caught
/// here. A complete run (every step of its schedule done, as `complete` says) has no record:
/// nothing is resumed from it. The record is a plain hash, against edits, not a signature
/// against a forger who rewrites it too.
fn check_record(paths: &RunPaths, meta: &RunMeta, steps: &[Step]) -> Result<(), RunFileError> {
    let done = meta.steps_done == meta.schedule.len();
    if meta.complete != done {
        return Err(RunFileError::Mismatch {
            path: paths.meta.clone(),
            msg: format!(
                "complete = {}, but {} of its {} steps are done: run.toml was edited after the run wrote it",
                meta.complete,
                meta.steps_done,
                meta.schedule.len()
            ),
        });
    }
    // A complete run of the pipeline keeps no record: what its rows and states tell is
    // checked (`check_complete`), the cache's hashes vouch for the rest.
    if meta.complete && meta.record.is_none() {
        return Ok(());
    }
    let Some(recorded) = &meta.record else {
        return Err(RunFileError::Mismatch {
            path: paths.meta.clone(),
            msg: "it has no record of its files (`record`), which every partial run writes: it was written by an older mikado, or edited; start it again (--force)".into(),
        });
    };
    let state = std::fs::read(&paths.state).map_err(io_err(&paths.state))?;
    let found = record_of(paths, meta, steps, &state)?;
    let file = |part: &str| match part {
        "csv" => paths.csv.clone(),
        "toml" => paths.meta.clone(),
        "state" => paths.state.clone(),
        saved => paths
            .states_dir
            .join(saved.strip_prefix("states/").unwrap_or(saved)),
    };
    let parts: std::collections::BTreeSet<&String> = recorded.keys().chain(found.keys()).collect();
    for part in parts {
        let why = match (recorded.get(part), found.get(part)) {
            (Some(a), Some(b)) if a == b => continue,
            (Some(_), Some(_)) => {
                "is not the file the run wrote (its sha256 differs from the one run.toml records)"
            }
            (Some(_), None) => "is missing, but run.toml records it",
            (None, _) => {
                "is not one the run wrote at the steps it has done (run.toml does not record it)"
            }
        };
        return Err(RunFileError::Mismatch {
            path: file(part),
            msg: format!("{why}: the run was edited after it was written"),
        });
    }
    Ok(())
}

/// The rows against run.toml: every converged one within its ftol, and at least its
/// `steps_done` of them.
fn check_rows(paths: &RunPaths, meta: &RunMeta, rows: &[Row]) -> Result<(), RunFileError> {
    // A converged step met its tolerance (residual <= ftol, the minimizer's stopping test):
    // a row beyond the recorded ftol was computed at a looser one, and a tolerance edited
    // tighter into run.toml would claim an accuracy its steps do not have. (Edited looser,
    // every row still meets it: the rows cannot tell.)
    if let Some((i, r)) = rows
        .iter()
        .enumerate()
        .find(|(_, r)| r.converged && r.residual > meta.params.ftol)
    {
        return Err(RunFileError::Mismatch {
            path: paths.meta.clone(),
            msg: format!(
                "ftol = {:e}, but the converged step of {} line {} has residual {:e}: the run was computed at another tolerance (run.toml was edited after the run wrote it)",
                meta.params.ftol,
                paths.csv.display(),
                i + 2,
                r.residual
            ),
        });
    }
    // Fewer rows than run.toml's count: run.csv lost its last rows (checked before the
    // derived columns, whose finite differences at the new last row would be blamed).
    if rows.len() < meta.steps_done {
        return Err(RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!(
                "{} rows but {} says {} steps are done: run.csv lost rows, or run.toml's steps_done was raised, after the run wrote them",
                rows.len(),
                paths.meta.display(),
                meta.steps_done
            ),
        });
    }
    Ok(())
}

/// The derived columns of each row are what the steps give.
fn check_derived(paths: &RunPaths, rows: &[Row], steps: &[Step]) -> Result<(), RunFileError> {
    // The derived columns are what the steps give (the run writes them from the steps, in
    // full precision): a stress edited into run.csv is refused, not carried on.
    for (i, (read, derived)) in rows
        .iter()
        .zip(crate::shear::observe::rows(steps))
        .enumerate()
    {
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
            // K and B are differences over neighbouring strains: at the last row, a row
            // removed after it (the battery's case) shows as its value.
            let last = i + 1 == rows.len() && matches!(name, "k" | "b");
            let why = if last {
                "run.csv lost its rows after this one (its difference reads the next strain), or was edited, after the run wrote it"
            } else {
                "the run was edited after it was written"
            };
            return Err(RunFileError::Mismatch {
                path: paths.csv.clone(),
                msg: format!(
                    "line {}: {name} is {}, but the steps give {}: {why}",
                    i + 2,
                    show(a),
                    show(b)
                ),
            });
        }
    }
    Ok(())
}

/// The strain of the state run.toml records is that of the last relaxed state of the steps
/// done.
fn check_state_strain(
    paths: &RunPaths,
    meta: &RunMeta,
    steps: &[Step],
) -> Result<(), RunFileError> {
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
        return Err(RunFileError::Mismatch {
            path: paths.meta.clone(),
            msg: format!(
                "steps_done = {}, whose last relaxed strain is {relaxed:e} (last step {last:e}), but the state it records is at gamma {g:e}: run.toml was edited after the run wrote it",
                meta.steps_done
            ),
        });
    }
    Ok(())
}

/// The state to resume from, checked against the network and the last step.
fn load_state(
    paths: &RunPaths,
    meta: &RunMeta,
    steps: &[Step],
    energy: &NetworkEnergy,
) -> Result<Resumed, RunFileError> {
    // The state run.toml records: a next state it records is finished (renamed in), one it
    // does not record (a kill before run.toml was written) discarded.
    if paths.state_next.exists() {
        let sha = if paths.state_next_sha256.exists() {
            &paths.state_next_sha256
        } else {
            &paths.state_sha256
        };
        let next = read_state_file(&paths.state_next, sha, energy.n_dof())
            .map(|(u, u_prev)| resumed(meta, steps, u, u_prev))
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
    let r = resumed(meta, steps, u, u_prev);
    check_state(paths, energy, &r)?;
    Ok(r)
}

pub(super) fn resumed(meta: &RunMeta, steps: &[Step], u: Vec<f64>, u_prev: Vec<f64>) -> Resumed {
    Resumed {
        meta: meta.clone(),
        steps: steps.to_vec(),
        u,
        previous: meta.state_prev_gamma.map(|g| (g, u_prev)),
    }
}

/// A run's state file (`dof,u,u_prev`), checked against the sha256 in `sha_path`.
pub(super) fn read_state_file(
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
pub(super) fn check_state(
    paths: &RunPaths,
    energy: &NetworkEnergy,
    r: &Resumed,
) -> Result<(), RunFileError> {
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
pub(super) const STATE_MATCH: f64 = 1e-12;
