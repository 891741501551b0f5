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
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Estimated core-hours of shear runs (`Plan::estimated_seconds`, the cost model) above
/// which `mikado run`, `verify` and `shear` ask for `--yes`: about 2 times the paper
/// profile, so most of a day on a 2-core machine; the cluster profiles need `--yes`.
pub const WORK_BOUND_CORE_HOURS: f64 = 24.0;

/// Algorithm versions: bump by hand when the meaning of a stage's output changes.
pub const GENERATE_VERSION: u32 = 2;
pub const SHEAR_VERSION: u32 = 5;
pub const OBSERVE_VERSION: u32 = 6;
pub const COLLAPSE_VERSION: u32 = 9;
pub const BENCH_VERSION: u32 = 3;
pub const PLOT_VERSION: u32 = 33;
pub const VERIFY_VERSION: u32 = 15;

/// The pipeline's stages, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Generate,
    Shear,
    Observe,
    Collapse,
    Bench,
    Plot,
    Verify,
}

impl Stage {
    pub const ALL: [Stage; 7] = [
        Stage::Generate,
        Stage::Shear,
        Stage::Observe,
        Stage::Collapse,
        Stage::Bench,
        Stage::Plot,
        Stage::Verify,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Stage::Generate => "generate",
            Stage::Shear => "shear",
            Stage::Observe => "observe",
            Stage::Collapse => "collapse",
            Stage::Bench => "bench",
            Stage::Plot => "plot",
            Stage::Verify => "verify",
        }
    }
    pub fn version(self) -> u32 {
        match self {
            Stage::Generate => GENERATE_VERSION,
            Stage::Shear => SHEAR_VERSION,
            Stage::Observe => OBSERVE_VERSION,
            Stage::Collapse => COLLAPSE_VERSION,
            Stage::Bench => BENCH_VERSION,
            Stage::Plot => PLOT_VERSION,
            Stage::Verify => VERIFY_VERSION,
        }
    }
}

/// Parameters of a shear artifact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShearSpec {
    pub params: ShearParams,
    pub save_states: Vec<f64>,
    /// The key of the run without its window: runs of one lineage differ only in how far
    /// along the grid they go, and a longer one continues a shorter one (not in the key).
    #[serde(skip)]
    pub lineage: String,
}

pub use crate::collapse::PointSpec;

/// One input of a scene: what it needs, and the artifact that holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInput {
    /// The scene that declared the need.
    pub scene: &'static str,
    pub need: Need,
    pub task: usize,
}

/// Parameters of a plot or verify artifact: the scene and its inputs in the order of its
/// needs (for the claims: the judged needs of the other scenes first).
#[derive(Clone, Debug)]
pub struct SceneSpec {
    pub scene: Arc<dyn Scene>,
    pub inputs: Vec<SceneInput>,
}

