//! Issue 3: the energy's derivatives and the four minimizers, tested where methods fail.

mod common;

use common::{
    gamma_for_compression, generated, generated_merging, kinked_chain, leaning_filament, noise,
};
use mikado::energy::NetworkEnergy;
use mikado::geom::Vec2;
use mikado::minimize::newton::Newton;
use mikado::minimize::{
    run, MinimizeError, Objective, Options, Solver, SparseHessian, Termination, DEFAULT_FTOL,
};
use mikado::network::{InvalidNetwork, Network};

/// Checks the gradient against central differences of the energy, and Hessian-vector
/// products against central differences of the gradient, with steps `h_grad` and `h_hess`.
fn fd_gradient_check(net: &Network, kappa: f64, gamma: f64, u: &[f64], h_grad: f64, h_hess: f64) {
    let e = NetworkEnergy::new(net, 1.0, kappa);
    let obj = e.at(gamma);
    let n = obj.dim();
    let mut g = vec![0.0; n];
    obj.value_grad(u, &mut g);
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(gmax > 0.0);
    let h = h_grad;
    for i in 0..n {
        let mut up = u.to_vec();
        let mut um = u.to_vec();
        up[i] += h;
        um[i] -= h;
        let fd = (obj.value(&up) - obj.value(&um)) / (2.0 * h);
        assert!(
            (fd - g[i]).abs() <= 1e-6 * gmax,
            "dof {i}: analytic {} fd {fd}",
            g[i]
        );
    }
    // Hessian-vector products against central differences of the gradient.
    let values = {
        let mut v = vec![0.0; obj.pattern().row_idx.len()];
        obj.hessian(u, &mut v);
        v
    };
    let h = h_hess;
    for seed in 0..3 {
        let v = noise(n, 1.0, 100 + seed);
        let mut hv = vec![0.0; n];
        obj.pattern().mul(&values, &v, &mut hv);
        let up: Vec<f64> = u.iter().zip(&v).map(|(a, b)| a + h * b).collect();
        let um: Vec<f64> = u.iter().zip(&v).map(|(a, b)| a - h * b).collect();
        let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
        obj.value_grad(&up, &mut gp);
        obj.value_grad(&um, &mut gm);
        let hmax = hv.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            assert!(
                (fd - hv[i]).abs() <= 1e-6 * hmax,
                "Hv[{i}]: analytic {} fd {fd}",
                hv[i]
            );
        }
    }
}

#[test]
fn gradient_and_hessian_match_finite_differences_on_a_kinked_chain() {
    let net = kinked_chain(1.0);
    // The chain must really contain what the check is about.
    let angles: Vec<f64> = net
        .bends
        .iter()
        .map(|b| net.ref_angle(b).abs().to_degrees())
        .collect();
    assert!(angles.iter().any(|a| (a - 90.0).abs() < 25.0), "{angles:?}");
    assert!(angles.iter().any(|a| *a > 175.0), "{angles:?}");
    assert!(net.segments.iter().any(|s| s.shift != 0));
    let n = 2 * (net.nodes.len() - 2);
    for (kappa, gamma) in [(1e-2, 0.0), (1.0, 0.3), (1e-5, -0.7)] {
        fd_gradient_check(&net, kappa, gamma, &noise(n, 2e-3, 1), 1e-6, 1e-6);
    }
}

#[test]
fn gradient_and_hessian_match_finite_differences_on_a_perturbed_network() {
    let net = generated(2.5, 7.0, 3);
    assert!(
        net.segments.iter().any(|s| s.shift != 0),
        "test network should cross the periodic edge"
    );
    // Perturb by a tenth of the shortest segment, and difference the gradient on the scale
    // of that segment too: its bends are ~kappa/s^3 stiff.
    let s = net.shortest_segment();
    let e = NetworkEnergy::new(&net, 1.0, 1e-2);
    let u = noise(e.n_dof(), 0.1 * s, 2);
    fd_gradient_check(&net, 1e-2, 0.1, &u, 1e-4 * s, 1e-4 * s);
}

