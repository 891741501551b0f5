//! Observables of a run, normalized as the paper plots them, and their ensemble averages over
//! seeds (the `observe` and `collapse` stages).
//!
//! Normalizations (paper p. 3–4): K/G_AFF and G/G_AFF with G_AFF = (pi/16)(mu/L)(L/l_c + 2 l_c/L
//! - 3) (`shear::observe::g_aff`); sigma_S/kappa (collapse of -sigma_N/sigma_S and B across
//! kappa, Fig. 3b, c insets); sigma_S l_c^3 (collapse of B across densities, Fig. 3d inset).
//! Stresses are as `shear` writes them (force per length of plate, in units of mu).

use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod build;
pub mod networks;
pub mod resolution;
pub use build::PointSpec;

/// What a run measures at each strain: the columns of an observation table, after `gamma`
/// and `converged`, in this order (`Obs::ALL`; each array of values is indexed by
/// [`Obs::index`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Obs {
    /// The shear stress sigma_S (from the plate forces).
    SigmaS,
    /// The normal stress sigma_N.
    SigmaN,
    /// The shear modulus G = sigma_S/gamma.
    G,
    /// The differential modulus K = d sigma_S / d gamma (finite differences over neighbouring strains).
    K,
    /// -sigma_N/sigma_S.
    NegRatio,
    /// The buckling order parameter B = (dE_c/dgamma)/(dE/dgamma).
    B,
    /// G / G_AFF.
    GOverGaff,
    /// K / G_AFF.
    KOverGaff,
    /// sigma_S / G_AFF.
    SigmaSOverGaff,
    /// sigma_N / G_AFF.
    SigmaNOverGaff,
    /// sigma_S / kappa (the abscissa of claim 9's collapse by kappa).
    SigmaSOverKappa,
    /// sigma_S l_c^3 (the abscissa of B's collapse by density).
    SigmaSLc3,
    /// E_bend / E: at small strain d ln G0 / d ln kappa.
    BendFraction,
}

impl Obs {
    /// Every observable, in column order.
    pub const ALL: [Obs; 13] = [
        Obs::SigmaS,
        Obs::SigmaN,
        Obs::G,
        Obs::K,
        Obs::NegRatio,
        Obs::B,
        Obs::GOverGaff,
        Obs::KOverGaff,
        Obs::SigmaSOverGaff,
        Obs::SigmaNOverGaff,
        Obs::SigmaSOverKappa,
        Obs::SigmaSLc3,
        Obs::BendFraction,
    ];

    /// Its column name in the observation, series and per-network tables.
    pub const fn name(self) -> &'static str {
        match self {
            Obs::SigmaS => "sigma_s",
            Obs::SigmaN => "sigma_n",
            Obs::G => "g",
            Obs::K => "k",
            Obs::NegRatio => "neg_ratio",
            Obs::B => "b",
            Obs::GOverGaff => "g_over_gaff",
            Obs::KOverGaff => "k_over_gaff",
            Obs::SigmaSOverGaff => "sigma_s_over_gaff",
            Obs::SigmaNOverGaff => "sigma_n_over_gaff",
            Obs::SigmaSOverKappa => "sigma_s_over_kappa",
            Obs::SigmaSLc3 => "sigma_s_lc3",
            Obs::BendFraction => "bend_fraction",
        }
    }

    /// Its place in a row's arrays of values.
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// The column names, in [`Obs::ALL`]'s order.
pub const OBSERVABLES: [&str; 13] = {
    let mut names = [""; 13];
    let mut i = 0;
    while i < names.len() {
        names[i] = Obs::ALL[i].name();
        i += 1;
    }
    names
};

/// The constants of one run that the normalizations use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConstants {
    pub kappa: f64,
    pub mu: f64,
    pub length: f64,
    pub width: f64,
    pub l_c: f64,
    pub measured_density: f64,
    pub g_aff: f64,
    pub g_affine_measured: f64,
    /// Its stretch part alone: what G_AFF approximates (`shear::observe::g_affine_stretch`).
    pub g_affine_stretch: f64,
    /// Small-strain modulus sigma_s/gamma at the first step (None if it did not converge).
    pub g0: Option<f64>,
    pub steps: usize,
    pub converged_steps: usize,
}

