//! What the plan costs by the cost model: each shear run's core-seconds, the plan's and each
//! scene's alone, and the order of the work (longest first).

use super::*;

impl Plan {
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
        Some(model.run_seconds(cost::paper_dof(net), net.midpoints, k, &gammas))
    }

    /// The estimated core-seconds of the plan's shear runs, each to its last strain (cached
    /// runs too: what a cold run costs).
    pub fn estimated_seconds(&self, model: &CostModel) -> f64 {
        (0..self.tasks.len())
            .filter_map(|i| self.run_seconds(model, i, usize::MAX))
            .fold(0.0, |a, b| a + b)
    }

    /// The core-seconds of a benchmark (Fig. 6) or stability-map (Fig. 8) task `i` by its
    /// work budgets: each minimization under a budget at its whole budget (it stops there
    /// or earlier), a gradient evaluation priced at the model's Newton iteration over the
    /// iteration's work in the task's own weights (`WorkCosts::newton_iteration`, measured
    /// on the benchmark network: on a smaller one a factorization weighs less, and this
    /// part comes out low), and its Newton references at the cost model's estimate (not a
    /// bound: the model's runs err by up to 2.4x). An order for the queue and a line of
    /// `status`, not a time limit. None for any other task.
    pub fn budget_seconds(&self, model: &CostModel, i: usize) -> Option<f64> {
        let t = &self.tasks[i];
        let net = t.inputs.iter().find_map(|&j| match &self.tasks[j].work {
            Work::Generate(g) => Some(g),
            _ => None,
        })?;
        let dof = cost::paper_dof(net);
        let (kappas, solvers, limit, costs, reference) = match &t.work {
            Work::Bench(b) => {
                // Per kappa: the relaxation at the first strain (from the reference state, in
                // one step) and the reference at the second (at 1e-4 of the tolerance), each
                // priced as the model's two steps of that schedule.
                let p = b.params();
                let steps = [p.gamma_from, p.gamma_to];
                let per_kappa = |k: f64| 2.0 * model.run_seconds(dof, net.midpoints, k, &steps);
                (
                    &b.kappas,
                    b.solvers.len() as f64,
                    b.work_limit,
                    b.costs,
                    per_kappa_sum(&b.kappas, per_kappa),
                )
            }
            Work::Stability(m) => {
                // Per kappa: the reference shear run over the whole schedule; each cell one
                // step of it under the budget.
                let schedule = m.shear.schedule();
                let cells = schedule.len() as f64;
                let per_kappa =
                    |k: f64| model.run_seconds(dof, net.midpoints, k / m.shear.mu, &schedule);
                let reference = per_kappa_sum(&m.kappas, per_kappa);
                (
                    &m.kappas,
                    m.solvers.len() as f64 * cells,
                    m.work_limit,
                    m.costs,
                    reference,
                )
            }
            _ => return None,
        };
        let gradient = model.iteration_seconds(dof, net.midpoints) / costs.newton_iteration();
        Some(reference + kappas.len() as f64 * solvers * limit * gradient)
    }

    /// The benchmark and stability-map tasks (Figs. 6 and 8), which `budget_seconds` prices
    /// by their work budgets rather than estimates.
    pub fn budgeted(&self) -> Vec<usize> {
        (0..self.tasks.len())
            .filter(|&i| matches!(self.tasks[i].work, Work::Bench(_) | Work::Stability(_)))
            .collect()
    }

    /// Each shear run's `cost` in the cost model's core-seconds (the longest first, the
    /// progress lines' ETA), and the artifacts built from one inherit it; the tasks are in
    /// an order where inputs come first.
    pub(super) fn price(&mut self, model: &CostModel) {
        for i in 0..self.tasks.len() {
            let own = self
                .run_seconds(model, i, usize::MAX)
                .or_else(|| self.budget_seconds(model, i));
            if let Some(s) = own {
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
}

/// The sum over `kappas` of `f`, in their order.
fn per_kappa_sum(kappas: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    kappas.iter().map(|&k| f(k)).fold(0.0, |a, b| a + b)
}
