//! The paper's figures 2–5, from ensemble series (Fig. 6 is in `fig6.rs`).
//! Each figure is an SVG, the CSV of every point (`panel,curve,x,y,y_std,n,drawn`), and a
//! caption naming the networks (W, L, L/l_c, seeds) it was computed from. A point is the mean
//! over the networks whose run converged at it, with a bar of one standard error where there
//! are two or more; a network that did not converge there is left out of the point and the
//! caption counts the points that lost one. Values a log axis cannot show are left out
//! (counted in the caption).

use super::builder::{refs, Builder, Drawn, Plotted, Point, Style};
use super::caption::{density_label, kappa_label, networks};
use super::chart::{Corner, Curve, Panel};
use super::DrawError;
use crate::collapse::Obs;

/// Fig. 2: sigma_S (solid) and -sigma_N (dashed) against gamma for several kappa.
pub fn fig2(main: &[Point]) -> Result<Drawn, DrawError> {
    let main = refs(main);
    let mut b = Builder::new();
    let mut curves = Vec::new();
    for (i, p) in main.iter().enumerate() {
        let l = kappa_label(p.meta.kappa);
        curves.push(b.curve(
            "a",
            &format!("sigma_S, {l}"),
            p,
            Plotted::of(Obs::SigmaS),
            Style {
                logs: (true, true),
                color: i,
                dashed: false,
            },
        ));
        curves.push(b.curve(
            "a",
            &format!("-sigma_N, {l}"),
            p,
            Plotted::of(Obs::SigmaN).negated(),
            Style {
                logs: (true, true),
                color: i,
                dashed: true,
            },
        ));
    }
    let panel = Panel {
        title: "Fig. 2: shear (solid) and normal (dashed, -sigma_N) stress".into(),
        x_label: "gamma".into(),
        y_label: "sigma_S, -sigma_N".into(),
        x_log: true,
        y_log: true,
        curves,
        inset: None,
        legend: Some(Corner::LowerRight),
    };
    let caption = format!(
        "Fig. 2. sigma_S (solid) and -sigma_N (dashed) against gamma, one colour per kappa. Networks: {}. Tests: sigma_N < 0 and |sigma_N| ~ sigma_S (claims 1, 2); sigma_S rises and |sigma_N| falls with kappa at fixed strain (claim 3).",
        networks(&main)
    );
    b.finish(&[panel], 1, caption)
}

/// Fig. 3 (a)–(d): the kappa series of (a)-(c), the G0 points of (a)'s inset, the
/// density series of (d).
pub fn fig3(main: &[Point], g0: &[Point], buck: &[Point]) -> Result<Drawn, DrawError> {
    let (main, g0, buck) = (refs(main), refs(g0), refs(buck));
    let mut b = Builder::new();
    let pa = fig3_a(&mut b, &main, &g0);
    let pb = twin(
        &mut b,
        &main,
        by_kappa,
        Twin {
            panel: "b",
            title: "(b) -sigma_N/sigma_S; inset vs sigma_S/kappa".into(),
            y: Obs::NegRatio,
            y_label: "-sigma_N/sigma_S",
            y_log: true,
            inset_x: Obs::SigmaSOverKappa,
            inset_x_label: "sigma_S/kappa",
            inset_corner: Corner::LowerRight,
        },
    );
    let pc = twin(
        &mut b,
        &main,
        by_kappa,
        Twin {
            panel: "c",
            title: "(c) B; inset vs sigma_S/kappa".into(),
            y: Obs::B,
            y_label: "B",
            y_log: false,
            inset_x: Obs::SigmaSOverKappa,
            inset_x_label: "sigma_S/kappa",
            inset_corner: Corner::UpperRight,
        },
    );
    let pd = twin(
        &mut b,
        &buck,
        |p: &Point| density_label(p.meta),
        Twin {
            panel: "d",
            title: format!(
                "(d) B at kappa = {:.0e}; inset vs sigma_S l_c^3",
                buck.first().map_or(0.0, |p| p.meta.kappa)
            ),
            y: Obs::B,
            y_label: "B",
            y_log: false,
            inset_x: Obs::SigmaSLc3,
            inset_x_label: "sigma_S l_c^3",
            inset_corner: Corner::UpperRight,
        },
    );
    let caption = format!(
        "Fig. 3. (a) K/G_AFF against sigma_S, one curve per kappa; inset G0/G_AFF against kappa, one curve per density (G0 at the first strain of the grid). (b) -sigma_N/sigma_S against sigma_S; inset against sigma_S/kappa. (c) B against sigma_S; inset against sigma_S/kappa. (d) B against sigma_S for several densities; inset against sigma_S l_c^3. G_AFF uses each network's measured l_c and its L. Networks (a-c): {}. Inset of (a): {}. (d): {}. Tests: onset of nonlinearity with buckling (claim 8), the collapses (claim 9), G0 against G_AFF (claim 4).",
        networks(&main),
        networks(&g0),
        networks(&buck)
    );
    b.finish(&[pa, pb, pc, pd], 2, caption)
}

