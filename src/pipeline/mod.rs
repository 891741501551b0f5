//! The pipeline: `pipeline.toml` -> a plan of content-keyed artifacts -> the cache -> the
//! figures and their audit manifest.
//!
//! The runner is a short loop over the fixed stage order (generate, shear, observe,
//! collapse, bench, plot, verify). Within a stage the artifacts that are not cached are built
//! in parallel (`jobs` threads, one artifact each: the sums inside a run stay sequential, so
//! results are the same for every `jobs`). A failed artifact is reported and everything that
//! depends on it is skipped; unconverged strain steps are not failures but flagged rows.

pub mod audit;
pub mod bundle;
pub mod config;
pub mod cost;
mod error;
pub mod gallery;
pub mod plan;
mod publish;
mod runner;
pub mod status;
pub mod store;

pub use error::{PathError, TaskError};
pub use runner::{execute, Fate, Outcome, HEARTBEAT_SECONDS};

pub use publish::{
    check_publish, interrupted_publish, publish, repair_publish, PublishError, PUBLISH_LOCK,
};
