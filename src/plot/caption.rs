//! What a caption says of the points drawn: the labels of their curves, and the networks
//! they are means over, each set named once.

use super::builder::Point;
use crate::collapse::SeriesMeta;

pub(crate) fn kappa_label(k: f64) -> String {
    format!("kappa = {k:.0e}")
}

pub(crate) fn density_label(m: &SeriesMeta) -> String {
    format!("L/l_c = {}", m.target_density)
}

/// The networks of a role's points, one clause per box, seed set and set of densities:
/// "W = 7, L = 2, L/l_c = 9, 13 (measured 9.04, 13.04), seeds 1-8", and where the
/// discretization is not the paper's (one midpoint per segment) ", at 1, 2 and 4 midpoints
/// per inter-crosslink segment". Densities and midpoints in the order the points come.
pub(crate) fn networks(points: &[&Point]) -> String {
    type Box = (f64, f64, Vec<u64>);
    // The densities (target, measured) of each box, seed set and discretization.
    let mut by_midpoints: Vec<(Box, u32, Vec<(f64, f64)>)> = Vec::new();
    for p in points {
        let m = p.meta;
        let key = (m.width, m.length, m.seeds.clone());
        let density = (m.target_density, m.measured_density);
        match by_midpoints
            .iter_mut()
            .find(|(k, mid, _)| *k == key && *mid == m.midpoints)
        {
            Some((_, _, d)) if d.contains(&density) => {}
            Some((_, _, d)) => d.push(density),
            None => by_midpoints.push((key, m.midpoints, vec![density])),
        }
    }
    // The same networks at several discretizations: one clause.
    let mut clauses: Vec<(Box, Vec<(f64, f64)>, Vec<u32>)> = Vec::new();
    for (key, mid, d) in by_midpoints {
        // The same densities in any order (as sets: each list holds a density once).
        let same = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.len() == b.len() && a.iter().all(|x| b.contains(x))
        };
        match clauses
            .iter_mut()
            .find(|(k, dd, _)| *k == key && same(dd, &d))
        {
            Some((_, _, mids)) => mids.push(mid),
            None => clauses.push((key, d, vec![mid])),
        }
    }
    clauses
        .iter()
        .map(|((width, length, seeds), densities, mids)| {
            let list = |v: Vec<String>| v.join(", ");
            let targets = list(densities.iter().map(|d| d.0.to_string()).collect());
            let measured = list(densities.iter().map(|d| format!("{:.2}", d.1)).collect());
            let resolution = match mids.as_slice() {
                [1] => String::new(),
                [m] => format!(", {m} midpoints per inter-crosslink segment"),
                _ => {
                    let names: Vec<String> = mids.iter().map(u32::to_string).collect();
                    let (last, rest) = names.split_last().expect("two or more");
                    format!(
                        ", at {} and {last} midpoints per inter-crosslink segment",
                        rest.join(", ")
                    )
                }
            };
            format!(
                "W = {width}, L = {length}, L/l_c = {targets} (measured {measured}), {}{resolution}",
                seed_list(seeds)
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// "seed 3", "seeds 1, 2", "seeds 1-8" (three or more consecutive), "seeds 1-4, 7".
fn seed_list(seeds: &[u64]) -> String {
    if let [one] = seeds {
        return format!("seed {one}");
    }
    let mut runs: Vec<(u64, u64)> = Vec::new();
    for &s in seeds {
        match runs.last_mut() {
            Some((_, end)) if s == *end + 1 => *end = s,
            _ => runs.push((s, s)),
        }
    }
    let parts: Vec<String> = runs
        .iter()
        .flat_map(|&(a, b)| match b - a {
            0 => vec![a.to_string()],
            1 => vec![a.to_string(), b.to_string()],
            _ => vec![format!("{a}-{b}")],
        })
        .collect();
    format!("seeds {}", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collapse::SeriesMeta;
    use crate::plot::builder::tests as fixtures;

    /// Every network is named once: one clause per box and seed set, its densities in
    /// order; the same networks at several discretizations in one clause.
    #[test]
    fn a_caption_names_each_set_of_networks_once() {
        let at = |density: f64, seeds: Vec<u64>, midpoints: u32, kappa: f64| SeriesMeta {
            target_density: density,
            measured_density: density + 0.031,
            seeds,
            midpoints,
            kappa,
            ..fixtures::meta()
        };
        let metas = [
            at(9.0, (1..=8).collect(), 1, 1e-3),
            at(9.0, (1..=8).collect(), 1, 1e-5),
            at(13.0, (1..=8).collect(), 1, 1e-3),
            at(30.0, vec![1, 2, 3, 4], 1, 1e-3),
            at(40.0, vec![1, 2, 3, 4], 1, 1e-3),
            at(13.0, vec![1, 2, 5], 1, 1e-3),
            at(13.0, vec![7], 2, 1e-3),
            at(13.0, vec![7], 4, 1e-3),
        ];
        let (nets, r) = (fixtures::networks(), fixtures::rows(&fixtures::networks()));
        let points: Vec<Point> = metas
            .iter()
            .map(|m| Point {
                meta: m,
                rows: &r,
                networks: &nets,
                runs: &[],
            })
            .collect();
        let all: Vec<&Point> = points.iter().collect();
        assert_eq!(
            networks(&all),
            "W = 3, L = 1, L/l_c = 9, 13 (measured 9.03, 13.03), seeds 1-8; \
             W = 3, L = 1, L/l_c = 30, 40 (measured 30.03, 40.03), seeds 1-4; \
             W = 3, L = 1, L/l_c = 13 (measured 13.03), seeds 1, 2, 5; \
             W = 3, L = 1, L/l_c = 13 (measured 13.03), seed 7, at 2 and 4 midpoints per \
             inter-crosslink segment"
        );
        assert_eq!(
            networks(&all[6..7]),
            "W = 3, L = 1, L/l_c = 13 (measured 13.03), seed 7, 2 midpoints per inter-crosslink segment"
        );
        assert_eq!(seed_list(&[1, 2, 3, 7, 8, 10]), "seeds 1-3, 7, 8, 10");
    }
}