#[test]
fn the_reference_state_is_stress_free() {
    let net = generated(3.0, 10.0, 11);
    let e = NetworkEnergy::new(&net, 1.0, 1e-3);
    let u = vec![0.0; e.n_dof()];
    let parts = e.parts(0.0, &u);
    // Round-off of the rest angles only: ten orders below the energy of a 1e-3 shear.
    let sheared = e.parts(1e-3, &u).total();
    assert!(parts.total() < 1e-10 * sheared, "{parts:?} vs {sheared}");
    let mut g = vec![0.0; e.n_dof()];
    e.at(0.0).value_grad(&u, &mut g);
    let mut g_sheared = vec![0.0; e.n_dof()];
    e.at(1e-3).value_grad(&u, &mut g_sheared);
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        max(&g) < 1e-8 * max(&g_sheared),
        "{} vs {}",
        max(&g),
        max(&g_sheared)
    );
}

/// Discrete critical chord strain of a pinned-pinned chain of n segments (rest length l0,
/// bend stiffness kappa/l0 per hinge): eps (1 - eps) = 4 kappa sin^2(pi/2n) / (mu l0^2).
fn critical_strain(n: usize, l0: f64, kappa: f64, mu: f64) -> f64 {
    let c = 4.0 * kappa * (std::f64::consts::PI / (2.0 * n as f64)).sin().powi(2) / (mu * l0 * l0);
    0.5 * (1.0 - (1.0 - 4.0 * c).sqrt())
}

/// Transverse first-mode perturbation of the leaning filament.
fn bow(n: usize, amp: f64) -> Vec<f64> {
    let perp = (1.0 / 2f64.sqrt()) * Vec2::new(1.0, 1.0);
    (1..n)
        .flat_map(|i| {
            let s = amp * (std::f64::consts::PI * i as f64 / n as f64).sin();
            [s * perp.x, s * perp.y]
        })
        .collect()
}