/// One run's observables at one strain. Unconverged steps keep their row (flagged) and no
/// values, so nothing downstream can use them as data.
#[derive(Clone, Debug, PartialEq)]
pub struct ObsRow {
    pub gamma: f64,
    pub converged: bool,
    pub values: [Option<f64>; OBSERVABLES.len()],
}

/// Observables of one run from its CSV rows.
pub fn observe(rows: &[crate::shear::observe::Row], c: &RunConstants) -> Vec<ObsRow> {
    rows.iter()
        .map(|r| {
            let mut v = [None; OBSERVABLES.len()];
            if r.converged {
                let lc3 = c.l_c.powi(3);
                let all = [
                    Some(r.sigma_s),
                    Some(r.sigma_n),
                    Some(r.g),
                    r.k,
                    Some(r.neg_ratio),
                    r.b,
                    Some(r.g / c.g_aff),
                    r.k.map(|k| k / c.g_aff),
                    Some(r.sigma_s / c.g_aff),
                    Some(r.sigma_n / c.g_aff),
                    Some(r.sigma_s / c.kappa),
                    Some(r.sigma_s * lc3),
                    // E_bend / E: at small strain d ln G0 / d ln kappa (dE/dkappa = E_bend/kappa
                    // at the minimum), 1 where bending dominates, 0 where stretching does.
                    (r.energy > 0.0).then(|| r.e_bend / r.energy),
                ];
                for (slot, x) in v.iter_mut().zip(all) {
                    *slot = x.filter(|x| x.is_finite());
                }
            }
            ObsRow {
                gamma: r.gamma,
                converged: r.converged,
                values: v,
            }
        })
        .collect()
}

/// The ensemble of one point at one strain: how many runs converged there, and the mean and
/// sample standard deviation of each observable over the runs that have it. A run whose
/// step did not converge at this strain is left out of this strain's means (and counted in
/// `n_runs - n`): it has no state to measure. An observable's own count can be smaller still
/// (K needs both neighbouring strains, B its first strain). The sample standard deviation
/// needs two values.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRow {
    pub gamma: f64,
    /// Runs converged at this strain.
    pub n: usize,
    pub n_runs: usize,
    pub mean: [Option<f64>; OBSERVABLES.len()],
    pub std: [Option<f64>; OBSERVABLES.len()],
    /// Runs each mean is over.
    pub count: [usize; OBSERVABLES.len()],
}

impl SeriesRow {
    /// The standard error of an observable's mean, std / sqrt(count) (None below two runs).
    pub fn standard_error(&self, c: usize) -> Option<f64> {
        self.std[c].map(|s| s / (self.count[c] as f64).sqrt())
    }
}

/// Ensemble statistics of one point (one density, kappa and schedule over seeds).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesMeta {
    pub kappa: f64,
    /// Stretching stiffness mu (paper Eq. 1) of the runs.
    pub mu: f64,
    pub length: f64,
    pub width: f64,
    pub target_density: f64,
    /// Midpoints between consecutive crosslinks (the networks' discretization).
    pub midpoints: u32,
    /// Each network sheared by +gamma and by -gamma, symmetrized (no odd part).
    #[serde(default)]
    pub pair: bool,
    pub seeds: Vec<u64>,
    /// Mean over the networks of the measured L/l_c, l_c and G_AFF.
    pub measured_density: f64,
    pub l_c: f64,
    pub g_aff: f64,
    pub g_affine_measured: f64,
    pub g_affine_stretch: f64,
    /// G0 over the networks whose first step converged: mean, sample standard deviation (two
    /// or more), and their number.
    pub g0_mean: Option<f64>,
    pub g0_std: Option<f64>,
    pub g0_count: usize,
    /// The largest G0 / G_affine (the network's own measured affine modulus, an exact upper
    /// bound) over the networks that have G0: the bound holds network by network.
    pub g0_over_affine_max: Option<f64>,
}

