//! Fig. 8 (beyond the paper): a stability map of the minimizers.
//!
//! One panel per minimizer: kappa (rows) against the strain steps of a shear run (columns);
//! each cell coloured by how that step's minimization ended under the work budget (green
//! when it converged, darker the more work it took), a black dot where the reference
//! Newton run did not converge either. A last panel shows the tool's own shear runs (Newton
//! with halvings) at one kappa against density. `fig8.csv` has one row per cell.

use super::builder::Drawn;
use super::chart::{grid_svg, Area};
use super::DrawError;
use crate::bench::stability::StabilityCell;
use crate::minimize::{Solver, Termination};
use crate::shear::observe::Row;
use plotters::prelude::*;

/// The colour of a minimization that did not converge, by why it stopped.
fn failure_colour(t: Termination) -> RGBColor {
    match t {
        Termination::Converged => RGBColor(0, 109, 44),
        Termination::MaxIter | Termination::TimeLimit | Termination::WorkLimit => {
            RGBColor(253, 141, 60)
        }
        Termination::Stalled => RGBColor(117, 107, 177),
        Termination::LineSearchFailed => RGBColor(215, 48, 39),
        Termination::TrustRegionCollapsed => RGBColor(254, 196, 79),
        Termination::NotDescent => RGBColor(231, 41, 138),
        Termination::Saddle => RGBColor(49, 130, 189),
        Termination::NonFinite => RGBColor(0, 0, 0),
        Termination::FactorizationFailed => RGBColor(150, 150, 150),
        Termination::Collapsed => RGBColor(140, 81, 10),
    }
}

/// Green from light (t = 0, little work) to dark (t = 1, the most work).
fn converged_colour(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(mix(199.0, 0.0), mix(233.0, 109.0), mix(192.0, 44.0))
}

/// The reasons shown in the key, in order.
const KEY: [(Termination, &str); 9] = [
    (Termination::WorkLimit, "work or iteration limit"),
    (Termination::Stalled, "stalled"),
    (Termination::LineSearchFailed, "line search failed"),
    (Termination::TrustRegionCollapsed, "trust region collapsed"),
    (Termination::NotDescent, "not descent"),
    (Termination::Saddle, "saddle"),
    (Termination::Collapsed, "collapsed"),
    (Termination::NonFinite, "non-finite"),
    (Termination::FactorizationFailed, "factorization failed"),
];

/// One cell to draw: column (step), row, how it ended, its shade (0..1), a dot.
struct Cell {
    col: usize,
    row: usize,
    termination: Termination,
    shade: f64,
    dot: bool,
}

/// One panel: a title, the row labels (bottom first), the strains of the columns, cells.
struct Grid {
    title: String,
    rows: Vec<String>,
    gammas: Vec<f64>,
    cells: Vec<Cell>,
}

/// log(v) / log(max) in [0, 1] (0 for v <= 1).
fn log_share(v: f64, max: f64) -> f64 {
    if v <= 1.0 || max <= 1.0 {
        0.0
    } else {
        v.ln() / max.ln()
    }
}

