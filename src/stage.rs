//! A stage of the pipeline as its own code declares it: the name of its folder in the cache,
//! the version of what its output means, the typed parameters it builds from, and the build
//! of one artifact into a directory. Each stage's module implements it beside the code it
//! versions (`network::io::GenerateStage`, `shear::run_files::ShearStage`,
//! `collapse::build::{ObserveStage, CollapseStage}`, `bench::{BenchStage, StabilityStage}`,
//! `scene::render::{PlotStage, VerifyStage}`); the runner (`pipeline::execute`) knows a stage
//! by this trait alone and adds what no stage knows about: the cache, its locks, the order
//! of the work, progress and the continuation of a cached shorter run.

use std::path::Path;

/// A built artifact a build reads: its directory, content key and label.
#[derive(Clone, Copy, Debug)]
pub struct Built<'a> {
    pub dir: &'a Path,
    pub key: &'a str,
    pub label: &'a str,
}

/// One stage: what it is called, what version of its output's meaning it writes, and how it
/// builds one artifact.
pub trait Stage {
    /// The folder of its artifacts in the cache, and its name in the log and the manifests.
    const NAME: &'static str;
    /// Part of every key of the stage's artifacts: bump it by hand when the meaning of the
    /// output changes (every artifact of the stage, and all that is built from them, is then
    /// computed again).
    const VERSION: u32;
    /// What one artifact is built from (the planner writes its canonical TOML into the key).
    type Params;
    type Error: std::error::Error;
    /// Build the artifact of `params` from `inputs` (in the order the planner gave them) into
    /// the empty directory `out` (or, for a resumable stage, what a killed build left there);
    /// the summary line of what was built. `log` hears about progress within the build.
    fn build(
        params: &Self::Params,
        inputs: &[Built],
        out: &Path,
        log: &dyn Fn(&str),
    ) -> Result<String, Self::Error>;
}
