//! Tests of the generator: cell list against all pairs, density, isotropy, pruning
//! invariants, merging, determinism.

use super::*;
use std::collections::{BTreeMap, BTreeSet, VecDeque};

fn params(width: f64, density: f64, seed: u64) -> GenerateParams {
    GenerateParams {
        width,
        length: 1.0,
        density,
        seed,
        midpoints: 1,
        merge_tolerance: 5e-5,
    }
}

#[test]
fn cell_list_finds_exactly_the_all_pairs_crossings() {
    // Narrow boxes make many crossings through the periodic edge; W = 1.5 has one cell column.
    for (w, density, seed) in [(3.0, 8.0, 1), (2.2, 12.0, 2), (1.5, 10.0, 3), (4.0, 6.0, 4)] {
        let p = params(w, density, seed);
        let (rods, crossings, _) = deposit(&p);
        let mut grid: Vec<(u32, u32, u64, u64)> = crossings
            .iter()
            .map(|c| (c.i, c.j, c.si.to_bits(), c.sj.to_bits()))
            .collect();
        let mut all: Vec<(u32, u32, u64, u64)> = crossings_all_pairs(&rods, w)
            .into_iter()
            .map(|(i, j, si, sj)| (i, j, si.to_bits(), sj.to_bits()))
            .collect();
        grid.sort_unstable();
        all.sort_unstable();
        assert!(!all.is_empty());
        let periodic = crossings.iter().filter(|c| {
            let (a, b) = (&rods[c.i as usize], &rods[c.j as usize]);
            (a.start.x - b.start.x).abs() > 0.5 * w
        });
        assert!(
            periodic.count() > 0,
            "the case W = {w} should cross the periodic edge"
        );
        assert_eq!(grid, all, "W = {w}, seed {seed}");
    }
}

/// Angle in [0, pi) of each kept filament, from its first segment.
fn filament_angles(net: &Network) -> Vec<f64> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for s in &net.segments {
        if seen.insert(s.filament) {
            let v = net.ref_vector(s.a, s.b, s.shift);
            out.push(v.y.atan2(v.x).rem_euclid(PI));
        }
    }
    out
}

#[test]
fn density_reaches_target_and_orientations_are_isotropic() {
    let target = 15.0;
    let mut angles = Vec::new();
    for seed in 1..=20 {
        let (net, r) = generate(&params(7.0, target, seed)).unwrap();
        // One filament adds about target * L / total_length to L/l_c; allow three.
        let total_len = 2.0 * r.crossings as f64 / r.measured_density;
        let one = target / total_len;
        assert!(
            r.measured_density >= target,
            "seed {seed}: {}",
            r.measured_density
        );
        assert!(
            r.measured_density - target < 3.0 * one,
            "seed {seed}: overshoot {}",
            r.measured_density - target
        );
        assert!((r.l_c - 1.0 / r.measured_density).abs() < 1e-15);
        angles.extend(filament_angles(&net));
    }
    // Axial Rayleigh test: for uniform angles 2 n |mean exp(2 i theta)|^2 is chi^2 with 2
    // degrees of freedom; 13.8 is its 0.1% quantile.
    let n = angles.len() as f64;
    let c: f64 = angles.iter().map(|t| (2.0 * t).cos()).sum::<f64>() / n;
    let s: f64 = angles.iter().map(|t| (2.0 * t).sin()).sum::<f64>() / n;
    let stat = 2.0 * n * (c * c + s * s);
    assert!(stat < 13.8, "Rayleigh statistic {stat} over {n} filaments");
    // Kolmogorov-Smirnov against uniform on [0, pi): sqrt(n) D < 1.95 at the 0.1% level.
    angles.sort_by(f64::total_cmp);
    let d = angles
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let f = t / PI;
            (f - k as f64 / n).abs().max(((k + 1) as f64 / n - f).abs())
        })
        .fold(0.0, f64::max);
    assert!(n.sqrt() * d < 1.95, "KS statistic {}", n.sqrt() * d);
}

