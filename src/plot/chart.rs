//! Line charts with log axes, legends, spread bars and insets, drawn to an SVG string.
//! Log axes are drawn as linear axes of log10 of the data, over whole decades, labelled 1eK.

use super::DrawError;
use plotters::chart::SeriesAnno;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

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

/// Where a panel puts its legend and its inset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The legend's corner (None: the panel draws no legend).
    pub legend: Option<Corner>,
    /// The inset's corner (None: the panel has no inset).
    pub inset: Option<Corner>,
    /// The top of the y axis to draw (transformed units): the data's, or higher to make room.
    pub y_top: f64,
    /// The bottom of the y axis (below the data's where it was extended downwards).
    pub y_bottom: f64,
    /// Points of the main panel (spread bars included) under the legend or the inset: 0
    /// unless the panel is too full for any placement to help.
    pub covered: usize,
}

fn position(c: Corner) -> SeriesLabelPosition {
    match c {
        Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
        Corner::UpperRight => SeriesLabelPosition::UpperRight,
        Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        Corner::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

/// The font size of a panel's labels, and of its legend.
fn font_size(small: bool) -> u32 {
    if small {
        11
    } else {
        15
    }
}

/// The legend's size in pixels, as plotters lays it out: the text block of the labels, the
/// symbol area (30) and a margin (10) on every side.
fn legend_size(p: &Panel, small: bool) -> Result<Option<(i32, i32)>, DrawError> {
    let labels: Vec<&str> = p
        .curves
        .iter()
        .filter(|c| !c.label.is_empty())
        .map(|c| c.label.as_str())
        .collect();
    if p.legend.is_none() || labels.is_empty() {
        return Ok(None);
    }
    let font: TextStyle = ("sans-serif", font_size(small) - 2).into();
    let mut text = MultiLineText::<_, &str>::new((0, 0), &font);
    for l in labels {
        text.push_line(l);
    }
    let (w, h) = text
        .estimate_dimension()
        .map_err(|e| format!("legend text: {e}"))?;
    Ok(Some((w + 30 + 20, h + 20)))
}

/// A box in pixels of the panel's area: (left, top, right, bottom).
type PixelBox = (f64, f64, f64, f64);

/// The legend's box in a plotting area (`px`, `py` in pixels), 5 pixels in from `corner`.
fn legend_box(
    px: &std::ops::Range<i32>,
    py: &std::ops::Range<i32>,
    size: (i32, i32),
    corner: Corner,
) -> PixelBox {
    let (lw, lh) = (size.0 as f64, size.1 as f64);
    let left = match corner {
        Corner::UpperLeft | Corner::LowerLeft => px.start as f64 + 5.0,
        Corner::UpperRight | Corner::LowerRight => px.end as f64 - lw - 5.0,
    };
    let top = match corner {
        Corner::UpperLeft | Corner::UpperRight => py.start as f64 + 5.0,
        Corner::LowerLeft | Corner::LowerRight => py.end as f64 - lh - 5.0,
    };
    (left, top, left + lw, top + lh)
}

fn overlap(a: PixelBox, b: PixelBox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Where a panel of `w` x `h` pixels puts its legend and its inset so that neither hides a
/// point of the main panel (spread bars included) nor the other: the requested corners if
/// they are free, else the inset moves first (to the first free corner), then the legend;
/// where no pair of corners is free the y axis is extended upwards (a decade at a time on a
/// log axis, 40% on a linear one, at most 4 times). If the panel is too full for any of
/// this, the placement that hides the fewest points, and their number.
pub fn layout(p: &Panel, w: u32, h: u32, small: bool) -> Result<Layout, DrawError> {
    let ((x0, x1), (y0, y1)) = data_ranges(p);
    let (px, py) = plot_rect(w, h, p, small);
    let points: Vec<(f64, f64)> = p
        .curves
        .iter()
        .flat_map(|c| {
            c.points
                .iter()
                .copied()
                .chain(c.spread.iter().flat_map(|s| [(s.0, s.1), (s.0, s.2)]))
        })
        .filter_map(|(x, y)| Some((tx(x, p.x_log)?, tx(y, p.y_log)?)))
        .collect();
    // Points in a box with a symbol's radius of margin, on a y axis from `y0` to `y1`.
    let covered = |b: PixelBox, (y0, y1): (f64, f64)| {
        let (l, t, r, bt) = (b.0 - 4.0, b.1 - 4.0, b.2 + 4.0, b.3 + 4.0);
        points
            .iter()
            .filter(|&&(x, y)| {
                let sx = px.start as f64 + (x - x0) / (x1 - x0) * (px.end - px.start) as f64;
                let sy = py.end as f64 - (y - y0) / (y1 - y0) * (py.end - py.start) as f64;
                sx >= l && sx <= r && sy >= t && sy <= bt
            })
            .count()
    };
    let corners = |first: Corner| {
        let mut v = vec![first];
        for c in [
            Corner::UpperLeft,
            Corner::UpperRight,
            Corner::LowerRight,
            Corner::LowerLeft,
        ] {
            if c != first {
                v.push(c);
            }
        }
        v
    };
    let legend = legend_size(p, small)?.map(|size| {
        let want = p.legend.expect("a legend has a corner");
        (size, corners(want))
    });
    let inset = p.inset.as_ref().map(|(_, c)| corners(*c));
    let inset_px = |c: Corner| {
        let (l, t, iw, ih) = inset_box(w, h, c);
        (l as f64, t as f64, (l + iw) as f64, (t + ih) as f64)
    };
    // Every pair of corners, in order of preference, with the points it hides.
    let candidates = |ys: (f64, f64)| {
        let mut out: Vec<(Option<Corner>, Option<Corner>, usize)> = Vec::new();
        let legends: Vec<Option<Corner>> = match &legend {
            Some((_, cs)) => cs.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        for lc in legends {
            let lbox = lc.map(|c| legend_box(&px, &py, legend.as_ref().expect("legend").0, c));
            let insets: Vec<Option<Corner>> = match &inset {
                Some(cs) => cs.iter().copied().map(Some).collect(),
                None => vec![None],
            };
            for ic in insets {
                let ibox = ic.map(inset_px);
                if let (Some(a), Some(b)) = (lbox, ibox) {
                    if overlap(a, b) {
                        continue;
                    }
                }
                let n = lbox.map_or(0, |b| covered(b, ys)) + ibox.map_or(0, |b| covered(b, ys));
                out.push((lc, ic, n));
            }
        }
        out
    };
    // The y axis as drawn: the data's, then extended upwards, downwards, or both.
    let step = |n: f64| if p.y_log { n } else { 0.4 * n * (y1 - y0) };
    let mut ranges = vec![(y0, y1)];
    for n in 1..=4 {
        let n = n as f64;
        ranges.extend([
            (y0, y1 + step(n)),
            (y0 - step(n), y1),
            (y0 - step(n), y1 + step(n)),
        ]);
    }
    for &ys in &ranges {
        if let Some(&(l, i, _)) = candidates(ys).iter().find(|c| c.2 == 0) {
            return Ok(Layout {
                legend: l,
                inset: i,
                y_bottom: ys.0,
                y_top: ys.1,
                covered: 0,
            });
        }
    }
    // The fewest points hidden, on the most extended axis; where every pair overlaps, the
    // preferred corners, and the points under both boxes.
    let ys = *ranges.last().expect("at least the data's range");
    let (l, i, n) = candidates(ys)
        .into_iter()
        .min_by_key(|c| c.2)
        .unwrap_or_else(|| {
            let l = legend
                .as_ref()
                .map(|(size, cs)| (cs[0], legend_box(&px, &py, *size, cs[0])));
            let i = inset.as_ref().map(|cs| cs[0]);
            let n =
                l.map_or(0, |(_, b)| covered(b, ys)) + i.map_or(0, |c| covered(inset_px(c), ys));
            (l.map(|x| x.0), i, n)
        });
    Ok(Layout {
        legend: l,
        inset: i,
        y_bottom: ys.0,
        y_top: ys.1,
        covered: n,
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
    let nx = if xl {
        ((x1 - x0) as usize + 1).min(if small { 5 } else { 9 })
    } else {
        6
    };
    let ny = if yl {
        ((y1 - y0) as usize + 1).min(if small { 5 } else { 9 })
    } else {
        6
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&|v| label(*v, xl))
        .y_label_formatter(&|v| label(*v, yl))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", font))
        .axis_desc_style(("sans-serif", font))
        .draw()
        .map_err(|x| e(&x))?;
    for c in &p.curves {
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
            draw_symbols(&mut chart, c.marker.unwrap_or(Marker::Circle), &pts, r, col)?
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
                base + line
                    + Polygon::new(body, fill)
                    + PathElement::new(outline, col.stroke_width(1))
            });
        }
        if let (Some(m), false) = (c.marker, c.markers_only) {
            draw_symbols(&mut chart, m, &pts, r, col)?;
        }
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
mod tests {
    use super::*;

    #[test]
    fn log_ranges_cover_whole_decades_and_drop_nonpositive_values() {
        assert_eq!(range([-2.5, 0.3].into_iter(), true), (-3.0, 1.0));
        assert_eq!(tx(-1.0, true), None);
        assert_eq!(tx(100.0, true), Some(2.0));
        assert_eq!(label(-3.0, true), "1e-3");
        assert_eq!(label(-2.5, true), "");
    }

    fn panel_with_inset(points: Vec<(f64, f64)>, corner: Corner) -> Panel {
        let inset = Panel {
            curves: vec![Curve {
                points: vec![(1.0, 1.0), (2.0, 2.0)],
                ..Curve::default()
            }],
            ..Panel::default()
        };
        Panel {
            curves: vec![Curve {
                points,
                ..Curve::default()
            }],
            inset: Some((Box::new(inset), corner)),
            ..Panel::default()
        }
    }

    #[test]
    fn an_inset_moves_off_the_data_or_makes_room_above_it() {
        // A rising line: the upper-left corner is free and is kept.
        let rising: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, i as f64)).collect();
        let p = panel_with_inset(rising, Corner::UpperLeft);
        let l = layout(&p, 560, 420, false).unwrap();
        assert_eq!((l.inset, l.covered), (Some(Corner::UpperLeft), 0));
        // A falling line covers the upper left and lower right: another corner is chosen.
        let falling: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 50.0 - i as f64)).collect();
        let p = panel_with_inset(falling, Corner::UpperLeft);
        let l = layout(&p, 560, 420, false).unwrap();
        assert_eq!(l.covered, 0);
        assert!(
            matches!(l.inset, Some(Corner::UpperRight | Corner::LowerLeft)),
            "{l:?}"
        );
        // Data everywhere: the y axis grows above the data until a corner is free.
        let grid: Vec<(f64, f64)> = (0..400)
            .map(|i| ((i % 20) as f64, (i / 20) as f64))
            .collect();
        let p = panel_with_inset(grid, Corner::LowerRight);
        let l = layout(&p, 560, 420, false).unwrap();
        assert_eq!(l.covered, 0);
        let ((_, _), (_, data_top)) = data_ranges(&p);
        assert!(l.y_top > data_top, "{} {data_top}", l.y_top);
        // The corner of the panel's own legend is never taken, even where it is free.
        let rising: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, i as f64)).collect();
        let mut p = panel_with_inset(rising, Corner::LowerRight);
        p.curves[0].label = "rising".into();
        p.legend = Some(Corner::LowerRight);
        let l = layout(&p, 560, 420, false).unwrap();
        assert_eq!(l.covered, 0);
        assert_eq!(l.legend, Some(Corner::LowerRight));
        assert_ne!(l.inset, Some(Corner::LowerRight));
    }

    #[test]
    fn a_legend_moves_off_the_data() {
        // A falling line through the upper left: the legend asked there goes elsewhere.
        let falling: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 50.0 - i as f64)).collect();
        let mut p = Panel {
            curves: vec![Curve {
                label: "a long label for a falling line".into(),
                points: falling,
                ..Curve::default()
            }],
            legend: Some(Corner::UpperLeft),
            ..Panel::default()
        };
        let l = layout(&p, 560, 420, false).unwrap();
        assert_eq!(l.covered, 0);
        assert!(
            matches!(l.legend, Some(Corner::UpperRight | Corner::LowerLeft)),
            "{l:?}"
        );
        // Its box is where plotters draws it: at the requested corner of a free panel the
        // drawn SVG's legend rectangle starts 5 pixels in from the plotting area.
        p.curves[0].points = vec![(0.0, 0.0), (1.0, 0.0)];
        let (px, py) = plot_rect(560, 420, &p, false);
        let size = legend_size(&p, false).unwrap().unwrap();
        let b = legend_box(&px, &py, size, Corner::UpperLeft);
        let svg = draw(&[p.clone()], 1, (560, 420)).unwrap();
        let rect = format!(
            r#"<rect x="{}" y="{}" width="{}" height="{}""#,
            b.0, b.1, size.0, size.1
        );
        assert!(svg.contains(&rect), "{rect} not in {svg}");
    }

    #[test]
    fn a_chart_names_its_curves() {
        let p = Panel {
            title: "t".into(),
            x_log: true,
            y_log: true,
            curves: vec![Curve {
                label: "kappa = 1e-5".into(),
                points: vec![(1e-3, 1e-4), (1e-1, 1e-2)],
                ..Curve::default()
            }],
            legend: Some(Corner::UpperLeft),
            ..Panel::default()
        };
        let svg = draw(&[p], 1, (400, 300)).unwrap();
        assert!(svg.contains("kappa = 1e-5"));
        assert!(svg.contains("1e-3"));
    }
}
