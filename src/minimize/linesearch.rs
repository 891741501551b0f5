//! Strong Wolfe line search (Nocedal & Wright, Algorithms 3.5 and 3.6) with the approximate
//! sufficient-decrease test of Hager & Zhang (2005) so that it still works when energy
//! differences fall to round-off near the minimum.

use super::{dot, Counted, Objective, State, Termination, Value};

#[derive(Clone, Copy, Debug)]
pub struct WolfeParams {
    /// Sufficient decrease.
    pub c1: f64,
    /// Curvature (0.1 for CG, 0.9 for quasi-Newton).
    pub c2: f64,
    pub max_evals: usize,
}

/// One evaluated trial point.
#[derive(Clone, Debug, Default)]
pub struct Trial {
    pub alpha: f64,
    pub x: Vec<f64>,
    pub g: Vec<f64>,
    pub value: Option<Value>,
    pub dphi: f64,
}

impl Trial {
    fn eval<O: Objective + ?Sized>(
        &mut self,
        obj: &Counted<'_, O>,
        st: &State,
        p: &[f64],
        alpha: f64,
    ) {
        self.x.resize(st.x.len(), 0.0);
        self.g.resize(st.x.len(), 0.0);
        for ((xi, x0), pi) in self.x.iter_mut().zip(&st.x).zip(p) {
            *xi = x0 + alpha * pi;
        }
        let v = obj.value_grad(&self.x, &mut self.g);
        self.alpha = alpha;
        self.dphi = dot(&self.g, p);
        self.value = Some(v);
    }
    fn f(&self) -> f64 {
        self.value.map_or(f64::NAN, |v| v.energy)
    }
    /// Move the trial into the state.
    pub fn accept(&mut self, st: &mut State) {
        let v = self.value.expect("evaluated trial");
        st.take(&mut self.x, &mut self.g, v);
    }
}