/// A curve's label on a figure of several kappa.
fn by_kappa(p: &Point) -> String {
    kappa_label(p.meta.kappa)
}

/// One curve of `y` against `x` per point, coloured in order, in panel `panel`.
fn curves_of(
    b: &mut Builder,
    panel: &str,
    pts: &[&Point],
    label: impl Fn(&Point) -> String,
    plotted: Plotted,
    logs: (bool, bool),
) -> Vec<Curve> {
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                panel,
                &label(p),
                p,
                plotted,
                Style {
                    logs,
                    color: i,
                    dashed: false,
                },
            )
        })
        .collect()
}

/// A panel of an observable against sigma_S, with an inset of the same against another
/// abscissa (Fig. 3 (b) to (d)).
struct Twin {
    panel: &'static str,
    title: String,
    y: Obs,
    y_label: &'static str,
    y_log: bool,
    inset_x: Obs,
    inset_x_label: &'static str,
    inset_corner: Corner,
}

/// The panel `t` of `pts`' curves (each labelled by `label`), and its inset.
fn twin(b: &mut Builder, pts: &[&Point], label: impl Fn(&Point) -> String, t: Twin) -> Panel {
    let logs = (true, t.y_log);
    let main = curves_of(
        b,
        t.panel,
        pts,
        &label,
        Plotted::of(t.y).against(Obs::SigmaS),
        logs,
    );
    let inset = curves_of(
        b,
        &format!("{}_inset", t.panel),
        pts,
        &label,
        Plotted::of(t.y).against(t.inset_x),
        logs,
    );
    Panel {
        title: t.title,
        x_label: "sigma_S".into(),
        y_label: t.y_label.into(),
        x_log: true,
        y_log: t.y_log,
        curves: main,
        inset: Some((
            Box::new(Panel {
                x_label: t.inset_x_label.into(),
                y_label: t.y_label.into(),
                x_log: true,
                y_log: t.y_log,
                curves: inset,
                ..Panel::default()
            }),
            t.inset_corner,
        )),
        legend: Some(Corner::UpperLeft),
    }
}

/// Fig. 3 (a): K/G_AFF against sigma_S, one curve per kappa, with its inset G0/G_AFF
/// against kappa, one curve per density.
fn fig3_a(b: &mut Builder, main: &[&Point], g0: &[&Point]) -> Panel {
    let a_curves = curves_of(
        b,
        "a",
        main,
        by_kappa,
        Plotted::of(Obs::KOverGaff).against(Obs::SigmaS),
        (true, true),
    );
    let mut densities: Vec<f64> = g0.iter().map(|p| p.meta.target_density).collect();
    densities.dedup();
    let mut g0_curves = Vec::new();
    for (i, d) in densities.iter().enumerate() {
        let mut pts = Vec::new();
        let mut spread = Vec::new();
        for p in g0.iter().filter(|p| p.meta.target_density == *d) {
            let label = format!("L/l_c = {d}");
            b.g0_point(
                "a_inset",
                &label,
                p.meta.kappa,
                p.meta,
                &mut pts,
                &mut spread,
            );
        }
        g0_curves.push(Curve {
            label: format!("L/l_c = {d}"),
            points: pts,
            spread,
            color: i,
            ..Curve::default()
        });
    }
    let inset_a = Panel {
        x_label: "kappa".into(),
        y_label: "G0/G_AFF".into(),
        x_log: true,
        y_log: true,
        curves: g0_curves,
        legend: Some(Corner::LowerRight),
        ..Panel::default()
    };
    Panel {
        title: "(a) K/G_AFF; inset G0/G_AFF vs kappa".into(),
        x_label: "sigma_S".into(),
        y_label: "K/G_AFF".into(),
        x_log: true,
        y_log: true,
        curves: a_curves,
        inset: Some((Box::new(inset_a), Corner::UpperLeft)),
        legend: Some(Corner::LowerRight),
    }
}

