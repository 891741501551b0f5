//! The files of a shear run, written as the run goes so that an interrupted run keeps its
//! steps and can be resumed:
//!
//! - `RUN.csv`: one row per finished step (`observe::Row`), rewritten atomically after each.
//! - `RUN.toml`: metadata (`RunMeta`); its `steps_done` is the commit point of a resume.
//! - `RUN.state.csv`: `dof,u,u_prev`, the relaxed non-affine displacements after the last
//!   step and the step before it (the secant predictor needs both).
//! - `RUN.states/state-<step>.csv` (+ `.toml`): node positions `id,x,y` at saved strains,
//!   the step counted from 1 as in the progress lines (step 27 of 40: `state-027.csv`).
//!
//! `record.rs` writes and reads the record, `resume.rs` checks a run before it is resumed,
//! `states.rs` saves and reads states; this file runs the schedule and builds the stage's
//! artifact.

mod record;
mod resume;
mod states;

pub use record::{read_run, write_progress, RunFileError, RunMeta, RunPaths};
pub use resume::{read_progress, Resumed};
pub use states::{check_saved_state, nearest_steps, read_state, save_state, StateMeta};

use crate::hash::write_atomic;
use crate::network::io::StoredNetwork;
use crate::shear::{ShearParams, Step};
use crate::stage::{Built, Stage};
use record::{io_err, param_differences};
use serde::Serialize;
use states::log_distance;
use std::path::Path;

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
    log: impl FnMut(&str),
) -> Result<RunMeta, RunFileError> {
    let paths = RunPaths::new(out);
    run_into(stored, params, save_states, resume, paths, stop_after, log)
}

/// `run_to_files` for a run of `mikado shear`: once complete it keeps its record of its
/// files (`RunMeta::record`), so that a resume of it checks every row and state as it does
/// a partial run's.
pub fn run_to_files_recorded(
    stored: &StoredNetwork,
    params: &ShearParams,
    save_states: &[f64],
    resume: bool,
    out: &Path,
    log: impl FnMut(&str),
) -> Result<RunMeta, RunFileError> {
    let paths = RunPaths {
        record_complete: true,
        ..RunPaths::new(out)
    };
    run_into(stored, params, save_states, resume, paths, None, log)
}

