//! Line charts with log axes, legends, spread bars and insets, drawn to an SVG string.
//! Log axes are drawn as linear axes of log10 of the data, over whole decades, labelled 1eK.

use super::DrawError;
use plotters::chart::SeriesAnno;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

mod layout;

use layout::*;
pub use layout::{layout, Layout};

/// One curve: points (x, y) in data units, optional spread bars (x, y_lo, y_hi).
#[derive(Clone, Debug, Default)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub spread: Vec<(f64, f64, f64)>,
    pub dashed: bool,
    /// Markers only, no line.
    pub markers_only: bool,
    /// Palette index.
    pub color: usize,
    /// A symbol at every point (besides the line, unless `markers_only`), so that curves
    /// read apart in grey scale and where they overlap.
    pub marker: Option<Marker>,
    /// Symbols drawn larger (an end point).
    pub big: bool,
}

/// A point symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
    /// An open circle.
    Ring,
}

impl Marker {
    /// Distinct symbols in a fixed order.
    pub const ALL: [Marker; 6] = [
        Marker::Circle,
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
        Marker::Ring,
    ];
}

/// Where an inset sits inside its panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Corner {
    #[default]
    UpperLeft,
    LowerRight,
    UpperRight,
    LowerLeft,
}

/// One panel of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_log: bool,
    pub y_log: bool,
    pub curves: Vec<Curve>,
    pub inset: Option<(Box<Panel>, Corner)>,
    /// The corner the legend prefers (None: no legend); `layout` moves it off the data.
    pub legend: Option<Corner>,
}

const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn tx(v: f64, log: bool) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

/// The axis range of transformed values: whole decades on log axes, 5% margins on linear ones.
fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        lo = lo.floor();
        hi = hi.ceil();
        if hi <= lo {
            hi = lo + 1.0;
        }
    } else {
        if hi <= lo {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            lo -= d;
            hi += d;
        }
        let m = 0.05 * (hi - lo);
        lo -= m;
        hi += m;
    }
    (lo, hi)
}

fn label(v: f64, log: bool) -> String {
    if log {
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else {
            String::new()
        }
    } else {
        let a = v.abs();
        if a != 0.0 && !(1e-3..1e4).contains(&a) {
            format!("{v:.1e}")
        } else {
            format!("{}", (v * 1e6).round() / 1e6)
        }
    }
}

pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A legend symbol centred at `at` (pixels): polygon body, outline polyline, and whether
/// the body is filled. No marker: an empty outline at the centre.
#[allow(clippy::type_complexity)]
fn legend_shape(m: Option<Marker>, at: (i32, i32)) -> (Vec<(i32, i32)>, Vec<(i32, i32)>, bool) {
    let (x, y) = at;
    let shift = |v: &[(i32, i32)]| v.iter().map(|&(a, b)| (x + a, y + b)).collect::<Vec<_>>();
    let octagon = [
        (3, 1),
        (1, 3),
        (-1, 3),
        (-3, 1),
        (-3, -1),
        (-1, -3),
        (1, -3),
        (3, -1),
        (3, 1),
    ];
    let closed = |v: &[(i32, i32)]| {
        let mut w = shift(v);
        w.push(w[0]);
        w
    };
    match m {
        None => (vec![at], vec![at], false),
        Some(Marker::Circle) => (shift(&octagon), shift(&octagon), true),
        Some(Marker::Ring) => (shift(&octagon), shift(&octagon), false),
        Some(Marker::Square) => {
            let sq = [(-3, -3), (3, -3), (3, 3), (-3, 3)];
            (shift(&sq), closed(&sq), true)
        }
        Some(Marker::Triangle) => {
            let t = [(0, -4), (4, 3), (-4, 3)];
            (shift(&t), closed(&t), true)
        }
        Some(Marker::Diamond) => {
            let d = [(0, -4), (4, 0), (0, 4), (-4, 0)];
            (shift(&d), closed(&d), true)
        }
        Some(Marker::Cross) => (
            vec![at],
            shift(&[(-3, -3), (3, 3), (0, 0), (3, -3), (-3, 3)]),
            false,
        ),
    }
}

