//! How two copies of an artifact's file differ: value by value for CSV, key by key for
//! TOML, and with their wall-clock fields left out.

use std::collections::BTreeMap;

/// Why two files could not be compared value by value: they differ in shape or in a cell
/// that is not a number (the audit reports such a file as changed).
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    #[error(transparent)]
    Csv(#[from] csv::Error),
    #[error(transparent)]
    Toml(#[from] toml::de::Error),
    #[error("{0} lines against {1}")]
    Lines(usize, usize),
    #[error("line {line}: {a} cells against {b}")]
    Cells { line: usize, a: usize, b: usize },
    #[error("line {line}, column {column}: {a:?} against {b:?}")]
    Cell {
        line: usize,
        column: String,
        a: String,
        b: String,
    },
}

/// The largest difference between two CSV files of the same shape: per column name, the
/// largest |a - b| and |a - b| / max(|a|, |b|); cells that are not numbers must be equal.
pub fn csv_difference(a: &str, b: &str) -> Result<BTreeMap<String, (f64, f64)>, DiffError> {
    // Parsed as CSV (quoted labels with commas are one cell), so a difference is reported
    // under its own column.
    let records = |text: &str| -> Result<Vec<csv::StringRecord>, csv::Error> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes())
            .records()
            .collect()
    };
    let (ra, rb) = (records(a)?, records(b)?);
    if ra.len() != rb.len() {
        return Err(DiffError::Lines(ra.len(), rb.len()));
    }
    let header: Vec<String> = ra
        .first()
        .map(|h| h.iter().map(String::from).collect())
        .unwrap_or_default();
    let mut out: BTreeMap<String, (f64, f64)> = BTreeMap::new();
    for (n, (x, y)) in ra.iter().zip(&rb).enumerate().skip(1) {
        if x.len() != y.len() {
            return Err(DiffError::Cells {
                line: n + 1,
                a: x.len(),
                b: y.len(),
            });
        }
        for (c, (p, q)) in x.iter().zip(y.iter()).enumerate() {
            if p == q {
                continue;
            }
            let name = header.get(c).cloned().unwrap_or_else(|| "?".into());
            match (p.parse::<f64>(), q.parse::<f64>()) {
                (Ok(u), Ok(v)) => {
                    let d = (u - v).abs();
                    let r = d / u.abs().max(v.abs()).max(f64::MIN_POSITIVE);
                    let e = out.entry(name).or_insert((0.0, 0.0));
                    e.0 = e.0.max(d);
                    e.1 = e.1.max(r);
                }
                _ => {
                    return Err(DiffError::Cell {
                        line: n + 1,
                        column: name,
                        a: p.to_string(),
                        b: q.to_string(),
                    })
                }
            }
        }
    }
    Ok(out)
}

/// The fields that hold wall-clock times, and only they, may differ between two runs: CSV
/// columns and TOML keys of these names (`seconds` of a run's steps in run.csv, of the
/// benchmark rows in bench.csv and fig6_seconds.csv, and their sums in run.toml).
pub const TIMING_FIELDS: [&str; 1] = ["seconds"];

/// The sha256 of a CSV or TOML file's content with its wall-clock fields (`TIMING_FIELDS`)
/// blanked: CSV cells of those columns emptied, TOML keys of those names removed at any
/// depth. None where the file has no such field (its own sha256 then says everything).
pub fn timing_free_sha256(name: &str, text: &str) -> Option<String> {
    let canonical = if name.ends_with(".csv") {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes());
        let mut records = r.records();
        let header = records.next()?.ok()?;
        let timing: Vec<usize> = (0..header.len())
            .filter(|&i| is_timing_column(&header[i]))
            .collect();
        if timing.is_empty() {
            return None;
        }
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&header).ok()?;
        for rec in records {
            let rec = rec.ok()?;
            let cells: Vec<&str> = (0..rec.len())
                .map(|i| if timing.contains(&i) { "" } else { &rec[i] })
                .collect();
            w.write_record(&cells).ok()?;
        }
        w.into_inner().ok()?
    } else if name.ends_with(".toml") {
        fn strip(v: &mut toml::Value) -> bool {
            let mut any = false;
            match v {
                toml::Value::Table(t) => {
                    let before = t.len();
                    t.retain(|k, _| !is_timing_column(k));
                    any |= t.len() != before;
                    for (_, x) in t.iter_mut() {
                        any |= strip(x);
                    }
                }
                toml::Value::Array(a) => {
                    for x in a {
                        any |= strip(x);
                    }
                }
                _ => {}
            }
            any
        }
        let mut v: toml::Value = toml::from_str(text).ok()?;
        if !strip(&mut v) {
            return None;
        }
        toml::to_string(&v).ok()?.into_bytes()
    } else {
        return None;
    };
    Some(crate::hash::sha256_hex(&canonical))
}

