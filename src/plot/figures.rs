//! The paper's figures 2–5, from ensemble series (Fig. 6 is in `fig6.rs`).
//! Each figure is an SVG, the CSV of every point (`panel,curve,x,y,y_std,n,drawn`), and a
//! caption naming the networks (W, L, L/l_c, seeds) it was computed from. A point is the mean
//! over the networks whose run converged at it, with a bar of one standard error where there
//! are two or more; a network that did not converge there is left out of the point and the
//! caption counts the points that lost one. Values a log axis cannot show are left out
//! (counted in the caption).

use super::chart::{draw, layout, Corner, Curve, Marker, Panel};
use super::DrawError;
use crate::collapse::{Obs, SeriesMeta, SeriesRow};
use crate::plot::table::FigureTable;

/// One point of a figure (a density and kappa over the profile's seeds) and its series.
#[derive(Clone, Copy)]
pub struct Point<'a> {
    pub meta: &'a SeriesMeta,
    pub rows: &'a [SeriesRow],
    /// Each network's observables (empty: the means of `rows` are used as they are).
    pub networks: &'a [crate::collapse::networks::NetworkRows],
    /// Each run's own steps, with how each minimization ended (the captions count the
    /// steps that did not converge by cause).
    pub runs: &'a [crate::collapse::networks::RunStep],
}

