//! From a profile and the selected figures to the list of artifacts to build, in stage order
//! (generate, shear, observe, collapse, bench, plot, verify), each with its content key. An
//! artifact two figures need appears once.

use super::config::{Profile, CLAIMS, CLAIM_FIGURES, FIGURES};
use super::store::artifact_key;
use crate::minimize::work::WorkCosts;
use crate::minimize::Solver;
use crate::network::generate::GenerateParams;
use crate::shear::ShearParams;
use serde::Serialize;
use std::collections::BTreeMap;

/// Algorithm versions: bump by hand when the meaning of a stage's output changes.
/// Estimated work (degrees of freedom x strain steps, `Plan::estimated_work`) above which
/// `mikado run` and `verify` ask for `--yes`: about 3 times the paper profile (1.8e8 for its
/// ensemble, 8 networks per point and 4 for the full runs from L/l_c = 30 to 60, about
/// 2.5 h on a 2-core machine), so most of a day.
pub const WORK_BOUND: f64 = 5e8;

pub const GENERATE_VERSION: u32 = 2;
pub const SHEAR_VERSION: u32 = 4;
pub const OBSERVE_VERSION: u32 = 2;
pub const COLLAPSE_VERSION: u32 = 5;
pub const BENCH_VERSION: u32 = 3;
pub const PLOT_VERSION: u32 = 18;
pub const VERIFY_VERSION: u32 = 8;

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

/// The strain schedule of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Schedule {
    /// The profile's `shear` schedule, gamma_min to gamma_max.
    Full,
    /// The profile's `small_strain` schedule (G0 only).
    Small,
}

/// Parameters of a shear artifact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShearSpec {
    pub params: ShearParams,
    pub save_states: Vec<f64>,
}

/// Parameters of a collapse artifact (a point of a figure, over the profile's seeds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointSpec {
    pub width: f64,
    pub length: f64,
    pub density: f64,
    pub kappa: f64,
    pub schedule: Schedule,
    pub seeds: Vec<u64>,
    /// Sheared by -gamma (left out of the key when false, so keys of +gamma points stay).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub negative: bool,
}

/// Parameters of a bench artifact (Fig. 6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchSpec {
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// Work budget of each run, in gradient evaluations.
    pub work_limit: f64,
    pub costs: WorkCosts,
}

/// Parameters of a stability-map artifact (Fig. 8).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilitySpec {
    pub kappas: Vec<f64>,
    pub solvers: Vec<Solver>,
    /// The profile's strain protocol (kappa and solver are set per row).
    pub shear: ShearParams,
    /// Work budget of each step, in gradient evaluations.
    pub work_limit: f64,
    pub costs: WorkCosts,
}

/// A curve or point set that a figure draws, and the artifact holding it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigureInput {
    /// Which part of the figure: "main", "g0", "buckling", "inset", "state", "network", "bench".
    pub role: String,
    pub density: f64,
    pub kappa: f64,
    pub task: usize,
}

/// A series the claims are judged on: the figure (or `claims` for the mirrored runs) and its
/// role there, and the collapse artifact holding it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerifyInput {
    pub figure: String,
    pub role: String,
    pub density: f64,
    pub kappa: f64,
    pub task: usize,
}

/// Parameters of the verify artifact: every series of the profile's figures, plus the
/// +gamma and -gamma runs of the `verify` section (roles "plus" and "minus").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VerifySpec {
    pub inputs: Vec<VerifyInput>,
}

/// Parameters of a plot artifact: the figure's section of the profile, serialized.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlotSpec {
    pub figure: String,
    pub section: String,
    pub inputs: Vec<FigureInput>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Work {
    Generate(GenerateParams),
    Shear(ShearSpec),
    Observe,
    Collapse(PointSpec),
    Bench(BenchSpec),
    Stability(StabilitySpec),
    Plot(PlotSpec),
    Verify(VerifySpec),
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
    /// Rough relative cost, for the order of the work and the progress lines' ETA only:
    /// degrees of freedom ~ (W/L)^2 (L/l_c)^2 of the network, times the strain steps for a
    /// shear run and the artifacts built from it (a benchmark keeps its network's).
    pub cost: f64,
}

