//! From a profile and the selected figures to the list of artifacts to build, in stage order
//! (generate, shear, observe, collapse, bench, plot, verify), each with its content key. An
//! artifact two figures need appears once.

use super::config::Profile;
use super::cost::{self, CostModel};
use super::store::artifact_key;
use crate::bench::stability::StabilitySpec;
use crate::bench::BenchSpec;
use crate::network::generate::GenerateParams;
use crate::scene::{
    self, Direction, Need, Point, Scene, Seeds, What, Window, CLAIMS, SMALL_POINTS,
};
use crate::shear::ShearParams;
use crate::stage::Stage;
use crate::{
    bench::BenchStage,
    collapse::build::{CollapseStage, ObserveStage},
    network::io::GenerateStage,
    scene::render::{PlotStage, VerifyStage},
    shear::run_files::ShearStage,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

mod costs;
mod runs;

use runs::{corrections, judged_at, RunId};

/// Estimated core-hours of shear runs (`Plan::estimated_seconds`, the cost model) above
/// which `mikado run`, `verify` and `shear` ask for `--yes`: about half a day of wall time
/// on a 2-core machine (the paper profile is 9.7 by the calibration of 2026-12-24).
pub const WORK_BOUND_CORE_HOURS: f64 = 24.0;

/// The pipeline's stages, in the order they run (each one's code: `crate::stage::Stage`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StageId {
    Generate,
    Shear,
    Observe,
    Collapse,
    Bench,
    Plot,
    Verify,
}

impl StageId {
    pub const ALL: [StageId; 7] = [
        StageId::Generate,
        StageId::Shear,
        StageId::Observe,
        StageId::Collapse,
        StageId::Bench,
        StageId::Plot,
        StageId::Verify,
    ];
    /// The stages in waves: a wave's artifacts read only those of earlier waves, so its
    /// stages share one work queue (the benchmarks and stability maps of Figs. 6 and 8 read
    /// only networks, and run beside the shear runs, longest first).
    pub const WAVES: [&'static [StageId]; 6] = [
        &[StageId::Generate],
        &[StageId::Shear, StageId::Bench],
        &[StageId::Observe],
        &[StageId::Collapse],
        &[StageId::Plot],
        &[StageId::Verify],
    ];
    /// Its name and version, as its own code declares them (`crate::stage::Stage`).
    pub fn name(self) -> &'static str {
        match self {
            StageId::Generate => GenerateStage::NAME,
            StageId::Shear => ShearStage::NAME,
            StageId::Observe => ObserveStage::NAME,
            StageId::Collapse => CollapseStage::NAME,
            StageId::Bench => BenchStage::NAME,
            StageId::Plot => PlotStage::NAME,
            StageId::Verify => VerifyStage::NAME,
        }
    }
    pub fn version(self) -> u32 {
        match self {
            StageId::Generate => GenerateStage::VERSION,
            StageId::Shear => ShearStage::VERSION,
            StageId::Observe => ObserveStage::VERSION,
            StageId::Collapse => CollapseStage::VERSION,
            StageId::Bench => BenchStage::VERSION,
            StageId::Plot => PlotStage::VERSION,
            StageId::Verify => VerifyStage::VERSION,
        }
    }
}

pub use crate::shear::run_files::ShearSpec;

pub use crate::collapse::build::ObserveSpec;
pub use crate::collapse::PointSpec;

pub use crate::scene::render::{SceneInput, SceneSpec};

#[derive(Clone, Debug, PartialEq)]
pub enum Work {
    Generate(GenerateParams),
    Shear(ShearSpec),
    Observe(ObserveSpec),
    Collapse(PointSpec),
    Bench(BenchSpec),
    Stability(StabilitySpec),
    /// A figure (plot stage) or the claims (verify stage).
    Scene(SceneSpec),
}

/// One artifact of the plan.
#[derive(Clone, Debug)]
pub struct Task {
    pub stage: StageId,
    pub label: String,
    /// Canonical parameters (TOML, field order of the typed struct).
    pub params: String,
    pub inputs: Vec<usize>,
    pub key: String,
    pub work: Work,
    /// Figures that need this artifact.
    pub figures: Vec<String>,
    /// Relative cost, for the order of the work and the progress lines' ETA only: a shear
    /// run's estimated core-seconds (the cost model), inherited by the artifacts built from
    /// it; a benchmark's or stability map's by its work budgets (`Plan::budget_seconds`);
    /// a network's (W/L)^2 (L/l_c)^2.
    pub cost: f64,
}

