//! Where a panel's legend and inset go: the placement, among the corners, that hides no
//! point of the data (or the fewest), and the pixel boxes it is judged on.

use super::*;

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

pub(super) fn position(c: Corner) -> SeriesLabelPosition {
    match c {
        Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
        Corner::UpperRight => SeriesLabelPosition::UpperRight,
        Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        Corner::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

/// The font size of a panel's labels, and of its legend.
pub(super) fn font_size(small: bool) -> u32 {
    if small {
        11
    } else {
        15
    }
}

/// The legend's size in pixels, as plotters lays it out: the text block of the labels, the
/// symbol area (30) and a margin (10) on every side.
pub(super) fn legend_size(p: &Panel, small: bool) -> Result<Option<(i32, i32)>, DrawError> {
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
pub(super) fn legend_box(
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

pub(super) fn overlap(a: PixelBox, b: PixelBox) -> bool {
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
