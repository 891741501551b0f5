//! Small networks shared by the integration tests.
#![allow(dead_code)]

/// The profile and shear sections of the tests' tiny profile (W = 2, L = 1, seeds 1 and 2,
/// 5 strains from 1e-3 to 0.1): each test file adds its `save_states` and figures, as in
/// `concat!(tiny_profile!(), "...")`.
#[allow(unused_macros)] // (a test file that builds no profile includes this module too)
macro_rules! tiny_profile {
    () => {
        r#"
[profiles.tiny]
width = 2.0
length = 1.0
seeds = [1, 2]

[profiles.tiny.shear]
mu = 1.0
gamma_min = 1e-3
gamma_max = 0.1
steps = 5
solver = "newton"
ftol = 1e-8
max_halvings = 4
max_iter = 0
predictor = "affine"
"#
    };
}

/// The error `pipeline.toml` text `text` is refused with (panics if it is accepted).
pub fn refused(text: &str) -> String {
    match mikado::pipeline::config::PipelineFile::parse(text, std::path::Path::new("pipeline.toml"))
    {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

use mikado::geom::Planar;
use mikado::geom::Vec2;
use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{NetworkMeta, StoredNetwork};
use mikado::network::{Bend, Network, Node, Role, Segment};

/// A generated network (default merge tolerance, one midpoint).
pub fn generated(width: f64, density: f64, seed: u64) -> Network {
    generated_merging(
        width,
        density,
        seed,
        GenerateParams::default_merge_tolerance(1.0),
    )
}

/// A generated network with its metadata (default merge tolerance).
pub fn stored(width: f64, density: f64, seed: u64) -> StoredNetwork {
    let p = params(
        width,
        density,
        seed,
        GenerateParams::default_merge_tolerance(1.0),
    );
    let (net, report) = generate(&p).expect("valid parameters");
    let meta = NetworkMeta::new(&p, &report, &net);
    StoredNetwork { net, meta }
}

/// Generation parameters with L = 1 and one midpoint.
fn params(width: f64, density: f64, seed: u64, merge: f64) -> GenerateParams {
    GenerateParams {
        width,
        length: 1.0,
        density,
        seed,
        midpoints: 1,
        merge_tolerance: merge,
    }
}

/// A validated network of one chain: `segments` in order, bends between consecutive ones
/// with rest angle `theta0`.
fn chain(width: f64, nodes: Vec<Node>, segments: Vec<Segment>, theta0: f64) -> Network {
    let bends = chain_bends(&segments, theta0);
    let net = Network {
        width,
        nodes,
        segments,
        bends,
    };
    net.validate().expect("valid test network");
    net
}

/// The bends along one chain of consecutive segments, all with rest angle `theta0`.
fn chain_bends(segments: &[Segment], theta0: f64) -> Vec<Bend> {
    segments
        .windows(2)
        .map(|w| Bend {
            filament: 0,
            a: w[0].a,
            b: w[0].b,
            c: w[1].b,
            shift_ab: w[0].shift,
            shift_bc: w[1].shift,
            rest_length: 0.5 * (w[0].rest_length + w[1].rest_length),
            rest_angle: theta0,
        })
        .collect()
}

/// A generated network whose anchors closer than `merge` are merged. A large merge tolerance
/// (9e-3 L) keeps the shortest segment near 5e-3, so that the gradient methods, whose
/// iteration count grows with the stiffness ratio (bends across short segments cost
/// ~kappa/s^3), converge within seconds.
pub fn generated_merging(width: f64, density: f64, seed: u64, merge: f64) -> Network {
    generate(&params(width, density, seed, merge))
        .expect("valid parameters")
        .0
}

/// One straight filament of `n` segments from the bottom plate at x = x0 to the top plate,
/// leaning left at 135 degrees, in a box of width `w` (so it crosses the periodic edge when
/// x0 < w). Under shear +gamma its chord is compressed by
/// eps = 1 - sqrt(((1 - gamma)^2 + 1) / 2).
pub fn leaning_filament(n: usize, w: f64, x0: f64) -> Network {
    let mut nodes = Vec::new();
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let x = (x0 - w * t).rem_euclid(w);
        let role = if i == 0 {
            Role::Bottom
        } else if i == n {
            Role::Top
        } else {
            Role::Free
        };
        nodes.push(Node {
            pos: Vec2::new(x, w * t),
            role,
        });
    }
    let l0 = w * 2f64.sqrt() / n as f64;
    let shift = |a: usize, b: usize, nodes: &[Node]| -> i8 {
        // Image of b nearest to a - the filament's step (-w/n, w/n).
        let want = nodes[a].pos.x - w / n as f64;
        ((want - nodes[b].pos.x) / w).round() as i8
    };
    let segments: Vec<Segment> = (0..n)
        .map(|i| Segment {
            filament: 0,
            a: i as u32,
            b: i as u32 + 1,
            shift: shift(i, i + 1, &nodes),
            rest_length: l0,
        })
        .collect();
    chain(w, nodes, segments, 0.0)
}

/// The shear strain that compresses the leaning filament's chord by `eps`.
pub fn gamma_for_compression(eps: f64) -> f64 {
    1.0 - (2.0 * (1.0 - eps).powi(2) - 1.0).sqrt()
}

/// A free chain with bends near 90 and 180 degrees, pinned at both ends to the plates.
pub fn kinked_chain(w: f64) -> Network {
    let pts = [
        (0.20, 0.0, Role::Bottom),
        (0.30, 0.25, Role::Free),
        (0.55, 0.26, Role::Free),   // ~90 degree turn at node 1
        (0.30, 0.2605, Role::Free), // ~180 degree reversal at node 2
        (0.35, 0.60, Role::Free),
        (0.95, 0.70, Role::Free),
        (0.10, 0.75, Role::Free), // across the periodic edge
        (0.15, w, Role::Top),
    ];
    let nodes: Vec<Node> = pts
        .iter()
        .map(|&(x, y, role)| Node {
            pos: Vec2::new(x * w, y * w),
            role,
        })
        .collect();
    let mut segments = Vec::new();
    for i in 0..nodes.len() - 1 {
        let dx = nodes[i + 1].pos.x - nodes[i].pos.x;
        let shift: i8 = if dx > 0.5 * w {
            -1
        } else if dx < -0.5 * w {
            1
        } else {
            0
        };
        let a = i as u32;
        let mut s = Segment {
            filament: 0,
            a,
            b: a + 1,
            shift,
            rest_length: 1.0,
        };
        let d = Network {
            width: w,
            nodes: nodes.clone(),
            segments: vec![],
            bends: vec![],
        }
        .ref_vector(a, a + 1, shift);
        // Rest lengths 5% off the reference so the state is stressed.
        s.rest_length = 0.95 * d.length();
        segments.push(s);
    }
    chain(w, nodes, segments, 0.1)
}

/// A deterministic pseudo-random vector in [-amp, amp]^n.
pub fn noise(n: usize, amp: f64, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            amp * (2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
        })
        .collect()
}