/// The artifacts of a profile's selected figures, inputs before the tasks that use them.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// The figures planned, in drawing order as given (every declared one when none was).
    pub figures: Vec<String>,
    pub tasks: Vec<Task>,
    by_key: BTreeMap<String, usize>,
    /// The strains each run goes to: the longest window any selected scene asks of it.
    windows: BTreeMap<RunId, usize>,
    /// The shear task of each run.
    runs: BTreeMap<RunId, usize>,
}

/// What one scene costs alone: its runs (the plan's shear task and the strains the scene
/// needs of it), which the cost model prices (`Plan::run_seconds`).
#[derive(Clone, Debug)]
pub struct SceneCost {
    pub scene: String,
    pub runs: Vec<(usize, usize)>,
}

#[derive(Debug, thiserror::Error)]
#[error("{key}: expected {expected}")]
pub struct PlanError {
    pub key: String,
    pub expected: String,
}

use scene::canonical;

impl Plan {
    fn add(
        &mut self,
        stage: StageId,
        label: String,
        params: String,
        inputs: Vec<usize>,
        work: Work,
        figure: &str,
    ) -> usize {
        let inherited = inputs
            .iter()
            .map(|&i| self.tasks[i].cost)
            .fold(0.0, f64::max);
        let cost = match &work {
            Work::Generate(g) => (g.width / g.length * g.density).powi(2),
            Work::Shear(spec) => inherited * spec.params.schedule().len() as f64,
            _ => inherited,
        };
        let input_keys: Vec<String> = inputs.iter().map(|&i| self.tasks[i].key.clone()).collect();
        let key = artifact_key(stage.name(), stage.version(), &params, &input_keys);
        if let Some(&i) = self.by_key.get(&key) {
            if !self.tasks[i].figures.iter().any(|f| f == figure) {
                self.tasks[i].figures.push(figure.to_string());
            }
            return i;
        }
        // Inputs are always added first: the tasks stay in a valid order within a stage,
        // and `ordered` sorts by stage.
        self.tasks.push(Task {
            stage,
            label,
            params,
            inputs,
            key: key.clone(),
            work,
            figures: vec![figure.to_string()],
            cost,
        });
        self.by_key.insert(key, self.tasks.len() - 1);
        self.tasks.len() - 1
    }

    /// The plan cut down to the tasks `keep` and everything they need (their inputs,
    /// transitively), in the original order with the inputs renumbered.
    pub fn restricted(&self, keep: &[usize]) -> Plan {
        let mut needed = vec![false; self.tasks.len()];
        let mut stack: Vec<usize> = keep.to_vec();
        while let Some(i) = stack.pop() {
            if !needed[i] {
                needed[i] = true;
                stack.extend(&self.tasks[i].inputs);
            }
        }
        let mut index = vec![usize::MAX; self.tasks.len()];
        let mut out = Plan {
            figures: self.figures.clone(),
            ..Plan::default()
        };
        for (i, t) in self.tasks.iter().enumerate().filter(|(i, _)| needed[*i]) {
            index[i] = out.tasks.len();
            let mut t = t.clone();
            t.inputs = t.inputs.iter().map(|&j| index[j]).collect();
            out.by_key.insert(t.key.clone(), out.tasks.len());
            out.tasks.push(t);
        }
        // The runs kept, renumbered; their windows are the whole plan's.
        out.windows = self.windows.clone();
        out.runs = self
            .runs
            .iter()
            .filter(|(_, &i)| needed[i])
            .map(|(id, &i)| (*id, index[i]))
            .collect();
        out
    }

    /// Indices of the tasks of one stage, in plan order.
    pub fn stage_tasks(&self, stage: StageId) -> Vec<usize> {
        (0..self.tasks.len())
            .filter(|&i| self.tasks[i].stage == stage)
            .collect()
    }