/// The mean, sample standard deviation (two or more) and number of `xs`.
fn stats(xs: &[f64]) -> (f64, Option<f64>, usize) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let sd = (xs.len() > 1)
        .then(|| (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    (m, sd, xs.len())
}

/// What a caption says after the number of points an inset or a legend covers, where they cover any.
pub const HIDDEN_POINTS: &str = "points of the main panels lie under an inset or a legend";

/// A drawn figure.
pub struct Drawn {
    pub svg: String,
    pub csv: String,
    pub caption: String,
    /// Further files beside the figure: (file name, contents).
    pub extra: Vec<(String, String)>,
}

pub(crate) struct Builder {
    pub(crate) csv: FigureTable,
    dropped: usize,
    /// The most networks behind one point, and the points with fewer than their ensemble.
    most: usize,
    short: usize,
    /// The unconverged steps of the runs drawn, by how their minimization ended, each point
    /// counted once however many panels draw it.
    causes: std::collections::BTreeMap<String, usize>,
    counted: Vec<(u64, u64, u64, u32, bool, Vec<u64>)>,
}

impl Builder {
    pub(crate) fn new() -> Self {
        Builder {
            csv: FigureTable::default(),
            dropped: 0,
            most: 0,
            short: 0,
            causes: Default::default(),
            counted: Vec::new(),
        }
    }

    /// Count the unconverged steps of a point's runs within its strains, once per point.
    fn count_failures(&mut self, pt: &Point) {
        let m = pt.meta;
        let id = (
            m.length.to_bits(),
            m.target_density.to_bits(),
            m.kappa.to_bits(),
            m.midpoints,
            m.pair,
            m.seeds.clone(),
        );
        if self.counted.contains(&id) {
            return;
        }
        let last = pt.rows.iter().map(|r| r.gamma.abs()).fold(0.0, f64::max);
        for s in pt
            .runs
            .iter()
            .filter(|s| !s.converged && s.gamma.abs() <= last)
        {
            *self.causes.entry(s.termination.clone()).or_default() += 1;
        }
        self.counted.push(id);
    }

    /// A curve of observable `y` (negated with `neg`) against `x` (None: gamma) from a
    /// series.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn curve(
        &mut self,
        panel: &str,
        label: &str,
        pt: &Point,
        x: Option<Obs>,
        y: Obs,
        neg: bool,
        logs: (bool, bool),
        color: usize,
        dashed: bool,
    ) -> Curve {
        self.count_failures(pt);
        let (cx, cy) = (x.map(Obs::index), y.index());
        let sign = if neg { -1.0 } else { 1.0 };
        let mut points = Vec::new();
        let mut spread = Vec::new();
        for (j, r) in pt.rows.iter().enumerate() {
            // x and y are means over the same networks: both over the networks that have
            // both there (K needs both neighbouring strains, so it can lack where sigma_S
            // has a value).
            let same = match cx {
                Some(c) if !pt.networks.is_empty() => {
                    let both: Vec<(f64, f64)> = pt
                        .networks
                        .iter()
                        .filter_map(|n| {
                            let row = n.rows.get(j)?;
                            Some((row.values[c]?, row.values[cy]?))
                        })
                        .collect();
                    if both.is_empty() {
                        continue;
                    }
                    let xs: Vec<f64> = both.iter().map(|b| b.0).collect();
                    let ys: Vec<f64> = both.iter().map(|b| b.1).collect();
                    let (y, sd, n) = stats(&ys);
                    Some((stats(&xs).0, y, sd, n))
                }
                _ => None,
            };
            let (xv, yv, sd, n) = match same {
                Some(v) => v,
                None => {
                    let xv = match cx {
                        None => Some(r.gamma),
                        Some(c) => r.mean[c],
                    };
                    let (Some(xv), Some(yv)) = (xv, r.mean[cy]) else {
                        continue;
                    };
                    (xv, yv, r.std[cy], r.count[cy])
                }
            };
            let yv = sign * yv;
            if (logs.0 && xv <= 0.0) || (logs.1 && yv <= 0.0) {
                self.dropped += 1;
                self.csv.not_drawn(panel, label, xv, yv, sd, n);
                continue;
            }
            // Fewer networks than the ensemble's in this point's mean: a run that did not
            // converge at this strain, or (K, B, and x and y over the same networks) at a
            // strain the value needs.
            let lost = n < r.n_runs;
            self.point(
                panel,
                label,
                (xv, yv),
                (sd, n, lost),
                &mut points,
                &mut spread,
            );
        }
        Curve {
            label: label.to_string(),
            points,
            spread,
            dashed,
            markers_only: false,
            color,
            // One symbol per kappa or density (as the paper's captions list them), so the
            // figure reads in grey scale too.
            marker: Some(Marker::ALL[color % Marker::ALL.len()]),
            big: false,
        }
    }

    /// One point of a curve: its CSV row, the point, and its bar of one standard error
    /// (std / sqrt(n)) where two or more networks have it. `stats`: the sample standard
    /// deviation, the number of networks, and whether a network of the ensemble is missing
    /// because its run did not converge there.
    pub(crate) fn point(
        &mut self,
        panel: &str,
        label: &str,
        (x, y): (f64, f64),
        (std, n, lost): (Option<f64>, usize, bool),
        points: &mut Vec<(f64, f64)>,
        bars: &mut Vec<(f64, f64, f64)>,
    ) {
        self.csv.row(panel, label, x, y, std, n);
        self.most = self.most.max(n);
        self.short += usize::from(lost);
        points.push((x, y));
        if let Some(sd) = std.filter(|_| n > 1) {
            let se = sd / (n as f64).sqrt();
            bars.push((x, y - se, y + se));
        }
    }

    /// One point of G0/G_AFF at abscissa `x` (none where no network has G0), with the
    /// standard error over the networks that have it.
    pub(crate) fn g0_point(
        &mut self,
        panel: &str,
        label: &str,
        x: f64,
        m: &SeriesMeta,
        points: &mut Vec<(f64, f64)>,
        bars: &mut Vec<(f64, f64, f64)>,
    ) {
        let Some(g) = m.g0_mean else { return };
        let stats = (
            m.g0_std.map(|s| s / m.g_aff),
            m.g0_count,
            m.g0_count < m.seeds.len(),
        );
        self.point(panel, label, (x, g / m.g_aff), stats, points, bars);
    }

    pub(crate) fn finish(
        self,
        panels: &[Panel],
        cols: usize,
        caption: String,
    ) -> Result<Drawn, DrawError> {
        let size = if panels.len() == 1 {
            (760, 560)
        } else {
            (560, 420)
        };
        let svg = draw(panels, cols, size)?;
        let mut caption = if self.dropped > 0 {
            format!(
                "{caption}\n\n{} converged values are not drawn because a log axis cannot show them (zero or of the other sign); the CSV keeps them, with drawn = false.",
                self.dropped
            )
        } else {
            caption
        };
        if self.most > 1 {
            caption.push_str(
                "\n\nEach point is the mean over the networks whose run converged at it (n in the CSV); bars: one standard error of the mean, y_std/sqrt(n).",
            );
        }
        if self.short > 0 {
            caption.push_str(&format!(
                " At {} points a network is left out: its run did not converge there, or at a strain the value needs (K and B are differences over neighbouring strains).",
                self.short
            ));
        }
        if !self.causes.is_empty() {
            let total: usize = self.causes.values().sum();
            let by: Vec<String> = self
                .causes
                .iter()
                .map(|(cause, n)| format!("{n} {cause}"))
                .collect();
            caption.push_str(&format!(
                " The runs drawn have {total} step{} that did not converge (after their halvings), by how the minimization ended (run.csv's `termination`): {}; each leaves its network out of that strain's point.",
                if total == 1 { "" } else { "s" },
                by.join(", ")
            ));
        }
        let mut hidden = 0;
        for p in panels {
            hidden += layout(p, size.0, size.1, false)?.covered;
        }
        if hidden > 0 {
            caption.push_str(&format!(
                "\n\n{hidden} {HIDDEN_POINTS} (the panels are too full for any placement)."
            ));
        }
        Ok(Drawn {
            svg,
            csv: self.csv.into_string(),
            caption,
            extra: Vec::new(),
        })
    }
}