#[test]
fn euler_buckling_sets_in_at_the_discrete_critical_strain() {
    let (n, w, kappa) = (8, 1.0, 1e-4);
    let net = leaning_filament(n, w, 0.4);
    assert!(net.segments.iter().any(|s| s.shift != 0));
    let l0 = net.segments[0].rest_length;
    let eps_c = critical_strain(n, l0, kappa, 1.0);
    // The continuum limit, for orientation: pi^2 kappa / (mu L^2).
    let continuum = std::f64::consts::PI.powi(2) * kappa / (n as f64 * l0).powi(2);
    assert!((eps_c / continuum - 1.0).abs() < 0.02);
    let e = NetworkEnergy::new(&net, 1.0, kappa);
    for solver in Solver::ALL {
        for (factor, buckles) in [(0.9, false), (1.2, true)] {
            let gamma = gamma_for_compression(factor * eps_c);
            let obj = e.at(gamma);
            let straight = e.parts(gamma, &vec![0.0; e.n_dof()]).total();
            let mut newton = Newton::default();
            let m = run(
                solver,
                &mut newton,
                &obj,
                bow(n, 1e-3 * l0),
                &Options::default(),
            )
            .unwrap();
            assert_eq!(
                m.termination,
                Termination::Converged,
                "{solver:?} at {factor} eps_c"
            );
            let parts = e.parts(gamma, &m.x);
            if buckles {
                assert!(parts.bend > 1e-3 * parts.stretch, "{solver:?}: {parts:?}");
                assert!(
                    parts.total() < straight * (1.0 - 1e-6),
                    "{solver:?}: {} vs {straight}",
                    parts.total()
                );
            } else {
                // The tolerance leaves a bow of amplitude ~ ftol F / lambda_min (bend energy
                // ~1e-10 of the stretch for FIRE); a buckled state has ~1e-1.
                assert!(parts.bend < 1e-8 * parts.stretch, "{solver:?}: {parts:?}");
                assert!((parts.total() / straight - 1.0).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn from_an_exactly_straight_start_gradient_methods_report_the_saddle_and_newton_buckles() {
    let (n, w, kappa) = (8, 1.0, 1e-4);
    let net = leaning_filament(n, w, 0.4);
    let eps_c = critical_strain(n, net.segments[0].rest_length, kappa, 1.0);
    let gamma = gamma_for_compression(1.5 * eps_c);
    let e = NetworkEnergy::new(&net, 1.0, kappa);
    let obj = e.at(gamma);
    let straight = vec![0.0; e.n_dof()];
    for solver in [Solver::Cg, Solver::Lbfgs, Solver::Fire] {
        let m = run(
            solver,
            &mut Newton::default(),
            &obj,
            straight.clone(),
            &Options::default(),
        )
        .unwrap();
        assert_eq!(m.termination, Termination::Saddle, "{solver:?}");
        // Without the probe, the same run would have been reported as converged.
        let blind = Options {
            check_saddle: false,
            ..Options::default()
        };
        let m = run(
            solver,
            &mut Newton::default(),
            &obj,
            straight.clone(),
            &blind,
        )
        .unwrap();
        assert_eq!(m.termination, Termination::Converged);
    }
    let m = run(
        Solver::Newton,
        &mut Newton::default(),
        &obj,
        straight.clone(),
        &Options::default(),
    )
    .unwrap();
    assert_eq!(m.termination, Termination::Converged);
    let buckled = e.parts(gamma, &m.x);
    assert!(buckled.bend > 1e-3 * buckled.stretch, "{buckled:?}");
    // The same buckled state as from a bowed start.
    let from_bow = run(
        Solver::Newton,
        &mut Newton::default(),
        &obj,
        bow(n, 1e-3),
        &Options::default(),
    )
    .unwrap();
    let other = e.parts(gamma, &from_bow.x);
    assert!((buckled.total() / other.total() - 1.0).abs() < 1e-9);
}

struct Relaxed {
    energy: f64,
    sigma_s: f64,
    sigma_n: f64,
    termination: Termination,
}

fn relax(net: &Network, kappa: f64, gamma: f64, solver: Solver, opts: &Options) -> Relaxed {
    let e = NetworkEnergy::new(net, 1.0, kappa);
    let m = run(
        solver,
        &mut Newton::default(),
        &e.at(gamma),
        vec![0.0; e.n_dof()],
        opts,
    )
    .unwrap();
    let s = e.stresses(gamma, &m.x);
    Relaxed {
        energy: m.energy,
        sigma_s: s.sigma_s,
        sigma_n: s.sigma_n,
        termination: m.termination,
    }
}

#[test]
fn the_five_minimizers_agree_on_a_small_network() {
    // At kappa = 1e-5 a network this soft can have several minima near gamma = 0.02, and
    // which one a descent ends in depends on its path (seeds 2 to 5 of this size have L-BFGS
    // end in another); on this one every method ends in Newton's.
    let net = generated_merging(1.2, 10.0, 1, 9e-3);
    for kappa in [1e-3, 1e-5] {
        let gamma = 0.02;
        let reference = relax(&net, kappa, gamma, Solver::Newton, &Options::default());
        assert_eq!(reference.termination, Termination::Converged);
        for solver in [Solver::NewtonLs, Solver::Lbfgs, Solver::Cg, Solver::Fire] {
            let r = relax(&net, kappa, gamma, solver, &Options::default());
            assert_eq!(
                r.termination,
                Termination::Converged,
                "{solver:?} kappa {kappa}"
            );
            let de = (r.energy / reference.energy - 1.0).abs();
            let ds = (r.sigma_s / reference.sigma_s - 1.0).abs();
            let dn = (r.sigma_n - reference.sigma_n).abs() / reference.sigma_s.abs();
            eprintln!("{solver:?} kappa {kappa}: dE {de:.1e} dsigma_s {ds:.1e} dsigma_n {dn:.1e}");
            assert!(
                de < 1e-9 && ds < 1e-6 && dn < 1e-6,
                "{solver:?} kappa {kappa}: {de} {ds} {dn}"
            );
        }
    }
}

#[test]
fn tightening_the_default_tolerance_100x_moves_the_stresses_by_less_than_1e_6() {
    let net = generated_merging(1.2, 10.0, 1, 9e-3);
    for solver in [Solver::Newton, Solver::Lbfgs] {
        for kappa in [1e-3, 1e-5] {
            let a = relax(&net, kappa, 0.02, solver, &Options::default());
            let tight = Options {
                ftol: DEFAULT_FTOL / 100.0,
                ..Options::default()
            };
            let b = relax(&net, kappa, 0.02, solver, &tight);
            assert_eq!(a.termination, Termination::Converged);
            assert_eq!(b.termination, Termination::Converged);
            let ds = (a.sigma_s / b.sigma_s - 1.0).abs();
            let dn = ((a.sigma_n - b.sigma_n) / b.sigma_n).abs();
            eprintln!("{solver:?} kappa {kappa}: dsigma_s {ds:.1e} dsigma_n {dn:.1e}");
            assert!(
                ds < 1e-6 && dn < 1e-6,
                "{solver:?} kappa {kappa}: {ds} {dn}"
            );
        }
    }
}

#[test]
fn plate_and_virial_stresses_agree_at_equilibrium_and_not_before() {
    let net = generated(3.0, 8.0, 7);
    let e = NetworkEnergy::new(&net, 1.0, 1e-4);
    let gamma = 0.1;
    let affine = e.stresses(gamma, &vec![0.0; e.n_dof()]);
    let m = run(
        Solver::Newton,
        &mut Newton::default(),
        &e.at(gamma),
        vec![0.0; e.n_dof()],
        &Options::default(),
    )
    .unwrap();
    let s = e.stresses(gamma, &m.x);
    assert!((s.virial_s / s.sigma_s - 1.0).abs() < 1e-6, "{s:?}");
    assert!(((s.virial_n - s.sigma_n) / s.sigma_s).abs() < 1e-6, "{s:?}");
    // Out of equilibrium the two routes differ: the check can fail.
    assert!(
        (affine.virial_s / affine.sigma_s - 1.0).abs() > 1e-3,
        "{affine:?}"
    );
}

#[test]
fn newton_reuses_its_symbolic_factorization_across_strain_steps() {
    let net = generated(3.0, 8.0, 7);
    let e = NetworkEnergy::new(&net, 1.0, 1e-4);
    let mut newton = Newton::default();
    let mut x = vec![0.0; e.n_dof()];
    for gamma in [0.01, 0.02, 0.04] {
        let m = run(
            Solver::Newton,
            &mut newton,
            &e.at(gamma),
            x,
            &Options::default(),
        )
        .unwrap();
        assert!(m.termination.converged());
        assert!(m.counts.factorizations >= 1);
        x = m.x;
    }
    assert_eq!(newton.symbolic_factorizations, 1);
}

#[test]
fn a_capped_run_on_soft_filaments_reports_that_it_did_not_converge() {
    let net = generated(3.0, 8.0, 8);
    let e = NetworkEnergy::new(&net, 1.0, 1e-7);
    let opts = Options {
        max_iter: 200,
        ..Options::default()
    };
    for solver in [Solver::Cg, Solver::Fire, Solver::Lbfgs] {
        let m = run(
            solver,
            &mut Newton::default(),
            &e.at(0.1),
            vec![0.0; e.n_dof()],
            &opts,
        )
        .unwrap();
        assert_eq!(m.termination, Termination::MaxIter, "{solver:?}");
        assert!(!m.termination.converged());
        assert!(m.residual > DEFAULT_FTOL);
    }
    let opts = Options {
        time_limit: Some(std::time::Duration::ZERO),
        ..Options::default()
    };
    let m = run(
        Solver::Cg,
        &mut Newton::default(),
        &e.at(0.1),
        vec![0.0; e.n_dof()],
        &opts,
    )
    .unwrap();
    assert_eq!(m.termination, Termination::TimeLimit);
}

#[test]
fn non_finite_input_is_refused() {
    let net = generated(3.0, 8.0, 7);
    let e = NetworkEnergy::new(&net, 1.0, 1e-3);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut x = vec![0.0; e.n_dof()];
        x[5] = bad;
        for solver in Solver::ALL {
            let err = run(
                solver,
                &mut Newton::default(),
                &e.at(0.1),
                x.clone(),
                &Options::default(),
            )
            .unwrap_err();
            assert!(
                matches!(err, MinimizeError::NonFiniteInput { index: 5, .. }),
                "{err}"
            );
            assert!(err.to_string().contains("index 5"));
        }
    }
    let mut broken = net.clone();
    broken.nodes[3].pos.x = f64::NAN;
    assert_eq!(broken.validate(), Err(InvalidNetwork::NodePosition(3)));
}

/// A vertical filament bottom -> P -> R -> top with a short first segment (s = 1e-3) and a
/// straight bend at P, and two single-segment struts from the top plate to P at +/- 0.3 in
/// x whose rest lengths exceed their lengths by `strain`, so that they push P down with a
/// force F = 2 mu (strain / (1 + strain)) cos(alpha). Nearly all of F goes into the short
/// segment (stiffness mu/s against 2 mu for P -> R), whose compressive force Eq. 1 bounds by
/// mu: below that it shortens to ~s (1 - F/mu), above it has no equilibrium.
fn strut_on_a_short_segment(force: f64) -> Network {
    use mikado::network::{Bend, Node, Role, Segment};
    let s = 1e-3;
    let node = |x: f64, y: f64, role| Node {
        pos: Vec2::new(x, y),
        role,
    };
    let nodes = vec![
        node(0.5, 0.0, Role::Bottom),
        node(0.5, s, Role::Free),
        node(0.5, 0.5, Role::Free),
        node(0.5, 1.0, Role::Top),
        node(0.2, 1.0, Role::Top),
        node(0.8, 1.0, Role::Top),
    ];
    let strut = (0.3f64.powi(2) + (1.0 - s).powi(2)).sqrt();
    let cos_alpha = (1.0 - s) / strut;
    // F = 2 mu e cos(alpha) with e = (l0 - l)/l0 the struts' compression.
    let e = force / (2.0 * cos_alpha);
    let l0 = strut / (1.0 - e);
    let seg = |filament, a, b, rest_length| Segment {
        filament,
        a,
        b,
        shift: 0,
        rest_length,
    };
    let segments = vec![
        seg(0, 0, 1, s),
        seg(0, 1, 2, 0.5 - s),
        seg(0, 2, 3, 0.5),
        seg(1, 4, 1, l0),
        seg(2, 5, 1, l0),
    ];
    let bends = vec![
        Bend {
            filament: 0,
            a: 0,
            b: 1,
            c: 2,
            shift_ab: 0,
            shift_bc: 0,
            rest_length: 0.25,
            rest_angle: 0.0,
        },
        Bend {
            filament: 0,
            a: 1,
            b: 2,
            c: 3,
            shift_ab: 0,
            shift_bc: 0,
            rest_length: 0.5 - 0.5 * s,
            rest_angle: 0.0,
        },
    ];
    let net = Network {
        width: 1.0,
        nodes,
        segments,
        bends,
    };
    net.validate().expect("valid test network");
    net
}

#[test]
fn a_short_segment_loaded_beyond_mu_collapses_for_every_minimizer_and_below_mu_holds() {
    let kappa = 1e-3;
    // The load is F = 0.8 mu and 1.3 mu at P; the short segment takes F / (1 + 2 s) of it.
    let holds = strut_on_a_short_segment(0.8);
    let e = NetworkEnergy::new(&holds, 1.0, kappa);
    let m = run(
        Solver::Newton,
        &mut Newton::default(),
        &e.at(0.0),
        vec![0.0; e.n_dof()],
        &Options::default(),
    )
    .unwrap();
    assert_eq!(m.termination, Termination::Converged);
    let pos = e.positions(0.0, &m.x);
    let ratio = holds.segment_strains_at(&pos)[0] + 1.0;
    // l/l0 = 1 - F_short/mu, F_short a little below 0.8 (the struts relax as P moves).
    assert!(ratio > 0.2 && ratio < 0.3, "l/l0 = {ratio}");
    assert!(e.collapsed_segment(0.0, &m.x).is_none());

    let breaks = strut_on_a_short_segment(1.3);
    let e = NetworkEnergy::new(&breaks, 1.0, kappa);
    for solver in Solver::ALL {
        let m = run(
            solver,
            &mut Newton::default(),
            &e.at(0.0),
            vec![0.0; e.n_dof()],
            &Options {
                max_iter: 100_000,
                ..Options::default()
            },
        )
        .unwrap();
        let r = breaks.segment_strains_at(&e.positions(0.0, &m.x))[0] + 1.0;
        eprintln!(
            "{solver}: {:?} l/l0 {r:e} it {}",
            m.termination, m.iterations
        );
        if solver == Solver::Fire {
            // FIRE's damped dynamics hovers just outside the cut-off (l/l0 ~ 2e-3) until
            // it stalls: not converged either way.
            assert!(!m.termination.converged() && r < 1e-2, "{solver}: l/l0 {r}");
        } else {
            assert_eq!(m.termination, Termination::Collapsed, "{solver}");
            assert_eq!(e.collapsed_segment(0.0, &m.x), Some(0), "{solver}");
        }
    }
}

#[test]
fn the_automatic_ordering_keeps_the_sparser_factor_of_amd_and_nested_dissection() {
    use mikado::minimize::newton::ordering::nested_dissection;
    use mikado::minimize::newton::{ordering_stats, Ordering};
    use mikado::minimize::SparseHessian;
    let mut picked_nd = false;
    for (w, density) in [(3.0, 15.0), (3.0, 40.0)] {
        let net = generated(w, density, 1);
        let e = NetworkEnergy::new(&net, 1.0, 1e-5);
        let obj = e.at(0.01);
        let pat = obj.pattern();
        let x = vec![0.0; e.n_dof()];
        let mut h = vec![0.0; pat.row_idx.len()];
        obj.hessian_projected(&x, &mut h);
        for k in pat.diagonal_slots() {
            h[k] += 1e-6;
        }
        let amd = ordering_stats(pat, &h, None, 1).unwrap().factor_nonzeros;
        let order = nested_dissection(pat, &e.dof_positions());
        let nd = ordering_stats(pat, &h, Some(&order), 1)
            .unwrap()
            .factor_nonzeros;
        let mut newton = Newton::default();
        assert_eq!(newton.ordering, Ordering::Auto, "the default");
        let mut rhs = vec![1.0; e.n_dof()];
        // One solve prepares the symbolic factorization the automatic choice made.
        let _ = newton.solve_exact(&obj, &x, &mut rhs);
        assert_eq!(
            newton.factor_nonzeros(),
            Some(amd.min(nd)),
            "W = {w}, L/l_c = {density}"
        );
        picked_nd |= nd < amd;
    }
    // The denser network is where nested dissection wins (measured: 0.96 of AMD's fill here,
    // 0.85 at W = 7, L = 2, L/l_c = 40).
    assert!(picked_nd);
}

#[test]
fn merged_crosslinks_leave_the_affine_modulus_independent_of_kappa() {
    // (A test of the generator that needs the energy: here, above both layers.)
    // The affine shear stretches filaments (mu) and bends only the kinks that merges leave
    // (kappa), so d2E/dgamma2 of the affine shear at kappa = 0.1 against its stretch part
    // measures the kinks. Before merges were placed by their cost and double bonds merged,
    // single near-triple points raised it by factors up to 90 on W = 3 networks and by 4-13%
    // at kappa = 0.1 on these (the paper profile's size).
    use mikado::network::generate::{generate, GenerateParams};
    use mikado::shear::observe::{g_affine_measured, g_affine_stretch};
    let mut merged_networks = 0;
    for (density, seed) in [(20.0, 1), (30.0, 3), (40.0, 2), (40.0, 3)] {
        let p = GenerateParams {
            width: 7.0,
            length: 2.0,
            density,
            seed,
            midpoints: 1,
            merge_tolerance: GenerateParams::default_merge_tolerance(2.0),
        };
        let (net, r) = generate(&p).unwrap();
        merged_networks += usize::from(r.merges > 0);
        // A merged node projected past a neighbour would fold its filament back (a rest angle
        // near pi, where the bend angle's branch cut lies); measured: at most 0.90 rad on the
        // 80 networks W = 7, L = 2, L/l_c 7 to 60, seeds 1 to 8.
        let kink = net
            .bends
            .iter()
            .map(|b| b.rest_angle.abs())
            .fold(0.0, f64::max);
        assert!(
            kink < 0.5 * std::f64::consts::PI,
            "seed {seed}: a rest angle of {kink}"
        );
        let stretch = g_affine_stretch(&NetworkEnergy::new(&net, 1.0, 1e-7));
        let stiff = g_affine_measured(&NetworkEnergy::new(&net, 1.0, 0.1));
        assert!(
            stiff / stretch - 1.0 < 0.01,
            "seed {seed} ({} merges): affine modulus {stiff} at kappa = 0.1, stretch part {stretch}",
            r.merges
        );
    }
    assert!(merged_networks >= 4, "the test needs merged crosslinks");
}