impl SeriesMeta {
    /// The standard error of the mean G0 (None below two networks).
    pub fn g0_standard_error(&self) -> Option<f64> {
        self.g0_std.map(|s| s / (self.g0_count as f64).sqrt())
    }
}

/// The length scale of Head, Levine & MacKintosh (PRL 2003) over the filament length:
/// lambda/L with lambda = l_c (l_c/l_b)^(1/3) and l_b = sqrt(kappa/mu). Where lambda << L
/// the deformation is affine and G0 -> G_AFF; where lambda ~ L bending dominates, G0 ~ kappa.
pub fn hlm_lambda_over_length(m: &SeriesMeta) -> f64 {
    let l_b = (m.kappa / m.mu).sqrt();
    m.l_c * (m.l_c / l_b).cbrt() / m.length
}

/// Mean and sample standard deviation (None for one value), summed in the given order.
fn mean_std(xs: &[f64]) -> (f64, Option<f64>) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let sd = (xs.len() > 1)
        .then(|| (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    (m, sd)
}

/// Runs that cannot be averaged.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("an ensemble of no runs")]
    Empty,
    #[error("run {0} has another strain schedule than run 0")]
    Schedule(usize),
}

/// Average runs with one strain schedule; seeds in the given order (fixed-order sums).
pub fn ensemble(runs: &[Vec<ObsRow>]) -> Result<Vec<SeriesRow>, EnsembleError> {
    let n_runs = runs.len();
    let first = runs.first().ok_or(EnsembleError::Empty)?;
    for (i, r) in runs.iter().enumerate() {
        if r.len() != first.len() || r.iter().zip(first).any(|(a, b)| a.gamma != b.gamma) {
            return Err(EnsembleError::Schedule(i));
        }
    }
    Ok((0..first.len())
        .map(|j| {
            let n = runs.iter().filter(|r| r[j].converged).count();
            let mut mean = [None; OBSERVABLES.len()];
            let mut std = [None; OBSERVABLES.len()];
            let mut count = [0; OBSERVABLES.len()];
            for c in 0..OBSERVABLES.len() {
                let xs: Vec<f64> = runs.iter().filter_map(|r| r[j].values[c]).collect();
                if !xs.is_empty() {
                    let (m, s) = mean_std(&xs);
                    mean[c] = Some(m);
                    std[c] = s;
                    count[c] = xs.len();
                }
            }
            SeriesRow {
                gamma: first[j].gamma,
                n,
                n_runs,
                mean,
                std,
                count,
            }
        })
        .collect())
}

/// The largest G0 / G_affine over the runs that have G0.
pub fn g0_over_affine_max(consts: &[RunConstants]) -> Option<f64> {
    consts
        .iter()
        .filter_map(|c| c.g0.map(|g| g / c.g_affine_measured))
        .reduce(f64::max)
}

/// G0 over the runs that have one: mean, sample standard deviation and their number.
pub fn g0_stats(consts: &[RunConstants]) -> (Option<f64>, Option<f64>, usize) {
    let g: Vec<f64> = consts.iter().filter_map(|c| c.g0).collect();
    if g.is_empty() {
        return (None, None, 0);
    }
    let (m, s) = mean_std(&g);
    (Some(m), s, g.len())
}

fn fmt(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v:e}"))
}

/// A cell of the table at `path`: empty (None) or a finite number.
fn parse_opt(path: &Path, s: &str, what: &str) -> Result<Option<f64>, TableError> {
    if s.is_empty() {
        return Ok(None);
    }
    let v: f64 = s
        .parse()
        .map_err(|_| table_err(path, format!("{what}: expected a number, got {s:?}")))?;
    if !v.is_finite() {
        return Err(table_err(
            path,
            format!("{what}: expected a finite number, got {s:?}"),
        ));
    }
    Ok(Some(v))
}

/// Errors reading a table: the file, the line and what was expected.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct TableError {
    pub path: String,
    pub message: String,
}

fn table_err(path: &Path, message: impl Into<String>) -> TableError {
    TableError {
        path: path.display().to_string(),
        message: message.into(),
    }
}

