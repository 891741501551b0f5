//! `pipeline.toml`: profiles (network size, strain schedule, seeds) and the scenes of each
//! figure (which densities, kappa values and strains it needs). Deserialized strictly, then
//! validated by [`Profile::validate`] before any computation starts.

use crate::minimize::work::WorkCosts;
use crate::minimize::Solver;
use crate::shear::Predictor;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The whole file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineFile {
    pub profiles: BTreeMap<String, Profile>,
}

/// One profile: everything the figures of one size need.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    #[serde(default)]
    pub description: String,
    /// W: box width and plate separation.
    pub width: f64,
    /// L: filament length, unless a figure sets its own.
    pub length: f64,
    /// Seeds of the networks of every point; figures show the mean and spread over them.
    pub seeds: Vec<u64>,
    /// The full shear runs of the densest networks on fewer seeds, where they cost most.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dense: Option<DenseSection>,
    #[serde(default = "one")]
    pub midpoints: u32,
    /// Merge tolerance (absolute); default 5e-5 L.
    #[serde(default)]
    pub merge_tolerance: Option<f64>,
    pub shear: ShearSection,
    /// The short schedule of the small-strain modulus G0 (inset of Fig. 3a).
    pub small_strain: SmallStrain,
    pub figures: Figures,
    /// What `mikado verify` needs beyond the figures' data (the +/- gamma runs).
    #[serde(default)]
    pub verify: Option<VerifySection>,
}

fn one() -> u32 {
    1
}

/// Points of the full shear schedule at `from_density` (L/l_c) and above use only the first
/// `seeds` seeds of the profile.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DenseSection {
    pub from_density: f64,
    pub seeds: usize,
}

impl Profile {
    /// The seeds of a point of the full schedule (`full`) or of the small-strain one.
    pub fn seeds_for(&self, density: f64, full: bool) -> &[u64] {
        match &self.dense {
            Some(d) if full && density >= d.from_density => &self.seeds[..d.seeds],
            _ => &self.seeds,
        }
    }
}

/// The strain protocol shared by every run of a profile.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSection {
    pub mu: f64,
    pub gamma_min: f64,
    pub gamma_max: f64,
    pub steps: usize,
    pub solver: Solver,
    pub ftol: f64,
    pub max_halvings: u32,
    /// Iteration cap of one minimization (0: the solver's default).
    pub max_iter: u64,
    pub predictor: Predictor,
    /// Strains at which node positions are kept (Fig. 1 draws one of them).
    #[serde(default)]
    pub save_states: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SmallStrain {
    /// First strain (default: `shear.gamma_min`). G0 is sigma_S/gamma there, so it must lie
    /// in the linear regime, which for soft dense networks ends well below 1e-3.
    #[serde(default)]
    pub gamma_min: Option<f64>,
    pub gamma_max: f64,
    pub steps: usize,
}

/// The figures a profile can draw; a figure left out is not available in that profile.
#[derive(Clone, Debug, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Figures {
    pub fig1: Option<Fig1>,
    pub fig2: Option<Fig2>,
    pub fig3: Option<Fig3>,
    pub fig4: Option<Fig4>,
    pub fig5: Option<Fig5>,
    pub fig6: Option<Fig6>,
    pub fig7: Option<Fig7>,
    pub fig8: Option<Fig8>,
}

/// Fig. 1: the strained network, stretched red, compressed blue.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig1 {
    pub density: f64,
    pub kappa: f64,
    /// The saved state nearest this strain is drawn (must be among `shear.save_states`).
    pub gamma: f64,
    pub length: Option<f64>,
}

/// Fig. 2: sigma_S and sigma_N against gamma, one density, several kappa.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig2 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

/// Fig. 3: (a) K/G_AFF, (b) -sigma_N/sigma_S, (c) B against sigma_S at one density, several
/// kappa; inset of (a) G0/G_AFF against kappa for several densities; (d) B at one kappa for
/// several densities.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig3 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
    pub g0_densities: Vec<f64>,
    pub g0_kappas: Vec<f64>,
    pub buckling_kappa: f64,
    pub buckling_densities: Vec<f64>,
    pub buckling_length: Option<f64>,
}

/// Fig. 4: sigma_N against sigma_S, both over G_AFF.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig4 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

/// Fig. 5: -sigma_N/sigma_S against gamma; inset at one kappa for several densities.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig5 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
    pub inset_kappa: f64,
    pub inset_densities: Vec<f64>,
    pub inset_length: Option<f64>,
}