type Chart<'c, 'b> = ChartContext<'c, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draw symbol `m` of radius `r` pixels at each of `pts`; returns the series, for its legend.
fn draw_symbols<'m, 'c, 'b>(
    chart: &'m mut Chart<'c, 'b>,
    m: Marker,
    pts: &[(f64, f64)],
    r: i32,
    col: RGBColor,
) -> Result<&'m mut SeriesAnno<'c, SVGBackend<'b>>, DrawError> {
    let (fill, line) = (col.filled(), col.stroke_width(2));
    let at = |q| EmptyElement::at(q);
    let drawn = match m {
        Marker::Circle => {
            chart.draw_series(pts.iter().map(|&q| at(q) + Circle::new((0, 0), r, fill)))
        }
        Marker::Ring => {
            chart.draw_series(pts.iter().map(|&q| at(q) + Circle::new((0, 0), r, line)))
        }
        Marker::Square => chart.draw_series(
            pts.iter()
                .map(|&q| at(q) + Rectangle::new([(-r, -r), (r, r)], fill)),
        ),
        Marker::Triangle => chart.draw_series(
            pts.iter()
                .map(|&q| at(q) + Polygon::new(vec![(0, -r - 1), (-r - 1, r), (r + 1, r)], fill)),
        ),
        Marker::Diamond => chart.draw_series(pts.iter().map(|&q| {
            at(q) + Polygon::new(vec![(0, -r - 1), (r + 1, 0), (0, r + 1), (-r - 1, 0)], fill)
        })),
        Marker::Cross => chart.draw_series(pts.iter().map(|&q| {
            at(q) + PathElement::new(vec![(-r, -r), (r, r), (0, 0), (r, -r), (-r, r)], line)
        })),
    };
    drawn.map_err(|x| DrawError(x.to_string()))
}

/// The transformed (log10 where the axis is logarithmic) ranges of a panel's data.
fn data_ranges(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let xs = p
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|q| q.0))
        .filter_map(|v| tx(v, p.x_log));
    let ys = p
        .curves
        .iter()
        .flat_map(|c| {
            c.points
                .iter()
                .map(|q| q.1)
                .chain(c.spread.iter().flat_map(|s| [s.1, s.2]))
        })
        .filter_map(|v| tx(v, p.y_log));
    (range(xs, p.x_log), range(ys, p.y_log))
}

/// The inset's box in pixels of its panel's area (w x h): (left, top, width, height).
fn inset_box(w: u32, h: u32, corner: Corner) -> (u32, u32, u32, u32) {
    let (iw, ih) = (w * 33 / 100, h * 4 / 10);
    let (left, top) = match corner {
        Corner::UpperLeft => (w * 14 / 100, h * 9 / 100),
        Corner::UpperRight => (w - iw - w * 3 / 100, h * 9 / 100),
        Corner::LowerRight => (w - iw - w * 3 / 100, h - ih - h * 14 / 100),
        Corner::LowerLeft => (w * 14 / 100, h - ih - h * 14 / 100),
    };
    (left, top, iw, ih)
}

/// The chart layout of a panel: margins, label areas, title.
fn builder<'a, 'b>(
    area: &'a Area<'b>,
    p: &Panel,
    small: bool,
) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let font = font_size(small);
    let mut b = ChartBuilder::on(area);
    b.margin(if small { 4 } else { 10 })
        .x_label_area_size(if small { 26 } else { 40 })
        .y_label_area_size(if small { 40 } else { 62 });
    if !p.title.is_empty() {
        b.caption(p.title.clone(), ("sans-serif", font + 2));
    }
    b
}

