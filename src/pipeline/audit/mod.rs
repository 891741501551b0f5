//! The audit manifest written beside the figures (profile, seeds, parameters, tool version,
//! the key and output hashes of every artifact) and `mikado audit`: the published files and
//! the manifest's entries checked without recomputing (`published.rs`), then the listed
//! artifacts recomputed from the seeds in a scratch cache and compared file by file
//! (`recompute.rs`, with the comparisons of `diff.rs`).

mod against_cache;
mod diff;
mod published;
mod recompute;

pub use against_cache::check_against_cache;
pub use diff::{
    csv_difference, is_timing_column, timing_free_sha256, timing_free_summary, toml_difference,
    DiffError, TIMING_FIELDS,
};
pub use published::check_published;
use published::publishes;
pub use recompute::audit;

use super::config::Profile;
use super::plan::Plan;
use super::store::Store;
use super::Outcome;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditEntry {
    pub stage: String,
    pub key: String,
    pub label: String,
    pub figures: Vec<String>,
    pub params: String,
    pub summary: String,
    pub outputs: BTreeMap<String, String>,
    /// For each output that records wall-clock times: the sha256 of its content with those
    /// fields blanked (`timing_free_sha256`), so that an auditor without the original cache
    /// can tell a recomputation that differs in its timings alone.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub content: BTreeMap<String, String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuditManifest {
    pub profile: String,
    pub tool_version: String,
    pub figures: Vec<String>,
    /// The profile the figures were computed with (seeds and every parameter).
    pub config: Profile,
    pub artifacts: Vec<AuditEntry>,
    /// The sha256 of the folder's gallery, `README.md` (written with the figures, from their
    /// captions and the claims table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gallery: Option<String>,
}

impl AuditManifest {
    /// The manifest of `outcome`, whose artifacts are in `store`.
    pub fn new(
        name: &str,
        profile: &Profile,
        plan: &Plan,
        outcome: &Outcome,
        store: &Store,
    ) -> Self {
        let artifacts = plan
            .tasks
            .iter()
            .zip(&outcome.manifests)
            .filter_map(|(t, m)| {
                let m = m.as_ref()?;
                let dir = store.dir(t.stage.name(), &m.key);
                let content = m
                    .outputs
                    .keys()
                    .filter_map(|f| {
                        let text = std::fs::read_to_string(dir.join(f)).ok()?;
                        Some((f.clone(), timing_free_sha256(f, &text)?))
                    })
                    .collect();
                Some(AuditEntry {
                    stage: t.stage.name().to_string(),
                    key: t.key.clone(),
                    label: t.label.clone(),
                    figures: t.figures.clone(),
                    params: t.params.clone(),
                    summary: m.summary.clone(),
                    outputs: m.outputs.clone(),
                    content,
                })
            })
            .collect();
        AuditManifest {
            profile: name.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            figures: plan.figures.clone(),
            config: profile.clone(),
            artifacts,
            gallery: None,
        }
    }

    pub fn load(path: &Path) -> Result<Self, crate::hash::FileError> {
        crate::hash::read_toml(path)
    }

    /// This manifest with `new` published over it: where both describe the same profile and
    /// configuration, the figures of both (each artifact once, `new`'s entry where both have
    /// it); otherwise `new` alone (`check_publish` refuses a run that would so leave
    /// figures unaudited).
    pub fn merged(self, new: AuditManifest) -> AuditManifest {
        if self.profile != new.profile || self.config != new.config {
            return new;
        }
        let mut figures = self.figures;
        for f in &new.figures {
            if !figures.contains(f) {
                figures.push(f.clone());
            }
        }
        let fresh: std::collections::BTreeSet<&str> =
            new.artifacts.iter().map(|a| a.key.as_str()).collect();
        // The old entries that a figure not redrawn now still needs; an old entry of redrawn
        // figures only, that the new plan no longer has (another stage version), is gone with
        // their files.
        // A published file has one entry: an old one that published a file this run
        // publishes again describes a file that is no longer there.
        let republished: std::collections::BTreeSet<&str> = new
            .artifacts
            .iter()
            .filter(|a| publishes(a))
            .flat_map(|a| a.outputs.keys().map(String::as_str))
            .collect();
        let mut artifacts: Vec<AuditEntry> = self
            .artifacts
            .into_iter()
            .filter(|a| !fresh.contains(a.key.as_str()))
            .filter(|a| a.figures.iter().any(|f| !new.figures.contains(f)))
            .filter(|a| {
                !publishes(a) || a.outputs.keys().all(|f| !republished.contains(f.as_str()))
            })
            .collect();
        artifacts.extend(new.artifacts);
        AuditManifest {
            figures,
            artifacts,
            ..new
        }
    }
}

/// An audit that could not start.
#[derive(Debug, thiserror::Error)]
pub enum AuditError {
    /// The manifest's configuration does not plan (this tool refuses it).
    #[error(transparent)]
    Plan(#[from] super::plan::PlanError),
    #[error("--figure {figure}: expected a figure of the manifest ({figures}), got one it does not list")]
    Figure { figure: String, figures: String },
}

/// One artifact's audit verdict.
#[derive(Clone, Debug)]
pub struct AuditLine {
    pub stage: String,
    pub label: String,
    pub matched: bool,
    pub detail: String,
}

/// A random sample of the artifacts to recompute (with their inputs): `count` of them,
/// drawn by ChaCha20 from `seed`, so that a sampled audit can be repeated exactly.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub count: usize,
    pub seed: u64,
}

impl Sample {
    /// `count` distinct indices below `n` (all of them if count >= n), in ascending order.
    pub fn pick(&self, n: usize) -> Vec<usize> {
        use rand_chacha::rand_core::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(self.seed);
        let mut all: Vec<usize> = (0..n).collect();
        // Partial Fisher-Yates: the first `count` places are the sample.
        let k = self.count.min(n);
        for i in 0..k {
            let j = i + (rng.next_u64() % (n - i) as u64) as usize;
            all.swap(i, j);
        }
        let mut picked = all[..k].to_vec();
        picked.sort_unstable();
        picked
    }
}
