//! Work in a deterministic unit: gradient-evaluation equivalents.
//!
//! Wall time varies from run to run and machine to machine, so a benchmark that is audited
//! byte for byte cannot be capped or charted by it. Work is instead counted: every
//! operation a minimizer does (`Counts`) weighted by its cost relative to one evaluation of
//! the energy and its gradient. The weights are measured once per network size
//! (`mikado bench --only costs`) and then fixed: a factorization's cost grows faster than
//! the system, so the weights of one network do not carry over to a much larger one.

use super::Counts;
use serde::{Deserialize, Serialize};

/// Cost of each counted operation, in gradient evaluations (a gradient evaluation costs 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkCosts {
    /// An energy evaluation without the gradient (line-search trial points).
    pub energy: f64,
    /// Assembly of the exact (or projected) sparse Hessian, or of the round-off floor.
    pub hessian: f64,
    /// One numerical sparse Cholesky factorization.
    pub factorization: f64,
    /// One solve with a factor (forward and back substitution).
    pub solve: f64,
    /// One sparse Hessian-vector product.
    pub product: f64,
}

impl WorkCosts {
    /// Measured with `mikado bench --only costs` on the benchmark network of the paper
    /// profile (W = 7, L = 1, L/l_c = 15, 50,050 degrees of freedom; one gradient
    /// evaluation 1.3 ms), rounded; the same within 7% at kappa = 1e-3, 1e-5 and 1e-7.
    pub const BENCHMARK: WorkCosts = WorkCosts {
        energy: 0.9,
        hessian: 2.3,
        factorization: 40.0,
        solve: 3.1,
        product: 0.43,
    };

    /// The work of `c`, in gradient evaluations.
    pub fn work(&self, c: &Counts) -> f64 {
        let energy_only = c.energy_evals.saturating_sub(c.gradient_evals);
        c.gradient_evals as f64
            + self.energy * energy_only as f64
            + self.hessian * c.hessian_evals as f64
            + self.factorization * c.factorizations as f64
            + self.solve * c.solves as f64
            + self.product * c.products as f64
    }

    /// The work of one Newton iteration in these weights: a gradient, an energy, a Hessian
    /// assembly, a factorization and a solve (what `bench --only costs` times one by one).
    pub fn newton_iteration(&self) -> f64 {
        1.0 + self.energy + self.hessian + self.factorization + self.solve
    }

    /// Every weight finite and non-negative; otherwise the name of the first that is not.
    pub fn invalid(&self) -> Option<&'static str> {
        [
            ("energy", self.energy),
            ("hessian", self.hessian),
            ("factorization", self.factorization),
            ("solve", self.solve),
            ("product", self.product),
        ]
        .into_iter()
        .find(|(_, v)| !(v.is_finite() && *v >= 0.0))
        .map(|(k, _)| k)
    }
}

/// A cap on the work of one minimization, and the amounts of work at which its state is
/// recorded (`Mark::Work` milestones).
#[derive(Clone, Debug, PartialEq)]
pub struct WorkBudget {
    pub costs: WorkCosts,
    /// Stop (`Termination::WorkLimit`) once the work reaches this.
    pub limit: f64,
    /// Record the first iterate at or beyond each of these amounts.
    pub marks: Vec<f64>,
}

/// `count` amounts of work spaced geometrically from `first` to `last`, both included.
pub fn geometric_marks(first: f64, last: f64, count: usize) -> Vec<f64> {
    if count < 2 || !(last > first) {
        return vec![last];
    }
    let r = (last / first).ln() / (count - 1) as f64;
    (0..count).map(|i| first * (r * i as f64).exp()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_weighs_each_count_and_only_energy_without_gradient_as_energy() {
        let c = Counts {
            energy_evals: 10,
            gradient_evals: 4,
            hessian_evals: 2,
            factorizations: 3,
            solves: 5,
            products: 7,
        };
        let w = WorkCosts {
            energy: 0.5,
            hessian: 2.0,
            factorization: 10.0,
            solve: 1.0,
            product: 0.25,
        };
        assert_eq!(w.work(&c), 4.0 + 3.0 + 4.0 + 30.0 + 5.0 + 1.75);
        assert_eq!(w.invalid(), None);
        let bad = WorkCosts { solve: -1.0, ..w };
        assert_eq!(bad.invalid(), Some("solve"));
    }

    #[test]
    fn geometric_marks_span_the_range_with_a_constant_ratio() {
        let m = geometric_marks(10.0, 1e4, 7);
        assert_eq!(m.len(), 7);
        assert!((m[0] - 10.0).abs() < 1e-12 && (m[6] - 1e4).abs() < 1e-9);
        for w in m.windows(2) {
            assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-12);
        }
    }
}