/// The plotting rectangle (pixel ranges in x and y) of a panel of `w` x `h` pixels, from a
/// throwaway chart with the same layout.
fn plot_rect(
    w: u32,
    h: u32,
    p: &Panel,
    small: bool,
) -> (std::ops::Range<i32>, std::ops::Range<i32>) {
    let mut scratch = String::new();
    let area = SVGBackend::with_string(&mut scratch, (w, h)).into_drawing_area();
    let chart = builder(&area, p, small).build_cartesian_2d(0.0..1.0, 0.0..1.0);
    chart.map_or((0..w as i32, 0..h as i32), |c| {
        c.plotting_area().get_pixel_range()
    })
}

fn draw_panel(area: &Area<'_>, p: &Panel, small: bool) -> Result<(), DrawError> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let (w, h) = area.dim_in_pixel();
    let ((x0, x1), _) = data_ranges(p);
    let placed = layout(p, w, h, small)?;
    let (y0, y1) = (placed.y_bottom, placed.y_top);
    let font = font_size(small);
    let mut chart = builder(area, p, small)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    let (xl, yl) = (p.x_log, p.y_log);
    // Labels: one a decade on a log axis, at most 5 (inset) or 9; 6 on a linear one.
    let labels = |log: bool, lo: f64, hi: f64| {
        if log {
            ((hi - lo) as usize + 1).min(if small { 5 } else { 9 })
        } else {
            6
        }
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(labels(xl, x0, x1))
        .y_labels(labels(yl, y0, y1))
        .x_label_formatter(&|v| label(*v, xl))
        .y_label_formatter(&|v| label(*v, yl))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", font))
        .axis_desc_style(("sans-serif", font))
        .draw()
        .map_err(|x| e(&x))?;
    for c in &p.curves {
        draw_curve(&mut chart, c, (xl, yl), small)?;
    }
    if let Some(corner) = placed.legend {
        chart
            .configure_series_labels()
            .position(position(corner))
            .label_font(("sans-serif", font - 2))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(|x| e(&x))?;
    }
    if let (Some((inset, _)), Some(corner)) = (&p.inset, placed.inset) {
        let (left, top, iw, ih) = inset_box(w, h, corner);
        let sub = area.clone().shrink((left, top), (iw, ih));
        sub.fill(&WHITE).map_err(|x| e(&x))?;
        draw_panel(&sub, inset, true)?;
    }
    Ok(())
}

/// One curve on `chart` (axes log as `(xl, yl)`): its error bars, its line (solid or
/// dashed) or symbols, its legend entry, and its symbols on the line.
fn draw_curve<'c, 'b: 'c>(
    chart: &mut Chart<'c, 'b>,
    c: &Curve,
    (xl, yl): (bool, bool),
    small: bool,
) -> Result<(), DrawError> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let col = color(c.color);
    let pts: Vec<(f64, f64)> = c
        .points
        .iter()
        .filter_map(|&(x, y)| Some((tx(x, xl)?, tx(y, yl)?)))
        .collect();
    for &(x, lo, hi) in &c.spread {
        if let (Some(x), Some(lo), Some(hi)) = (tx(x, xl), tx(lo, yl), tx(hi, yl)) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    col.mix(0.6).stroke_width(1),
                )))
                .map_err(|x| e(&x))?;
        }
    }
    let r = match (small, c.big) {
        (true, false) => 2,
        (false, false) => 3,
        (true, true) => 4,
        (false, true) => 6,
    };
    let anno = if c.markers_only {
        draw_symbols(chart, c.marker.unwrap_or(Marker::Circle), &pts, r, col)?
    } else if c.dashed {
        chart
            .draw_series(DashedLineSeries::new(
                pts.clone(),
                6,
                4,
                col.stroke_width(2),
            ))
            .map_err(|x| e(&x))?
    } else {
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(|x| e(&x))?
    };
    if !c.label.is_empty() {
        let (dashed, only, marker) = (c.dashed, c.markers_only, c.marker);
        anno.label(c.label.as_str()).legend(move |(x, y)| {
            let len = if dashed { 6 } else { 16 };
            let base = EmptyElement::at((x, y));
            let line = PathElement::new(
                vec![(0, 0), (if only { 0 } else { len }, 0)],
                col.stroke_width(2),
            );
            // One element type for every symbol: a polygon (the filled body) and a
            // polyline (the outline).
            let (body, outline, filled) = legend_shape(marker, (8, 0));
            let fill = if filled {
                col.filled()
            } else {
                col.mix(0.0).filled()
            };
            base + line + Polygon::new(body, fill) + PathElement::new(outline, col.stroke_width(1))
        });
    }
    if let (Some(m), false) = (c.marker, c.markers_only) {
        draw_symbols(chart, m, &pts, r, col)?;
    }
    Ok(())
}

