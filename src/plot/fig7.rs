//! Fig. 7 (beyond the paper): the small-strain modulus against the length scale of Head,
//! Levine & MacKintosh (PRL 2003), lambda = l_c (l_c/l_b)^(1/3) with l_b = sqrt(kappa/mu).
//! (a) G0/G_AFF against kappa, one curve per density; (b) the same against lambda/L: where
//! the curves of all densities fall on one, the crossover from bending-dominated (G0 ~ kappa)
//! to affine (G0 -> G_AFF) response is set by lambda/L alone (claim 12).

use super::builder::{refs, Builder, Drawn, Point};
use super::caption::networks;
use super::chart::{Corner, Curve, Marker, Panel};
use super::DrawError;
use crate::collapse::hlm_lambda_over_length;

/// Fig. 7 from the small-strain series.
pub fn fig7(points: &[Point]) -> Result<Drawn, DrawError> {
    let hlm = refs(points);
    let mut densities: Vec<f64> = hlm.iter().map(|p| p.meta.target_density).collect();
    densities.sort_by(f64::total_cmp);
    densities.dedup();
    let mut b = Builder::new();
    let mut panels = Vec::new();
    for (panel, x_label) in [("a", "kappa"), ("b", "lambda/L")] {
        let mut curves = Vec::new();
        for (i, d) in densities.iter().enumerate() {
            let mut pts = Vec::new();
            let mut spread = Vec::new();
            for p in hlm.iter().filter(|p| p.meta.target_density == *d) {
                let x = if panel == "a" {
                    p.meta.kappa
                } else {
                    hlm_lambda_over_length(p.meta)
                };
                let label = format!("L/l_c = {d}");
                b.g0_point(panel, &label, x, p.meta, &mut pts, &mut spread);
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            curves.push(Curve {
                label: format!("L/l_c = {d}"),
                points: pts,
                spread,
                color: i,
                marker: Some(Marker::ALL[i % Marker::ALL.len()]),
                ..Curve::default()
            });
        }
        panels.push(Panel {
            title: format!("({panel}) G0/G_AFF against {x_label}"),
            x_label: x_label.into(),
            y_label: "G0/G_AFF".into(),
            x_log: true,
            y_log: true,
            curves,
            inset: None,
            legend: (panel == "a").then_some(Corner::LowerRight),
        });
    }
    let caption = format!(
        "Fig. 7 (beyond the paper). The small-strain modulus G0 = sigma_S/gamma (at the first strain of the profile's grid) over G_AFF, (a) against kappa and (b) against lambda/L, lambda = l_c (l_c/l_b)^(1/3), l_b = sqrt(kappa/mu) (Head, Levine & MacKintosh, PRL 91, 108102 (2003)), one curve per density. If lambda/L alone sets the crossover from bending-dominated to affine response, the curves of (b) fall on one (claim 12). Networks: {}.",
        networks(&hlm)
    );
    b.finish(&panels, 2, caption)
}