/// Fig. 6 (beyond the paper): wall time against the error of sigma_S and sigma_N per minimizer.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig6 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each minimization, in gradient-evaluation equivalents (deterministic,
    /// unlike a time limit, so the figure is reproduced byte for byte).
    pub work_limit: f64,
    /// Cost of each operation in gradient evaluations (`mikado bench --only costs`); none:
    /// those measured on the paper profile's benchmark network.
    pub costs: Option<WorkCosts>,
    pub width: Option<f64>,
    pub length: Option<f64>,
}

/// Fig. 7 (beyond the paper): G0/G_AFF against lambda/L (Head, Levine & MacKintosh 2003)
/// for several densities and kappa, from the small-strain runs.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig7 {
    pub densities: Vec<f64>,
    pub kappas: Vec<f64>,
    pub length: Option<f64>,
}

/// Fig. 8 (beyond the paper): where each minimizer fails, kappa against the strain steps of
/// a shear run on one network under a work budget per step, and Newton's own steps at
/// `newton_kappa` against density (the profile's shear runs).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig8 {
    pub density: f64,
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each step, in gradient-evaluation equivalents.
    pub work_limit: f64,
    /// As for Fig. 6; none: those of the paper profile's benchmark network.
    pub costs: Option<WorkCosts>,
    pub length: Option<f64>,
    pub newton_kappa: f64,
    pub newton_densities: Vec<f64>,
}

/// `mikado verify`: the networks also sheared by -gamma (claims 5 and 11: the part of
/// sigma_N even in gamma), at one density and several kappa.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VerifySection {
    pub mirror_density: f64,
    pub mirror_kappas: Vec<f64>,
    pub mirror_length: Option<f64>,
    /// Seeds of the small-strain +/- gamma pairs that measure the seed-to-seed spread of the
    /// odd part of sigma_N (the finite-size scale of claims 1 and 11); none: an estimate.
    #[serde(default)]
    pub spread_seeds: Vec<u64>,
}

/// Figure names, in drawing order.
pub const FIGURES: [&str; 8] = [
    "fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8",
];

/// The table of the paper's claims (`mikado verify`), selectable like a figure.
pub use crate::verify::CLAIMS;

/// The figures whose series the claims are judged on.
pub const CLAIM_FIGURES: [&str; 5] = ["fig2", "fig3", "fig4", "fig5", "fig7"];

/// A `pipeline.toml` that cannot be used: names the file, the key and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    // The OS error is part of the message, not a chained source: printed once.
    #[error("{path}: {err}")]
    Read { path: PathBuf, err: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: {key}: expected {expected}, got {got}")]
    Invalid {
        path: PathBuf,
        key: String,
        expected: String,
        got: String,
    },
}

impl PipelineFile {
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|err| ConfigError::Read {
            path: path.to_path_buf(),
            err,
        })?;
        Self::parse(&text, path)
    }

    /// Parse and validate every profile; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let file: PipelineFile = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.to_path_buf(),
            // toml's message names the line, the column and the key.
            message: e.to_string().trim_end().to_string(),
        })?;
        for (name, p) in &file.profiles {
            p.validate(&format!("profiles.{name}"))
                .map_err(|(key, expected, got)| ConfigError::Invalid {
                    path: path.to_path_buf(),
                    key,
                    expected,
                    got,
                })?;
        }
        Ok(file)
    }

    pub fn profile(&self, name: &str, path: &Path) -> Result<&Profile, ConfigError> {
        self.profiles.get(name).ok_or_else(|| ConfigError::Invalid {
            path: path.to_path_buf(),
            key: format!("profiles.{name}"),
            expected: format!(
                "one of the declared profiles ({})",
                self.profiles.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
            got: format!("no profile `{name}` in the file"),
        })
    }
}

type Refusal = (String, String, String);

fn refuse(key: String, expected: &str, got: impl std::fmt::Debug) -> Refusal {
    (key, expected.to_string(), format!("{got:?}"))
}

/// The minimizers of a benchmark figure, their work budget and its weights.
fn methods(
    at: &str,
    solvers: &[Solver],
    work_limit: f64,
    costs: &Option<WorkCosts>,
) -> Result<(), Refusal> {
    if solvers.is_empty() {
        return Err(refuse(format!("{at}.solvers"), "a non-empty list", solvers));
    }
    if !(work_limit.is_finite() && work_limit >= 1.0) {
        return Err(refuse(
            format!("{at}.work_limit"),
            "a number of gradient evaluations >= 1",
            work_limit,
        ));
    }
    if let Some(bad) = costs.as_ref().and_then(|c| c.invalid()) {
        return Err(refuse(
            format!("{at}.costs.{bad}"),
            "a finite cost >= 0 (in gradient evaluations)",
            costs,
        ));
    }
    Ok(())
}