/// Draw panels on a grid of `cols` columns, each `panel_px` pixels, to an SVG string.
pub fn draw(panels: &[Panel], cols: usize, panel_px: (u32, u32)) -> Result<String, DrawError> {
    draw_keyed(panels, cols, panel_px, &[])
}

/// As `draw`, with one key for the whole figure in a strip below the panels: each entry
/// the line and symbol of a curve and its label (curves' own legends are drawn as well
/// where a panel asks for one).
pub fn draw_keyed(
    panels: &[Panel],
    cols: usize,
    panel_px: (u32, u32),
    key: &[Curve],
) -> Result<String, DrawError> {
    let key_h = if key.is_empty() { 0 } else { 34 };
    grid_svg(panels.len(), cols, panel_px, key_h, |areas, strip| {
        for (area, p) in areas.iter().zip(panels) {
            draw_panel(area, p, false)?;
        }
        draw_key_strip(strip, key)
    })
}

/// An SVG of `n` panels of `panel_px` pixels on a grid of `cols` columns, with a strip of
/// `strip_h` pixels below them; `draw` fills the panel areas (row by row) and the strip.
pub fn grid_svg(
    n: usize,
    cols: usize,
    panel_px: (u32, u32),
    strip_h: u32,
    draw: impl FnOnce(&[Area<'_>], &Area<'_>) -> Result<(), DrawError>,
) -> Result<String, DrawError> {
    let cols = cols.max(1);
    let rows = n.div_ceil(cols).max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(
            &mut svg,
            (panel_px.0 * cols as u32, panel_px.1 * rows as u32 + strip_h),
        )
        .into_drawing_area();
        root.fill(&WHITE).map_err(|x| x.to_string())?;
        let (top, strip) = root.split_vertically(panel_px.1 * rows as u32);
        draw(&top.split_evenly((rows, cols)), &strip)?;
        root.present().map_err(|x| x.to_string())?;
    }
    Ok(svg)
}

/// The entries of a figure's key in a row: each curve's line and symbol, and its label.
fn draw_key_strip(strip: &Area<'_>, key: &[Curve]) -> Result<(), DrawError> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let mut x = 16i32;
    for c in key {
        let col = color(c.color);
        let y = 16i32;
        if !c.markers_only {
            strip
                .draw(&PathElement::new(
                    vec![(x, y), (x + 22, y)],
                    col.stroke_width(2),
                ))
                .map_err(|v| e(&v))?;
        }
        let (body, outline, filled) = legend_shape(c.marker, (x + 11, y));
        let fill = if filled {
            col.filled()
        } else {
            col.mix(0.0).filled()
        };
        strip.draw(&Polygon::new(body, fill)).map_err(|v| e(&v))?;
        strip
            .draw(&PathElement::new(outline, col.stroke_width(1)))
            .map_err(|v| e(&v))?;
        strip
            .draw(&Text::new(
                c.label.clone(),
                (x + 28, y - 7),
                ("sans-serif", 14).into_font(),
            ))
            .map_err(|v| e(&v))?;
        x += 48 + 8 * c.label.len() as i32;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
