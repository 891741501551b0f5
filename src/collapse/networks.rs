//! The per-network tables of a point: each network's own steps (`runs.csv`, both directions
//! of a +/- gamma pair, as the shear runs wrote them) and its observables
//! (`network_observables.csv`, symmetrized for a pair), so that a statistic over the networks (paired differences,
//! per-network onsets) and a referee's own recomputation need nothing but these files.

use super::{
    mean_std, obs_row, observation_reader, table_err, Obs, ObsRow, TableError, OBSERVABLES,
};
use crate::shear::Step;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One step of one network's run, as `shear` computed it: the strain of the run (negative
/// for a -gamma run), the plate stresses and the energies of paper Eqs. 1-2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunStep {
    pub seed: u64,
    /// The network's measured mean distance between crosslinks along a filament, and its
    /// G_AFF = (pi/16)(mu/L)(L/l_c + 2 l_c/L - 3).
    pub l_c: f64,
    pub g_aff: f64,
    /// The modulus of this network's purely affine shear (an exact upper bound on G0), and
    /// its stretch part alone (what G_AFF approximates).
    pub g_affine: f64,
    pub g_stretch: f64,
    /// `plus` or `minus`: the sense of the shear.
    pub direction: String,
    pub gamma: f64,
    pub sigma_s: f64,
    pub sigma_n: f64,
    pub energy: f64,
    pub e_stretch: f64,
    pub e_bend: f64,
    pub e_compress: f64,
    pub converged: bool,
    /// How the step's minimization ended (`minimize::Termination`: `converged`, else why
    /// not, as run.csv records it).
    pub termination: String,
}

impl RunStep {
    pub fn of(seed: u64, run: &crate::shear::run_files::RunMeta, s: &Step) -> RunStep {
        RunStep {
            seed,
            l_c: run.l_c,
            g_aff: run.g_aff,
            g_affine: run.g_affine_measured,
            g_stretch: run.g_affine_stretch,
            direction: if s.gamma < 0.0 { "minus" } else { "plus" }.into(),
            gamma: s.gamma,
            sigma_s: s.sigma_s,
            sigma_n: s.sigma_n,
            energy: s.energy,
            e_stretch: s.e_stretch,
            e_bend: s.e_bend,
            e_compress: s.e_compress,
            converged: s.converged,
            termination: s.termination.as_str().to_string(),
        }
    }
}

pub fn write_steps(path: &Path, rows: &[RunStep]) -> Result<(), TableError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| table_err(path, e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| table_err(path, e.to_string()))?;
    crate::hash::write_atomic(path, &bytes).map_err(|e| table_err(path, e.to_string()))
}

pub fn read_steps(path: &Path) -> Result<Vec<RunStep>, TableError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| table_err(path, e.to_string()))?;
    let mut out = Vec::new();
    for (i, rec) in r.deserialize().enumerate() {
        let row: RunStep = rec.map_err(|e| table_err(path, format!("line {}: {e}", i + 2)))?;
        out.push(row);
    }
    Ok(out)
}

/// One network's observables (the columns of `observe.csv`), by seed.
#[derive(Clone, Debug, PartialEq)]
pub struct NetworkRows {
    pub seed: u64,
    pub rows: Vec<ObsRow>,
}

/// Observable `y` at strain `j` averaged over the networks that have both it and `x` there,
/// and `x` over the same networks (a curve of y against x then pairs two means of one set):
/// (mean x, mean y, y's sample standard deviation (two networks or more), networks); None
/// where no network has both. Sums in the networks' order.
pub fn joint_mean(
    nets: &[NetworkRows],
    j: usize,
    x: Obs,
    y: Obs,
) -> Option<(f64, f64, Option<f64>, usize)> {
    let (cx, cy) = (x.index(), y.index());
    let (xs, ys): (Vec<f64>, Vec<f64>) = nets
        .iter()
        .filter_map(|n| {
            let row = n.rows.get(j)?;
            Some((row.values[cx]?, row.values[cy]?))
        })
        .unzip();
    if ys.is_empty() {
        return None;
    }
    let (my, sd) = mean_std(&ys);
    Some((mean_std(&xs).0, my, sd, ys.len()))
}