fn positive(key: String, v: f64) -> Result<(), Refusal> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(refuse(key, "a positive finite number", v))
    }
}

fn positives(key: String, v: &[f64]) -> Result<(), Refusal> {
    if v.is_empty() {
        return Err(refuse(key, "a non-empty list", v));
    }
    for (i, &x) in v.iter().enumerate() {
        positive(format!("{key}[{i}]"), x)?;
    }
    Ok(())
}

fn density(key: String, v: f64) -> Result<(), Refusal> {
    if v.is_finite() && v > 1.0 {
        Ok(())
    } else {
        Err(refuse(
            key,
            "a density L/l_c above 1 (below, no network spans the plates)",
            v,
        ))
    }
}

fn densities(key: String, v: &[f64]) -> Result<(), Refusal> {
    if v.is_empty() {
        return Err(refuse(key, "a non-empty list", v));
    }
    for (i, &x) in v.iter().enumerate() {
        density(format!("{key}[{i}]"), x)?;
    }
    Ok(())
}

fn has_repeats(seeds: &[u64]) -> bool {
    let mut s = seeds.to_vec();
    s.sort_unstable();
    s.windows(2).any(|w| w[0] == w[1])
}

fn length(key: String, v: Option<f64>) -> Result<(), Refusal> {
    v.map_or(Ok(()), |v| positive(key, v))
}