    /// The plan of `figures` (all the profile declares, and the claims, when empty) of
    /// profile `name`. Selecting `claims` brings in every declared figure whose series the
    /// claims judge.
    pub fn new(name: &str, p: &Profile, figures: &[String]) -> Result<Plan, PlanError> {
        let at = format!("profiles.{name}");
        let declared = p.scenes(&at).map_err(|(key, expected, got)| PlanError {
            key,
            expected: format!("{expected}, got {got}"),
        })?;
        let names: Vec<&str> = declared.iter().map(|s| s.name()).collect();
        let claims = figures.is_empty() || figures.iter().any(|f| f == CLAIMS);
        let mut selected: Vec<Arc<dyn Scene>> = Vec::new();
        for fig in figures.iter().filter(|f| *f != CLAIMS) {
            if !scene::names().contains(&fig.as_str()) {
                return Err(PlanError {
                    key: format!("--figure {fig}"),
                    expected: format!("one of {}, {CLAIMS}", scene::names().join(", ")),
                });
            }
            let Some(s) = declared.iter().find(|s| s.name() == fig) else {
                return Err(PlanError {
                    key: format!("{at}.figures.{fig}"),
                    expected: format!(
                        "a declared figure (this profile declares {})",
                        names.join(", ")
                    ),
                });
            };
            if !selected.iter().any(|x| x.name() == s.name()) {
                selected.push(s.clone());
            }
        }
        if figures.is_empty() {
            selected = declared.clone();
        }
        if claims {
            let ctx = p.context();
            for s in &declared {
                let judged = s.needs(&ctx).iter().any(|n| n.source.is_some());
                if judged && !selected.iter().any(|x| x.name() == s.name()) {
                    selected.push(s.clone());
                }
            }
        }
        // Some figures: their part of the whole profile's plan, so that each artifact is the
        // one `make figures` computes (a run as far as the longest window any declared scene
        // asks of it), whichever figures a run selects; manifests of partial runs then merge.
        let whole = Plan::of_scenes(p, &declared, true);
        // Every network it plans must be one `generate` can make (L below W, a merge
        // tolerance below L, a size that fits in memory): refused now, not in its stage.
        for t in &whole.tasks {
            if let Work::Generate(g) = &t.work {
                use crate::network::generate::{check_params, GenerateError};
                check_params(g).map_err(|e| match e {
                    GenerateError::Invalid { key, expected, got } => PlanError {
                        key: format!("{at}.{key} (network {})", t.label),
                        expected: format!("{expected}, got {got}"),
                    },
                    other => PlanError {
                        key: format!("{at} (network {})", t.label),
                        expected: format!("a network generate can build: {other}"),
                    },
                })?;
            }
        }
        if selected.len() == declared.len() && claims {
            return Ok(whole);
        }
        let names: Vec<String> = selected.iter().map(|s| s.name().to_string()).collect();
        let mut wanted = names.clone();
        if claims {
            wanted.push(CLAIMS.to_string());
        }
        let keep: Vec<usize> = (0..whole.tasks.len())
            .filter(|&i| {
                let t = &whole.tasks[i];
                // The figures' own artifacts and the claims' (its `verify` artifact and its
                // own +/- gamma runs), not the other figures that share their runs.
                match &t.work {
                    Work::Scene(spec) => wanted.iter().any(|w| w == spec.scene.name()),
                    _ => t.figures.iter().any(|f| wanted.contains(f)),
                }
            })
            .collect();
        let mut part = whole.restricted(&keep);
        part.figures = wanted;
        Ok(part)
    }

