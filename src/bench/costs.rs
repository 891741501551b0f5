//! The cost of each counted operation relative to one gradient evaluation, measured on a
//! network (`mikado bench --only costs`): the weights of `WorkCosts`.

use crate::energy::NetworkEnergy;
use crate::minimize::newton::Newton;
use crate::minimize::work::WorkCosts;
use crate::minimize::{run, Objective, Options, Solver, SparseHessian};
use crate::network::Network;
use std::time::Instant;

/// Seconds per call of `f`: repeated until `budget` seconds have passed (at least 3 calls),
/// the fastest of three such rounds.
fn per_call(budget: f64, mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            let mut calls = 0u32;
            while calls < 3 || t.elapsed().as_secs_f64() < budget {
                f();
                calls += 1;
            }
            t.elapsed().as_secs_f64() / calls as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// Measured costs on `net` at `kappa`, at the minimum of the energy at strain `gamma` (where
/// the Hessian is positive definite, so that a factorization is one attempt), and the
/// seconds of one gradient evaluation.
pub fn measure_costs(net: &Network, kappa: f64, gamma: f64, budget: f64) -> (WorkCosts, f64) {
    let e = NetworkEnergy::new(net, 1.0, kappa);
    let obj = e.at(gamma);
    let mut newton = Newton::default();
    let x = run(
        Solver::Newton,
        &mut newton,
        &obj,
        vec![0.0; e.n_dof()],
        &Options::default(),
    )
    .expect("finite start")
    .x;
    let n = x.len();
    let mut g = vec![0.0; n];
    let mut h = vec![0.0; obj.pattern().row_idx.len()];
    let gradient = per_call(budget, || {
        obj.value_grad(&x, &mut g);
    });
    let energy = per_call(budget, || {
        std::hint::black_box(obj.value(&x));
    });
    let hessian = per_call(budget, || obj.hessian(&x, &mut h));
    // factorize_exact assembles the Hessian too.
    let assembly_and_factor = per_call(budget, || {
        newton
            .factorize_exact(&obj, &x)
            .expect("positive definite at a minimum");
    });
    let mut rhs = g.clone();
    let solve = per_call(budget, || {
        rhs.clone_from(&g);
        newton.solve_factored(&mut rhs);
    });
    let mut y = vec![0.0; n];
    let product = per_call(budget, || obj.pattern().mul(&h, &g, &mut y));
    let costs = WorkCosts {
        energy: energy / gradient,
        hessian: hessian / gradient,
        factorization: (assembly_and_factor - hessian).max(0.0) / gradient,
        solve: solve / gradient,
        product: product / gradient,
    };
    (costs, gradient)
}
