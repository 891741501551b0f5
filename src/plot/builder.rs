//! What every figure drawn from ensemble series shares: its points (a density and kappa over
//! the profile's seeds, with their series), the `Builder` that turns them into curves, bars
//! and the CSV of every point while it counts what it leaves out (unconverged networks by
//! cause, values a log axis cannot show), and the caption's account of it.

use super::chart::{draw, layout, Curve, Marker, Panel};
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

/// What a curve draws: observable `y`, negated where `negated`, against `x` (None: gamma;
/// else x's mean over the same networks as y's).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plotted {
    pub x: Option<Obs>,
    pub y: Obs,
    pub negated: bool,
}

impl Plotted {
    /// `y` against gamma.
    pub(crate) fn of(y: Obs) -> Self {
        Plotted {
            x: None,
            y,
            negated: false,
        }
    }
    /// Against `x` instead of gamma.
    pub(crate) fn against(self, x: Obs) -> Self {
        Plotted { x: Some(x), ..self }
    }
    /// Its negative (what a log axis shows of sigma_N < 0).
    pub(crate) fn negated(self) -> Self {
        Plotted {
            negated: true,
            ..self
        }
    }
}

/// How a curve is drawn: which axes are logarithmic (x, y), its colour and symbol index,
/// dashed or solid.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Style {
    pub logs: (bool, bool),
    pub color: usize,
    pub dashed: bool,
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

    /// A curve of `what` from a point's series, drawn in `style`.
    pub(crate) fn curve(
        &mut self,
        panel: &str,
        label: &str,
        pt: &Point,
        what: Plotted,
        style: Style,
    ) -> Curve {
        let Plotted { x, y, negated } = what;
        let Style {
            logs,
            color,
            dashed,
        } = style;
        self.count_failures(pt);
        let (cx, cy) = (x.map(Obs::index), y.index());
        let sign = if negated { -1.0 } else { 1.0 };
        let mut points = Vec::new();
        let mut spread = Vec::new();
        for (j, r) in pt.rows.iter().enumerate() {
            // x and y are means over the same networks: both over the networks that have
            // both there (K needs both neighbouring strains, so it can lack where sigma_S
            // has a value).
            let same = match x {
                Some(x) if !pt.networks.is_empty() => {
                    match crate::collapse::networks::joint_mean(pt.networks, j, x, y) {
                        Some(v) => Some(v),
                        None => continue,
                    }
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

pub(crate) fn refs<'a>(points: &'a [Point<'a>]) -> Vec<&'a Point<'a>> {
    points.iter().collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::collapse::networks::NetworkRows;
    use crate::collapse::{ObsRow, OBSERVABLES};

    pub(crate) fn meta() -> SeriesMeta {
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
    pub(crate) fn networks() -> Vec<NetworkRows> {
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

    pub(crate) fn rows(nets: &[NetworkRows]) -> Vec<SeriesRow> {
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
            b.curve(
                "a",
                "c",
                &pt,
                Plotted::of(y),
                Style {
                    logs: (true, false),
                    color: 0,
                    dashed: false,
                },
            );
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
            Plotted::of(Obs::SigmaS),
            Style {
                logs: (true, true),
                color: 0,
                dashed: false,
            },
        );
        assert_eq!(b.short, 0);
        // K against sigma_S: the middle point is over 2 of the 3 networks, though every
        // step of every run converged.
        let mut b = Builder::new();
        b.curve(
            "a",
            "c",
            &pt,
            Plotted::of(Obs::K).against(Obs::SigmaS),
            Style {
                logs: (true, true),
                color: 0,
                dashed: false,
            },
        );
        assert_eq!(b.short, 1);
    }
}