pub fn write_networks(path: &Path, nets: &[NetworkRows]) -> Result<(), TableError> {
    let e = |e: String| table_err(path, e);
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["seed", "gamma", "converged"];
    header.extend(OBSERVABLES);
    w.write_record(&header).map_err(|x| e(x.to_string()))?;
    for n in nets {
        for r in &n.rows {
            let mut rec = vec![
                n.seed.to_string(),
                format!("{:e}", r.gamma),
                r.converged.to_string(),
            ];
            rec.extend(
                r.values
                    .iter()
                    .map(|v| v.map_or(String::new(), |x| format!("{x:e}"))),
            );
            w.write_record(&rec).map_err(|x| e(x.to_string()))?;
        }
    }
    let bytes = w.into_inner().map_err(|x| e(x.to_string()))?;
    crate::hash::write_atomic(path, &bytes).map_err(|x| e(x.to_string()))
}

/// The networks of a `network_observables.csv`, in the order of their first row.
pub fn read_networks(path: &Path) -> Result<Vec<NetworkRows>, TableError> {
    let mut r = observation_reader(path, &["seed", "gamma", "converged"])?;
    let mut out: Vec<NetworkRows> = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| table_err(path, format!("line {line}: {e}")))?;
        let seed: u64 = rec[0]
            .parse()
            .map_err(|_| table_err(path, format!("line {line}, seed: expected an integer")))?;
        let row = obs_row(path, &rec, 1, line)?;
        match out.last_mut() {
            Some(n) if n.seed == seed => n.rows.push(row),
            _ => out.push(NetworkRows {
                seed,
                rows: vec![row],
            }),
        }
    }
    Ok(out)
}

/// A point's steps with the point's parameters, one row per network, direction and strain:
/// the profile's tidy table of every network (`networks.csv`).
#[derive(Serialize)]
struct TidyRow<'a> {
    width: f64,
    length: f64,
    /// The target L/l_c of the network's generation (its measured one: length / l_c).
    density: f64,
    kappa: f64,
    /// Midpoints added between consecutive crosslinks (the discretization).
    midpoints: u32,
    seed: u64,
    l_c: f64,
    g_aff: f64,
    /// The network's affine shear modulus (the exact bound on G0) and its stretch part.
    g_affine: f64,
    g_stretch: f64,
    direction: &'a str,
    gamma: f64,
    sigma_s: f64,
    sigma_n: f64,
    energy: f64,
    e_stretch: f64,
    e_bend: f64,
    e_compress: f64,
    converged: bool,
    /// How the step's minimization ended: `converged`, else why not.
    termination: &'a str,
}

/// A point's networks: (width, length, target L/l_c, kappa, midpoints).
pub type PointAt = (f64, f64, f64, f64, u32);

