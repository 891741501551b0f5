//! Scenes: each figure and the claims table is a type that declares the data it needs (a
//! list of [`Need`]s: ensemble points, a network, a run, a benchmark) and, given that data,
//! draws or judges it. [`REGISTRY`] lists them; the planner (`pipeline::plan`) turns the
//! needs of the selected scenes into content-keyed artifacts, each built once.
//!
//! Adding a figure: one file here with its settings (a serde struct, the section
//! `[profiles.P.figures.NAME]` of `pipeline.toml`), its `KIND`, its needs and its drawing
//! (`named_by_kind!()` gives its `name` and `section`), and one line in [`REGISTRY`].

/// In an `impl Scene` of a figure whose settings are its own struct, with its `KIND` in
/// scope: `name` is the kind's, `section` the canonical TOML of the settings.
macro_rules! named_by_kind {
    () => {
        fn name(&self) -> &'static str {
            KIND.name
        }
        fn section(&self) -> String {
            $crate::scene::canonical(self)
        }
    };
}

pub mod by_kappa;
pub mod check;
pub mod claims;
pub mod fig1;
pub mod fig10;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod fig5;
pub mod fig6;
pub mod fig7;
pub mod fig8;
pub mod fig9;
mod load;
pub mod out_of_sample;
pub mod render;
pub mod resolution;

use crate::bench::BenchSpec;
use crate::verify::Source;
use serde::Serialize;
use std::path::Path;

pub use check::Refusal;
pub use load::{load_series, Loaded};

/// How far along the profile's strain grid a scene needs a series. Every run of a network
/// (at one kappa and direction) is one run on the profile's grid, as long as the longest
/// window any selected scene asks of it; each series is cut to its own window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// The whole grid, to the profile's `shear.gamma_max`.
    Full,
    /// The first [`SMALL_POINTS`] strains: linear response (G0 at the first, K and B by
    /// finite differences over three).
    Small,
    /// The strains of the grid up to this one (at least [`SMALL_POINTS`]).
    Until(f64),
}

/// The strains of a [`Window::Small`] series.
pub const SMALL_POINTS: usize = 3;

/// Which networks a point is averaged over.
#[derive(Clone, Debug, PartialEq)]
pub enum Seeds {
    /// The profile's seeds (fewer for the full runs of dense networks, `Profile::seeds_for`).
    Profile,
    /// Exactly these.
    These(Vec<u64>),
}

/// Which way a point's networks are sheared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// By +gamma alone.
    Plus,
    /// By -gamma alone.
    Minus,
    /// By +gamma and by -gamma, each network's two runs combined into the part of each
    /// observable of its parity (`shear::observe::symmetrize`: sigma_S odd, sigma_N and the
    /// energies even). A network sheared by -gamma is its mirror image sheared by +gamma, an
    /// equally likely sample, so the pair is an unbiased (antithetic) estimator whose odd
    /// finite-size terms cancel exactly.
    Pair,
}

impl Direction {
    /// The signs of its runs: false for +gamma, true for -gamma.
    pub fn runs(self) -> &'static [bool] {
        match self {
            Direction::Plus => &[false],
            Direction::Minus => &[true],
            Direction::Pair => &[false, true],
        }
    }
}

/// One ensemble point: a density and kappa, over networks, sheared on a schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub length: f64,
    pub density: f64,
    pub kappa: f64,
    pub window: Window,
    pub direction: Direction,
    pub seeds: Seeds,
    /// Midpoints between consecutive crosslinks of its networks (the discretization of a
    /// filament; `None`: the profile's). The same seed gives the same filaments and
    /// crosslinks at every resolution.
    pub midpoints: Option<u32>,
}

/// What a scene needs, one artifact each. `role`, `density` and `kappa` name the part of the
/// scene it serves (in labels and the artifact keys; never matched on).
#[derive(Clone, Debug, PartialEq)]
pub struct Need {
    pub role: &'static str,
    pub density: f64,
    pub kappa: f64,
    /// Where the claims read it, if they do.
    pub source: Option<Source>,
    pub what: What,
}

