//! The data file beside each figure: every point, one row each, as CSV with the columns
//! `panel,curve,x,y,y_std,n,drawn`: y is the mean over the n networks that have the point,
//! y_std their sample standard deviation (empty for one network); the bars drawn are the
//! standard error y_std / sqrt(n); `drawn` is false for a value its log axis cannot show
//! (zero or of the other sign), kept here rather than dropped. Written through the csv crate, so a curve label with a
//! comma (`sigma_S, kappa = 1e-3`) is quoted and every row has the header's six fields.

/// The rows of one figure's CSV.
pub struct FigureTable {
    w: csv::Writer<Vec<u8>>,
}

/// The columns of a figure's CSV.
pub const HEADER: [&str; 7] = ["panel", "curve", "x", "y", "y_std", "n", "drawn"];

impl Default for FigureTable {
    fn default() -> Self {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(HEADER).expect("writing to memory");
        FigureTable { w }
    }
}

impl FigureTable {
    /// One point: the panel, the curve's label, x, y, the sample standard deviation of y over
    /// the networks (None for one) and their number.
    pub fn row(&mut self, panel: &str, curve: &str, x: f64, y: f64, y_std: Option<f64>, n: usize) {
        self.record(panel, curve, (x, y), y_std, n, true);
    }

    /// A point its panel cannot draw (a value of the wrong sign on a log axis).
    pub fn not_drawn(
        &mut self,
        panel: &str,
        curve: &str,
        x: f64,
        y: f64,
        y_std: Option<f64>,
        n: usize,
    ) {
        self.record(panel, curve, (x, y), y_std, n, false);
    }

    fn record(
        &mut self,
        panel: &str,
        curve: &str,
        (x, y): (f64, f64),
        y_std: Option<f64>,
        n: usize,
        drawn: bool,
    ) {
        self.w
            .write_record([
                panel,
                curve,
                &format!("{x:e}"),
                &format!("{y:e}"),
                &y_std.map_or(String::new(), |s| format!("{s:e}")),
                &n.to_string(),
                &drawn.to_string(),
            ])
            .expect("writing to memory");
    }

    /// The CSV text.
    pub fn into_string(self) -> String {
        let bytes = self.w.into_inner().expect("writing to memory");
        String::from_utf8(bytes).expect("the rows are UTF-8")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_with_a_comma_is_one_field() {
        let mut t = FigureTable::default();
        t.row("a", "sigma_S, kappa = 1e-3", 1.0, 2.5, None, 1);
        let text = t.into_string();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        assert_eq!(r.headers().unwrap(), HEADER.as_slice());
        let rows: Vec<csv::StringRecord> = r.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), 1);
        assert_eq!(&rows[0][1], "sigma_S, kappa = 1e-3");
        assert_eq!(rows[0][3].parse::<f64>().unwrap(), 2.5);
    }
}
