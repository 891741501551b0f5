//! Picture of a network (paper Fig. 1): filaments, plates, crosslinks; optionally a strained
//! state with each segment coloured by its strain (red stretched, blue compressed).

use super::PlotError;
use crate::geom::Vec2;
use crate::network::{Network, Role};
use std::path::Path;

/// What to draw: the reference network, or a deformed state of it.
pub struct NetworkPicture<'a> {
    pub net: &'a Network,
    /// Node positions of a deformed state (reference positions when `None`).
    pub positions: Option<&'a [Vec2]>,
    /// Shear strain of the state: the top plate is displaced by gamma W.
    pub gamma: f64,
    /// Per-segment strain (l - l0)/l0, coloured when given; its magnitude saturates the
    /// colour at `strain_scale`.
    pub segment_strain: Option<&'a [f64]>,
    pub strain_scale: f64,
    pub title: String,
}

/// The colour of a segment of strain `e` with the colour saturating at |e| = `scale`:
/// white through red when stretched, through blue when compressed.
fn strain_colour(e: f64, scale: f64) -> (u8, u8, u8) {
    let t = (e.abs() / scale).min(1.0);
    let fade = (200.0 * (1.0 - t)) as u8;
    if e >= 0.0 {
        (220, fade, fade)
    } else {
        (fade, fade, 220)
    }
}

/// Draw to an SVG file `size_px` pixels wide. Written by hand rather than through plotters,
/// so that coordinates keep sub-pixel precision (straight filaments stay straight at any
/// size); a strained state gets a colour scale of segment strain below the picture.
pub fn draw_network(pic: &NetworkPicture, path: &Path, size_px: u32) -> Result<(), PlotError> {
    let f = Frame::new(pic, size_px);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{size_px}\" height=\"{:.0}\" viewBox=\"0 0 {size_px} {:.0}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{:.1}\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\" text-anchor=\"middle\">{}</text>\n<g stroke-width=\"{:.2}\" stroke-linecap=\"round\">\n",
        f.height.ceil(),
        f.height.ceil(),
        f.width / 2.0,
        xml_escape(&pic.title),
        f.stroke
    );
    segments(&mut svg, pic, &f);
    svg.push_str("</g>\n");
    // Plates.
    let w = pic.net.width;
    for y in [0.0, w] {
        svg.push_str(&format!(
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"black\" stroke-width=\"{:.2}\"/>\n",
            f.px(f.x_lo),
            f.py(y),
            f.px(f.x_hi),
            f.py(y),
            3.0 * f.stroke
        ));
    }
    // Crosslinks: free nodes on two or more filaments.
    svg.push_str("<g fill=\"black\">\n");
    let shared = shared_nodes(pic.net);
    for (i, n) in pic.net.nodes.iter().enumerate() {
        if shared[i] && n.role == Role::Free {
            let p = position(pic, i as u32);
            svg.push_str(&format!(
                "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\"/>\n",
                f.px(p.x),
                f.py(p.y),
                f.stroke
            ));
        }
    }
    svg.push_str("</g>\n");
    if pic.segment_strain.is_some() {
        svg.push_str(&colour_bar(
            pic.strain_scale,
            f.width,
            f.title_h + f.plot_h + 10.0,
        ));
    }
    svg.push_str("</svg>\n");
    crate::hash::write_atomic(path, svg.as_bytes()).map_err(|e| PlotError {
        path: path.to_path_buf(),
        msg: e.to_string(),
    })
}

/// The picture's frame: the data range (the sheared cell and a margin), its scale to pixels
/// (y up), the heights of the title and the plot, the picture's size, and the stroke width.
struct Frame {
    x_lo: f64,
    x_hi: f64,
    y_hi: f64,
    title_h: f64,
    plot_h: f64,
    margin: f64,
    scale: f64,
    width: f64,
    height: f64,
    stroke: f64,
}