fn draw_grid(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    g: &Grid,
) -> Result<(), DrawError> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let n = g.gammas.len().max(1);
    let m = g.rows.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .caption(&g.title, ("sans-serif", 15))
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(0.5f64..n as f64 + 0.5, -0.5f64..m as f64 - 0.5)
        .map_err(|x| e(&x))?;
    let gammas = g.gammas.clone();
    let rows = g.rows.clone();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n.min(9))
        .y_labels(m)
        .x_label_formatter(&|v| {
            let i = v.round() as usize;
            if (v - v.round()).abs() < 1e-6 && i >= 1 && i <= gammas.len() {
                format!("{:.0e}", gammas[i - 1])
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|v| {
            let j = v.round();
            if (v - j).abs() < 1e-6 && j >= 0.0 && (j as usize) < rows.len() {
                rows[j as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc("gamma of the step")
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    chart
        .draw_series(g.cells.iter().map(|c| {
            let (x, y) = (c.col as f64, c.row as f64);
            let colour = if c.termination.converged() {
                converged_colour(c.shade)
            } else {
                failure_colour(c.termination)
            };
            Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], colour.filled())
        }))
        .map_err(|x| e(&x))?;
    chart
        .draw_series(
            g.cells
                .iter()
                .filter(|c| c.dot)
                .map(|c| Circle::new((c.col as f64, c.row as f64), 2, BLACK.filled())),
        )
        .map_err(|x| e(&x))?;
    Ok(())
}

/// The key below the panels: the colour of each reason, and the green ramp of work.
fn draw_key(area: &Area<'_>) -> Result<(), DrawError> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let style = ("sans-serif", 13).into_font();
    let mut x = 12i32;
    let put = |label: &str, colour: RGBColor, x: &mut i32| -> Result<(), DrawError> {
        area.draw(&Rectangle::new([(*x, 10), (*x + 14, 24)], colour.filled()))
            .map_err(|v| e(&v))?;
        area.draw(&Text::new(label.to_string(), (*x + 18, 11), style.clone()))
            .map_err(|v| e(&v))?;
        *x += 26 + 7 * label.len() as i32;
        Ok(())
    };
    put("converged, little work", converged_colour(0.0), &mut x)?;
    put("converged, much work", converged_colour(1.0), &mut x)?;
    for (t, label) in KEY {
        put(label, failure_colour(t), &mut x)?;
    }
    Ok(())
}

/// The CSV of every cell.
fn table(cells: &[StabilityCell], newton: &[(f64, Vec<Row>)]) -> Result<String, DrawError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let e = |x: csv::Error| x.to_string();
    w.write_record([
        "panel",
        "solver",
        "kappa",
        "density",
        "step",
        "gamma",
        "termination",
        "work",
        "iterations",
        "reference_converged",
    ])
    .map_err(e)?;
    for c in cells {
        w.write_record([
            "kappa",
            c.solver.as_str(),
            &format!("{:e}", c.kappa),
            "",
            &c.step.to_string(),
            &format!("{:e}", c.gamma),
            c.termination.as_str(),
            &format!("{:e}", c.work),
            &c.iterations.to_string(),
            &c.reference_converged.to_string(),
        ])
        .map_err(e)?;
    }
    for (d, rows) in newton {
        for (i, r) in rows.iter().enumerate() {
            w.write_record([
                "density",
                "newton",
                "",
                &format!("{d:e}"),
                &(i + 1).to_string(),
                &format!("{:e}", r.gamma),
                r.termination.as_str(),
                "",
                &r.iterations.to_string(),
                "",
            ])
            .map_err(e)?;
        }
    }
    let bytes = w.into_inner().map_err(|x| x.to_string())?;
    String::from_utf8(bytes).map_err(|x| DrawError(x.to_string()))
}

/// Fig. 8 from the stability cells (each under `work_limit`) and the Newton runs at
/// `newton_kappa` by density.
pub fn fig8(
    cells: &[StabilityCell],
    newton: &[(f64, Vec<Row>)],
    work_limit: f64,
    newton_kappa: f64,
    network: &str,
) -> Result<Drawn, DrawError> {
    let mut solvers: Vec<Solver> = Vec::new();
    for c in cells {
        if !solvers.contains(&c.solver) {
            solvers.push(c.solver);
        }
    }
    let mut kappas: Vec<f64> = cells.iter().map(|c| c.kappa).collect();
    kappas.sort_by(f64::total_cmp);
    kappas.dedup();
    let mut steps: Vec<(usize, f64)> = cells.iter().map(|c| (c.step, c.gamma)).collect();
    steps.sort_by_key(|s| s.0);
    steps.dedup_by_key(|s| s.0);
    let gammas: Vec<f64> = steps.iter().map(|s| s.1).collect();
    let mut grids = Vec::new();
    let mut summary = Vec::new();
    for &s in &solvers {
        let mine: Vec<&StabilityCell> = cells.iter().filter(|c| c.solver == s).collect();
        let failed = mine.iter().filter(|c| !c.termination.converged()).count();
        summary.push(format!("{s} {failed} of {}", mine.len()));
        grids.push(Grid {
            title: format!("{s}: kappa against the step"),
            rows: kappas.iter().map(|k| format!("{k:.0e}")).collect(),
            gammas: gammas.clone(),
            cells: mine
                .iter()
                .map(|c| Cell {
                    col: c.step,
                    row: kappas.iter().position(|k| *k == c.kappa).unwrap_or(0),
                    termination: c.termination,
                    shade: log_share(c.work, work_limit),
                    dot: !c.reference_converged,
                })
                .collect(),
        });
    }
    let max_it = newton
        .iter()
        .flat_map(|(_, rows)| rows.iter().map(|r| r.iterations))
        .max()
        .unwrap_or(1) as f64;
    let mut newton_failed = Vec::new();
    if !newton.is_empty() {
        let (grid, failed) = newton_grid(newton, newton_kappa, max_it);
        grids.push(grid);
        newton_failed = failed;
    }
    let svg = grid_svg(grids.len(), 3, (520, 300), 36, |areas, strip| {
        for (area, g) in areas.iter().zip(&grids) {
            draw_grid(area, g)?;
        }
        draw_key(strip)
    })?;
    let caption = format!(
        "Fig. 8 (beyond the paper). Where each minimizer fails. One panel per minimizer: kappa against the strain steps of a shear run on {network}; cell (kappa, step i) starts from the Newton-relaxed state at step i-1 moved affinely to step i and is minimized to the profile's residual tolerance (shear.ftol) under a budget of {:.0e} gradient evaluations (the work unit of Fig. 6). Green: converged, darker the more work (log scale, up to the budget); other colours: why it stopped (key below); a black dot: the reference Newton step (with halvings) did not converge there either. Steps not converged: {}. Last panel: the profile's own shear runs (Newton with up to 4 halvings) at kappa = {:.0e} against density, darker the more Newton iterations (up to {max_it:.0}); steps not converged: {}. Every cell is a row of fig8.csv.",
        work_limit,
        summary.join(", "),
        newton_kappa,
        if newton_failed.is_empty() {
            "none shown".to_string()
        } else {
            newton_failed.join(", ")
        }
    );
    Ok(Drawn {
        svg,
        csv: table(cells, newton)?,
        caption,
        extra: Vec::new(),
    })
}

/// The last panel: the profile's own shear runs at `newton_kappa`, one row per density,
/// shaded by their Newton iterations (up to `max_it`); and each density's count of steps
/// not converged.
fn newton_grid(newton: &[(f64, Vec<Row>)], newton_kappa: f64, max_it: f64) -> (Grid, Vec<String>) {
    let mut failed = Vec::new();
    let mut cells = Vec::new();
    for (j, (d, rows)) in newton.iter().enumerate() {
        let bad = rows.iter().filter(|r| !r.converged).count();
        failed.push(format!("L/l_c = {d}: {bad}"));
        for (i, r) in rows.iter().enumerate() {
            cells.push(Cell {
                col: i + 1,
                row: j,
                termination: if r.converged {
                    Termination::Converged
                } else {
                    r.termination
                },
                shade: log_share(r.iterations as f64, max_it),
                dot: false,
            });
        }
    }
    let grid = Grid {
        title: format!(
            "shear runs (newton, halvings), kappa = {:.0e}",
            newton_kappa
        ),
        rows: newton.iter().map(|(d, _)| format!("L/l_c {d}")).collect(),
        gammas: newton[0].1.iter().map(|r| r.gamma).collect(),
        cells,
    };
    (grid, failed)
}