fn kappa_label(k: f64) -> String {
    format!("kappa = {k:.0e}")
}

fn density_label(m: &SeriesMeta) -> String {
    format!("L/l_c = {}", m.target_density)
}

/// "W = 7, L = 2, L/l_c = 13 (measured 13.04), seeds [1, 2]" for the points of a role.
pub(crate) fn networks(points: &[&Point]) -> String {
    let mut seen: Vec<String> = Vec::new();
    for p in points {
        let m = p.meta;
        // The discretization where it is not the paper's (one midpoint per segment).
        let resolution = if m.midpoints == 1 {
            String::new()
        } else {
            format!(", {} midpoints per inter-crosslink segment", m.midpoints)
        };
        let s = format!(
            "W = {}, L = {}, L/l_c = {} (measured {:.2}), seeds {:?}{resolution}",
            m.width, m.length, m.target_density, m.measured_density, m.seeds
        );
        if !seen.contains(&s) {
            seen.push(s);
        }
    }
    seen.join("; ")
}

pub(crate) fn refs<'a>(points: &'a [Point<'a>]) -> Vec<&'a Point<'a>> {
    points.iter().collect()
}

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
            None,
            Obs::SigmaS,
            false,
            (true, true),
            i,
            false,
        ));
        curves.push(b.curve(
            "a",
            &format!("-sigma_N, {l}"),
            p,
            None,
            Obs::SigmaN,
            true,
            (true, true),
            i,
            true,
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
    let ll = (true, true);
    let lin_y = (true, false);
    let curves =
        |b: &mut Builder, panel: &str, x: Option<Obs>, y: Obs, logs: (bool, bool)| -> Vec<Curve> {
            main.iter()
                .enumerate()
                .map(|(i, p)| {
                    b.curve(
                        panel,
                        &kappa_label(p.meta.kappa),
                        p,
                        x,
                        y,
                        false,
                        logs,
                        i,
                        false,
                    )
                })
                .collect()
        };
    // (a) K/G_AFF with its inset G0/G_AFF against kappa, one curve per density.
    let a_curves = curves(&mut b, "a", Some(Obs::SigmaS), Obs::KOverGaff, ll);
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
    let pa = Panel {
        title: "(a) K/G_AFF; inset G0/G_AFF vs kappa".into(),
        x_label: "sigma_S".into(),
        y_label: "K/G_AFF".into(),
        x_log: true,
        y_log: true,
        curves: a_curves,
        inset: Some((Box::new(inset_a), Corner::UpperLeft)),
        legend: Some(Corner::LowerRight),
    };
    let pb = Panel {
        title: "(b) -sigma_N/sigma_S; inset vs sigma_S/kappa".into(),
        x_label: "sigma_S".into(),
        y_label: "-sigma_N/sigma_S".into(),
        x_log: true,
        y_log: true,
        curves: curves(&mut b, "b", Some(Obs::SigmaS), Obs::NegRatio, ll),
        inset: Some((
            Box::new(Panel {
                x_label: "sigma_S/kappa".into(),
                y_label: "-sigma_N/sigma_S".into(),
                x_log: true,
                y_log: true,
                curves: curves(
                    &mut b,
                    "b_inset",
                    Some(Obs::SigmaSOverKappa),
                    Obs::NegRatio,
                    ll,
                ),
                ..Panel::default()
            }),
            Corner::LowerRight,
        )),
        legend: Some(Corner::UpperLeft),
    };
    let pc = Panel {
        title: "(c) B; inset vs sigma_S/kappa".into(),
        x_label: "sigma_S".into(),
        y_label: "B".into(),
        x_log: true,
        y_log: false,
        curves: curves(&mut b, "c", Some(Obs::SigmaS), Obs::B, lin_y),
        inset: Some((
            Box::new(Panel {
                x_label: "sigma_S/kappa".into(),
                y_label: "B".into(),
                x_log: true,
                y_log: false,
                curves: curves(&mut b, "c_inset", Some(Obs::SigmaSOverKappa), Obs::B, lin_y),
                ..Panel::default()
            }),
            Corner::UpperRight,
        )),
        legend: Some(Corner::UpperLeft),
    };
    let d_main: Vec<Curve> = buck
        .iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                "d",
                &density_label(p.meta),
                p,
                Some(Obs::SigmaS),
                Obs::B,
                false,
                lin_y,
                i,
                false,
            )
        })
        .collect();
    let d_inset: Vec<Curve> = buck
        .iter()
        .enumerate()
        .map(|(i, p)| {
            b.curve(
                "d_inset",
                &density_label(p.meta),
                p,
                Some(Obs::SigmaSLc3),
                Obs::B,
                false,
                lin_y,
                i,
                false,
            )
        })
        .collect();
    let pd = Panel {
        title: format!(
            "(d) B at kappa = {:.0e}; inset vs sigma_S l_c^3",
            buck.first().map_or(0.0, |p| p.meta.kappa)
        ),
        x_label: "sigma_S".into(),
        y_label: "B".into(),
        x_log: true,
        y_log: false,
        curves: d_main,
        inset: Some((
            Box::new(Panel {
                x_label: "sigma_S l_c^3".into(),
                y_label: "B".into(),
                x_log: true,
                y_log: false,
                curves: d_inset,
                ..Panel::default()
            }),
            Corner::UpperRight,
        )),
        legend: Some(Corner::UpperLeft),
    };
    let caption = format!(
        "Fig. 3. (a) K/G_AFF against sigma_S, one curve per kappa; inset G0/G_AFF against kappa, one curve per density (G0 at the first strain of the grid). (b) -sigma_N/sigma_S against sigma_S; inset against sigma_S/kappa. (c) B against sigma_S; inset against sigma_S/kappa. (d) B against sigma_S for several densities; inset against sigma_S l_c^3. G_AFF uses each network's measured l_c and its L. Networks (a-c): {}. Inset of (a): {}. (d): {}. Tests: onset of nonlinearity with buckling (claim 8), the collapses (claim 9), G0 against G_AFF (claim 4).",
        networks(&main),
        networks(&g0),
        networks(&buck)
    );
    b.finish(&[pa, pb, pc, pd], 2, caption)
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
                Some(Obs::SigmaSOverGaff),
                Obs::SigmaNOverGaff,
                true,
                (true, true),
                i,
                false,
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
                None,
                Obs::NegRatio,
                false,
                (true, true),
                i,
                false,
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
                None,
                Obs::NegRatio,
                false,
                (true, true),
                i,
                false,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collapse::networks::NetworkRows;
    use crate::collapse::{ObsRow, OBSERVABLES};

    fn meta() -> SeriesMeta {
        SeriesMeta {
            kappa: 1e-5,
            mu: 1.0,
            length: 1.0,
            width: 3.0,
            target_density: 10.0,
            midpoints: 1,
            pair: true,
            seeds: vec![1, 2, 3],
            measured_density: 10.0,
            l_c: 0.1,
            g_aff: 1.0,
            g_affine_measured: 1.2,
            g_affine_stretch: 1.1,
            g0_mean: Some(0.5),
            g0_std: None,
            g0_count: 3,
            g0_over_affine_max: None,
        }
    }

    /// Three networks at three strains, every step converged; network 3 has no K at the
    /// middle strain (a neighbouring strain of its run did not converge).
    fn networks() -> Vec<NetworkRows> {
        let (cs, ck) = (Obs::SigmaS.index(), Obs::K.index());
        (1..=3u64)
            .map(|seed| NetworkRows {
                seed,
                rows: [1e-3, 2e-3, 4e-3]
                    .iter()
                    .enumerate()
                    .map(|(j, &g)| {
                        let mut values = [None; OBSERVABLES.len()];
                        values[cs] = Some(g);
                        values[ck] = (seed != 3 || j != 1).then_some(1.0 + seed as f64);
                        ObsRow {
                            gamma: g,
                            converged: true,
                            values,
                        }
                    })
                    .collect(),
            })
            .collect()
    }

    fn rows(nets: &[NetworkRows]) -> Vec<SeriesRow> {
        (0..3)
            .map(|j| {
                let mut mean = [None; OBSERVABLES.len()];
                let mut count = [0; OBSERVABLES.len()];
                for c in 0..OBSERVABLES.len() {
                    let v: Vec<f64> = nets.iter().filter_map(|n| n.rows[j].values[c]).collect();
                    if !v.is_empty() {
                        mean[c] = Some(v.iter().sum::<f64>() / v.len() as f64);
                        count[c] = v.len();
                    }
                }
                SeriesRow {
                    gamma: nets[0].rows[j].gamma,
                    n: 3,
                    n_runs: 3,
                    mean,
                    std: [None; OBSERVABLES.len()],
                    count,
                }
            })
            .collect()
    }

    #[test]
    fn the_unconverged_steps_of_the_runs_drawn_are_counted_by_cause_once_per_point() {
        let (m, nets) = (meta(), networks());
        let r = rows(&nets);
        let last = r.iter().map(|r| r.gamma).fold(0.0, f64::max);
        let step = |gamma: f64, termination: &str| crate::collapse::networks::RunStep {
            seed: 1,
            l_c: 0.1,
            g_aff: 1.0,
            g_affine: 1.0,
            g_stretch: 1.0,
            direction: "plus".into(),
            gamma,
            sigma_s: 0.0,
            sigma_n: 0.0,
            energy: 0.0,
            e_stretch: 0.0,
            e_bend: 0.0,
            e_compress: 0.0,
            converged: termination == "converged",
            termination: termination.into(),
        };
        // Two failures within the point's strains, one beyond them (another scene's window).
        let runs = [
            step(last / 2.0, "max_iter"),
            step(last, "stalled"),
            step(last / 4.0, "converged"),
            step(2.0 * last, "max_iter"),
        ];
        let pt = Point {
            meta: &m,
            rows: &r,
            networks: &nets,
            runs: &runs,
        };
        let mut b = Builder::new();
        for y in [Obs::SigmaS, Obs::SigmaN] {
            b.curve("a", "c", &pt, None, y, false, (true, false), 0, false);
        }
        let by: Vec<(&str, usize)> = b.causes.iter().map(|(c, n)| (c.as_str(), *n)).collect();
        assert_eq!(by, [("max_iter", 1), ("stalled", 1)]);
    }

    #[test]
    fn a_point_whose_mean_lacks_a_network_is_counted_in_the_caption() {
        let (m, nets) = (meta(), networks());
        let r = rows(&nets);
        let pt = Point {
            meta: &m,
            rows: &r,
            networks: &nets,
            runs: &[],
        };
        // sigma_S against gamma: every network at every strain.
        let mut b = Builder::new();
        b.curve(
            "a",
            "c",
            &pt,
            None,
            Obs::SigmaS,
            false,
            (true, true),
            0,
            false,
        );
        assert_eq!(b.short, 0);
        // K against sigma_S: the middle point is over 2 of the 3 networks, though every
        // step of every run converged.
        let mut b = Builder::new();
        b.curve(
            "a",
            "c",
            &pt,
            Some(Obs::SigmaS),
            Obs::K,
            false,
            (true, true),
            0,
            false,
        );
        assert_eq!(b.short, 1);
    }
}