#[derive(Clone, Debug, PartialEq)]
pub enum What {
    /// The ensemble series of a point (the `collapse` artifact).
    Series(Point),
    /// The network of the profile's first seed (`width` none: the profile's).
    Network {
        width: Option<f64>,
        length: f64,
        density: f64,
    },
    /// The full +gamma run of the first seed's network, with its saved states.
    Run {
        length: f64,
        density: f64,
        kappa: f64,
    },
    /// A minimizer benchmark on the first seed's network.
    Bench {
        width: f64,
        length: f64,
        density: f64,
        spec: BenchSpec,
    },
    /// A stability map on the first seed's network: every solver at every kappa on every
    /// step of the profile's full schedule (at `shear_kappa`, whose solver and kappa each
    /// row replaces), under `work_limit` gradient evaluations per step.
    Stability {
        length: f64,
        density: f64,
        shear_kappa: f64,
        kappas: Vec<f64>,
        solvers: Vec<crate::minimize::Solver>,
        work_limit: f64,
        costs: crate::minimize::work::WorkCosts,
    },
}

impl Need {
    /// The ensemble series of a point over the profile's seeds, each network sheared by
    /// +gamma and by -gamma (a [`Direction::Pair`]).
    pub fn series(role: &'static str, length: f64, density: f64, kappa: f64, w: Window) -> Need {
        Need {
            role,
            density,
            kappa,
            source: None,
            what: What::Series(Point {
                length,
                density,
                kappa,
                window: w,
                direction: Direction::Pair,
                seeds: Seeds::Profile,
                midpoints: None,
            }),
        }
    }

    /// The same need on networks of `m` midpoints per inter-crosslink segment (a series;
    /// other needs keep the profile's networks).
    pub fn at_midpoints(mut self, m: u32) -> Need {
        if let What::Series(pt) = &mut self.what {
            pt.midpoints = Some(m);
        }
        self
    }

    /// The same need, read by the claims as `s`.
    pub fn judged_as(self, s: Source) -> Need {
        Need {
            source: Some(s),
            ..self
        }
    }
}

/// What the profile gives every scene.
#[derive(Clone, Debug)]
pub struct Context {
    pub width: f64,
    pub length: f64,
    /// The profile's seeds.
    pub seeds: Vec<u64>,
    /// Strains at which the full runs keep node positions.
    pub save_states: Vec<f64>,
    /// The first and last strain of the profile's grid (a window must end within them).
    pub grid: (f64, f64),
    /// The stretching stiffness, against which every kappa must be one a run can minimize.
    pub mu: f64,
    /// The claims' two-level correction (`verify.correction`), which the scenes that judge
    /// readings of their own (the out-of-sample sets) apply to their points too.
    pub correction: Option<claims::Correction>,
}

/// One built input of a scene, in the order of its needs.
pub struct Input<'a> {
    pub need: &'a Need,
    /// The artifact's directory and key.
    pub dir: &'a Path,
    pub key: &'a str,
    pub label: &'a str,
}

/// The files a scene writes, and a one-line summary.
pub struct Rendered {
    pub files: Vec<(String, String)>,
    pub summary: String,
}

impl Rendered {
    /// `NAME.svg`, `NAME.csv`, `NAME.md` and the figure's extra files.
    pub fn figure(name: &str, d: crate::plot::builder::Drawn, summary: String) -> Rendered {
        let mut files = vec![
            (format!("{name}.svg"), d.svg),
            (format!("{name}.csv"), d.csv),
            (format!("{name}.md"), d.caption),
        ];
        files.extend(d.extra);
        Rendered { files, summary }
    }
}

/// A scene that could not be drawn or judged.
#[derive(Debug, thiserror::Error)]
#[error("{scene}: {msg}")]
pub struct SceneError {
    pub scene: &'static str,
    pub msg: String,
}

impl SceneError {
    pub fn new(scene: &'static str, msg: impl std::fmt::Display) -> SceneError {
        SceneError {
            scene,
            msg: msg.to_string(),
        }
    }
}