impl Frame {
    /// The frame of `pic` drawn `size_px` wide (a colour bar below where it has strains).
    fn new(pic: &NetworkPicture, size_px: u32) -> Frame {
        let w = pic.net.width;
        let shift_top = pic.gamma * w;
        let x_lo = shift_top.min(0.0) - 0.02 * w;
        let x_hi = w + shift_top.max(0.0) + 0.02 * w;
        let (y_lo, y_hi) = (-0.03 * w, 1.03 * w);
        let (title_h, bar_h, margin) = (
            30.0,
            if pic.segment_strain.is_some() {
                56.0
            } else {
                0.0
            },
            8.0,
        );
        let width = f64::from(size_px);
        let scale = (width - 2.0 * margin) / (x_hi - x_lo);
        let plot_h = (y_hi - y_lo) * scale;
        Frame {
            x_lo,
            x_hi,
            y_hi,
            title_h,
            plot_h,
            margin,
            scale,
            width,
            height: title_h + plot_h + bar_h + margin,
            stroke: (width / 500.0).max(1.0),
        }
    }
    /// Data x to pixels.
    fn px(&self, x: f64) -> f64 {
        self.margin + (x - self.x_lo) * self.scale
    }
    /// Data y to pixels (y up).
    fn py(&self, y: f64) -> f64 {
        self.title_h + (self.y_hi - y) * self.scale
    }
}

/// Node `i`'s position in the picture: its relaxed one where given, else the reference.
fn position(pic: &NetworkPicture, i: u32) -> Vec2 {
    match pic.positions {
        Some(p) => p[i as usize],
        None => pic.net.nodes[i as usize].pos,
    }
}

/// Each segment in its own image, coloured by its strain where given; one whose far end
/// lies outside the box in x is drawn a second time one period over, so the picture shows
/// the periodic wrap.
fn segments(svg: &mut String, pic: &NetworkPicture, f: &Frame) {
    let w = pic.net.width;
    let shift_top = pic.gamma * w;
    let mut line = |a: Vec2, bx: f64, by: f64, rgb: (u8, u8, u8)| {
        svg.push_str(&format!(
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"#{:02x}{:02x}{:02x}\"/>\n",
            f.px(a.x),
            f.py(a.y),
            f.px(bx),
            f.py(by),
            rgb.0,
            rgb.1,
            rgb.2
        ));
    };
    for (k, s) in pic.net.segments.iter().enumerate() {
        let a = position(pic, s.a);
        let b = position(pic, s.b);
        let bx = b.x + f64::from(s.shift) * w;
        let rgb = pic
            .segment_strain
            .map_or((40, 40, 40), |e| strain_colour(e[k], pic.strain_scale));
        line(a, bx, b.y, rgb);
        let off = if bx > w + shift_top.max(0.0) || a.x > w + shift_top.max(0.0) {
            -w
        } else if bx < shift_top.min(0.0) || a.x < shift_top.min(0.0) {
            w
        } else {
            0.0
        };
        if off != 0.0 {
            line(Vec2::new(a.x + off, a.y), bx + off, b.y, rgb);
        }
    }
}

/// The nodes on segments of two or more filaments.
fn shared_nodes(net: &crate::network::Network) -> Vec<bool> {
    let mut first_filament = vec![u32::MAX; net.nodes.len()];
    let mut shared = vec![false; net.nodes.len()];
    for s in &net.segments {
        for n in [s.a, s.b] {
            let f = &mut first_filament[n as usize];
            if *f == u32::MAX {
                *f = s.filament;
            } else if *f != s.filament {
                shared[n as usize] = true;
            }
        }
    }
    shared
}

/// The colour scale of segment strain: 21 swatches from -scale to +scale, labelled.
fn colour_bar(scale: f64, width: f64, top: f64) -> String {
    let (n, bar_w) = (21usize, 0.6 * width);
    let left = (width - bar_w) / 2.0;
    let cell = bar_w / n as f64;
    let mut out = String::new();
    for k in 0..n {
        let e = scale * (2.0 * k as f64 / (n - 1) as f64 - 1.0);
        let (r, g, b) = strain_colour(e, scale);
        out.push_str(&format!(
            "<rect x=\"{:.2}\" y=\"{top:.2}\" width=\"{:.2}\" height=\"14\" fill=\"#{r:02x}{g:02x}{b:02x}\"/>\n",
            left + k as f64 * cell,
            cell + 0.2
        ));
    }
    for (x, label) in [
        (left, format!("{:.2e}", -scale)),
        (left + bar_w / 2.0, "0".to_string()),
        (left + bar_w, format!("{scale:.2e}")),
    ] {
        out.push_str(&format!(
            "<text x=\"{x:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">{label}</text>\n",
            top + 28.0
        ));
    }
    out.push_str(&format!(
        "<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">segment strain (l - l0)/l0 (saturating at the 95th percentile of |strain|)</text>\n",
        width / 2.0,
        top + 44.0
    ));
    out
}

