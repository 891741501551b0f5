//! The claims table and the thresholds' list, checked whole: each entry's readings are its
//! own, and every threshold is perturbed alone.

use super::super::tests::test_names;
use super::super::*;
use super::CLAIMS;

/// The claims table: ids strictly increasing, each entry's readings its own (each reading
/// returns a row of its entry's id, even without data), the first registered and every
/// other revised, and every row's sentence the entry's.
#[test]
fn the_claims_table_gives_each_reading_its_claim() {
    let d = Data::new(&[], Thresholds::REGISTERED, test_names);
    assert!(CLAIMS.windows(2).all(|w| w[0].id < w[1].id));
    for e in CLAIMS {
        for (i, read) in e.readings.iter().enumerate() {
            let c = read(&d);
            assert_eq!(
                c.id, e.id,
                "a reading of claim {} returns claim {}",
                e.id, c.id
            );
            assert_eq!(
                c.reading == "registered",
                i == 0,
                "claim {}: {}",
                e.id,
                c.reading
            );
            assert!(c.paper.starts_with(e.sentence), "claim {}", e.id);
            assert_eq!(c.verdict, Verdict::NotTested, "claim {} without data", e.id);
        }
    }
    let rows: usize = CLAIMS.iter().map(|e| e.readings.len()).sum();
    assert_eq!(evaluate(&[], test_names).len(), rows);
}

/// Every threshold is perturbed once by each robustness factor, alone: the perturbed
/// thresholds differ from the registered ones in exactly one value, by that factor, and no
/// threshold is left out.
#[test]
fn every_threshold_is_perturbed_alone_by_each_factor() {
    let mut registered = Thresholds::REGISTERED;
    let values: Vec<(&str, f64)> = registered
        .each()
        .into_iter()
        .map(|(n, x)| (n, *x))
        .collect();
    let p = Thresholds::perturbed();
    assert_eq!(p.len(), values.len() * ROBUSTNESS_FACTORS.len());
    for (name, f, mut t) in p {
        let changed: Vec<(&str, f64)> = t
            .each()
            .into_iter()
            .zip(&values)
            .filter(|((_, x), (_, r))| **x != *r)
            .map(|((n, x), (_, r))| (n, *x / r))
            .collect();
        assert_eq!(changed.len(), 1, "{name} x {f}: {changed:?}");
        assert_eq!(changed[0].0, name);
        assert!((changed[0].1 - f).abs() < 1e-12, "{name}: {}", changed[0].1);
    }
    let mut names: Vec<&str> = values.iter().map(|v| v.0).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), values.len());
}
