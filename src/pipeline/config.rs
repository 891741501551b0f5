//! `pipeline.toml`: profiles (network size, strain schedule, seeds) and the sections of their
//! scenes (each parsed by its own type, `crate::scene`). Deserialized strictly, then
//! validated by [`Profile::validate`] before any computation starts.

use crate::minimize::Solver;
use crate::scene::check::{has_repeats, positive, refuse, Refusal};
use crate::scene::claims::{Claims, VerifySection};
use crate::scene::{self, Context, Scene};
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
    /// The runs of the densest networks beyond linear response on fewer seeds, where they
    /// cost most.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dense: Option<DenseSection>,
    #[serde(default = "one")]
    pub midpoints: u32,
    /// Merge tolerance (absolute); default 5e-5 L.
    #[serde(default)]
    pub merge_tolerance: Option<f64>,
    pub shear: ShearSection,
    /// The figures, by name: each section is parsed by its scene (`crate::scene::REGISTRY`).
    pub figures: BTreeMap<String, toml::Value>,
    /// What `mikado verify` needs beyond the figures' data (the +/- gamma runs).
    #[serde(default)]
    pub verify: Option<VerifySection>,
}

fn one() -> u32 {
    1
}

/// Points beyond linear response (every window but the small-strain one) at `from_density`
/// (L/l_c) and above use only the first `seeds` seeds of the profile.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DenseSection {
    pub from_density: f64,
    pub seeds: usize,
}

impl Profile {
    /// The seeds of a point beyond linear response (`beyond`) or of a small-strain one.
    pub fn seeds_for(&self, density: f64, beyond: bool) -> &[u64] {
        match &self.dense {
            Some(d) if beyond && density >= d.from_density => &self.seeds[..d.seeds],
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

impl ShearSection {
    /// The parameters of a run on the whole grid at `kappa`.
    pub fn params(&self, kappa: f64, negative: bool) -> crate::shear::ShearParams {
        crate::shear::ShearParams {
            kappa,
            mu: self.mu,
            gamma_min: self.gamma_min,
            gamma_max: self.gamma_max,
            steps: self.steps,
            solver: self.solver,
            ftol: self.ftol,
            negative,
            max_halvings: self.max_halvings,
            step_time_limit: 0.0,
            max_iter: self.max_iter,
            predictor: self.predictor,
            window: None,
        }
    }
}

/// A `pipeline.toml` that cannot be used: names the file, the key and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    // The OS error is part of the message, not a chained source: printed once.
    #[error(
        "{path}: {err} (the pipeline declaration: run where pipeline.toml is, or give --config)"
    )]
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