impl Profile {
    /// Check every value; on failure (key, expected, got).
    pub fn validate(&self, at: &str) -> Result<(), Refusal> {
        positive(format!("{at}.width"), self.width)?;
        positive(format!("{at}.length"), self.length)?;
        if self.seeds.is_empty() {
            return Err(refuse(
                format!("{at}.seeds"),
                "at least one seed",
                &self.seeds,
            ));
        }
        if has_repeats(&self.seeds) {
            return Err(refuse(
                format!("{at}.seeds"),
                "distinct seeds (a repeated seed is the same network counted twice)",
                &self.seeds,
            ));
        }
        if let Some(d) = &self.dense {
            positive(format!("{at}.dense.from_density"), d.from_density)?;
            if d.seeds == 0 || d.seeds > self.seeds.len() {
                return Err(refuse(
                    format!("{at}.dense.seeds"),
                    &format!("1 to {} (the number of seeds)", self.seeds.len()),
                    d.seeds,
                ));
            }
        }
        if self.midpoints == 0 {
            return Err(refuse(format!("{at}.midpoints"), "at least 1", 0));
        }
        if let Some(t) = self.merge_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(refuse(format!("{at}.merge_tolerance"), "a length >= 0", t));
            }
        }
        let s = &self.shear;
        let sh = format!("{at}.shear");
        positive(format!("{sh}.mu"), s.mu)?;
        positive(format!("{sh}.gamma_min"), s.gamma_min)?;
        if !(s.gamma_max.is_finite() && s.gamma_max > s.gamma_min) {
            return Err(refuse(
                format!("{sh}.gamma_max"),
                "a strain above gamma_min",
                s.gamma_max,
            ));
        }
        if s.steps < 3 {
            return Err(refuse(
                format!("{sh}.steps"),
                "at least 3 steps (K and B need three points)",
                s.steps,
            ));
        }
        positive(format!("{sh}.ftol"), s.ftol)?;
        for (i, &g) in s.save_states.iter().enumerate() {
            positive(format!("{sh}.save_states[{i}]"), g)?;
        }
        let ss = &self.small_strain;
        if let Some(g) = ss.gamma_min {
            positive(format!("{at}.small_strain.gamma_min"), g)?;
        }
        if !(ss.gamma_max.is_finite() && ss.gamma_max > ss.gamma_min.unwrap_or(s.gamma_min)) {
            return Err(refuse(
                format!("{at}.small_strain.gamma_max"),
                "a strain above small_strain.gamma_min (default shear.gamma_min)",
                ss.gamma_max,
            ));
        }
        if ss.steps < 3 {
            return Err(refuse(
                format!("{at}.small_strain.steps"),
                "at least 3 steps",
                ss.steps,
            ));
        }
        let f = &self.figures;
        let fk = format!("{at}.figures");
        if let Some(x) = &f.fig1 {
            density(format!("{fk}.fig1.density"), x.density)?;
            positive(format!("{fk}.fig1.kappa"), x.kappa)?;
            positive(format!("{fk}.fig1.gamma"), x.gamma)?;
            length(format!("{fk}.fig1.length"), x.length)?;
            if !s
                .save_states
                .iter()
                .any(|g| (g - x.gamma).abs() <= 1e-12 * x.gamma)
            {
                return Err(refuse(
                    format!("{fk}.fig1.gamma"),
                    &format!("one of {sh}.save_states {:?}", s.save_states),
                    x.gamma,
                ));
            }
        }
        if let Some(x) = &f.fig2 {
            density(format!("{fk}.fig2.density"), x.density)?;
            positives(format!("{fk}.fig2.kappas"), &x.kappas)?;
            length(format!("{fk}.fig2.length"), x.length)?;
        }
        if let Some(x) = &f.fig3 {
            density(format!("{fk}.fig3.density"), x.density)?;
            positives(format!("{fk}.fig3.kappas"), &x.kappas)?;
            length(format!("{fk}.fig3.length"), x.length)?;
            densities(format!("{fk}.fig3.g0_densities"), &x.g0_densities)?;
            positives(format!("{fk}.fig3.g0_kappas"), &x.g0_kappas)?;
            positive(format!("{fk}.fig3.buckling_kappa"), x.buckling_kappa)?;
            densities(
                format!("{fk}.fig3.buckling_densities"),
                &x.buckling_densities,
            )?;
            length(format!("{fk}.fig3.buckling_length"), x.buckling_length)?;
        }
        if let Some(x) = &f.fig4 {
            density(format!("{fk}.fig4.density"), x.density)?;
            positives(format!("{fk}.fig4.kappas"), &x.kappas)?;
            length(format!("{fk}.fig4.length"), x.length)?;
        }
        if let Some(x) = &f.fig5 {
            density(format!("{fk}.fig5.density"), x.density)?;
            positives(format!("{fk}.fig5.kappas"), &x.kappas)?;
            length(format!("{fk}.fig5.length"), x.length)?;
            positive(format!("{fk}.fig5.inset_kappa"), x.inset_kappa)?;
            densities(format!("{fk}.fig5.inset_densities"), &x.inset_densities)?;
            length(format!("{fk}.fig5.inset_length"), x.inset_length)?;
        }
        if let Some(x) = &f.fig6 {
            density(format!("{fk}.fig6.density"), x.density)?;
            positives(format!("{fk}.fig6.kappas"), &x.kappas)?;
            methods(&format!("{fk}.fig6"), &x.solvers, x.work_limit, &x.costs)?;
            length(format!("{fk}.fig6.length"), x.length)?;
            length(format!("{fk}.fig6.width"), x.width)?;
        }
        if let Some(x) = &f.fig7 {
            densities(format!("{fk}.fig7.densities"), &x.densities)?;
            positives(format!("{fk}.fig7.kappas"), &x.kappas)?;
            length(format!("{fk}.fig7.length"), x.length)?;
        }
        if let Some(x) = &f.fig8 {
            density(format!("{fk}.fig8.density"), x.density)?;
            positives(format!("{fk}.fig8.kappas"), &x.kappas)?;
            methods(&format!("{fk}.fig8"), &x.solvers, x.work_limit, &x.costs)?;
            length(format!("{fk}.fig8.length"), x.length)?;
            positive(format!("{fk}.fig8.newton_kappa"), x.newton_kappa)?;
            densities(format!("{fk}.fig8.newton_densities"), &x.newton_densities)?;
        }
        if let Some(v) = &self.verify {
            let vk = format!("{at}.verify");
            density(format!("{vk}.mirror_density"), v.mirror_density)?;
            positives(format!("{vk}.mirror_kappas"), &v.mirror_kappas)?;
            length(format!("{vk}.mirror_length"), v.mirror_length)?;
            if has_repeats(&v.spread_seeds) {
                return Err(refuse(
                    format!("{vk}.spread_seeds"),
                    "distinct seeds (a repeated seed is the same network counted twice)",
                    &v.spread_seeds,
                ));
            }
            if !v.spread_seeds.is_empty() && v.spread_seeds.len() < 3 {
                return Err(refuse(
                    format!("{vk}.spread_seeds"),
                    "at least 3 seeds (a spread from fewer means little), or none",
                    &v.spread_seeds,
                ));
            }
        }
        Ok(())
    }
}