/// Fig. 4: -sigma_N/G_AFF against sigma_S/G_AFF.
pub fn fig4(main: &[Point]) -> Result<Drawn, DrawError> {
    let main = refs(main);
    let mut b = Builder::new();
    let curves: Vec<Curve> = main
        .iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                "a",
                &kappa_label(p.meta.kappa),
                p,
                Plotted::of(Obs::SigmaNOverGaff)
                    .against(Obs::SigmaSOverGaff)
                    .negated(),
                Style {
                    logs: (true, true),
                    color: i,
                    dashed: false,
                },
            )
        })
        .collect();
    let panel = Panel {
        title: "Fig. 4: normal against shear stress".into(),
        x_label: "sigma_S/G_AFF".into(),
        y_label: "-sigma_N/G_AFF".into(),
        x_log: true,
        y_log: true,
        curves,
        inset: None,
        legend: Some(Corner::LowerRight),
    };
    let caption = format!(
        "Fig. 4. -sigma_N/G_AFF against sigma_S/G_AFF, one curve per kappa. Networks: {}. Tests: sigma_N ~ sigma_S^2 for stiff filaments over a wide initial range, shrinking as kappa decreases (claim 5).",
        networks(&main)
    );
    b.finish(&[panel], 1, caption)
}

/// Fig. 5: -sigma_N/sigma_S against gamma; inset at one kappa for several densities.
/// Fig. 5: the kappa series and the inset's density series.
pub fn fig5(main: &[Point], inset: &[Point]) -> Result<Drawn, DrawError> {
    let (main, inset) = (refs(main), refs(inset));
    let mut b = Builder::new();
    let curves: Vec<Curve> = main
        .iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                "a",
                &kappa_label(p.meta.kappa),
                p,
                Plotted::of(Obs::NegRatio),
                Style {
                    logs: (true, true),
                    color: i,
                    dashed: false,
                },
            )
        })
        .collect();
    let inset_curves: Vec<Curve> = inset
        .iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                "a_inset",
                &density_label(p.meta),
                p,
                Plotted::of(Obs::NegRatio),
                Style {
                    logs: (true, true),
                    color: i,
                    dashed: false,
                },
            )
        })
        .collect();
    let panel = Panel {
        title: "Fig. 5: -sigma_N/sigma_S against strain".into(),
        x_label: "gamma".into(),
        y_label: "-sigma_N/sigma_S".into(),
        x_log: true,
        y_log: true,
        curves,
        inset: Some((
            Box::new(Panel {
                title: format!(
                    "kappa = {:.0e}",
                    inset.first().map_or(0.0, |p| p.meta.kappa)
                ),
                x_label: "gamma".into(),
                y_label: "-sigma_N/sigma_S".into(),
                x_log: true,
                y_log: true,
                curves: inset_curves,
                legend: Some(Corner::LowerRight),
                ..Panel::default()
            }),
            Corner::LowerRight,
        )),
        legend: Some(Corner::UpperLeft),
    };
    let caption = format!(
        "Fig. 5. -sigma_N/sigma_S against gamma, one curve per kappa; inset one kappa, several densities. Networks: {}. Inset: {}. Tests: the peak grows and moves to smaller strain as kappa decreases (claim 6); weak kappa dependence at large strain (claim 7); onset strain against density (claim 10).",
        networks(&main),
        networks(&inset)
    );
    b.finish(&[panel], 1, caption)
}