impl PartialEq for SceneSpec {
    fn eq(&self, o: &Self) -> bool {
        self.scene.name() == o.scene.name()
            && self.scene.section() == o.scene.section()
            && self.inputs == o.inputs
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Work {
    Generate(GenerateParams),
    Shear(ShearSpec),
    /// The observables of a run's first strains (`pair`: of a +gamma and a -gamma run of one
    /// network, symmetrized).
    Observe {
        points: usize,
        pair: bool,
        seed: u64,
    },
    Collapse(PointSpec),
    Bench(BenchSpec),
    Stability(StabilitySpec),
    /// A figure (plot stage) or the claims (verify stage).
    Scene(SceneSpec),
}

/// One artifact of the plan.
#[derive(Clone, Debug)]
pub struct Task {
    pub stage: Stage,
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
    /// it (a benchmark keeps its network's); a network's (W/L)^2 (L/l_c)^2.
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

/// A shear run of one network at one kappa and direction: (length, density, kappa) as
/// bits, the midpoints, the seed, -gamma.
type RunId = (u64, u64, u64, u32, u64, bool);

/// Where a run or point is: filament length, target L/l_c, kappa and the midpoints per
/// inter-crosslink segment of its networks.
#[derive(Clone, Copy, Debug)]
struct At {
    length: f64,
    density: f64,
    kappa: f64,
    midpoints: u32,
}

impl At {
    /// At the profile's resolution.
    fn profile(p: &Profile, length: f64, density: f64, kappa: f64) -> At {
        At {
            length,
            density,
            kappa,
            midpoints: p.midpoints,
        }
    }

    fn of(p: &Profile, pt: &Point) -> At {
        At {
            length: pt.length,
            density: pt.density,
            kappa: pt.kappa,
            midpoints: pt.midpoints.unwrap_or(p.midpoints),
        }
    }
}

fn run_id(at: At, seed: u64, negative: bool) -> RunId {
    (
        at.length.to_bits(),
        at.density.to_bits(),
        at.kappa.to_bits(),
        at.midpoints,
        seed,
        negative,
    )
}

/// The needs of `needs` the claims judge, on networks of `m` midpoints per segment.
fn judged_at(needs: &[Need], m: u32) -> Vec<Need> {
    needs
        .iter()
        .filter(|n| n.source.is_some())
        .map(|n| n.clone().at_midpoints(m))
        .collect()
}

/// The two-level corrections of the judged needs among `needs` (the profile's `verify.correction`):
/// each corrected point at the finer resolution on the last of its seeds.
fn corrections(p: &Profile, needs: &[Need]) -> Vec<Need> {
    let Some(c) = p.verify.as_ref().and_then(|v| v.two_level()) else {
        return Vec::new();
    };
    needs
        .iter()
        .filter_map(|n| match &n.what {
            What::Series(pt) if n.source.is_some() => c.of(n, &Plan::seeds_of(p, pt)),
            _ => None,
        })
        .collect()
}

/// The labels' note of a resolution other than the profile's (the profile's keeps its
/// labels as they were before resolutions could differ).
fn midpoints_label(p: &Profile, at: At) -> String {
    if at.midpoints == p.midpoints {
        String::new()
    } else {
        format!(" m={}", at.midpoints)
    }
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
        stage: Stage,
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

    /// The estimated core-seconds of shear task `i` over its first `points` strains (the
    /// cost model); None for a task that is not a shear run.
    pub fn run_seconds(&self, model: &CostModel, i: usize, points: usize) -> Option<f64> {
        let t = &self.tasks[i];
        let Work::Shear(spec) = &t.work else {
            return None;
        };
        let net = t.inputs.iter().find_map(|&j| match &self.tasks[j].work {
            Work::Generate(g) => Some(g),
            _ => None,
        })?;
        let mut gammas = spec.params.schedule();
        gammas.truncate(points);
        let k = spec.params.kappa / spec.params.mu;
        Some(model.run_seconds(cost::dof(net), k, &gammas))
    }

    /// The estimated core-seconds of the plan's shear runs, each to its last strain (cached
    /// runs too: what a cold run costs).
    pub fn estimated_seconds(&self, model: &CostModel) -> f64 {
        (0..self.tasks.len())
            .filter_map(|i| self.run_seconds(model, i, usize::MAX))
            .fold(0.0, |a, b| a + b)
    }

    /// The tasks the cost model does not estimate: the benchmarks and the stability map
    /// (Figs. 6 and 8), whose minimizations run under a work budget, not to convergence.
    pub fn unestimated(&self) -> usize {
        self.tasks
            .iter()
            .filter(|t| matches!(t.work, Work::Bench(_) | Work::Stability(_)))
            .count()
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
    pub fn stage_tasks(&self, stage: Stage) -> Vec<usize> {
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

    /// Each shear run's `cost` in the cost model's core-seconds (the longest first, the
    /// progress lines' ETA), and the artifacts built from one inherit it; the tasks are in
    /// an order where inputs come first.
    fn price(&mut self, model: &CostModel) {
        for i in 0..self.tasks.len() {
            if let Some(s) = self.run_seconds(model, i, usize::MAX) {
                self.tasks[i].cost = s;
            } else if !matches!(self.tasks[i].work, Work::Generate(_)) {
                let t = &self.tasks[i];
                let inherited = t
                    .inputs
                    .iter()
                    .map(|&j| self.tasks[j].cost)
                    .fold(0.0, f64::max);
                self.tasks[i].cost = inherited;
            }
        }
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
            (Stage::Verify, params)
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
            (Stage::Plot, params)
        };
        let spec = SceneSpec {
            scene: s.clone(),
            inputs,
        };
        self.add(stage, fig.to_string(), params, deps, Work::Scene(spec), fig);
    }

    /// The artifact that satisfies one need (with what it needs beneath it).
    fn need(&mut self, p: &Profile, need: &Need, fig: &str) -> usize {
        match &need.what {
            What::Series(pt) => {
                let seeds = Self::seeds_of(p, pt);
                let points = Self::points(p, pt.window);
                self.point(p, At::of(p, pt), points, pt.direction, &seeds, fig)
            }
            What::Network {
                width,
                length,
                density,
            } => {
                let width = width.unwrap_or(p.width);
                let at = At::profile(p, *length, *density, 0.0);
                self.network(p, at, p.seeds[0], width, fig)
            }
            What::Run {
                length,
                density,
                kappa,
            } => {
                let at = At::profile(p, *length, *density, *kappa);
                self.run(p, at, p.seeds[0], false, fig).1
            }
            What::Bench {
                width,
                length,
                density,
                spec,
            } => {
                let at = At::profile(p, *length, *density, 0.0);
                let net = self.network(p, at, p.seeds[0], *width, fig);
                let names: Vec<&str> = spec.solvers.iter().map(|s| s.as_str()).collect();
                let label = format!("{} solvers={}", self.tasks[net].label, names.join(","));
                let work = Work::Bench(spec.clone());
                self.add(Stage::Bench, label, canonical(spec), vec![net], work, fig)
            }
            What::Stability {
                length,
                density,
                shear_kappa,
                kappas,
                solvers,
                work_limit,
                costs,
            } => {
                let at = At::profile(p, *length, *density, 0.0);
                let net = self.network(p, at, p.seeds[0], p.width, fig);
                let spec = StabilitySpec {
                    kappas: kappas.clone(),
                    solvers: solvers.clone(),
                    shear: p.shear.params(*shear_kappa, false),
                    work_limit: *work_limit,
                    costs: *costs,
                };
                let names: Vec<&str> = solvers.iter().map(|s| s.as_str()).collect();
                let label = format!(
                    "{} stability solvers={}",
                    self.tasks[net].label,
                    names.join(",")
                );
                let params = canonical(&spec);
                self.add(
                    Stage::Bench,
                    label,
                    params,
                    vec![net],
                    Work::Stability(spec),
                    fig,
                )
            }
        }
    }

    fn generate_params(p: &Profile, at: At, seed: u64, width: f64) -> GenerateParams {
        GenerateParams {
            width,
            length: at.length,
            density: at.density,
            seed,
            midpoints: at.midpoints,
            merge_tolerance: p
                .merge_tolerance
                .unwrap_or_else(|| GenerateParams::default_merge_tolerance(at.length)),
        }
    }

    /// The estimated cold cost of each selected scene planned alone, in the plan's order,
    /// each run as far as that scene needs it. The claims count their own +/- gamma runs
    /// only (the figures they judge are listed on their own).
    pub fn scene_costs(&self, p: &Profile) -> Vec<SceneCost> {
        let ctx = p.context();
        let mut scenes: Vec<Arc<dyn Scene>> = p.scenes("").unwrap_or_default();
        scenes.push(Arc::new(p.claims()));
        self.figures
            .iter()
            .filter_map(|name| scenes.iter().find(|s| s.name() == name))
            .map(|s| {
                let mut needs = s.needs(&ctx);
                // The claims at a converged resolution: the judged series of every declared
                // scene again on finer networks, theirs alone.
                let finer = p.verify.as_ref().and_then(|v| v.converged_midpoints);
                if let (true, Some(m)) = (s.judges(), finer) {
                    for other in scenes.iter().filter(|o| !o.judges()) {
                        needs.extend(judged_at(&other.needs(&ctx), m));
                    }
                }
                // The two-level corrections: the claims' own runs on the last seeds.
                if s.judges() {
                    for other in scenes.iter().filter(|o| !o.judges()) {
                        needs.extend(corrections(p, &other.needs(&ctx)));
                    }
                }
                let runs = Self::union(p, &needs);
                SceneCost {
                    scene: s.name().to_string(),
                    runs: runs
                        .iter()
                        .filter_map(|(id, &points)| Some((*self.runs.get(id)?, points)))
                        .collect(),
                }
            })
            .collect()
    }

    fn network(&mut self, p: &Profile, at: At, seed: u64, width: f64, fig: &str) -> usize {
        let g = Self::generate_params(p, at, seed, width);
        let (length, density) = (at.length, at.density);
        let label = format!(
            "W={width} L={length} L/lc={density}{} seed={seed}",
            midpoints_label(p, at)
        );
        self.add(
            Stage::Generate,
            label,
            canonical(&g),
            vec![],
            Work::Generate(g),
            fig,
        )
    }

    /// The strains of the grid a window covers.
    fn points(p: &Profile, w: Window) -> usize {
        let s = &p.shear;
        match w {
            Window::Full => s.steps,
            Window::Small => SMALL_POINTS.min(s.steps),
            Window::Until(g) => {
                let grid = p.shear.params(1.0, false).grid();
                let n = grid.iter().take_while(|&&x| x <= g * (1.0 + 1e-12)).count();
                n.max(SMALL_POINTS).min(s.steps)
            }
        }
    }

    /// The networks of a point.
    fn seeds_of(p: &Profile, pt: &Point) -> Vec<u64> {
        match &pt.seeds {
            // The dense networks' fewer seeds hold beyond linear response.
            Seeds::Profile => {
                let beyond = Self::points(p, pt.window) > SMALL_POINTS;
                p.seeds_for(pt.density, beyond).to_vec()
            }
            Seeds::These(s) => s.clone(),
        }
    }

    /// The runs the needs use, each as far along the grid as the longest of them asks.
    fn union(p: &Profile, needs: &[Need]) -> BTreeMap<RunId, usize> {
        let mut runs: BTreeMap<RunId, usize> = BTreeMap::new();
        for n in needs {
            for (id, points) in Self::runs_of(p, n) {
                let w = runs.entry(id).or_insert(0);
                *w = (*w).max(points);
            }
        }
        runs
    }

    /// The runs a need uses and how far along the grid it needs each.
    fn runs_of(p: &Profile, n: &Need) -> Vec<(RunId, usize)> {
        match &n.what {
            What::Series(pt) => {
                let points = Self::points(p, pt.window);
                let at = At::of(p, pt);
                let mut v = Vec::new();
                for seed in Self::seeds_of(p, pt) {
                    for &negative in pt.direction.runs() {
                        v.push((run_id(at, seed, negative), points));
                    }
                }
                v
            }
            What::Run {
                length,
                density,
                kappa,
            } => {
                let id = run_id(At::profile(p, *length, *density, *kappa), p.seeds[0], false);
                vec![(id, p.shear.steps)]
            }
            _ => Vec::new(),
        }
    }

    /// The shear run of one network (with the network beneath it): (network, run). With
    /// `negative`, the strains of the schedule are negated.
    fn run(&mut self, p: &Profile, at: At, seed: u64, negative: bool, fig: &str) -> (usize, usize) {
        let kappa = at.kappa;
        let net = self.network(p, at, seed, p.width, fig);
        let id = run_id(at, seed, negative);
        let points = *self
            .windows
            .get(&id)
            .expect("the union covers every run the scenes need");
        let whole = p.shear.params(kappa, negative);
        let grid = whole.grid();
        // The saved states this window reaches (placed on the whole grid, as the run does).
        let save_states: Vec<f64> = if negative {
            Vec::new()
        } else {
            let within = |g: f64| {
                crate::shear::run_files::nearest_steps(&grid, &[g])
                    .first()
                    .is_some_and(|&i| i < points)
            };
            p.shear
                .save_states
                .iter()
                .copied()
                .filter(|&g| within(g))
                .collect()
        };
        // Everything but the window: the saved strains too, all of them (a continued run
        // saves the ones its longer window reaches).
        #[derive(Serialize)]
        struct Lineage<'a> {
            params: &'a ShearParams,
            save_states: &'a [f64],
        }
        let all_saved: &[f64] = if negative { &[] } else { &p.shear.save_states };
        let lineage = artifact_key(
            "shear-lineage",
            Stage::Shear.version(),
            &canonical(&Lineage {
                params: &whole,
                save_states: all_saved,
            }),
            std::slice::from_ref(&self.tasks[net].key),
        );
        let spec = ShearSpec {
            params: ShearParams {
                window: (points < whole.steps).then_some(points),
                ..whole
            },
            save_states,
            lineage,
        };
        let sense = if negative { " -gamma" } else { "" };
        let label = format!(
            "{} kappa={kappa:e} to gamma {:.3e} ({points} strains){sense}",
            self.tasks[net].label,
            grid.get(points.saturating_sub(1)).map_or(0.0, |g| g.abs())
        );
        let run = self.add(
            Stage::Shear,
            label,
            canonical(&spec),
            vec![net],
            Work::Shear(spec),
            fig,
        );
        self.runs.insert(id, run);
        (net, run)
    }

    /// The collapse artifact of one point over `seeds`, sheared in `direction`, with the
    /// runs and networks beneath it.
    fn point(
        &mut self,
        p: &Profile,
        at: At,
        points: usize,
        direction: Direction,
        seeds: &[u64],
        fig: &str,
    ) -> usize {
        let pair = direction == Direction::Pair;
        let (length, density, kappa) = (at.length, at.density, at.kappa);
        let mut observed = Vec::new();
        for &seed in seeds {
            let mut deps = Vec::new();
            for &negative in direction.runs() {
                let (net, run) = self.run(p, at, seed, negative, fig);
                if deps.is_empty() {
                    deps.push(net);
                }
                deps.push(run);
            }
            // The observables of the point's own strains, whatever the run's length: K and B
            // (finite differences) at its last strain as a run of exactly that window has them.
            let run_label = &self.tasks[deps[1]].label;
            let label = if pair {
                format!("{run_label} +/-gamma observed to {points} strains")
            } else {
                format!("{run_label} observed to {points} strains")
            };
            #[derive(Serialize)]
            struct Canon {
                points: usize,
                #[serde(skip_serializing_if = "std::ops::Not::not")]
                pair: bool,
            }
            let obs = self.add(
                Stage::Observe,
                label,
                canonical(&Canon { points, pair }),
                deps,
                Work::Observe { points, pair, seed },
                fig,
            );
            observed.push(obs);
        }
        let spec = PointSpec {
            width: p.width,
            length,
            density,
            kappa,
            midpoints: at.midpoints,
            points,
            seeds: seeds.to_vec(),
            negative: direction == Direction::Minus,
            pair,
        };
        let sense = match direction {
            Direction::Plus => "",
            Direction::Minus => " -gamma",
            Direction::Pair => " +/-gamma",
        };
        let label = format!(
            "W={} L={length} L/lc={density}{} kappa={kappa:e} {points} strains{sense} seeds={seeds:?}",
            p.width,
            midpoints_label(p, at)
        );
        self.add(
            Stage::Collapse,
            label,
            canonical(&spec),
            observed,
            Work::Collapse(spec),
            fig,
        )
    }
}
