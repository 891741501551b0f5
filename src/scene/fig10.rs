//! Fig. 10 (beyond the paper): the paper's two sizes. The paper simulated W = 7 with L = 1
//! and L = 2; the profile runs L = 2. This scene runs one density at both, at equal bending
//! stiffness kappa/(mu L^2), draws them side by side, says at which strains each observable
//! moves with W/L beyond its errors, and judges the claims these series can test at each
//! size.
//!
//! Why equal kappa/(mu L^2): Eqs. 1 and 2 with every length scaled by s (mu fixed) give the
//! same energy at kappa s^2, so an L = 1 network at kappa is an L = 2 network at 4 kappa in
//! a box twice as wide, with stresses halved (an energy per area). Its dimensionless
//! observables (the stresses over G_AFF, -sigma_N/sigma_S, B) then differ from the L = 2
//! network's by W/L alone. At equal kappa the comparison would also change the stiffness
//! fourfold.

use super::check::{declared, density, has_repeats, kappas, positive, refuse};
use super::load::networks_csv;
use super::{
    load, typed, Context, Direction, Input, Kind, Need, Point, Refusal, Rendered, Scene,
    SceneError, Seeds, What, Window,
};
use crate::plot::builder::Point as Drawn;
use crate::plot::fig10::{self as draw, size_label, stiffness_label};
use crate::verify::{self, sizes, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const KIND: Kind = Kind {
    name: "fig10",
    parse,
    resolved: false,
    reads: &[],
};

/// The sources the claims read these series as: Fig. 2's (sigma_S and sigma_N against
/// gamma by kappa) and Fig. 5's (-sigma_N/sigma_S against gamma by kappa).
const JUDGED_AS: [Source; 2] = [Source::Stresses, Source::Ratio];

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fig10 {
    /// The date the comparison and its reading were declared, before the networks of the
    /// second size were computed.
    pub declared: String,
    pub density: f64,
    /// The bending stiffnesses at the profile's length; the second size runs each at
    /// kappa (other_length / length)^2, the same kappa/(mu L^2).
    pub kappas: Vec<f64>,
    /// The second filament length (the first is the profile's), in the profile's box.
    pub other_length: f64,
    /// The networks of each size (the same seeds give other networks at the other length).
    pub seeds: Vec<u64>,
    /// The profile's length and width (from the profile, not the section).
    #[serde(skip_deserializing, default)]
    pub length: f64,
    #[serde(skip_deserializing, default)]
    pub width: f64,
}

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    let mut x: Fig10 = typed(v, at)?;
    x.length = ctx.length;
    x.width = ctx.width;
    declared(at, &x.declared)?;
    density(format!("{at}.density"), x.density)?;
    kappas(format!("{at}.kappas"), &x.kappas, ctx)?;
    positive(format!("{at}.other_length"), x.other_length)?;
    if x.other_length == ctx.length || x.other_length >= ctx.width {
        return Err(refuse(
            format!("{at}.other_length"),
            &format!(
                "a filament length other than the profile's ({}) and below its width ({})",
                ctx.length, ctx.width
            ),
            x.other_length,
        ));
    }
    let scaled: Vec<f64> = x.kappas.iter().map(|&k| x.scaled(k)).collect();
    kappas(
        format!("{at}.kappas (scaled to other_length)"),
        &scaled,
        ctx,
    )?;
    if x.seeds.len() < 2 || has_repeats(&x.seeds) {
        return Err(refuse(
            format!("{at}.seeds"),
            "at least 2 distinct seeds (each size's spread is a standard error)",
            &x.seeds,
        ));
    }
    Ok(Box::new(x))
}

impl Fig10 {
    /// The kappa of the second size with the same kappa/(mu L^2) as `kappa` at the first.
    fn scaled(&self, kappa: f64) -> f64 {
        kappa * (self.other_length / self.length).powi(2)
    }

    fn need(&self, length: f64, kappa: f64) -> Need {
        Need {
            role: "size",
            density: self.density,
            kappa,
            source: None,
            what: What::Series(Point {
                length,
                density: self.density,
                kappa,
                window: Window::Full,
                direction: Direction::Pair,
                seeds: Seeds::These(self.seeds.clone()),
                midpoints: None,
            }),
        }
    }
}

