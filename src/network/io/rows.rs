//! One CSV file read row by row: its header, each line's cells parsed, every error with the
//! file and the line.

use super::*;

/// What is wrong with one record of a network file: reported as the file's
/// [`NetworkIoError::Malformed`] at the record's line.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub(super) struct RowError(pub(super) String);

/// One CSV record with typed accessors whose errors say which column and what was expected.
pub(super) struct Row<'a> {
    rec: &'a csv::StringRecord,
    header: &'a [&'a str],
}

impl Row<'_> {
    pub(super) fn field(&self, i: usize) -> &str {
        self.rec.get(i).unwrap_or("")
    }
    pub(super) fn int<T: std::str::FromStr>(&self, i: usize, what: &str) -> Result<T, RowError> {
        let s = self.field(i);
        s.parse().map_err(|_| {
            RowError(format!(
                "column `{}`: expected a non-negative integer ({what}), found `{s}`",
                self.header[i]
            ))
        })
    }
    pub(super) fn float(&self, i: usize, what: &str) -> Result<f64, RowError> {
        let s = self.field(i);
        let v: f64 = s.parse().map_err(|_| {
            RowError(format!(
                "column `{}`: expected a number ({what}), found `{s}`",
                self.header[i]
            ))
        })?;
        if !v.is_finite() {
            return Err(RowError(format!(
                "column `{}`: expected a finite number ({what}), found `{s}`",
                self.header[i]
            )));
        }
        Ok(v)
    }
    pub(super) fn positive(&self, i: usize, what: &str) -> Result<f64, RowError> {
        let v = self.float(i, what)?;
        if v <= 0.0 {
            return Err(RowError(format!(
                "column `{}`: expected {what} > 0, found {v}",
                self.header[i]
            )));
        }
        Ok(v)
    }
    pub(super) fn shift(&self, i: usize, what: &str) -> Result<i8, RowError> {
        let s = self.field(i);
        match s.parse::<i8>() {
            Ok(v) if (-1..=1).contains(&v) => Ok(v),
            _ => Err(RowError(format!(
                "column `{}`: expected {what} in -1, 0, 1, found `{s}`",
                self.header[i]
            ))),
        }
    }
}

/// Parse `text` as CSV with exactly the columns of `header`, calling `f` on each record.
pub(super) fn for_rows(
    path: &Path,
    text: &str,
    header: &str,
    mut f: impl FnMut(&Row) -> Result<(), RowError>,
) -> Result<(), NetworkIoError> {
    let malformed = |line: u64, msg: String| NetworkIoError::Malformed {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let cols: Vec<&str> = header.split(',').collect();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rec = csv::StringRecord::new();
    let mut first = true;
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                return Err(malformed(line, format!("unreadable CSV: {e}")));
            }
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if first {
            first = false;
            let got: Vec<&str> = rec.iter().collect();
            if got != cols {
                return Err(malformed(
                    line,
                    format!("expected the header `{header}`, found `{}`", got.join(",")),
                ));
            }
            continue;
        }
        if rec.len() != cols.len() {
            return Err(malformed(
                line,
                format!(
                    "expected {} columns ({header}), found {}",
                    cols.len(),
                    rec.len()
                ),
            ));
        }
        f(&Row {
            rec: &rec,
            header: &cols,
        })
        .map_err(|e| malformed(line, e.0))?;
    }
    if first {
        return Err(malformed(
            1,
            format!("empty file: expected the header `{header}`"),
        ));
    }
    Ok(())
}
