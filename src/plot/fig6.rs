//! Fig. 6 (beyond the paper): a work-precision diagram of the minimizers on one strain step.
//!
//! x: work in gradient-evaluation equivalents (deterministic, `WorkCosts`); y: the error of
//! sigma_S (top row) and of sigma_N relative to sigma_S (bottom row) against the reference,
//! one column per kappa. Each minimizer is a line with its own symbol through the states
//! recorded along its run; its last state is a large symbol, and the caption says why each
//! run stopped. The paper's own stopping rule (Numerical Recipes `frprmn`) is marked on the
//! CG curve where it would have stopped. Wall times are in `fig6_seconds.csv` beside it (a
//! timing file: only its `seconds` column may differ between runs).

use super::builder::Drawn;
use super::chart::{draw_keyed, Curve, Marker, Panel};
use super::table::FigureTable;
use super::DrawError;
use crate::bench::{BenchRow, RowMark};
use crate::minimize::work::WorkCosts;
use crate::minimize::Solver;

/// Errors below this are the reference itself (round-off): drawn at the floor.
const ERROR_FLOOR: f64 = 1e-16;

/// The error a row shows in panel `what`.
fn error(r: &BenchRow, what: &str) -> f64 {
    let e = if what == "sigma_s" {
        r.sigma_s_error
    } else {
        r.sigma_n_error
    };
    e.max(ERROR_FLOOR)
}

/// The solvers of `rows`, in the order they first appear.
fn solvers(rows: &[BenchRow]) -> Vec<Solver> {
    let mut out: Vec<Solver> = Vec::new();
    for r in rows {
        if !out.contains(&r.solver) {
            out.push(r.solver);
        }
    }
    out
}

/// One run's path: its work marks and its end, in order of work, without repeated states
/// (several marks can fall on one expensive iteration).
fn path<'r>(rows: &[&'r BenchRow]) -> Vec<&'r BenchRow> {
    let mut p: Vec<&BenchRow> = rows
        .iter()
        .copied()
        .filter(|r| matches!(r.mark, RowMark::Work | RowMark::End))
        .collect();
    p.sort_by(|a, b| a.work.total_cmp(&b.work));
    p.dedup_by(|b, a| a.work == b.work);
    p
}

/// Fig. 6 from the benchmark rows; `network` names the benchmark network.
pub fn fig6(rows: &[BenchRow], network: &str, costs: &WorkCosts) -> Result<Drawn, DrawError> {
    let mut kappas: Vec<f64> = rows.iter().map(|r| r.kappa).collect();
    kappas.dedup();
    let solvers = solvers(rows);
    let mut csv = FigureTable::default();
    let mut panels = Vec::new();
    for (what, name) in [("sigma_s", "sigma_S"), ("sigma_n", "sigma_N")] {
        for &k in &kappas {
            let curves = error_curves(rows, &solvers, what, k, &mut csv);
            panels.push(Panel {
                title: format!("{name} error, kappa = {k:.0e}"),
                x_label: "work (gradient evaluations)".into(),
                y_label: format!("relative error of {name}"),
                x_log: true,
                y_log: true,
                curves,
                inset: None,
                // One key for the figure, below the panels.
                legend: None,
            });
        }
    }
    let mut key: Vec<Curve> = solvers
        .iter()
        .enumerate()
        .map(|(i, s)| Curve {
            label: s.to_string(),
            color: i,
            marker: Some(Marker::ALL[i % Marker::ALL.len()]),
            ..Curve::default()
        })
        .collect();
    key.push(Curve {
        label: "cg stopped by the NR rule".into(),
        color: 8,
        marker: Some(Marker::Cross),
        markers_only: true,
        ..Curve::default()
    });
    let svg = draw_keyed(&panels, kappas.len().max(1), (480, 380), &key)?;
    Ok(Drawn {
        svg,
        csv: csv.into_string(),
        caption: caption(rows, &kappas, &solvers, network, costs),
        extra: vec![("fig6_seconds.csv".into(), seconds_table(rows)?)],
    })
}