impl Scene for Fig10 {
    named_by_kind!();
    /// Per kappa: the profile's length, then the other.
    fn needs(&self, _: &Context) -> Vec<Need> {
        self.kappas
            .iter()
            .flat_map(|&k| {
                [
                    self.need(self.length, k),
                    self.need(self.other_length, self.scaled(k)),
                ]
            })
            .collect()
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let loaded = load::all(KIND.name, inputs)?;
        let points = load::points(&loaded);
        let pairs: Vec<(Drawn, Drawn)> = points.chunks(2).map(|p| (p[0], p[1])).collect();
        let mut d = draw::fig10(&pairs).map_err(err)?;
        let (la, lb) = match pairs.first() {
            Some((a, b)) => (size_label(a), size_label(b)),
            None => return Err(err("no kappa")),
        };

        // Every observable at every strain, size against size.
        let series = |i: usize, source: Source| verify::Series {
            source,
            key: inputs[i].key,
            meta: &loaded[i].meta,
            rows: &loaded[i].rows,
            networks: &loaded[i].networks,
            levels: None,
        };
        let mut moves = Vec::new();
        for (k, (a, _)) in pairs.iter().enumerate() {
            let label = stiffness_label(a);
            let m = sizes::moves(
                &series(2 * k, Source::Stresses),
                &series(2 * k + 1, Source::Stresses),
            );
            moves.extend(m.into_iter().map(|m| (label.clone(), m)));
        }

        // The claims at each size, on that size's series alone.
        let at = |size: usize| -> Vec<verify::Series> {
            (0..pairs.len())
                .flat_map(|k| JUDGED_AS.map(|s| series(2 * k + size, s)))
                .collect()
        };
        let first = verify::evaluate(&at(0), super::figure_of);
        let second = verify::evaluate(&at(1), super::figure_of);
        let mut claims = sizes::at_two_sizes(first, second, &la, &lb);
        let networks = format!("{}_networks.csv", KIND.name);
        for c in &mut claims {
            c.sources = networks.clone();
        }
        let intro = format!(
            "# The claims at both of the paper's sizes: {la} and {lb}\n\nThe paper simulated W = 7 with L = 1 and L = 2; the paper profile runs L = 2. Here L/l_c = {} at {la} (L = {}) and {lb} (L = {}), at equal bending stiffness kappa/(mu L^2) ({}), seeds {:?} at each size, each network sheared by +gamma and by -gamma and symmetrized. Declared in `pipeline.toml` on {} with this reading, before the networks at L = {} were computed. The series are read as Fig. 2's (sigma_S and sigma_N by kappa) and Fig. 5's (-sigma_N/sigma_S by kappa) at this density; the claims they cannot test are left out. Each row at {la} is followed by the same reading at {lb}; both say whether the verdict is the same. The thresholds are those of `claims.md`. `{networks}` holds every network's own steps.\n\n## Where the curves move with W/L\n\nAt every strain both sizes have, each observable's means are compared by Welch's test: a value moves where |t| exceeds Student's critical value for Welch's degrees of freedom at the coverage of {} normal standard errors. Every value is in `fig10_moves.csv`.\n\n{}\n## The claims",
            self.density,
            self.length,
            self.other_length,
            pairs
                .iter()
                .map(|(a, _)| stiffness_label(a).replace("kappa/(mu L^2) = ", ""))
                .collect::<Vec<_>>()
                .join(", "),
            self.seeds,
            self.declared,
            self.other_length,
            verify::RESOLVE_SE,
            sizes::moves_md(&moves, &la, &lb),
        );
        let moved = moves.iter().filter(|m| m.1.moves).count();
        let changed = claims
            .chunks(2)
            .filter(|p| p.len() == 2 && p[0].verdict != p[1].verdict)
            .count();
        d.extra.extend([
            (
                format!("{}_claims.md", KIND.name),
                verify::table_md(&intro, &claims),
            ),
            (
                format!("{}_claims.csv", KIND.name),
                verify::claims_csv(&claims).map_err(err)?,
            ),
            (format!("{}_moves.csv", KIND.name), sizes::moves_csv(&moves)),
            (networks, networks_csv(&loaded).map_err(err)?),
        ]);
        Ok(Rendered::figure(
            KIND.name,
            d,
            format!(
                "{} kappa at two sizes: {moved} of {} values move with W/L, {changed} of {} verdicts change",
                pairs.len(),
                moves.len(),
                claims.len() / 2
            ),
        ))
    }
}

fn err(e: impl std::fmt::Display) -> SceneError {
    SceneError::new(KIND.name, e)
}
