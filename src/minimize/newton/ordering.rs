//! A fill-reducing ordering from the node coordinates: nested dissection by recursive
//! coordinate bisection, to set against faer's AMD (`mikado bench --only ordering`).
//!
//! A region (a set of unknowns) is split at the median of its longer coordinate extent; the
//! unknowns of the lower half coupled to the upper half (through any Hessian entry, the
//! periodic seam included) form the separator. The order is: the lower half without the
//! separator, the upper half (each ordered the same way, recursively), then the separator,
//! so that eliminating either half creates no fill in the other. Regions of at most
//! `LEAF` unknowns keep their order.

use crate::minimize::HessianPattern;

/// Regions this small are not split further.
const LEAF: usize = 64;

/// The symmetric adjacency of the pattern (every off-diagonal entry, both ways).
fn adjacency(pat: &HessianPattern) -> Vec<Vec<usize>> {
    let mut adj = vec![Vec::new(); pat.n];
    for j in 0..pat.n {
        for &i in &pat.row_idx[pat.col_ptr[j]..pat.col_ptr[j + 1]] {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
    }
    adj
}

/// The nested-dissection order of the unknowns of `pat`, with `coords[i]` the position of
/// unknown i: `order[k]` is the unknown eliminated k-th.
pub fn nested_dissection(pat: &HessianPattern, coords: &[[f64; 2]]) -> Vec<usize> {
    assert_eq!(coords.len(), pat.n, "one position per unknown");
    let adj = adjacency(pat);
    let mut side = vec![u8::MAX; pat.n];
    let mut order = Vec::with_capacity(pat.n);
    let mut stack: Vec<(Vec<usize>, bool)> = vec![((0..pat.n).collect(), false)];
    // An explicit stack in place of recursion: (region, already split) entries; a split
    // region pushes its separator (done), the upper half, then the lower half.
    while let Some((region, done)) = stack.pop() {
        if done || region.len() <= LEAF {
            order.extend(region);
            continue;
        }
        let extent = |a: usize| {
            let (lo, hi) = region
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &i| {
                    (l.min(coords[i][a]), h.max(coords[i][a]))
                });
            hi - lo
        };
        let axis = if extent(0) >= extent(1) { 0 } else { 1 };
        let mut sorted = region;
        sorted.sort_by(|&a, &b| coords[a][axis].total_cmp(&coords[b][axis]).then(a.cmp(&b)));
        let half = sorted.len() / 2;
        for (k, &i) in sorted.iter().enumerate() {
            side[i] = u8::from(k >= half);
        }
        let (mut lower, mut sep) = (Vec::new(), Vec::new());
        for &i in &sorted[..half] {
            if adj[i].iter().any(|&j| side[j] == 1) {
                sep.push(i);
            } else {
                lower.push(i);
            }
        }
        let upper = sorted[half..].to_vec();
        for &i in &sorted {
            side[i] = u8::MAX;
        }
        stack.push((sep, true));
        stack.push((upper, false));
        stack.push((lower, false));
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5-point Laplacian pattern of an m x m grid (lower triangle) and its coordinates.
    fn grid(m: usize) -> (HessianPattern, Vec<[f64; 2]>) {
        let n = m * m;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for j in 0..n {
            let mut rows = vec![j];
            if j % m + 1 < m {
                rows.push(j + 1);
            }
            if j + m < n {
                rows.push(j + m);
            }
            row_idx.extend(rows);
            col_ptr.push(row_idx.len());
        }
        let coords = (0..n).map(|i| [(i % m) as f64, (i / m) as f64]).collect();
        (
            HessianPattern {
                n,
                col_ptr,
                row_idx,
            },
            coords,
        )
    }

    #[test]
    fn the_order_is_a_permutation_and_no_unknown_follows_a_neighbour_across_a_separator() {
        let (pat, coords) = grid(40);
        let order = nested_dissection(&pat, &coords);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..pat.n).collect::<Vec<_>>());
        // The last separator (the top-level one) splits the grid: removing it leaves no
        // edge between the unknowns ordered before the upper half and those after.
        let pos: Vec<usize> = {
            let mut p = vec![0; pat.n];
            for (k, &i) in order.iter().enumerate() {
                p[i] = k;
            }
            p
        };
        // The top-level cut is at x = 19.5: the separator is the column x = 19 (40
        // unknowns), ordered last; the lower half without it (760) comes first.
        let sep_start = pat.n - 40;
        let adj = adjacency(&pat);
        let half = pat.n / 2 - 40;
        for i in 0..pat.n {
            for &j in &adj[i] {
                let (a, b) = (pos[i].min(pos[j]), pos[i].max(pos[j]));
                assert!(
                    !(a < half && b >= half && b < sep_start && a < sep_start),
                    "{i} and {j} are coupled across the top-level separator"
                );
            }
        }
    }
}