/// One panel's curves, the error of `what` against work at kappa `k`: each solver's path
/// and its end, and the CG run's stops by the paper's rule (one black cross per
/// tolerance); each point also a row of `csv`.
fn error_curves(
    rows: &[BenchRow],
    solvers: &[Solver],
    what: &str,
    k: f64,
    csv: &mut FigureTable,
) -> Vec<Curve> {
    let mut curves = Vec::new();
    let panel = format!("{what}_{k:e}");
    for (i, &s) in solvers.iter().enumerate() {
        let mine: Vec<&BenchRow> = rows
            .iter()
            .filter(|r| r.kappa == k && r.solver == s)
            .collect();
        let Some(end) = mine.iter().find(|r| r.mark == RowMark::End) else {
            continue;
        };
        let marker = Marker::ALL[i % Marker::ALL.len()];
        let pts: Vec<(f64, f64)> = path(&mine)
            .iter()
            .map(|r| (r.work, error(r, what)))
            .collect();
        for &(x, y) in &pts {
            csv.row(&panel, s.as_str(), x, y, None, 1);
        }
        let end_label = format!("{} end: {}", s, end.termination.as_str());
        csv.row(&panel, &end_label, end.work, error(end, what), None, 1);
        curves.push(Curve {
            points: pts,
            color: i,
            marker: Some(marker),
            ..Curve::default()
        });
        curves.push(Curve {
            points: vec![(end.work, error(end, what))],
            markers_only: true,
            big: true,
            color: i,
            marker: Some(marker),
            ..Curve::default()
        });
        // The NR rule's stops, drawn (and listed) for CG, the paper's method.
        let nr_rows = mine
            .iter()
            .filter(|r| r.mark == RowMark::NrRule && s == Solver::Cg);
        for r in nr_rows {
            let tol = r.mark_value.unwrap_or(f64::NAN);
            csv.row(
                &panel,
                &format!("{s} NR rule ftol = {tol:.0e}"),
                r.work,
                error(r, what),
                None,
                1,
            );
        }
    }
    // The paper's stopping rule, on the CG run: one black cross per tolerance.
    let nr: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.kappa == k && r.solver == Solver::Cg && r.mark == RowMark::NrRule)
        .map(|r| (r.work, error(r, what)))
        .collect();
    if !nr.is_empty() {
        curves.push(Curve {
            points: nr,
            markers_only: true,
            big: true,
            color: 8,
            marker: Some(Marker::Cross),
            ..Curve::default()
        });
    }
    curves
}

/// How each run ended and what the NR rule returned, in words.
fn caption(
    rows: &[BenchRow],
    kappas: &[f64],
    solvers: &[Solver],
    network: &str,
    costs: &WorkCosts,
) -> String {
    let mut ends = Vec::new();
    for &k in kappas {
        let parts: Vec<String> = solvers
            .iter()
            .filter_map(|&s| {
                let end = rows
                    .iter()
                    .find(|r| r.kappa == k && r.solver == s && r.mark == RowMark::End)?;
                Some(format!(
                    "{s} {} after {:.0} (sigma_S error {:.1e})",
                    end.termination.as_str(),
                    end.work,
                    end.sigma_s_error
                ))
            })
            .collect();
        ends.push(format!("kappa = {k:.0e}: {}", parts.join(", ")));
    }
    let mut nr = Vec::new();
    for &k in kappas {
        let parts: Vec<String> = rows
            .iter()
            .filter(|r| r.kappa == k && r.solver == Solver::Cg && r.mark == RowMark::NrRule)
            .map(|r| {
                format!(
                    "ftol = {:.0e}: sigma_S error {:.1e}, sigma_N {:.1e}",
                    r.mark_value.unwrap_or(f64::NAN),
                    r.sigma_s_error,
                    r.sigma_n_error
                )
            })
            .collect();
        if !parts.is_empty() {
            nr.push(format!("kappa = {k:.0e}: {}", parts.join("; ")));
        }
    }
    format!(
        "Fig. 6 (beyond the paper). Work-precision diagram of the minimizers on one strain step (gamma 0.0100 to 0.0125, from the relaxed state with the affine guess): the relative error of sigma_S (top) and of sigma_N relative to sigma_S (bottom) against Newton at a residual of 1e-12, along each run, against the work done. Work is counted in gradient evaluations, the other operations weighted by their cost measured with `mikado bench --only costs`: an energy evaluation {}, a Hessian assembly {}, a sparse Cholesky factorization {}, a solve with the factor {}, a Hessian-vector product {}. One column per kappa; each minimizer a line with its own symbol, its last state a large symbol; errors below {ERROR_FLOOR:.0e} drawn at that floor. Network: {network}. Where and why each run stopped: {}. Black crosses: where nonlinear CG with the Numerical Recipes stopping rule (frprmn, 2|dE| <= ftol (|E| + |E'| + 1e-10)), the paper's method, would have stopped and claimed convergence: {}. Wall times: fig6_seconds.csv.",
        costs.energy,
        costs.hessian,
        costs.factorization,
        costs.solve,
        costs.product,
        ends.join("; "),
        if nr.is_empty() {
            "not reached".to_string()
        } else {
            nr.join("; ")
        }
    )
}

/// The wall time of every recorded state: `solver,kappa,mark,mark_value,work,seconds`.
fn seconds_table(rows: &[BenchRow]) -> Result<String, DrawError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let e = |x: csv::Error| x.to_string();
    w.write_record(["solver", "kappa", "mark", "mark_value", "work", "seconds"])
        .map_err(e)?;
    for r in rows {
        let mark = match r.mark {
            RowMark::Work => "work",
            RowMark::Residual => "residual",
            RowMark::NrRule => "nr_rule",
            RowMark::End => "end",
        };
        w.write_record([
            r.solver.as_str(),
            &format!("{:e}", r.kappa),
            mark,
            &r.mark_value.map_or(String::new(), |v| format!("{v:e}")),
            &format!("{:e}", r.work),
            &format!("{:e}", r.seconds),
        ])
        .map_err(e)?;
    }
    let bytes = w.into_inner().map_err(|x| x.to_string())?;
    String::from_utf8(bytes).map_err(|x| DrawError(x.to_string()))
}
