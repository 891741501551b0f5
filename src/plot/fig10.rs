//! Fig. 10 (beyond the paper): the paper's two sizes, W/L = 3.5 and 7, at equal bending
//! stiffness kappa/(mu L^2). Drawing only: the comparison's numbers are the scene's.

use super::builder::{Builder, Drawn, Plotted, Point, Style};
use super::caption::networks;
use super::chart::{Corner, Panel};
use super::DrawError;
use crate::collapse::Obs;

/// "kappa/(mu L^2) = 2.5e-4": the stiffness both sizes of a pair share.
pub fn stiffness_label(p: &Point) -> String {
    let m = p.meta;
    format!(
        "kappa/(mu L^2) = {:.1e}",
        m.kappa / (m.mu * m.length * m.length)
    )
}

/// "W/L = 3.5".
pub fn size_label(p: &Point) -> String {
    format!("W/L = {}", p.meta.width / p.meta.length)
}

/// Four panels against gamma: sigma_S/G_AFF, -sigma_N/G_AFF, -sigma_N/sigma_S and B; one
/// colour per stiffness, the first size solid, the second dashed. `pairs`: (first size,
/// second size) of each stiffness.
pub fn fig10(pairs: &[(Point, Point)]) -> Result<Drawn, DrawError> {
    let mut b = Builder::new();
    // (panel, observable, negated, log y, title, y label)
    let panels: [(&str, Obs, bool, bool, &str, &str); 4] = [
        (
            "a",
            Obs::SigmaSOverGaff,
            false,
            true,
            "(a) shear stress",
            "sigma_S/G_AFF",
        ),
        (
            "b",
            Obs::SigmaNOverGaff,
            true,
            true,
            "(b) normal stress",
            "-sigma_N/G_AFF",
        ),
        (
            "c",
            Obs::NegRatio,
            false,
            true,
            "(c) normal over shear stress",
            "-sigma_N/sigma_S",
        ),
        ("d", Obs::B, false, false, "(d) buckling", "B"),
    ];
    let mut drawn = Vec::new();
    for (name, y, neg, y_log, title, y_label) in panels {
        let mut curves = Vec::new();
        for (i, (a, c)) in pairs.iter().enumerate() {
            for (p, dashed) in [(a, false), (c, true)] {
                let label = format!("{}, {}", stiffness_label(p), size_label(p));
                curves.push(b.curve(
                    name,
                    &label,
                    p,
                    Plotted {
                        x: None,
                        y,
                        negated: neg,
                    },
                    Style {
                        logs: (true, y_log),
                        color: i,
                        dashed,
                    },
                ));
            }
        }
        drawn.push(Panel {
            title: format!("Fig. 10 {title}"),
            x_label: "gamma".into(),
            y_label: y_label.into(),
            x_log: true,
            y_log,
            curves,
            inset: None,
            legend: (name == "a").then_some(Corner::LowerRight),
        });
    }
    let first: Vec<&Point> = pairs.iter().map(|p| &p.0).collect();
    let second: Vec<&Point> = pairs.iter().map(|p| &p.1).collect();
    let sizes = |v: &[&Point]| v.first().map_or(String::new(), |p| size_label(p));
    let caption = format!(
        "Fig. 10 (beyond the paper). The paper's two sizes at one density: {} (solid) against {} (dashed), one colour per bending stiffness kappa/(mu L^2), which both sizes of a colour share (the L = 1 networks at a quarter of the L = 2 kappa). Rescaled by 2/L, the L = 1 network is an L = 2 network in a box twice as wide at the same kappa, so the two differ only by W/L. (a) sigma_S/G_AFF, (b) -sigma_N/G_AFF, (c) -sigma_N/sigma_S, (d) B, against gamma. Networks: {}; {}. Each network sheared by +gamma and by -gamma and symmetrized. The strains where a curve moves with W/L beyond its errors are in fig10_moves.csv, the claims at both sizes in fig10_claims.md.",
        sizes(&first),
        sizes(&second),
        networks(&first),
        networks(&second),
    );
    b.finish(&drawn, 2, caption)
}