/// Check the pruning invariants on a network: no dangling ends, and every node connected to
/// both plates.
fn check_pruned(net: &Network) {
    // Per node: the filaments through it and its neighbours along each.
    let mut along: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    let mut filaments: Vec<BTreeSet<u32>> = vec![BTreeSet::new(); net.nodes.len()];
    for s in &net.segments {
        for n in [s.a, s.b] {
            *along.entry((n, s.filament)).or_default() += 1;
            filaments[n as usize].insert(s.filament);
        }
    }
    for (i, node) in net.nodes.iter().enumerate() {
        let i = i as u32;
        if node.role != Role::Free {
            continue;
        }
        let fs = &filaments[i as usize];
        assert!(!fs.is_empty(), "node {i} is on no filament");
        // A node on one filament only is a midpoint or an interior point: it needs a
        // neighbour on both sides along that filament.
        if fs.len() == 1 {
            let f = *fs.iter().next().unwrap();
            assert_eq!(
                along[&(i, f)],
                2,
                "node {i} is a dangling end of filament {f}"
            );
        }
        // A filament may end at a crosslink (an anchor), but then some filament goes on.
        let degree: u32 = fs.iter().map(|f| along[&(i, *f)]).sum();
        assert!(degree >= 2, "free node {i} has degree {degree}");
    }
    let mut adj = vec![Vec::new(); net.nodes.len()];
    for s in &net.segments {
        adj[s.a as usize].push(s.b);
        adj[s.b as usize].push(s.a);
    }
    for plate in [Role::Bottom, Role::Top] {
        let mut seen = vec![false; net.nodes.len()];
        let mut queue: VecDeque<u32> = (0..net.nodes.len() as u32)
            .filter(|&i| net.nodes[i as usize].role == plate)
            .collect();
        queue.iter().for_each(|&i| seen[i as usize] = true);
        while let Some(i) = queue.pop_front() {
            for &j in &adj[i as usize] {
                if !seen[j as usize] {
                    seen[j as usize] = true;
                    queue.push_back(j);
                }
            }
        }
        assert!(
            seen.iter().all(|s| *s),
            "some node is not connected to the {plate:?} plate"
        );
    }
}

#[test]
fn pruning_leaves_no_dangling_ends_and_only_plate_to_plate_pieces() {
    // Sparse networks have a lot to prune; dense ones little.
    let mut removed = (0, 0);
    for (w, density, seed) in [(5.0, 3.0, 1), (5.0, 4.0, 2), (4.0, 6.0, 3), (7.0, 15.0, 4)] {
        let (net, r) = match generate(&params(w, density, seed)) {
            // Pruned to nothing: refused as empty (tested below).
            Err(GenerateError::Empty { .. }) => continue,
            other => other.unwrap(),
        };
        assert!(net.validate().is_ok());
        check_pruned(&net);
        assert_eq!(
            r.filaments_kept + r.filaments_removed_dangling + r.filaments_removed_disconnected,
            r.filaments_deposited
        );
        removed.0 += r.filaments_removed_dangling;
        removed.1 += r.filaments_removed_disconnected;
    }
    assert!(
        removed.0 > 0 && removed.1 > 0,
        "the sparse cases must exercise both prunings: {removed:?}"
    );
}

#[test]
fn reference_state_is_consistent_with_rest_lengths_and_angles() {
    let (net, r) = generate(&params(4.0, 40.0, 5)).unwrap();
    assert!(r.merges > 0, "this case should merge some anchors");
    for s in &net.segments {
        let l = net.ref_vector(s.a, s.b, s.shift).length();
        assert_eq!(l, s.rest_length);
        assert!(l < 1.0);
    }
    let mut kinked = 0;
    for b in &net.bends {
        let theta = net.ref_angle(b);
        if b.rest_angle != 0.0 {
            kinked += 1;
            assert_eq!(theta, b.rest_angle);
        } else {
            assert!(
                theta.abs() < 1e-9,
                "an unmerged bend is straight, got {theta}"
            );
        }
    }
    assert!(kinked > 0);
    assert!(
        net.shortest_segment() > 0.4 * 5e-5,
        "merging bounds the shortest segment"
    );
}

#[test]
fn merging_touches_under_one_percent_of_crosslinks_at_density_60() {
    let (_, r) = generate(&params(5.0, 60.0, 1)).unwrap();
    let frac = r.merges as f64 / r.crossings as f64;
    assert!(frac < 0.01, "merged {frac}");
    assert!(r.merges > 0);
}

#[test]
fn midpoints_split_each_inter_crosslink_segment_equally() {
    for m in [0u32, 1, 3] {
        let mut p = params(3.0, 10.0, 2);
        p.midpoints = m;
        let (net, _) = generate(&p).unwrap();
        let mut p0 = p.clone();
        p0.midpoints = 0;
        let (net0, _) = generate(&p0).unwrap();
        assert_eq!(net.segments.len(), net0.segments.len() * (m as usize + 1));
        // Each anchor-to-anchor segment is cut into m + 1 pieces of equal length.
        for (k, s0) in net0.segments.iter().enumerate() {
            let parts = &net.segments[k * (m as usize + 1)..(k + 1) * (m as usize + 1)];
            let sum: f64 = parts.iter().map(|s| s.rest_length).sum();
            assert!((sum - s0.rest_length).abs() < 1e-12 * (1.0 + s0.rest_length));
        }
    }
}