pub fn write_observations(path: &Path, rows: &[ObsRow]) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["gamma", "converged"];
    header.extend(OBSERVABLES);
    w.write_record(&header)?;
    for r in rows {
        let mut rec = vec![format!("{:e}", r.gamma), r.converged.to_string()];
        rec.extend(r.values.iter().map(|v| fmt(*v)));
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    crate::hash::write_atomic(path, &bytes)
}

pub fn read_observations(path: &Path) -> Result<Vec<ObsRow>, TableError> {
    let mut r = observation_reader(path, &["gamma", "converged"])?;
    let mut out = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| table_err(path, format!("line {line}: {e}")))?;
        out.push(obs_row(path, &rec, 0, line)?);
    }
    Ok(out)
}

/// A reader of an observation table whose header is `leading` then the observables, refusing
/// any other header.
pub(crate) fn observation_reader(
    path: &Path,
    leading: &[&str],
) -> Result<csv::Reader<std::fs::File>, TableError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| table_err(path, e.to_string()))?;
    let expected: Vec<&str> = leading.iter().copied().chain(OBSERVABLES).collect();
    let header = r.headers().map_err(|e| table_err(path, e.to_string()))?;
    if !header.iter().eq(expected.iter().copied()) {
        return Err(table_err(
            path,
            format!("line 1: expected the header {}", expected.join(",")),
        ));
    }
    Ok(r)
}

/// The observation row of a record whose `gamma` column is `at` (then `converged` and the
/// observables), naming the file, line and column of a bad value.
pub(crate) fn obs_row(
    path: &Path,
    rec: &csv::StringRecord,
    at: usize,
    line: usize,
) -> Result<ObsRow, TableError> {
    let gamma = parse_opt(path, &rec[at], &format!("line {line}, gamma"))?
        .ok_or_else(|| table_err(path, format!("line {line}: gamma is empty")))?;
    let converged = match &rec[at + 1] {
        "true" => true,
        "false" => false,
        s => {
            return Err(table_err(
                path,
                format!("line {line}, converged: expected true or false, got {s:?}"),
            ))
        }
    };
    let mut values = [None; OBSERVABLES.len()];
    for (c, slot) in values.iter_mut().enumerate() {
        *slot = parse_opt(
            path,
            &rec[at + 2 + c],
            &format!("line {line}, {}", OBSERVABLES[c]),
        )?;
    }
    Ok(ObsRow {
        gamma,
        converged,
        values,
    })
}

pub fn write_series(path: &Path, rows: &[SeriesRow]) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["gamma".to_string(), "n".into(), "n_runs".into()];
    for o in OBSERVABLES {
        header.push(format!("{o}_mean"));
        header.push(format!("{o}_std"));
        header.push(format!("{o}_n"));
    }
    w.write_record(&header)?;
    for r in rows {
        let mut rec = vec![
            format!("{:e}", r.gamma),
            r.n.to_string(),
            r.n_runs.to_string(),
        ];
        for c in 0..OBSERVABLES.len() {
            rec.push(fmt(r.mean[c]));
            rec.push(fmt(r.std[c]));
            rec.push(r.count[c].to_string());
        }
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    crate::hash::write_atomic(path, &bytes)
}