/// The tidy table of `points` (each point's networks and steps), each network's run once: a
/// run drawn by two points (two figures, two windows) is given as the longest of them.
pub fn tidy_csv(points: &[(PointAt, &[RunStep])]) -> Result<String, csv::Error> {
    type Key = (u64, u64, u64, u64, u32, u64, String);
    type Run<'a> = (Key, PointAt, Vec<&'a RunStep>);
    let mut runs: Vec<Run> = Vec::new();
    for (at, steps) in points {
        let mut by_run: Vec<(Key, Vec<&RunStep>)> = Vec::new();
        for s in *steps {
            let key = (
                at.0.to_bits(),
                at.1.to_bits(),
                at.2.to_bits(),
                at.3.to_bits(),
                at.4,
                s.seed,
                s.direction.clone(),
            );
            match by_run.iter_mut().find(|r| r.0 == key) {
                Some(r) => r.1.push(s),
                None => by_run.push((key, vec![s])),
            }
        }
        for (key, rows) in by_run {
            match runs.iter_mut().find(|r| r.0 == key) {
                Some(r) if rows.len() > r.2.len() => r.2 = rows,
                Some(_) => {}
                None => runs.push((key, *at, rows)),
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    for (_, at, rows) in &runs {
        for step in rows {
            w.serialize(TidyRow {
                width: at.0,
                length: at.1,
                density: at.2,
                kappa: at.3,
                midpoints: at.4,
                seed: step.seed,
                l_c: step.l_c,
                g_aff: step.g_aff,
                g_affine: step.g_affine,
                g_stretch: step.g_stretch,
                direction: &step.direction,
                gamma: step.gamma,
                sigma_s: step.sigma_s,
                sigma_n: step.sigma_n,
                energy: step.energy,
                e_stretch: step.e_stretch,
                e_bend: step.e_bend,
                e_compress: step.e_compress,
                converged: step.converged,
                termination: &step.termination,
            })?;
        }
    }
    let bytes = w
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))?;
    Ok(String::from_utf8(bytes).expect("a CSV of strings is UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(seed: u64, gamma: f64) -> RunStep {
        RunStep {
            seed,
            l_c: 0.1,
            g_aff: 1.0,
            g_affine: 1.2,
            g_stretch: 1.1,
            direction: if gamma < 0.0 { "minus" } else { "plus" }.into(),
            gamma,
            sigma_s: gamma,
            sigma_n: -gamma * gamma,
            energy: gamma * gamma,
            e_stretch: gamma * gamma,
            e_bend: 0.0,
            e_compress: 0.0,
            converged: true,
            termination: "converged".into(),
        }
    }

    #[test]
    fn tables_round_trip_and_the_tidy_table_gives_each_run_once() {
        let dir = std::env::temp_dir().join(format!("mikado-networks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let steps = vec![step(1, 0.1), step(1, -0.1), step(2, 0.1)];
        write_steps(&dir.join("runs.csv"), &steps).unwrap();
        assert_eq!(read_steps(&dir.join("runs.csv")).unwrap(), steps);
        let mut values = [None; OBSERVABLES.len()];
        values[0] = Some(1.5e-3);
        let row = ObsRow {
            gamma: 0.1,
            converged: true,
            values,
        };
        let nets = vec![
            NetworkRows {
                seed: 3,
                rows: vec![row.clone(), row.clone()],
            },
            NetworkRows {
                seed: 7,
                rows: vec![row],
            },
        ];
        write_networks(&dir.join("networks.csv"), &nets).unwrap();
        assert_eq!(read_networks(&dir.join("networks.csv")).unwrap(), nets);
        let _ = std::fs::remove_dir_all(&dir);
        // The same network drawn to one strain by one point and to two by another: given
        // once, as the longer.
        let at = (3.0, 1.0, 13.0, 1e-3, 1);
        let longer = vec![step(1, 0.1), step(1, 0.2)];
        let text = tidy_csv(&[(at, &steps[..1]), (at, &longer)]).unwrap();
        assert_eq!(text.lines().count(), 3, "{text}");
        assert!(text.starts_with("width,length,density,kappa,midpoints,seed,"));
    }

    #[test]
    fn a_joint_mean_is_over_the_networks_that_have_both_values() {
        let net = |seed, x: Option<f64>, y: Option<f64>| {
            let mut values = [None; OBSERVABLES.len()];
            values[Obs::SigmaS.index()] = x;
            values[Obs::K.index()] = y;
            NetworkRows {
                seed,
                rows: vec![ObsRow {
                    gamma: 0.1,
                    converged: true,
                    values,
                }],
            }
        };
        // The third network lacks K there (its neighbouring strain did not converge): it
        // counts in neither mean; the fourth lacks sigma_S.
        let nets = [
            net(1, Some(1.0), Some(2.0)),
            net(2, Some(3.0), Some(6.0)),
            net(3, Some(100.0), None),
            net(4, None, Some(100.0)),
        ];
        let (x, y, sd, n) = joint_mean(&nets, 0, Obs::SigmaS, Obs::K).unwrap();
        assert_eq!((x, y, n), (2.0, 4.0, 2));
        assert!((sd.unwrap() - 8f64.sqrt()).abs() < 1e-15);
        // One network: no spread; none: no point; a strain beyond the rows: none.
        let one = joint_mean(&nets[..1], 0, Obs::SigmaS, Obs::K).unwrap();
        assert_eq!(one, (1.0, 2.0, None, 1));
        assert_eq!(joint_mean(&nets[2..3], 0, Obs::SigmaS, Obs::K), None);
        assert_eq!(joint_mean(&nets, 1, Obs::SigmaS, Obs::K), None);
    }
}