#[test]
fn bad_parameters_are_refused_with_the_key() {
    let ok = params(7.0, 15.0, 1);
    let cases: Vec<(GenerateParams, &str)> = vec![
        (
            GenerateParams {
                width: 0.0,
                ..ok.clone()
            },
            "width",
        ),
        (
            GenerateParams {
                width: f64::NAN,
                ..ok.clone()
            },
            "width",
        ),
        (
            GenerateParams {
                length: -1.0,
                ..ok.clone()
            },
            "length",
        ),
        (
            GenerateParams {
                length: 7.0,
                ..ok.clone()
            },
            "length",
        ),
        (
            GenerateParams {
                density: 0.0,
                ..ok.clone()
            },
            "density",
        ),
        (
            GenerateParams {
                density: f64::INFINITY,
                ..ok.clone()
            },
            "density",
        ),
        (
            GenerateParams {
                merge_tolerance: -1e-5,
                ..ok.clone()
            },
            "merge_tolerance",
        ),
        // The battery's hang: 100,000 midpoints on a W = 2 box fit the memory guard (4e7
        // nodes) and build silently for minutes.
        (
            GenerateParams {
                midpoints: 100_000,
                ..ok.clone()
            },
            "midpoints",
        ),
        (
            GenerateParams {
                midpoints: MAX_MIDPOINTS + 1,
                ..ok.clone()
            },
            "midpoints",
        ),
    ];
    for (p, key) in cases {
        match generate(&p) {
            Err(GenerateError::Invalid { key: k, .. }) => assert_eq!(k, key),
            other => panic!(
                "{key}: expected an Invalid error, got {:?}",
                other.map(|_| ())
            ),
        }
    }
    let huge = GenerateParams {
        width: 3000.0,
        density: 100.0,
        ..ok
    };
    assert!(matches!(
        generate(&huge),
        Err(GenerateError::TooLarge { .. })
    ));
}

/// The battery's hang: W = 1e-300 (and 1e200) squared under- (over-) flows, no crossing is
/// found and deposition never ends. Lengths outside `LENGTH_RANGE` are refused at once, and
/// at its ends the network is the unit-size one's, scaled: the generator deposits in units
/// of the box.
#[test]
fn lengths_whose_products_leave_the_double_range_are_refused_and_the_range_ends_scale() {
    for (w, l, key) in [
        (1e-300, 1e-301, "width"),
        (1e200, 5e199, "width"),
        (0.5, 1e-51, "length"),
    ] {
        let p = GenerateParams {
            width: w,
            length: l,
            merge_tolerance: 5e-5 * l,
            ..params(2.0, 8.0, 1)
        };
        match generate(&p) {
            Err(GenerateError::Invalid { key: k, got, .. }) => {
                assert_eq!(k, key, "W = {w}, L = {l}");
                // Shown as written, not as hundreds of digits.
                assert!(got.len() < 12, "{got}");
            }
            other => panic!("W = {w}, L = {l}: {:?}", other.map(|_| ())),
        }
    }
    let (unit, _) = generate(&params(2.0, 8.0, 1)).unwrap();
    for s in [LENGTH_RANGE.0, LENGTH_RANGE.1 / 2.0] {
        let p = GenerateParams {
            width: 2.0 * s,
            length: s,
            merge_tolerance: 5e-5 * s,
            ..params(2.0, 8.0, 1)
        };
        let (net, _) = generate(&p).unwrap();
        assert_eq!(net.nodes.len(), unit.nodes.len(), "scale {s}");
        assert_eq!(net.segments.len(), unit.segments.len(), "scale {s}");
        assert_eq!(net.bends.len(), unit.bends.len(), "scale {s}");
        for (a, b) in net.nodes.iter().zip(&unit.nodes) {
            assert!((a.pos.x / s - b.pos.x).abs() < 1e-12, "scale {s}");
        }
    }
}

#[test]
fn a_density_too_low_for_any_plate_to_plate_path_is_an_error_not_an_empty_network() {
    match generate(&params(3.0, 1e-9, 1)) {
        Err(GenerateError::Empty { deposited, .. }) => assert!(deposited >= 1),
        other => panic!("expected an empty-network error, got {other:?}"),
    }
    // Just above the rigidity threshold a network survives.
    assert!(generate(&params(3.0, 9.0, 1)).is_ok());
}
