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

#[cfg(test)]
mod tests {
    use super::Choice;
    use crate::minimize::newton::Ordering;
    use crate::minimize::Solver;
    use crate::shear::Predictor;

    /// The name on the command line is the one serde reads and writes (`pipeline.toml`,
    /// run.toml), for every value.
    fn names_are_serde_names<
        T: Choice + serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    >() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct W<T> {
            v: T,
        }
        for &v in T::ALL {
            let text = toml::to_string(&W { v }).unwrap();
            assert_eq!(text.trim(), format!("v = \"{}\"", v.name()));
            let back: W<T> = toml::from_str(&text).unwrap();
            assert_eq!(back.v, v);
            assert_eq!(T::from_name(v.name()), Some(v));
            assert!(!v.help().is_empty());
        }
        assert_eq!(T::from_name("no such value"), None);
    }

    #[test]
    fn every_named_value_reads_and_writes_its_own_name() {
        names_are_serde_names::<Solver>();
        names_are_serde_names::<Predictor>();
        names_are_serde_names::<Ordering>();
    }
}