pub fn read_series(path: &Path) -> Result<Vec<SeriesRow>, TableError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| table_err(path, e.to_string()))?;
    let width = 3 + 3 * OBSERVABLES.len();
    let header = r.headers().map_err(|e| table_err(path, e.to_string()))?;
    if header.len() != width || &header[0] != "gamma" {
        return Err(table_err(
            path,
            format!("line 1: expected {width} columns starting with gamma"),
        ));
    }
    let mut out = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| table_err(path, format!("line {line}: {e}")))?;
        let num = |j: usize| parse_opt(path, &rec[j], &format!("line {line}, column {}", j + 1));
        let count = |j: usize| {
            rec[j].parse::<usize>().map_err(|_| {
                table_err(
                    path,
                    format!("line {line}, column {}: expected a count", j + 1),
                )
            })
        };
        let gamma = num(0)?.ok_or_else(|| table_err(path, format!("line {line}: no gamma")))?;
        let mut mean = [None; OBSERVABLES.len()];
        let mut std = [None; OBSERVABLES.len()];
        let mut counts = [0; OBSERVABLES.len()];
        for c in 0..OBSERVABLES.len() {
            mean[c] = num(3 + 3 * c)?;
            std[c] = num(4 + 3 * c)?;
            counts[c] = count(5 + 3 * c)?;
        }
        out.push(SeriesRow {
            gamma,
            n: count(1)?,
            n_runs: count(2)?,
            mean,
            std,
            count: counts,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(gamma: f64, converged: bool, x: f64) -> ObsRow {
        let mut values = [None; OBSERVABLES.len()];
        if converged {
            values[0] = Some(x);
        }
        ObsRow {
            gamma,
            converged,
            values,
        }
    }

    #[test]
    fn an_unconverged_run_is_left_out_of_that_strains_mean_and_counted() {
        let a = vec![row(0.1, true, 1.0), row(0.2, true, 2.0)];
        let b = vec![row(0.1, true, 3.0), row(0.2, false, 0.0)];
        let c = vec![row(0.1, true, 5.0), row(0.2, true, 6.0)];
        let s = ensemble(&[a, b, c]).unwrap();
        assert_eq!(s[0].mean[0], Some(3.0));
        assert_eq!((s[0].n, s[0].count[0]), (3, 3));
        // Sample variance of 1, 3, 5 is 4; the standard error 2/sqrt(3).
        assert!((s[0].std[0].unwrap() - 2.0).abs() < 1e-15);
        assert!((s[0].standard_error(0).unwrap() - 2.0 / 3f64.sqrt()).abs() < 1e-15);
        // At 0.2 the unconverged run has no value: the mean is over the other two, and the
        // counts say so; the unconverged value 0.0 must not enter it.
        assert_eq!((s[1].n, s[1].n_runs, s[1].count[0]), (2, 3, 2));
        assert_eq!(s[1].mean[0], Some(4.0));
        // One value: a mean without a spread.
        let one = ensemble(&[vec![row(0.1, true, 7.0)]]).unwrap();
        assert_eq!((one[0].mean[0], one[0].std[0]), (Some(7.0), None));
        assert_eq!(one[0].standard_error(0), None);
    }

    #[test]
    fn the_affine_bound_is_judged_network_by_network() {
        let c = |g0: Option<f64>, g_affine: f64| RunConstants {
            kappa: 1e-3,
            mu: 1.0,
            length: 1.0,
            width: 3.0,
            l_c: 0.1,
            measured_density: 10.0,
            g_aff: 1.0,
            g_affine_measured: g_affine,
            g_affine_stretch: g_affine,
            g0,
            steps: 1,
            converged_steps: 1,
        };
        // Mean G0 1.0 under mean G_affine 1.25, yet the first network exceeds its own bound;
        // a network without G0 takes no part.
        let runs = [c(Some(1.1), 1.0), c(Some(0.9), 1.5), c(None, 0.1)];
        assert_eq!(g0_over_affine_max(&runs), Some(1.1));
        assert_eq!(g0_stats(&runs).2, 2);
        assert_eq!(g0_over_affine_max(&runs[2..]), None);
    }

    #[test]
    fn ensemble_refuses_mixed_schedules() {
        let a = vec![row(0.1, true, 1.0)];
        let b = vec![row(0.2, true, 1.0)];
        assert!(ensemble(&[a, b]).is_err());
    }

    #[test]
    fn tables_round_trip_and_corruption_names_the_line() {
        let dir = std::env::temp_dir().join(format!("mikado-collapse-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("obs.csv");
        let rows = vec![row(0.1, true, 1.25e-7), row(0.2, false, 0.0)];
        write_observations(&p, &rows).unwrap();
        assert_eq!(read_observations(&p).unwrap(), rows);
        let text = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, text.replacen("1.25e-7", "NaN", 1)).unwrap();
        let e = read_observations(&p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("sigma_s"), "{e}");
        let s = ensemble(&[rows.clone(), rows]).unwrap();
        let q = dir.join("series.csv");
        write_series(&q, &s).unwrap();
        assert_eq!(read_series(&q).unwrap(), s);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