    /// The plan of the given scenes of profile `p` (registered or not), and of the claims
    /// table over them when `claims`.
    pub fn of_scenes(p: &Profile, selected: &[Arc<dyn Scene>], claims: bool) -> Plan {
        let ctx = p.context();
        let mut all: Vec<Need> = selected.iter().flat_map(|s| s.needs(&ctx)).collect();
        // The claims at a converged resolution judge the same series on finer networks.
        let finer = claims
            .then(|| p.verify.as_ref().and_then(|v| v.converged_midpoints))
            .flatten();
        if claims {
            // The claims judge the paper's model at the profile's resolution, whatever
            // resolution a figure draws its own series at, and the finer copies beside.
            let mut judged = judged_at(&all, p.midpoints);
            if let Some(m) = finer {
                judged.extend(judged_at(&all, m));
            }
            judged.extend(corrections(p, &all));
            all.extend(judged);
            all.extend(p.claims().needs(&ctx));
        }
        let mut plan = Plan {
            windows: Self::union(p, &all),
            ..Plan::default()
        };
        for s in selected {
            plan.add_scene(p, s.clone(), &[]);
        }
        plan.figures = selected.iter().map(|s| s.name().to_string()).collect();
        if claims {
            let judged: Vec<SceneInput> = plan
                .tasks
                .iter()
                .filter_map(|t| match &t.work {
                    Work::Scene(spec) => Some(spec.inputs.iter()),
                    _ => None,
                })
                .flatten()
                .filter(|i| i.need.source.is_some())
                .cloned()
                .collect();
            // At the profile's resolution: the figure's own series where it draws them there
            // (the same artifacts), else planned for the claims.
            let mut judged_both: Vec<SceneInput> = judged
                .iter()
                .map(|i| match &i.need.what {
                    What::Series(pt) if pt.midpoints.is_some_and(|m| m != p.midpoints) => {
                        let need = i.need.clone().at_midpoints(p.midpoints);
                        let task = plan.need(p, &need, CLAIMS);
                        SceneInput {
                            scene: i.scene,
                            need,
                            task,
                        }
                    }
                    _ => i.clone(),
                })
                .collect();
            if let Some(m) = finer {
                for i in &judged {
                    let need = i.need.clone().at_midpoints(m);
                    let task = plan.need(p, &need, CLAIMS);
                    judged_both.push(SceneInput {
                        scene: i.scene,
                        need,
                        task,
                    });
                }
            }
            for i in &judged {
                for need in corrections(p, std::slice::from_ref(&i.need)) {
                    let task = plan.need(p, &need, CLAIMS);
                    judged_both.push(SceneInput {
                        scene: i.scene,
                        need,
                        task,
                    });
                }
            }
            let judged = judged_both;
            plan.add_scene(p, Arc::new(p.claims()), &judged);
            plan.figures.push(CLAIMS.to_string());
        }
        plan.price(&CostModel::builtin());
        plan
    }

    /// A scene's artifact and everything beneath it; `judged` (the claims' only) are inputs
    /// already planned, before its own.
    fn add_scene(&mut self, p: &Profile, s: Arc<dyn Scene>, judged: &[SceneInput]) {
        let fig = s.name();
        let mut inputs = judged.to_vec();
        for need in s.needs(&p.context()) {
            let task = self.need(p, &need, fig);
            inputs.push(SceneInput {
                scene: fig,
                need,
                task,
            });
        }
        let deps: Vec<usize> = inputs.iter().map(|i| i.task).collect();
        let (stage, params) = if s.judges() {
            // The verify artifact's parameters name its inputs by scene, role and point
            // (their keys enter the artifact key as inputs) and its section: the same
            // series judged another way (every network at a finer resolution, or the
            // two-level correction on all of them) is another artifact.
            #[derive(Serialize)]
            struct Canon<'a> {
                section: &'a str,
                inputs: Vec<(&'a str, &'a str, f64, f64)>,
            }
            let section = s.section();
            let params = canonical(&Canon {
                section: &section,
                inputs: inputs
                    .iter()
                    .map(|i| (i.scene, i.need.role, i.need.density, i.need.kappa))
                    .collect(),
            });
            (StageId::Verify, params)
        } else {
            #[derive(Serialize)]
            struct Canon<'a> {
                figure: &'a str,
                section: &'a str,
                inputs: Vec<(&'a str, f64, f64)>,
            }
            let section = s.section();
            let params = canonical(&Canon {
                figure: fig,
                section: &section,
                inputs: inputs
                    .iter()
                    .map(|i| (i.need.role, i.need.density, i.need.kappa))
                    .collect(),
            });
            (StageId::Plot, params)
        };
        let spec = SceneSpec {
            scene: s.clone(),
            inputs,
        };
        self.add(stage, fig.to_string(), params, deps, Work::Scene(spec), fig);
    }
}
