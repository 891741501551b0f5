//! What the out-of-sample sets share: a point of a set, the table writer and the seed range
//! of the table's intro.

use super::super::claims::two_level_series;
use super::super::load::networks_csv;
use super::super::{
    load_series, Context, Direction, Input, Need, Point, Rendered, SceneError, Seeds, What, Window,
};
use crate::verify::{self, Source};

/// The fewest networks per point: a standard error from fewer means little.
pub const MIN_SEEDS: usize = 3;

/// One point of a set: a +/- gamma series and where the claims read it.
pub(crate) struct SetPoint {
    pub density: f64,
    pub kappa: f64,
    /// The window's last strain (None: the whole grid).
    pub until: Option<f64>,
    pub seeds: Vec<u64>,
    pub sources: Vec<Source>,
}

impl SetPoint {
    /// Its series. No `source`: the profile's claims table never reads these networks.
    pub fn need(&self, role: &'static str, length: f64) -> Need {
        Need {
            role,
            density: self.density,
            kappa: self.kappa,
            source: None,
            what: What::Series(Point {
                length,
                density: self.density,
                kappa: self.kappa,
                window: self.until.map_or(Window::Full, Window::Until),
                direction: Direction::Pair,
                seeds: Seeds::These(self.seeds.clone()),
                midpoints: None,
            }),
        }
    }
}

/// The set's needs: each point's series, in the order of `points`, then, where the profile
/// judges its claims by the two-level correction (`verify.correction`), each corrected
/// point's correction: the same point at the finer resolution on its last seeds.
pub(crate) fn set_needs(
    points: &[SetPoint],
    role: &'static str,
    length: f64,
    ctx: &Context,
) -> Vec<Need> {
    let mut needs: Vec<Need> = points.iter().map(|p| p.need(role, length)).collect();
    if let Some(c) = &ctx.correction {
        let corrections: Vec<Need> = points
            .iter()
            .zip(&needs)
            .filter_map(|(p, n)| c.of(n, &p.seeds))
            .collect();
        needs.extend(corrections);
    }
    needs
}

/// The loaded points of a set, each read as each of its sources.
fn as_series<'a>(
    v: &'a [(&'a Vec<Source>, &'a str, crate::scene::Loaded)],
) -> Vec<verify::Series<'a>> {
    v.iter()
        .flat_map(|(sources, key, l)| {
            sources.iter().map(move |&source| verify::Series {
                source,
                key,
                meta: &l.meta,
                rows: &l.rows,
                networks: &l.networks,
                levels: None,
            })
        })
        .collect()
}

/// Judge `claims` on the set's series alone and write its table: `intro` is given the name
/// of the per-network file. Inputs beyond the points' own are their two-level corrections
/// (`set_needs`): the claims are then judged on the corrected points too, each row followed
/// by its converged one.
pub(crate) fn judged_table(
    name: &'static str,
    claims: &[u32],
    intro: impl Fn(&str) -> String,
    points: &[SetPoint],
    inputs: &[Input],
) -> Result<Rendered, SceneError> {
    let err = |e: String| SceneError::new(name, e);
    let mut loaded = Vec::new();
    for (i, p) in inputs.iter().zip(points) {
        let l = load_series(i.dir).map_err(|e| err(e.to_string()))?;
        loaded.push((&p.sources, i.key, l));
    }
    // The corrections, each read as the sources of the point it corrects.
    let mut finer = Vec::new();
    for i in &inputs[points.len().min(inputs.len())..] {
        let l = load_series(i.dir).map_err(|e| err(e.to_string()))?;
        // The point it corrects: the same point (density, kappa, window) on seeds of its own.
        let corrects = |p: &SetPoint| match &i.need.what {
            What::Series(pt) => {
                pt.density == p.density
                    && pt.kappa == p.kappa
                    && pt.window == p.until.map_or(Window::Full, Window::Until)
                    && l.meta.seeds.iter().all(|s| p.seeds.contains(s))
            }
            _ => false,
        };
        let Some(p) = points.iter().find(|p| corrects(p)) else {
            return Err(err(format!(
                "{}: the correction of no point of the set",
                i.label
            )));
        };
        finer.push((&p.sources, i.key, l));
    }
    let series = as_series(&loaded);
    let fine_series = as_series(&finer);
    let model = verify::evaluate(&series, super::super::figure_of);
    let all = if fine_series.is_empty() {
        model
    } else {
        let corrected = two_level_series(&series, &fine_series).map_err(|e| err(e.to_string()))?;
        let set: Vec<verify::Series> = corrected
            .iter()
            .map(|(source, key, k)| k.series(*source, key))
            .collect();
        let networks = finer
            .iter()
            .map(|f| f.2.meta.seeds.len())
            .max()
            .unwrap_or(0);
        let left_out = loaded.len() - finer.len();
        verify::at_two_levels(
            model,
            verify::evaluate(&set, super::super::figure_of),
            networks,
            &if left_out == 0 {
                String::new()
            } else {
                format!("{left_out} points without a correction left out")
            },
        )
    };
    let mut judged: Vec<verify::Claim> =
        all.into_iter().filter(|c| claims.contains(&c.id)).collect();
    let sources = format!("{name}_networks.csv");
    for c in &mut judged {
        c.sources = sources.clone();
    }
    let networks = networks_csv(loaded.iter().chain(&finer).map(|(_, _, l)| l))
        .map_err(|e| err(e.to_string()))?;
    let files = vec![
        (
            format!("{name}.md"),
            verify::table_md(&intro(&sources), &judged),
        ),
        (
            format!("{name}.csv"),
            verify::claims_csv(&judged).map_err(|e| err(e.to_string()))?,
        ),
        (sources, networks),
    ];
    let count = |v: verify::Verdict| judged.iter().filter(|c| c.verdict == v).count();
    Ok(Rendered {
        files,
        summary: format!(
            "{} readings out of sample: {} pass, {} fail, {} not resolved, {} not tested",
            judged.len(),
            count(verify::Verdict::Pass),
            count(verify::Verdict::Fail),
            count(verify::Verdict::NotResolved),
            count(verify::Verdict::NotTested)
        ),
    })
}

/// "101 to 164" for consecutive seeds, else the list.
pub(crate) fn seed_range(seeds: &[u64]) -> String {
    let consecutive = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if consecutive && seeds.len() > 2 => format!("{a} to {b}"),
        _ => format!("{seeds:?}"),
    }
}