/// A figure or the claims table.
pub trait Scene: std::fmt::Debug + Send + Sync {
    /// The key of its section in `pipeline.toml` and the stem of its files.
    fn name(&self) -> &'static str;
    /// Its settings as canonical TOML (field order of the struct; part of the plot key).
    fn section(&self) -> String;
    /// What it needs, in the order `render` receives it.
    fn needs(&self, ctx: &Context) -> Vec<Need>;
    /// The claims table judges the needs of every other selected scene that have a
    /// `source` besides its own needs (`render`'s inputs are those, in the scenes' order,
    /// then its own needs), in the `verify` stage.
    fn judges(&self) -> bool {
        false
    }
    /// The seeds of networks this scene alone judges (an out-of-sample set), which no other
    /// such set may share (`Profile::validate`); none for a scene on the profile's seeds.
    fn own_seeds(&self) -> &[u64] {
        &[]
    }
    /// Draw or judge; `out` is the artifact's directory, where a drawing that writes its own
    /// file puts it (the returned files are written there too).
    fn render(&self, inputs: &[Input], out: &Path) -> Result<Rendered, SceneError>;
}

/// A kind of scene: its name and how its section of `pipeline.toml` becomes one.
pub struct Kind {
    pub name: &'static str,
    /// Parse and validate the section (`at`: its key, for errors).
    pub parse: fn(&toml::Value, &Context, &str) -> Result<Box<dyn Scene>, Refusal>,
    /// Whether its section takes `midpoints = m`, the resolution of its series' networks
    /// ([`resolution::AtMidpoints`]); a scene that sets its own resolutions (Fig. 9) or
    /// reads no ensemble series (the network picture, the benchmarks) does not.
    pub resolved: bool,
    /// The sources of the claims its series are judged as (each [`Need::judged_as`] of its
    /// needs): the claims table names the files of those series by this scene's name.
    pub reads: &'static [Source],
}

/// Every figure, in drawing order. The claims table is `claims::Claims`, built from the
/// profile's `verify` section.
pub const REGISTRY: &[Kind] = &[
    fig1::KIND,
    fig2::KIND,
    fig3::KIND,
    fig4::KIND,
    fig5::KIND,
    fig6::KIND,
    fig7::KIND,
    fig8::KIND,
    fig9::KIND,
    fig10::KIND,
    out_of_sample::onsets::KIND,
    out_of_sample::curves::KIND,
];

/// The name of the claims table, selectable like a figure.
pub const CLAIMS: &str = claims::NAME;

/// The scenes that write a table (`NAME.md` with its own heading) and no drawing.
pub const TABLES: &[&str] = &[
    CLAIMS,
    out_of_sample::onsets::KIND.name,
    out_of_sample::curves::KIND.name,
];

/// The name of the figure that draws `source` (the first of the registry that reads it),
/// the stem of the files the claims table cites; the claims table's own for the sources no
/// figure draws (its mirrored and seed-pair runs).
pub fn figure_of(source: Source) -> &'static str {
    REGISTRY
        .iter()
        .find(|k| k.reads.contains(&source))
        .map_or(CLAIMS, |k| k.name)
}

/// The names of the registered figures.
pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|k| k.name).collect()
}

/// Parse one section with the typed settings of its kind: serde, unknown keys refused.
pub fn typed<T: serde::de::DeserializeOwned>(v: &toml::Value, at: &str) -> Result<T, Refusal> {
    v.clone().try_into().map_err(|e: toml::de::Error| {
        check::refuse(
            at.to_string(),
            "this figure's keys, each of its type",
            e.message(),
        )
    })
}

/// Canonical TOML of a scene's settings (the field order of its struct).
pub fn canonical<T: Serialize>(v: &T) -> String {
    #[derive(Serialize)]
    struct Wrap<'a, T: Serialize> {
        p: &'a T,
    }
    toml::to_string(&Wrap { p: v }).expect("typed settings serialize to TOML")
}

/// The label of a benchmark or stability artifact of one column (`kappa`) of Fig. 6 or 8:
/// the label of the whole figure's (`all`: the network and the solvers) and the kappa.
pub fn column_label(all: &str, kappa: f64) -> String {
    format!("{all} kappa={kappa:e}")
}

/// The label of the whole figure's artifact from one of its columns' (`column_label`).
pub fn of_all_kappas(column: &str) -> &str {
    column.rsplit_once(" kappa=").map_or(column, |(all, _)| all)
}