/// Text safe inside an SVG element.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Draw a stored network, or one of its saved strained states coloured by segment strain
/// (saturating at the 95th percentile of |strain|), as `mikado draw` and Fig. 1 do.
/// Returns the segment strains drawn (empty for the reference state).
pub fn draw_state(
    stored: &crate::network::io::StoredNetwork,
    state: Option<(&crate::shear::run_files::StateMeta, &[Vec2])>,
    out: &Path,
    size_px: u32,
) -> Result<Vec<f64>, PlotError> {
    if let Some(dir) = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
    {
        return Err(PlotError {
            path: out.to_path_buf(),
            msg: format!("the folder {} does not exist", dir.display()),
        });
    }
    let m = &stored.meta;
    let title = format!(
        "W = {}, L = {}, L/l_c = {:.2}, seed {}",
        m.width, m.length, m.measured_density, m.seed
    );
    let strains = state
        .map(|(_, pos)| stored.net.segment_strains_at(pos))
        .unwrap_or_default();
    let mut a: Vec<f64> = strains.iter().map(|v| v.abs()).collect();
    a.sort_by(|x, y| x.total_cmp(y));
    let scale = a.get(a.len() * 95 / 100).copied().unwrap_or(1.0).max(1e-12);
    let pic = NetworkPicture {
        net: &stored.net,
        positions: state.map(|(_, p)| p),
        gamma: state.map_or(0.0, |(sm, _)| sm.gamma),
        segment_strain: state.map(|_| strains.as_slice()),
        strain_scale: scale,
        title: match state {
            Some((sm, _)) => format!("{title}, kappa = {:e}, gamma = {:.4}", sm.kappa, sm.gamma),
            None => title,
        },
    };
    draw_network(&pic, out, size_px)?;
    Ok(strains)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Node, Segment};

    #[test]
    fn a_straight_filament_is_drawn_straight_at_sub_pixel_precision() {
        // One filament of 7 segments across the box at a slope of 1/3: with coordinates
        // rounded to whole pixels its segments would kink by up to half a pixel.
        let w = 3.0;
        let n = 7;
        let nodes: Vec<Node> = (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                Node {
                    pos: Vec2::new(0.4 + t, w * t),
                    role: if i == 0 {
                        Role::Bottom
                    } else if i == n {
                        Role::Top
                    } else {
                        Role::Free
                    },
                }
            })
            .collect();
        let segments = (0..n)
            .map(|i| Segment {
                filament: 0,
                a: i as u32,
                b: i as u32 + 1,
                shift: 0,
                rest_length: (1.0 + w * w).sqrt() / n as f64,
            })
            .collect();
        let net = Network {
            width: w,
            nodes,
            segments,
            bends: Vec::new(),
        };
        let pic = NetworkPicture {
            net: &net,
            positions: None,
            gamma: 0.0,
            segment_strain: Some(&[0.01; 7]),
            strain_scale: 0.01,
            title: "a <test>".into(),
        };
        let path = std::env::temp_dir().join(format!("mikado-draw-{}.svg", std::process::id()));
        draw_network(&pic, &path, 333).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(svg.contains("a &lt;test&gt;"), "the title is escaped");
        let attr = |l: &str, k: &str| -> f64 {
            let at = l.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
            l[at..].split('"').next().unwrap().parse().unwrap()
        };
        let segs: Vec<[f64; 4]> = svg
            .lines()
            .filter(|l| l.starts_with("<line") && l.contains("#dc"))
            .map(|l| [attr(l, "x1"), attr(l, "y1"), attr(l, "x2"), attr(l, "y2")])
            .collect();
        assert_eq!(segs.len(), 7);
        let slope = |s: &[f64; 4]| (s[3] - s[1]) / (s[2] - s[0]);
        // Slope -3 over 14.5 px per segment: 0.01 px of rounding moves it by ~2e-3, a
        // whole-pixel grid by up to 0.1.
        for s in &segs {
            assert!((slope(s) - slope(&segs[0])).abs() < 1e-2, "{segs:?}");
        }
        for p in segs.windows(2) {
            assert_eq!((p[0][2], p[0][3]), (p[1][0], p[1][1]), "segments meet");
        }
        // The colour scale is drawn for a strained state.
        assert!(svg.contains("segment strain"));
    }
}
