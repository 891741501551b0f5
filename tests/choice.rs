//! Every named value (solver, predictor, ordering) reads and writes its own name: the names
//! the command line, `pipeline.toml` and run.toml share (`mikado::choice`).

use mikado::choice::Choice;
use mikado::minimize::newton::Ordering;
use mikado::minimize::Solver;
use mikado::shear::Predictor;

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