/// Whether a CSV column or TOML key holds a wall-clock time (`TIMING_FIELDS`).
pub fn is_timing_column(name: &str) -> bool {
    TIMING_FIELDS.contains(&name)
}

/// An artifact's summary line with its wall-clock times masked ("64 steps, 0 not converged,
/// 156.0 s of minimization" reads "... # s of minimization"): a number followed by the unit
/// `s`. What two builds of one artifact must agree on.
pub fn timing_free_summary(summary: &str) -> String {
    let words: Vec<&str> = summary.split(' ').collect();
    let timing = |i: usize| {
        words[i].parse::<f64>().is_ok()
            && words
                .get(i + 1)
                .is_some_and(|u| u.trim_end_matches([',', ';', ')']) == "s")
    };
    (0..words.len())
        .map(|i| if timing(i) { "#" } else { words[i] })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The keys (dotted paths) at which two TOML documents differ, timing fields left out;
/// Err if either does not parse.
pub fn toml_difference(a: &str, b: &str) -> Result<Vec<String>, DiffError> {
    fn walk(path: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
        match (a, b) {
            (toml::Value::Table(x), toml::Value::Table(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    if is_timing_column(k) {
                        continue;
                    }
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    match (x.get(k), y.get(k)) {
                        (Some(u), Some(v)) => walk(&p, u, v, out),
                        _ => out.push(p),
                    }
                }
            }
            _ if a == b => {}
            _ => out.push(path.to_string()),
        }
    }
    let pa: toml::Value = toml::from_str(a)?;
    let pb: toml::Value = toml::from_str(b)?;
    let mut out = Vec::new();
    walk("", &pa, &pb, &mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_difference_measures_floats_and_refuses_other_changes() {
        let a = "gamma,seconds,x\n0.1,1.5,2\n0.2,1.0,3\n";
        let b = "gamma,seconds,x\n0.1,1.7,2\n0.2,1.0,3.003\n";
        let d = csv_difference(a, b).unwrap();
        assert!((d["seconds"].0 - 0.2).abs() < 1e-12);
        assert!((d["x"].1 - 0.003 / 3.003).abs() < 1e-12);
        assert!(!d.contains_key("gamma"));
        assert!(csv_difference(a, "gamma,seconds,x\n0.1,1.5,2\n").is_err());
        assert!(csv_difference("a\ntrue\n", "a\nfalse\n").is_err());
        // A quoted label with a comma is one cell: a change in y is reported under y.
        let f = "panel,curve,x,y,y_std\na,\"sigma_S, kappa = 1e-3\",1e-3,2e-3,0e0\n";
        let d = csv_difference(f, &f.replace("2e-3", "3e-3")).unwrap();
        assert_eq!(d.keys().collect::<Vec<_>>(), vec!["y"]);
    }

    #[test]
    fn summaries_agree_up_to_their_wall_clock_times() {
        let a = "64 steps, 0 not converged, 156.0 s of minimization";
        let b = "64 steps, 0 not converged, 9.5 s of minimization";
        assert_eq!(timing_free_summary(a), timing_free_summary(b));
        let c = "64 steps, 1 not converged, 156.0 s of minimization";
        assert_ne!(timing_free_summary(a), timing_free_summary(c));
        // A count is not a time: "21 claims: 21 pass" keeps its numbers.
        let d = "21 claims: 20 pass, 1 fail, 0 not resolved, 0 not tested";
        assert_eq!(timing_free_summary(d), d);
        assert_ne!(
            timing_free_summary(d),
            timing_free_summary(&d.replace("20 pass, 1 fail", "21 pass, 0 fail"))
        );
    }

    #[test]
    fn toml_difference_ignores_only_the_timing_fields() {
        let a = "g0 = 1.5\nseconds = 3.0\n[x]\nseconds = 1.0\nk = 2\n";
        assert!(toml_difference(a, &a.replace("3.0", "4.5"))
            .unwrap()
            .is_empty());
        assert!(toml_difference(a, &a.replace("= 1.0", "= 9.0"))
            .unwrap()
            .is_empty());
        assert_eq!(
            toml_difference(a, &a.replace("g0 = 1.5", "g0 = 123")).unwrap(),
            vec!["g0".to_string()]
        );
        assert_eq!(
            toml_difference(a, &a.replace("k = 2", "k = 3")).unwrap(),
            vec!["x.k".to_string()]
        );
    }
}
