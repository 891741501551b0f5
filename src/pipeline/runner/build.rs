//! One artifact built into the cache: under its lock, into its partial directory, by its
//! stage's own build (`crate::stage::Stage`), then committed; a shear run first continued
//! from the longest cached shorter window of its lineage.

use super::super::plan::{StageId, Task, Work};
use super::super::store::{Lookup, Manifest, Store};
use super::super::{PathError, TaskError};
use crate::bench::{BenchStage, StabilityStage};
use crate::collapse::build::{CollapseStage, ObserveStage};
use crate::network::io::GenerateStage;
use crate::scene::render::{PlotStage, VerifyStage};
use crate::shear::run_files::{continue_from, ShearSpec, ShearStage};
use crate::stage::{Built, Stage};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Build one artifact into its partial directory and commit it; `false` beside its manifest
/// when another process built it while this one waited for its lock.
pub(super) fn build_task(
    t: &Task,
    inputs: &[(PathBuf, Manifest)],
    store: &Store,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(Manifest, bool), TaskError> {
    let stage = t.stage.name();
    // One builder per artifact across processes: a second run on the same cache waits here,
    // then finds the artifact built (or resumes what a killed builder left).
    let lock_path = format!("{}/{stage}/.{}.lock", store.root.display(), t.key);
    let _lock = store
        .lock(stage, &t.key)
        .map_err(PathError::at(&lock_path))?;
    if let Lookup::Cached(m) = store.lookup(stage, &t.key) {
        return Ok((m, false));
    }
    let partial = store.partial_dir(stage, &t.key);
    // Only a shear run resumes from a partial directory; anything else starts clean.
    if !matches!(t.work, Work::Shear(_)) && partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(PathError::at(partial.display()))?;
    }
    std::fs::create_dir_all(&partial).map_err(PathError::at(partial.display()))?;
    let built: Vec<Built> = inputs
        .iter()
        .map(|(dir, m)| Built {
            dir,
            key: &m.key,
            label: &m.label,
        })
        .collect();
    let said = |m: &str| log(&format!("{stage} {}: {m}", t.label));
    let t0 = Instant::now();
    let summary = match &t.work {
        Work::Generate(p) => build::<GenerateStage>(p, &built, &partial, &said)?,
        Work::Shear(spec) => {
            continue_cached(spec, store, &partial, &said)?;
            build::<ShearStage>(spec, &built, &partial, &said)?
        }
        Work::Observe(spec) => build::<ObserveStage>(spec, &built, &partial, &said)?,
        Work::Collapse(spec) => build::<CollapseStage>(spec, &built, &partial, &said)?,
        Work::Bench(spec) => build::<BenchStage>(spec, &built, &partial, &said)?,
        Work::Stability(spec) => build::<StabilityStage>(spec, &built, &partial, &said)?,
        Work::Scene(spec) if t.stage == StageId::Verify => {
            build::<VerifyStage>(spec, &built, &partial, &said)?
        }
        Work::Scene(spec) => build::<PlotStage>(spec, &built, &partial, &said)?,
    };
    let manifest = Manifest {
        stage: stage.to_string(),
        version: t.stage.version(),
        key: t.key.clone(),
        label: t.label.clone(),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        params: t.params.clone(),
        inputs: inputs.iter().map(|(_, m)| m.key.clone()).collect(),
        outputs: Default::default(),
        seconds: t0.elapsed().as_secs_f64(),
        summary,
    };
    let m = store
        .commit(&partial, manifest)
        .map_err(PathError::at(partial.display()))?;
    if let Work::Shear(spec) = &t.work {
        let points = spec.params.schedule().len();
        store
            .record_lineage(stage, &spec.lineage, points, &m.key)
            .map_err(PathError::at(format!("{stage}/.lineage/{}", spec.lineage)))?;
    }
    Ok((m, true))
}

/// A stage's build, its error as the task's.
fn build<S: Stage>(
    params: &S::Params,
    inputs: &[Built],
    out: &Path,
    log: &dyn Fn(&str),
) -> Result<String, TaskError>
where
    TaskError: From<S::Error>,
{
    Ok(S::build(params, inputs, out, log)?)
}

/// A shear run not yet begun in `partial` starts from the longest cached shorter window of
/// its lineage, which is its beginning. That run's files are read without its lock: a copy
/// being replaced at that moment fails a check of `continue_from` or of the resume, and the
/// run starts afresh (never trusted half-way).
fn continue_cached(
    spec: &ShearSpec,
    store: &Store,
    partial: &Path,
    said: &dyn Fn(&str),
) -> Result<(), PathError> {
    if partial.join("run.toml").exists() {
        return Ok(());
    }
    let points = spec.params.schedule().len();
    let Some((n, dir)) = store.longest_before(ShearStage::NAME, &spec.lineage, points) else {
        return Ok(());
    };
    match continue_from(&dir.join("run.csv"), &partial.join("run.csv"), &spec.params) {
        Ok(()) => said(&format!(
            "continuing the cached run of its first {n} strains"
        )),
        Err(e) => {
            said(&format!(
                "cannot continue the cached run ({e}); starting again"
            ));
            std::fs::remove_dir_all(partial).map_err(PathError::at(partial.display()))?;
            std::fs::create_dir_all(partial).map_err(PathError::at(partial.display()))?;
        }
    }
    Ok(())
}
