//! Measured runs kept beyond their cache: one CSV row per strain step of each run (what the
//! cost model reads of a run, and what it cost), written by `mikado cost --save-runs` and
//! read back by `mikado cost --runs`, so that a calibration can be checked or refitted after
//! the cache that timed it is gone.

use super::MeasuredRun;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One strain step of one run.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Row {
    run: String,
    width: f64,
    length: f64,
    midpoints: u32,
    dof: f64,
    dof_paper: f64,
    kappa_over_mu: f64,
    gamma: f64,
    iterations: u64,
    seconds: f64,
}

/// A file of saved runs that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum SavedRunsError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}, line {line}: expected a row of run,width,length,midpoints,dof,dof_paper,kappa_over_mu,gamma,iterations,seconds: {message}")]
    Row {
        path: String,
        line: u64,
        message: String,
    },
    #[error("{path}, line {line}: run {run:?} changes its {key} from the run's first row")]
    Inconsistent {
        path: String,
        line: u64,
        run: String,
        key: &'static str,
    },
    #[error("{path}: expected at least one run, found none")]
    Empty { path: String },
}

/// Write `runs` to `path`, each run's steps in order.
pub fn write_runs(path: &Path, runs: &[MeasuredRun]) -> Result<(), SavedRunsError> {
    let io = |source| SavedRunsError::Io {
        path: path.display().to_string(),
        source,
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| io(e.into()))?;
    for r in runs {
        for ((&gamma, &iterations), &seconds) in r.gammas.iter().zip(&r.iterations).zip(&r.seconds)
        {
            w.serialize(Row {
                run: r.label.clone(),
                width: r.size.0,
                length: r.size.1,
                midpoints: r.midpoints,
                dof: r.dof,
                dof_paper: r.dof_paper,
                kappa_over_mu: r.kappa_over_mu,
                gamma,
                iterations,
                seconds,
            })
            .map_err(|e| io(e.into()))?;
        }
    }
    w.flush().map_err(io)
}

/// The runs saved in `path` (consecutive rows of one label are one run's steps).
pub fn read_runs(path: &Path) -> Result<Vec<MeasuredRun>, SavedRunsError> {
    let name = path.display().to_string();
    let mut rd = csv::Reader::from_path(path).map_err(|e| SavedRunsError::Io {
        path: name.clone(),
        source: e.into(),
    })?;
    let mut runs: Vec<MeasuredRun> = Vec::new();
    // The header is line 1.
    let mut line = 1;
    for row in rd.deserialize::<Row>() {
        line += 1;
        let row = row.map_err(|e| SavedRunsError::Row {
            path: name.clone(),
            line: e.position().map_or(0, |p| p.line()),
            message: e.to_string(),
        })?;
        let same = runs.last().is_some_and(|r| r.label == row.run);
        if !same {
            runs.push(MeasuredRun {
                label: row.run.clone(),
                size: (row.width, row.length),
                dof: row.dof,
                dof_paper: row.dof_paper,
                midpoints: row.midpoints,
                kappa_over_mu: row.kappa_over_mu,
                gammas: Vec::new(),
                iterations: Vec::new(),
                seconds: Vec::new(),
            });
        }
        let r = runs.last_mut().expect("a run was just pushed");
        let changed = [
            ("width", r.size.0 != row.width),
            ("length", r.size.1 != row.length),
            ("midpoints", r.midpoints != row.midpoints),
            ("dof", r.dof != row.dof),
            ("dof_paper", r.dof_paper != row.dof_paper),
            ("kappa_over_mu", r.kappa_over_mu != row.kappa_over_mu),
        ]
        .into_iter()
        .find(|c| c.1);
        if let Some((key, _)) = changed {
            return Err(SavedRunsError::Inconsistent {
                path: name,
                line,
                run: row.run,
                key,
            });
        }
        r.gammas.push(row.gamma);
        r.iterations.push(row.iterations);
        r.seconds.push(row.seconds);
    }
    if runs.is_empty() {
        return Err(SavedRunsError::Empty { path: name });
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs() -> Vec<MeasuredRun> {
        let one = |label: &str, m: u32| MeasuredRun {
            label: label.into(),
            size: (3.0, 1.0),
            dof: 7535.0 * f64::from(m),
            dof_paper: 7535.0,
            midpoints: m,
            kappa_over_mu: 1e-7,
            gammas: vec![1e-5, 0.1 / 3.0, 1.0],
            iterations: vec![3, 40, 170],
            seconds: vec![0.017, 0.4 / 3.0, 1.7],
        };
        vec![one("a, with a comma", 1), one("b", 3)]
    }

    /// A file in a scratch directory of this test process.
    fn scratch(name: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("mikado-saved-runs-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join("runs.csv")
    }

    #[test]
    fn saved_runs_read_back_as_written() {
        let p = scratch("roundtrip");
        write_runs(&p, &runs()).unwrap();
        assert_eq!(read_runs(&p).unwrap(), runs());
    }

    #[test]
    fn a_bad_file_of_runs_is_named_with_its_line() {
        let p = scratch("bad");
        write_runs(&p, &runs()).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        // The second run's third row says another kappa.
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[6] = lines[6].replace("1e-7", "1e-5");
        std::fs::write(&p, lines.join("\n")).unwrap();
        let e = read_runs(&p).unwrap_err().to_string();
        assert!(e.contains("line 7") && e.contains("kappa_over_mu"), "{e}");
        std::fs::write(&p, text.replace(",170,", ",many,")).unwrap();
        let e = read_runs(&p).unwrap_err().to_string();
        assert!(e.contains("line 4"), "{e}");
        std::fs::write(&p, text.lines().next().unwrap()).unwrap();
        let e = read_runs(&p).unwrap_err().to_string();
        assert!(e.contains("at least one run"), "{e}");
    }
}
