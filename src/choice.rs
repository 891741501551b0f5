//! A closed set of named values (a solver, a predictor, an ordering): the names used in
//! `pipeline.toml` and on the command line, with one line of help each. The binary builds
//! its parsers from this; the library knows nothing of the command line.

pub trait Choice: Copy + Sized + 'static {
    /// Every value, in the order help lists them.
    const ALL: &'static [Self];
    /// The value's name (as serde writes it).
    fn name(self) -> &'static str;
    /// One line on what it is.
    fn help(self) -> &'static str;
    /// The value of a name.
    fn from_name(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == s)
    }
}