/// The artifacts of a profile's selected figures, inputs before the tasks that use them.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// The figures planned, in drawing order as given (every declared one when none was).
    pub figures: Vec<String>,
    pub tasks: Vec<Task>,
    by_key: BTreeMap<String, usize>,
}

#[derive(Debug, thiserror::Error)]
#[error("{key}: expected {expected}")]
pub struct PlanError {
    pub key: String,
    pub expected: String,
}

fn canonical<T: Serialize>(v: &T) -> String {
    #[derive(Serialize)]
    struct Wrap<'a, T: Serialize> {
        p: &'a T,
    }
    toml::to_string(&Wrap { p: v }).expect("typed parameters serialize to TOML")
}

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
            Work::Shear(spec) => inherited * spec.params.steps as f64,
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

    /// Indices of the tasks of one stage, in plan order.
    /// Estimated work of the plan's shear runs: the sum over runs of degrees of freedom
    /// (2 per node, `generate::estimated_size`) times strain steps. Cached runs count too:
    /// this is what a cold run costs.
    pub fn estimated_work(&self) -> f64 {
        self.tasks
            .iter()
            .filter_map(|t| match &t.work {
                Work::Shear(spec) => {
                    let net = t.inputs.iter().find_map(|&i| match &self.tasks[i].work {
                        Work::Generate(g) => Some(g),
                        _ => None,
                    })?;
                    let (_, nodes) = crate::network::generate::estimated_size(net);
                    Some(2.0 * nodes * spec.params.steps as f64)
                }
                _ => None,
            })
            // From +0: an empty sum of f64 is -0, printed "-0.00e0".
            .fold(0.0, |a, b| a + b)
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
        out
    }

    pub fn stage_tasks(&self, stage: Stage) -> Vec<usize> {
        (0..self.tasks.len())
            .filter(|&i| self.tasks[i].stage == stage)
            .collect()
    }

    /// The plan of `figures` (all the profile declares, and the claims, when empty) of
    /// profile `name`. Selecting `claims` brings in every declared figure it judges.
    pub fn new(name: &str, p: &Profile, figures: &[String]) -> Result<Plan, PlanError> {
        let declared: Vec<&str> = FIGURES
            .iter()
            .copied()
            .filter(|f| p.figure_declared(f))
            .collect();
        let mut selected: Vec<String> = if figures.is_empty() {
            declared.iter().map(|s| s.to_string()).collect()
        } else {
            figures.iter().filter(|f| *f != CLAIMS).cloned().collect()
        };
        let claims = figures.is_empty() || figures.iter().any(|f| f == CLAIMS);
        if claims {
            for f in CLAIM_FIGURES {
                if declared.contains(&f) && !selected.iter().any(|s| s == f) {
                    selected.push(f.to_string());
                }
            }
        }
        let mut plan = Plan::default();
        for fig in &selected {
            if !FIGURES.contains(&fig.as_str()) {
                return Err(PlanError {
                    key: format!("--figure {fig}"),
                    expected: format!("one of {}, {CLAIMS}", FIGURES.join(", ")),
                });
            }
            if !declared.contains(&fig.as_str()) {
                return Err(PlanError {
                    key: format!("profiles.{name}.figures.{fig}"),
                    expected: format!(
                        "a declared figure (this profile declares {})",
                        declared.join(", ")
                    ),
                });
            }
            plan.add_figure(p, fig);
        }
        if claims {
            plan.add_claims(p);
            selected.push(CLAIMS.to_string());
        }
        plan.figures = selected;
        Ok(plan)
    }

    /// The verify artifact: every series the claims' figures draw, and the +/- gamma runs
    /// of the profile's `verify` section.
    fn add_claims(&mut self, p: &Profile) {
        let mut inputs = Vec::new();
        for t in &self.tasks {
            let Work::Plot(spec) = &t.work else { continue };
            if !CLAIM_FIGURES.contains(&spec.figure.as_str()) {
                continue;
            }
            for i in &spec.inputs {
                inputs.push(VerifyInput {
                    figure: spec.figure.clone(),
                    role: i.role.clone(),
                    density: i.density,
                    kappa: i.kappa,
                    task: i.task,
                });
            }
        }
        if let Some(v) = &p.verify {
            let length = v.mirror_length.unwrap_or(p.length);
            for &kappa in &v.mirror_kappas {
                let at = (length, v.mirror_density, kappa);
                inputs.extend(self.mirrored(p, at, Schedule::Full, &p.seeds, ["plus", "minus"]));
                // The seed-to-seed spread of the odd part in linear response: one +/- gamma
                // pair of small-strain runs per seed.
                for &seed in &v.spread_seeds {
                    let roles = ["spread_plus", "spread_minus"];
                    inputs.extend(self.mirrored(p, at, Schedule::Small, &[seed], roles));
                }
            }
        }
        #[derive(Serialize)]
        struct Canon<'a> {
            inputs: Vec<(&'a str, &'a str, f64, f64)>,
        }
        let params = canonical(&Canon {
            inputs: inputs
                .iter()
                .map(|i| (i.figure.as_str(), i.role.as_str(), i.density, i.kappa))
                .collect(),
        });
        let deps = inputs.iter().map(|i| i.task).collect();
        self.add(
            Stage::Verify,
            CLAIMS.to_string(),
            params,
            deps,
            Work::Verify(VerifySpec { inputs }),
            CLAIMS,
        );
    }

    /// The +gamma and -gamma points of one network (length, density, kappa) over `seeds`, as
    /// inputs of the claims with the given roles.
    fn mirrored(
        &mut self,
        p: &Profile,
        (length, density, kappa): (f64, f64, f64),
        schedule: Schedule,
        seeds: &[u64],
        roles: [&str; 2],
    ) -> [VerifyInput; 2] {
        [false, true].map(|negative| VerifyInput {
            figure: CLAIMS.to_string(),
            role: roles[usize::from(negative)].to_string(),
            density,
            kappa,
            task: self.signed_point(p, length, density, kappa, schedule, negative, seeds, CLAIMS),
        })
    }

    fn network(
        &mut self,
        p: &Profile,
        length: f64,
        density: f64,
        seed: u64,
        width: f64,
        fig: &str,
    ) -> usize {
        let g = GenerateParams {
            width,
            length,
            density,
            seed,
            midpoints: p.midpoints,
            merge_tolerance: p
                .merge_tolerance
                .unwrap_or_else(|| GenerateParams::default_merge_tolerance(length)),
        };
        let label = format!("W={width} L={length} L/lc={density} seed={seed}");
        self.add(
            Stage::Generate,
            label,
            canonical(&g),
            vec![],
            Work::Generate(g),
            fig,
        )
    }

    fn shear_params(p: &Profile, kappa: f64, schedule: Schedule, negative: bool) -> ShearParams {
        let s = &p.shear;
        let ss = &p.small_strain;
        let (gamma_min, gamma_max, steps) = match schedule {
            Schedule::Full => (s.gamma_min, s.gamma_max, s.steps),
            Schedule::Small => (ss.gamma_min.unwrap_or(s.gamma_min), ss.gamma_max, ss.steps),
        };
        ShearParams {
            kappa,
            mu: s.mu,
            gamma_min,
            gamma_max,
            steps,
            solver: s.solver,
            ftol: s.ftol,
            negative,
            max_halvings: s.max_halvings,
            step_time_limit: 0.0,
            max_iter: s.max_iter,
            predictor: s.predictor,
        }
    }

    /// The shear run of one network (with the network beneath it): (network, run). With
    /// `negative`, the strains of the schedule are negated.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        p: &Profile,
        length: f64,
        density: f64,
        seed: u64,
        kappa: f64,
        schedule: Schedule,
        negative: bool,
        fig: &str,
    ) -> (usize, usize) {
        let net = self.network(p, length, density, seed, p.width, fig);
        let spec = ShearSpec {
            params: Self::shear_params(p, kappa, schedule, negative),
            save_states: match schedule {
                Schedule::Full if !negative => p.shear.save_states.clone(),
                _ => vec![],
            },
        };
        let sense = if negative { " -gamma" } else { "" };
        let label = format!(
            "{} kappa={kappa:e} {:?}{sense}",
            self.tasks[net].label, schedule
        );
        let run = self.add(
            Stage::Shear,
            label,
            canonical(&spec),
            vec![net],
            Work::Shear(spec),
            fig,
        );
        (net, run)
    }

    /// The collapse artifact of one point over the profile's seeds (`Profile::seeds_for`),
    /// with the runs and networks beneath it.
    fn point(
        &mut self,
        p: &Profile,
        length: f64,
        density: f64,
        kappa: f64,
        schedule: Schedule,
        fig: &str,
    ) -> usize {
        let seeds = p.seeds_for(density, schedule == Schedule::Full);
        self.signed_point(p, length, density, kappa, schedule, false, seeds, fig)
    }

    /// [`Plan::point`] over `seeds`, sheared by -gamma when `negative`.
    #[allow(clippy::too_many_arguments)]
    fn signed_point(
        &mut self,
        p: &Profile,
        length: f64,
        density: f64,
        kappa: f64,
        schedule: Schedule,
        negative: bool,
        seeds: &[u64],
        fig: &str,
    ) -> usize {
        let mut observed = Vec::new();
        for &seed in seeds {
            let (net, run) = self.run(p, length, density, seed, kappa, schedule, negative, fig);
            let label = self.tasks[run].label.clone();
            let obs = self.add(
                Stage::Observe,
                label,
                String::new(),
                vec![net, run],
                Work::Observe,
                fig,
            );
            observed.push(obs);
        }
        let spec = PointSpec {
            width: p.width,
            length,
            density,
            kappa,
            schedule,
            seeds: seeds.to_vec(),
            negative,
        };
        let sense = if negative { " -gamma" } else { "" };
        let label = format!(
            "W={} L={length} L/lc={density} kappa={kappa:e} {:?}{sense} seeds={seeds:?}",
            p.width, schedule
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

    fn add_figure(&mut self, p: &Profile, fig: &str) {
        let f = &p.figures;
        let mut inputs = Vec::new();
        let input = |role: &str, density: f64, kappa: f64, task: usize| FigureInput {
            role: role.to_string(),
            density,
            kappa,
            task,
        };
        let section;
        match fig {
            "fig1" => {
                let x = f.fig1.as_ref().expect("declared");
                section = canonical(x);
                let length = x.length.unwrap_or(p.length);
                // The first seed's run, drawn at its saved state.
                let (net, run) = self.run(
                    p,
                    length,
                    x.density,
                    p.seeds[0],
                    x.kappa,
                    Schedule::Full,
                    false,
                    fig,
                );
                inputs.push(input("network", x.density, x.kappa, net));
                inputs.push(input("state", x.density, x.kappa, run));
            }
            "fig2" | "fig4" => {
                let (density, kappas, length) = match fig {
                    "fig2" => {
                        let x = f.fig2.as_ref().expect("declared");
                        section = canonical(x);
                        (x.density, &x.kappas, x.length)
                    }
                    _ => {
                        let x = f.fig4.as_ref().expect("declared");
                        section = canonical(x);
                        (x.density, &x.kappas, x.length)
                    }
                };
                let length = length.unwrap_or(p.length);
                for &k in kappas {
                    let t = self.point(p, length, density, k, Schedule::Full, fig);
                    inputs.push(input("main", density, k, t));
                }
            }
            "fig3" => {
                let x = f.fig3.as_ref().expect("declared");
                section = canonical(x);
                let length = x.length.unwrap_or(p.length);
                for &k in &x.kappas {
                    let t = self.point(p, length, x.density, k, Schedule::Full, fig);
                    inputs.push(input("main", x.density, k, t));
                }
                for &d in &x.g0_densities {
                    for &k in &x.g0_kappas {
                        let t = self.point(p, length, d, k, Schedule::Small, fig);
                        inputs.push(input("g0", d, k, t));
                    }
                }
                let bl = x.buckling_length.unwrap_or(length);
                for &d in &x.buckling_densities {
                    let t = self.point(p, bl, d, x.buckling_kappa, Schedule::Full, fig);
                    inputs.push(input("buckling", d, x.buckling_kappa, t));
                }
            }
            "fig5" => {
                let x = f.fig5.as_ref().expect("declared");
                section = canonical(x);
                let length = x.length.unwrap_or(p.length);
                for &k in &x.kappas {
                    let t = self.point(p, length, x.density, k, Schedule::Full, fig);
                    inputs.push(input("main", x.density, k, t));
                }
                let il = x.inset_length.unwrap_or(length);
                for &d in &x.inset_densities {
                    let t = self.point(p, il, d, x.inset_kappa, Schedule::Full, fig);
                    inputs.push(input("inset", d, x.inset_kappa, t));
                }
            }
            "fig6" => {
                let x = f.fig6.as_ref().expect("declared");
                section = canonical(x);
                let width = x.width.unwrap_or(p.width);
                let length = x.length.unwrap_or(p.length);
                let net = self.network(p, length, x.density, p.seeds[0], width, fig);
                let spec = BenchSpec {
                    kappas: x.kappas.clone(),
                    solvers: x.solvers.clone(),
                    work_limit: x.work_limit,
                    costs: x.costs.unwrap_or(WorkCosts::BENCHMARK),
                };
                let names: Vec<&str> = x.solvers.iter().map(|s| s.as_str()).collect();
                let label = format!("{} solvers={}", self.tasks[net].label, names.join(","));
                let b = self.add(
                    Stage::Bench,
                    label,
                    canonical(&spec),
                    vec![net],
                    Work::Bench(spec),
                    fig,
                );
                inputs.push(input("bench", x.density, 0.0, b));
            }
            "fig7" => {
                let x = f.fig7.as_ref().expect("declared");
                section = canonical(x);
                let length = x.length.unwrap_or(p.length);
                for &d in &x.densities {
                    for &k in &x.kappas {
                        let t = self.point(p, length, d, k, Schedule::Small, fig);
                        inputs.push(input("hlm", d, k, t));
                    }
                }
            }
            "fig8" => {
                let x = f.fig8.as_ref().expect("declared");
                section = canonical(x);
                let length = x.length.unwrap_or(p.length);
                let net = self.network(p, length, x.density, p.seeds[0], p.width, fig);
                let spec = StabilitySpec {
                    kappas: x.kappas.clone(),
                    solvers: x.solvers.clone(),
                    shear: Self::shear_params(p, x.newton_kappa, Schedule::Full, false),
                    work_limit: x.work_limit,
                    costs: x.costs.unwrap_or(WorkCosts::BENCHMARK),
                };
                let names: Vec<&str> = x.solvers.iter().map(|s| s.as_str()).collect();
                let label = format!(
                    "{} stability solvers={}",
                    self.tasks[net].label,
                    names.join(",")
                );
                let b = self.add(
                    Stage::Bench,
                    label,
                    canonical(&spec),
                    vec![net],
                    Work::Stability(spec),
                    fig,
                );
                inputs.push(input("stability", x.density, 0.0, b));
                // Newton's steps against density: the profile's own runs of the first seed.
                for &d in &x.newton_densities {
                    let (_, run) = self.run(
                        p,
                        length,
                        d,
                        p.seeds[0],
                        x.newton_kappa,
                        Schedule::Full,
                        false,
                        fig,
                    );
                    inputs.push(input("newton", d, x.newton_kappa, run));
                }
            }
            other => unreachable!("checked against FIGURES: {other}"),
        }
        let spec = PlotSpec {
            figure: fig.to_string(),
            section,
            inputs: inputs.clone(),
        };
        // The plot's parameters name its inputs by role and point; their keys enter the
        // artifact key as inputs.
        let deps: Vec<usize> = inputs.iter().map(|i| i.task).collect();
        #[derive(Serialize)]
        struct Canon<'a> {
            figure: &'a str,
            section: &'a str,
            inputs: Vec<(&'a str, f64, f64)>,
        }
        let params = canonical(&Canon {
            figure: fig,
            section: &spec.section,
            inputs: inputs
                .iter()
                .map(|i| (i.role.as_str(), i.density, i.kappa))
                .collect(),
        });
        self.add(
            Stage::Plot,
            fig.to_string(),
            params,
            deps,
            Work::Plot(spec),
            fig,
        );
    }
}

impl Profile {
    pub fn figure_declared(&self, fig: &str) -> bool {
        let f = &self.figures;
        match fig {
            "fig1" => f.fig1.is_some(),
            "fig2" => f.fig2.is_some(),
            "fig3" => f.fig3.is_some(),
            "fig4" => f.fig4.is_some(),
            "fig5" => f.fig5.is_some(),
            "fig6" => f.fig6.is_some(),
            "fig7" => f.fig7.is_some(),
            "fig8" => f.fig8.is_some(),
            _ => false,
        }
    }
}