    /// Parse and validate every profile; `path` names the file in errors. A profile with
    /// `extends = "P"` is profile P with its own keys over P's (tables merged key by key,
    /// anything else replaced): e.g. a cluster profile that is the paper's with more seeds.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let parse_err = |message: String| ConfigError::Parse {
            path: path.to_path_buf(),
            message,
        };
        // toml's message names the line, the column and the key.
        let mut raw: toml::Table =
            toml::from_str(text).map_err(|e| parse_err(e.to_string().trim_end().to_string()))?;
        let file: PipelineFile =
            if resolve_extends(&mut raw).map_err(|e| parse_err(e.to_string()))? {
                toml::Value::Table(raw)
                    .try_into()
                    .map_err(|e: toml::de::Error| parse_err(e.to_string().trim_end().to_string()))?
            } else {
                toml::from_str(text).map_err(|e| parse_err(e.to_string().trim_end().to_string()))?
            };
        for (name, p) in &file.profiles {
            p.validate(&format!("profiles.{name}"))
                .map_err(|(key, expected, got)| {
                    // A figure's section is checked by its scene: say where it begins.
                    let at = format!("profiles.{name}.figures.");
                    let line = key
                        .strip_prefix(&at)
                        .and_then(|rest| section_line(text, &file, name, rest.split('.').next()?));
                    let key = match line {
                        Some(l) => format!("line {l}: {key}"),
                        None => key,
                    };
                    ConfigError::Invalid {
                        path: path.to_path_buf(),
                        key,
                        expected,
                        got,
                    }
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

/// A profile's `extends` that cannot be resolved.
#[derive(Debug, thiserror::Error)]
enum ExtendsError {
    #[error("profiles.{0}: expected a profile (a table)")]
    NotATable(String),
    #[error("profiles.{0}.extends: expected the name of a profile")]
    NotAName(String),
    #[error(
        "profiles.{name}.extends: expected a declared profile, not part of a cycle, got {parent:?}"
    )]
    Unknown { name: String, parent: String },
}

/// Resolve every `extends` of `raw`'s profiles in place; whether there was any.
fn resolve_extends(raw: &mut toml::Table) -> Result<bool, ExtendsError> {
    let Some(toml::Value::Table(profiles)) = raw.get("profiles").cloned() else {
        return Ok(false);
    };
    fn resolved(
        profiles: &toml::Table,
        name: &str,
        depth: usize,
    ) -> Result<toml::Table, ExtendsError> {
        let Some(toml::Value::Table(own)) = profiles.get(name) else {
            return Err(ExtendsError::NotATable(name.to_string()));
        };
        let mut own = own.clone();
        let Some(parent) = own.remove("extends") else {
            return Ok(own);
        };
        let toml::Value::String(parent) = parent else {
            return Err(ExtendsError::NotAName(name.to_string()));
        };
        if depth > profiles.len() || !profiles.contains_key(&parent) {
            return Err(ExtendsError::Unknown {
                name: name.to_string(),
                parent,
            });
        }
        let mut base = resolved(profiles, &parent, depth + 1)?;
        merge(&mut base, own);
        Ok(base)
    }
    fn merge(base: &mut toml::Table, over: toml::Table) {
        for (k, v) in over {
            match (base.get_mut(&k), v) {
                (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
                (_, v) => {
                    base.insert(k, v);
                }
            }
        }
    }
    let mut any = false;
    let mut out = toml::Table::new();
    for name in profiles.keys() {
        if let Some(toml::Value::Table(t)) = profiles.get(name) {
            any |= t.contains_key("extends");
        }
        out.insert(
            name.clone(),
            toml::Value::Table(resolved(&profiles, name, 0)?),
        );
    }
    raw.insert("profiles".into(), toml::Value::Table(out));
    Ok(any)
}

/// The line where the section of figure `fig` of profile `name` begins (in the profile it
/// extends, if it inherits the section).
fn section_line(text: &str, file: &PipelineFile, name: &str, fig: &str) -> Option<usize> {
    let header = |p: &str| format!("[profiles.{p}.figures.{fig}]");
    let find = |p: &str| {
        text.lines()
            .position(|l| l.trim() == header(p))
            .map(|i| i + 1)
    };
    find(name).or_else(|| {
        // An inherited section: the first other profile that declares it with these values.
        let mine = file.profiles.get(name)?.figures.get(fig)?;
        file.profiles
            .iter()
            .filter(|(n, p)| n.as_str() != name && p.figures.get(fig) == Some(mine))
            .find_map(|(n, _)| find(n))
    })
}

impl Profile {
    /// What every scene of the profile is given.
    pub fn context(&self) -> Context {
        Context {
            width: self.width,
            length: self.length,
            seeds: self.seeds.clone(),
            save_states: self.shear.save_states.clone(),
            grid: (self.shear.gamma_min, self.shear.gamma_max),
            mu: self.shear.mu,
            correction: self.verify.as_ref().and_then(|v| v.two_level()).cloned(),
        }
    }

    /// The declared figures, parsed by their scenes, in drawing order; `at` is the profile's
    /// key, for errors.
    pub fn scenes(&self, at: &str) -> Result<Vec<std::sync::Arc<dyn Scene>>, Refusal> {
        for name in self.figures.keys() {
            if !scene::names().contains(&name.as_str()) {
                return Err(refuse(
                    format!("{at}.figures.{name}"),
                    &format!("one of the figures {}", scene::names().join(", ")),
                    name,
                ));
            }
        }
        let ctx = self.context();
        let mut out = Vec::new();
        for kind in scene::REGISTRY {
            if let Some(v) = self.figures.get(kind.name) {
                let key = format!("{at}.figures.{}", kind.name);
                let (v, m) = if kind.resolved {
                    scene::resolution::split(v, &key)?
                } else {
                    (v.clone(), None)
                };
                let parsed = (kind.parse)(&v, &ctx, &key)?;
                let resolved: std::sync::Arc<dyn Scene> = match m {
                    Some(midpoints) if midpoints != self.midpoints => {
                        std::sync::Arc::new(scene::resolution::AtMidpoints {
                            inner: parsed,
                            midpoints,
                        })
                    }
                    _ => parsed.into(),
                };
                out.push(resolved);
            }
        }
        Ok(out)
    }

    /// The claims table of the profile.
    pub fn claims(&self) -> Claims {
        Claims(self.verify.clone(), self.midpoints)
    }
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
            return Err(refuse(
                format!("{at}.midpoints"),
                "at least 1 (without a midpoint a segment between two crosslinks cannot buckle)",
                0,
            ));
        }
        if self.midpoints > crate::scene::fig9::MAX_MIDPOINTS {
            return Err(refuse(
                format!("{at}.midpoints"),
                &format!(
                    "at most {} midpoints per segment, as for any figure's (the observables converge by m = 4, Fig. 9)",
                    crate::scene::fig9::MAX_MIDPOINTS
                ),
                self.midpoints,
            ));
        }
        if let Some(t) = self.merge_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(refuse(format!("{at}.merge_tolerance"), "a length >= 0", t));
            }
        }
        let s = &self.shear;
        let sh = format!("{at}.shear");
        // The profile's own, stricter checks of the grid, then those of a shear run (as
        // `mikado shear` makes them).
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
        // (kappa = mu, the middle of the range: the figures' kappas are checked by them.)
        s.params(s.mu, false)
            .validate()
            .map_err(|e| (format!("{sh}.{}", e.key), e.expected.to_string(), e.got))?;
        for (i, &g) in s.save_states.iter().enumerate() {
            positive(format!("{sh}.save_states[{i}]"), g)?;
            // As `shear --save-states`: a strain of the grid (a state is saved at the step
            // nearest each).
            if !(g >= s.gamma_min && g <= s.gamma_max) {
                return Err(refuse(
                    format!("{sh}.save_states[{i}]"),
                    &format!(
                        "a strain of the grid, from gamma_min = {:e} to gamma_max = {:e}",
                        s.gamma_min, s.gamma_max
                    ),
                    g,
                ));
            }
        }
        // The out-of-sample sets and the finite-size scale's seeds: each networks that no
        // other set judges.
        let mut sets: Vec<(String, Vec<u64>)> = self
            .scenes(at)?
            .iter()
            .filter(|s| !s.own_seeds().is_empty())
            .map(|s| {
                (
                    format!("{at}.figures.{}.seeds", s.name()),
                    s.own_seeds().to_vec(),
                )
            })
            .collect();
        if let Some(v) = self.verify.as_ref().filter(|v| !v.scale_seeds.is_empty()) {
            sets.push((format!("{at}.verify.scale_seeds"), v.scale_seeds.clone()));
        }
        for (i, (key, seeds)) in sets.iter().enumerate() {
            for (other, theirs) in &sets[..i] {
                let shared: Vec<u64> = seeds
                    .iter()
                    .copied()
                    .filter(|s| theirs.contains(s))
                    .collect();
                if !shared.is_empty() {
                    return Err(refuse(
                        key.clone(),
                        &format!("seeds disjoint from {other} (each set's networks are judged by it alone)"),
                        format!("{shared:?} in both"),
                    ));
                }
            }
        }
        if let Some(v) = &self.verify {
            v.validate(&format!("{at}.verify"), &self.context())?;
            if let Some(c) = v
                .correction
                .as_ref()
                .filter(|c| c.midpoints <= self.midpoints)
            {
                return Err(refuse(
                    format!("{at}.verify.correction.midpoints"),
                    &format!(
                        "a resolution finer than the profile's midpoints = {} (the claims are judged there already)",
                        self.midpoints
                    ),
                    c.midpoints,
                ));
            }
            if v.converged_midpoints == Some(self.midpoints) {
                return Err(refuse(
                    format!("{at}.verify.converged_midpoints"),
                    &format!(
                        "a resolution other than the profile's midpoints = {} (the claims are judged there already)",
                        self.midpoints
                    ),
                    self.midpoints,
                ));
            }
        }
        Ok(())
    }
}
