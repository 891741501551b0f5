//! Picture of a network (paper Fig. 1): filaments, plates, crosslinks; optionally a strained
//! state with each segment coloured by its strain (red stretched, blue compressed).

use super::PlotError;
use crate::geom::Vec2;
use crate::network::{Network, Role};
use plotters::prelude::*;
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

/// Draw to an SVG file of `size_px` x `size_px` pixels.
pub fn draw_network(pic: &NetworkPicture, path: &Path, size_px: u32) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.to_path_buf(),
        msg: e.to_string(),
    };
    let net = pic.net;
    let w = net.width;
    let shift_top = pic.gamma * w;
    let pos = |i: u32| match pic.positions {
        Some(p) => p[i as usize],
        None => net.nodes[i as usize].pos,
    };
    let root = SVGBackend::new(path, (size_px, size_px + 30)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let x_lo = shift_top.min(0.0) - 0.02 * w;
    let x_hi = w + shift_top.max(0.0) + 0.02 * w;
    let mut chart = ChartBuilder::on(&root)
        .caption(&pic.title, ("sans-serif", 16))
        .margin(8)
        .build_cartesian_2d(x_lo..x_hi, -0.03 * w..1.03 * w)
        .map_err(|e| err(&e))?;
    let stroke = ((f64::from(size_px) / 500.0).round() as u32).max(1);
    let colour = |k: usize| -> RGBColor {
        match pic.segment_strain {
            None => RGBColor(40, 40, 40),
            Some(s) => {
                let t = (s[k].abs() / pic.strain_scale).min(1.0);
                let fade = (200.0 * (1.0 - t)) as u8;
                if s[k] >= 0.0 {
                    RGBColor(220, fade, fade)
                } else {
                    RGBColor(fade, fade, 220)
                }
            }
        }
    };
    // Each segment in its own image; one whose far end lies outside the box in x is drawn a
    // second time one period over, so the picture shows the periodic wrap.
    let mut lines = Vec::with_capacity(net.segments.len() * 2);
    for (k, s) in net.segments.iter().enumerate() {
        let a = pos(s.a);
        let b = pos(s.b);
        let bx = b.x + f64::from(s.shift) * w;
        let style = ShapeStyle::from(&colour(k)).stroke_width(stroke);
        lines.push(PathElement::new(vec![(a.x, a.y), (bx, b.y)], style));
        let off = if bx > w + shift_top.max(0.0) || a.x > w + shift_top.max(0.0) {
            -w
        } else if bx < shift_top.min(0.0) || a.x < shift_top.min(0.0) {
            w
        } else {
            0.0
        };
        if off != 0.0 {
            lines.push(PathElement::new(
                vec![(a.x + off, a.y), (bx + off, b.y)],
                style,
            ));
        }
    }
    chart.draw_series(lines).map_err(|e| err(&e))?;
    // Plates.
    let plate = ShapeStyle::from(&BLACK).stroke_width(3 * stroke);
    chart
        .draw_series([
            PathElement::new(vec![(x_lo, 0.0), (x_hi, 0.0)], plate),
            PathElement::new(vec![(x_lo, w), (x_hi, w)], plate),
        ])
        .map_err(|e| err(&e))?;
    // Crosslinks: nodes on two or more filaments; plate attachments as squares.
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
    let dot = ((f64::from(size_px) / 500.0).round() as i32).max(1);
    chart
        .draw_series(
            net.nodes
                .iter()
                .enumerate()
                .filter(|(i, n)| shared[*i] && n.role == Role::Free)
                .map(|(i, _)| {
                    let p = pos(i as u32);
                    Circle::new((p.x, p.y), dot, ShapeStyle::from(&BLACK).filled())
                }),
        )
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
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
