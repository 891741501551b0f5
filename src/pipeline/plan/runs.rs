//! Each need of a scene as artifacts: its networks, its shear runs (one per network, kappa
//! and direction, as far as the longest window any scene asks of it) and its points (the
//! observed runs and their collapse).

use super::*;

/// A shear run of one network at one kappa and direction: (length, density, kappa) as
/// bits, the midpoints, the seed, -gamma.
pub(super) type RunId = (u64, u64, u64, u32, u64, bool);

/// Where a run or point is: filament length, target L/l_c, kappa and the midpoints per
/// inter-crosslink segment of its networks.
#[derive(Clone, Copy, Debug)]
pub(super) struct At {
    pub(super) length: f64,
    pub(super) density: f64,
    pub(super) kappa: f64,
    pub(super) midpoints: u32,
}

impl At {
    /// At the profile's resolution.
    pub(super) fn profile(p: &Profile, length: f64, density: f64, kappa: f64) -> At {
        At {
            length,
            density,
            kappa,
            midpoints: p.midpoints,
        }
    }

    pub(super) fn of(p: &Profile, pt: &Point) -> At {
        At {
            length: pt.length,
            density: pt.density,
            kappa: pt.kappa,
            midpoints: pt.midpoints.unwrap_or(p.midpoints),
        }
    }
}

pub(super) fn run_id(at: At, seed: u64, negative: bool) -> RunId {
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
pub(super) fn judged_at(needs: &[Need], m: u32) -> Vec<Need> {
    needs
        .iter()
        .filter(|n| n.source.is_some())
        .map(|n| n.clone().at_midpoints(m))
        .collect()
}

/// The two-level corrections of the judged needs among `needs` (the profile's `verify.correction`):
/// each corrected point at the finer resolution on the last of its seeds.
pub(super) fn corrections(p: &Profile, needs: &[Need]) -> Vec<Need> {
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
pub(super) fn midpoints_label(p: &Profile, at: At) -> String {
    if at.midpoints == p.midpoints {
        String::new()
    } else {
        format!(" m={}", at.midpoints)
    }
}

impl Plan {
    /// The artifact that satisfies one need (with what it needs beneath it).
    pub(super) fn need(&mut self, p: &Profile, need: &Need, fig: &str) -> usize {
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
                let all = format!("{} solvers={}", self.tasks[net].label, names.join(","));
                let label = columns_label(&all, &spec.kappas);
                let work = Work::Bench(spec.clone());
                self.add(StageId::Bench, label, canonical(spec), vec![net], work, fig)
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
                let all = format!(
                    "{} stability solvers={}",
                    self.tasks[net].label,
                    names.join(",")
                );
                let label = columns_label(&all, kappas);
                let params = canonical(&spec);
                self.add(
                    StageId::Bench,
                    label,
                    params,
                    vec![net],
                    Work::Stability(spec),
                    fig,
                )
            }
        }
    }

    pub(super) fn generate_params(p: &Profile, at: At, seed: u64, width: f64) -> GenerateParams {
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

    pub(super) fn network(
        &mut self,
        p: &Profile,
        at: At,
        seed: u64,
        width: f64,
        fig: &str,
    ) -> usize {
        let g = Self::generate_params(p, at, seed, width);
        let (length, density) = (at.length, at.density);
        let label = format!(
            "W={width} L={length} L/lc={density}{} seed={seed}",
            midpoints_label(p, at)
        );
        self.add(
            StageId::Generate,
            label,
            canonical(&g),
            vec![],
            Work::Generate(g),
            fig,
        )
    }

    /// The strains of the grid a window covers.
    pub(super) fn points(p: &Profile, w: Window) -> usize {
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
    pub(super) fn seeds_of(p: &Profile, pt: &Point) -> Vec<u64> {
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
    pub(super) fn union(p: &Profile, needs: &[Need]) -> BTreeMap<RunId, usize> {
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
    pub(super) fn runs_of(p: &Profile, n: &Need) -> Vec<(RunId, usize)> {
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
    pub(super) fn run(
        &mut self,
        p: &Profile,
        at: At,
        seed: u64,
        negative: bool,
        fig: &str,
    ) -> (usize, usize) {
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
            StageId::Shear.version(),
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
            StageId::Shear,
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
    pub(super) fn point(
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
                StageId::Observe,
                label,
                canonical(&Canon { points, pair }),
                deps,
                Work::Observe(ObserveSpec { points, pair, seed }),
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
            StageId::Collapse,
            label,
            canonical(&spec),
            observed,
            Work::Collapse(spec),
            fig,
        )
    }
}

/// A benchmark's or stability map's label: the figure's whole (`all`), and its kappa where
/// it is one column of the figure (`scene::column_label`).
fn columns_label(all: &str, kappas: &[f64]) -> String {
    match kappas {
        [kappa] => crate::scene::column_label(all, *kappa),
        _ => all.to_string(),
    }
}