fn run_into(
    stored: &StoredNetwork,
    params: &ShearParams,
    save_states: &[f64],
    resume: bool,
    paths: RunPaths,
    stop_after: Option<usize>,
    mut log: impl FnMut(&str),
) -> Result<RunMeta, RunFileError> {
    if let Some(bad) = save_states.iter().find(|g| !(g.is_finite() && **g != 0.0)) {
        return Err(RunFileError::Format {
            path: paths.csv.clone(),
            msg: format!("save_states: expected finite nonzero strains, got {bad}"),
        });
    }
    let mut shear = super::Shear::new(&stored.net, params.clone());
    let mut meta = RunMeta::new(stored, &shear.energy, params);
    let mut steps: Vec<Step> = Vec::new();
    if resume {
        refuse_orphans(&paths)?;
    }
    // The saved strains are placed on the whole grid, so that a window has the states of
    // the longer run it begins (and no state nearest a strain beyond its end).
    let save_at: Vec<usize> = nearest_steps(&params.grid(), save_states)
        .into_iter()
        .filter(|&i| i < meta.schedule.len())
        .collect();
    if resume && paths.meta.exists() {
        let r = read_progress(&paths, &meta, &shear.energy)?;
        check_saved_states(&paths, &save_at, r.steps.len())?;
        if r.steps.len() == meta.schedule.len() {
            resume::check_complete(&paths, stored, &r)?;
            log(&format!(
                "the run is complete ({} of {} steps): nothing to resume; G0 {}",
                r.steps.len(),
                meta.schedule.len(),
                g0_text(r.meta.g0)
            ));
            return Ok(r.meta);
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
    let schedule = meta.schedule.clone();
    for (i, &gamma) in schedule.iter().enumerate().skip(steps.len()) {
        if stop_after.is_some_and(|n| steps.len() >= n) {
            break;
        }
        let step = {
            // A minimization that runs long says so (the log is FnMut; the heartbeat, Fn).
            let said = std::cell::RefCell::new(&mut log);
            let beat = |m: &str| {
                (said.borrow_mut())(&format!("step {:>3}/{}: {m}", i + 1, schedule.len()))
            };
            shear.step_to_with(gamma, Some(&beat))
        };
        log(&step_line(i, schedule.len(), &step));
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
        g0_text(meta.g0),
        paths.csv.display()
    ));
    Ok(meta)
}

/// A resume needs the run's record: steps (or a state) without it are refused rather than
/// started again over them. A run.csv of no step (its header alone) is what a kill before
/// the first run.toml leaves: nothing was computed, and the run starts.
fn refuse_orphans(paths: &RunPaths) -> Result<(), RunFileError> {
    let has_steps = |p: &Path| {
        std::fs::read_to_string(p).map_or(true, |t| t.lines().skip(1).any(|l| !l.is_empty()))
    };
    let orphan = [&paths.csv, &paths.state]
        .into_iter()
        .find(|p| p.exists() && (*p != &paths.csv || has_steps(p)));
    match orphan.filter(|_| !paths.meta.exists()) {
        Some(found) => Err(RunFileError::Format {
            path: paths.meta.clone(),
            msg: format!(
                "missing, but {} is there: the run's record is gone, so it cannot be resumed; remove {} to start again",
                found.display(),
                found.display()
            ),
        }),
        None => Ok(()),
    }
}

/// The states saved at the `done` steps are there: a resume would not save them again (nor
/// can a complete run's record stand for states it no longer has).
fn check_saved_states(
    paths: &RunPaths,
    save_at: &[usize],
    done: usize,
) -> Result<(), RunFileError> {
    for &i in save_at {
        let csv = paths.saved_state(i + 1);
        if i < done && !(csv.is_file() && csv.with_extension("toml").is_file()) {
            return Err(RunFileError::Mismatch {
                path: csv,
                msg: format!(
                    "the state saved at step {} (of the {done} done) is missing, with or without its .toml: a resume does not compute it again (run afresh with --force)",
                    i + 1
                ),
            });
        }
    }
    Ok(())
}

/// The log line of step `i` of `n`.
fn step_line(i: usize, n: usize, step: &Step) -> String {
    format!(
        "step {:>3}/{n}: gamma {:.4e} sigma_s {:.4e} sigma_n {:.4e} {} ({} it, {:.2} s{})",
        i + 1,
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
    )
}

/// G0 as the log prints it.
fn g0_text(g0: Option<f64>) -> String {
    g0.map_or("n/a (first step not converged)".to_string(), |g| {
        format!("{g:.4e}")
    })
}

/// Parameters of a shear artifact: the run and the strains whose states it saves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShearSpec {
    pub params: ShearParams,
    pub save_states: Vec<f64>,
    /// The key of the run without its window: runs of one lineage differ only in how far
    /// along the grid they go, and a longer one continues a shorter one (not in the key).
    #[serde(skip)]
    pub lineage: String,
}

/// The `shear` stage: a run's files (`run.csv` and the rest) as its artifact.
pub struct ShearStage;

impl Stage for ShearStage {
    const NAME: &'static str = "shear";
    /// 6: the trust region judges a step by its gradients where the energy's round-off
    /// hides the predicted decrease (`newton::trust_region`); 7: only a step that lowers
    /// the residual (6 wandered at the gradients' round-off floor).
    const VERSION: u32 = 7;
    type Params = ShearSpec;
    type Error = RunFileError;
    /// The run of `spec` on the network of the one input.
    fn build(
        spec: &ShearSpec,
        inputs: &[Built],
        out: &Path,
        log: &dyn Fn(&str),
    ) -> Result<String, RunFileError> {
        build_run(inputs[0].dir, &spec.params, &spec.save_states, out, log)
    }
}

/// The `shear` stage's artifact: the run of `params` on the network in `net`, its files in
/// the directory `out` (`run.csv` and the rest). A partial run left there (interrupted, or
/// begun by [`continue_from`]) is resumed; one that cannot be resumed (damaged, or another
/// version's) is discarded, never trusted, and the run starts again from the first strain.
/// The resume state stays: a longer window continues from it. `log` hears of resumes.
fn build_run(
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
    let (mut meta, rows) = read_run(&src.csv)?;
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
    // The metadata last: it is the commit point of the resume, with the record of the
    // files copied (the rows as their steps write them).
    meta.params = params.clone();
    meta.schedule = grid;
    meta.complete = false;
    let steps: Vec<Step> = rows.iter().map(crate::shear::observe::Row::step).collect();
    let state = std::fs::read(&dst.state).map_err(io_err(&dst.state))?;
    let done = &steps[..meta.steps_done.min(steps.len())];
    meta.record = Some(record::record_of(&dst, &meta, done, &state)?);
    let text = record::meta_text(&dst, &meta)?;
    write_atomic(&dst.meta, text.as_bytes()).map_err(io_err(&dst.meta))
}