/// Search along `p` (a descent direction) from `st`, starting at step `alpha0`. On success
/// `out` holds the accepted point.
pub fn wolfe<O: Objective + ?Sized>(
    obj: &Counted<'_, O>,
    st: &State,
    p: &[f64],
    alpha0: f64,
    prm: &WolfeParams,
    out: &mut Trial,
    spare: &mut Trial,
) -> Result<(), Termination> {
    let f0 = st.energy;
    let d0 = dot(&st.g, p);
    if !(d0 < 0.0) {
        return Err(Termination::NotDescent);
    }
    // Round-off window of the energy (Hager-Zhang epsilon).
    let eps_f = 1e-12 * f0.abs() + 1e-300;
    let decrease_ok = |t: &Trial| {
        let f = t.f();
        f <= f0 + prm.c1 * t.alpha * d0 || (f <= f0 + eps_f && t.dphi <= (2.0 * prm.c1 - 1.0) * d0)
    };
    let curvature_ok = |t: &Trial| t.dphi.abs() <= -prm.c2 * d0;
    let finite = |t: &Trial| t.f().is_finite() && t.dphi.is_finite();
    // Lower than the best point so far; within round-off, judged by the slope: a point
    // still going downhill is taken as progress, one past the minimum is not.
    let better = |t: &Trial, lo_f: f64| {
        let df = t.f() - lo_f;
        df < -eps_f || (df <= eps_f && t.dphi < 0.0)
    };

    let mut evals = 0;
    // `lo` is the best point satisfying sufficient decrease so far (alpha = 0 at start).
    let mut lo = Trial {
        alpha: 0.0,
        dphi: d0,
        value: None,
        x: Vec::new(),
        g: Vec::new(),
    };
    let mut lo_f = f0;
    let mut alpha = alpha0;
    let mut hi_alpha;
    let mut hi_f;
    let mut hi_dphi;
    // Bracketing phase.
    loop {
        out.eval(obj, st, p, alpha);
        evals += 1;
        if !finite(out) || !decrease_ok(out) || (lo.alpha > 0.0 && !better(out, lo_f)) {
            hi_alpha = alpha;
            hi_f = if finite(out) { out.f() } else { f64::INFINITY };
            hi_dphi = if finite(out) { out.dphi } else { f64::NAN };
            break;
        }
        if curvature_ok(out) {
            return Ok(());
        }
        if out.dphi >= 0.0 {
            hi_alpha = lo.alpha;
            hi_f = lo_f;
            hi_dphi = lo.dphi;
            std::mem::swap(&mut lo, out);
            lo_f = lo.f();
            break;
        }
        std::mem::swap(&mut lo, out);
        lo_f = lo.f();
        if evals >= prm.max_evals {
            {
                *out = lo;
                return Ok(());
            }
        }
        alpha *= 4.0;
    }
    // Zoom phase between lo and hi.
    loop {
        if evals >= prm.max_evals
            || (hi_alpha - lo.alpha).abs() <= 1e-14 * lo.alpha.abs().max(hi_alpha.abs())
        {
            // Accept the best sufficient-decrease point if there is one.
            if lo.alpha > 0.0 {
                {
                    *out = lo;
                    return Ok(());
                }
            }
            return Err(Termination::LineSearchFailed);
        }
        let a = if (hi_f - lo_f).abs() <= eps_f && hi_dphi.is_finite() {
            // Energies within round-off of each other: use the derivatives only (secant).
            secant(lo.alpha, lo.dphi, hi_alpha, hi_dphi)
        } else {
            interpolate(lo.alpha, lo_f, lo.dphi, hi_alpha, hi_f, hi_dphi)
        };
        spare.eval(obj, st, p, a);
        evals += 1;
        if !finite(spare) || !decrease_ok(spare) || !better(spare, lo_f) {
            hi_alpha = a;
            hi_f = if finite(spare) {
                spare.f()
            } else {
                f64::INFINITY
            };
            hi_dphi = if finite(spare) { spare.dphi } else { f64::NAN };
            continue;
        }
        if curvature_ok(spare) {
            std::mem::swap(out, spare);
            return Ok(());
        }
        if spare.dphi * (hi_alpha - lo.alpha) >= 0.0 {
            hi_alpha = lo.alpha;
            hi_f = lo_f;
            hi_dphi = lo.dphi;
        }
        std::mem::swap(&mut lo, spare);
        lo_f = lo.f();
    }
}

/// Zero of the linear interpolant of the slope between lo and hi, safeguarded.
fn secant(a0: f64, d0: f64, a1: f64, d1: f64) -> f64 {
    let (lo, hi) = (a0.min(a1), a0.max(a1));
    let width = hi - lo;
    let a = a0 - d0 * (a1 - a0) / (d1 - d0);
    if a.is_finite() && a > lo + 0.1 * width && a < hi - 0.1 * width {
        a
    } else {
        0.5 * (lo + hi)
    }
}

/// Safeguarded cubic (or quadratic, or bisection) minimizer of phi on [lo, hi].
fn interpolate(a0: f64, f0: f64, d0: f64, a1: f64, f1: f64, d1: f64) -> f64 {
    let (lo, hi) = (a0.min(a1), a0.max(a1));
    let width = hi - lo;
    let safe = |a: f64| a.is_finite() && a > lo + 0.1 * width && a < hi - 0.1 * width;
    if f1.is_finite() && d1.is_finite() {
        let d1_ = d0 + d1 - 3.0 * (f0 - f1) / (a0 - a1);
        let disc = d1_ * d1_ - d0 * d1;
        if disc >= 0.0 {
            let d2 = (a1 - a0).signum() * disc.sqrt();
            let a = a1 - (a1 - a0) * (d1 + d2 - d1_) / (d1 - d0 + 2.0 * d2);
            if safe(a) {
                return a;
            }
        }
    }
    if f1.is_finite() {
        // Quadratic through f0, d0, f1.
        let h = a1 - a0;
        let denom = 2.0 * (f1 - f0 - d0 * h);
        if denom > 0.0 {
            let a = a0 - d0 * h * h / denom;
            if safe(a) {
                return a;
            }
        }
    }
    0.5 * (lo + hi)
}
