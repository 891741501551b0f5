//! Known answers of the ensemble judges (`ensemble.rs`).

use super::*;

fn est(mean: f64, se: f64, n: usize) -> Estimate {
    Estimate {
        mean,
        se: Some(se),
        n,
    }
}

#[test]
fn an_order_holds_fails_or_is_unresolved_at_two_standard_errors() {
    // Difference 1, combined standard error 0.3 (0.3 = hypot(0.18, 0.24)).
    assert_eq!(
        below(est(0.0, 0.18, 4), est(1.0, 0.24, 4), RESOLVE_SE),
        Outcome::Holds
    );
    assert_eq!(
        below(est(1.0, 0.18, 4), est(0.0, 0.24, 4), RESOLVE_SE),
        Outcome::Opposite
    );
    // Difference 0.3 against 2 x 0.3: per-network spreads 0.36 and 0.48, so resolving
    // needs 4 (0.36^2 + 0.48^2) / 0.3^2 = 16 networks per point.
    assert_eq!(
        below(est(0.0, 0.18, 4), est(0.3, 0.24, 4), RESOLVE_SE),
        Outcome::Unresolved {
            needed: 16,
            rel: 0.3 / 0.3
        }
    );
    // One side on a single network takes the other side's per-network spread (0.48):
    // the difference 1 is within 2 x sqrt(0.48^2 + 0.48^2 / 4) = 1.07.
    let single = Estimate {
        mean: 1.0,
        se: None,
        n: 1,
    };
    assert!(matches!(
        below(est(0.0, 0.24, 4), single, RESOLVE_SE),
        Outcome::Unresolved { .. }
    ));
    // One network: the point values decide.
    let one = |m| Estimate {
        mean: m,
        se: None,
        n: 1,
    };
    assert_eq!(below(one(0.0), one(1e-9), RESOLVE_SE), Outcome::Holds);
    assert_eq!(below(one(0.1), one(0.0), RESOLVE_SE), Outcome::Opposite);
}

/// A two-level quantity on 4 networks, its fine value on the last two.
fn levels(coarse: [f64; 4], fine: [f64; 2]) -> PerNetwork {
    PerNetwork::from_levels(
        (0..4)
            .map(|i| {
                let paired = two_level::Paired {
                    coarse: coarse[i],
                    fine: (i >= 2).then(|| fine[i - 2]),
                };
                (i as u64 + 1, paired)
            })
            .collect(),
    )
}

#[test]
fn a_two_level_difference_takes_the_two_level_error_with_the_corrections_networks() {
    // The coarse differences are 0.1 on every network; the fine ones 0.4 and 0.0 on the
    // corrected networks: correction 0.1, estimate 0.2, and z = 0.05 + (0.3, -0.1), so
    // the error is sqrt(0.08 / 2) = 0.2.
    let a = levels([1.0, 5.0, 9.0, 13.0], [9.0, 13.0]);
    let b = levels([1.1, 5.1, 9.1, 13.1], [9.4, 13.0]);
    let d = differences(&a, &b);
    let e = estimate_of(&d).unwrap();
    assert!((e.mean - 0.2).abs() < 1e-12, "{e:?}");
    assert!((e.se.unwrap() - 0.2).abs() < 1e-12, "{e:?}");
    assert_eq!(e.n, 2, "the correction's networks");
    // The values as read: fine on the corrected networks, coarse + 0.1 elsewhere.
    let v: Vec<f64> = d.iter().map(|p| p.1).collect();
    for (x, y) in v.iter().zip([0.2, 0.2, 0.4, 0.0]) {
        assert!((x - y).abs() < 1e-12, "{v:?}");
    }
    let m = |p: &PerNetwork| estimate_of(p).unwrap();
    // 0.2 is within 2 two-level errors: not resolved. The same values read as four
    // networks of their own (error 0.08) would hold.
    assert!(matches!(
        below_paired(&a, &b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
        Outcome::Unresolved { .. }
    ));
    let plain_a: PerNetwork = a.iter().copied().collect();
    let plain_b: PerNetwork = b.iter().copied().collect();
    assert_eq!(
        below_paired(&plain_a, &plain_b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
        Outcome::Holds
    );
    // A per-network map keeps both levels: -d has the opposite mean, the same error.
    let neg = PerNetwork::combine(&[&d], &|v| Some(-v[0]?));
    let n = estimate_of(&neg).unwrap();
    assert!((n.mean + 0.2).abs() < 1e-12 && (n.se.unwrap() - 0.2).abs() < 1e-12);
}

#[test]
fn shared_networks_are_compared_by_their_differences() {
    // Two points on the same three networks: a large spread between networks (1, 5, 9)
    // that both share, and a per-network difference of 0.1 +/- 0.01. Unpaired, the
    // difference is far inside the spread; paired, it holds.
    let a: PerNetwork = vec![(1, 1.0), (2, 5.0), (3, 9.0)].into();
    let b: PerNetwork = vec![(1, 1.09), (2, 5.1), (3, 9.11)].into();
    let m = |v: &PerNetwork| {
        let n = v.len() as f64;
        let mean = v.iter().map(|p| p.1).sum::<f64>() / n;
        let var = v.iter().map(|p| (p.1 - mean).powi(2)).sum::<f64>() / (n - 1.0);
        est(mean, (var / n).sqrt(), v.len())
    };
    assert!(matches!(
        below(m(&a), m(&b), RESOLVE_SE),
        Outcome::Unresolved { .. }
    ));
    assert_eq!(
        below_paired(&a, &b, (m(&a), m(&b)), RESOLVE_SE, Law::Normal),
        Outcome::Holds
    );
    assert_eq!(
        below_paired(&b, &a, (m(&b), m(&a)), RESOLVE_SE, Law::Normal),
        Outcome::Opposite
    );
    // Networks are matched by seed, not by position: b's seeds reversed is another pairing.
    let shuffled: PerNetwork = vec![(3, 1.09), (2, 5.1), (1, 9.11)].into();
    assert!(matches!(
        below_paired(
            &a,
            &shuffled,
            (m(&a), m(&shuffled)),
            RESOLVE_SE,
            Law::Normal
        ),
        Outcome::Unresolved { .. }
    ));
    // No network in common: the points are independent.
    let other: PerNetwork = vec![(7, 1.09), (8, 5.1), (9, 9.11)].into();
    assert_eq!(
        below_paired(&a, &other, (m(&a), m(&other)), RESOLVE_SE, Law::Normal),
        below(m(&a), m(&other), RESOLVE_SE)
    );
}

#[test]
fn a_tally_is_never_a_pass_with_an_unresolved_relation() {
    let mut t = Tally::default();
    assert_eq!(t.verdict(), Verdict::Fail, "nothing held");
    t.add(Outcome::Holds);
    assert_eq!(t.verdict(), Verdict::Pass);
    t.add(Outcome::Unresolved {
        needed: 9,
        rel: 0.1,
    });
    assert_eq!(t.verdict(), Verdict::NotResolved);
    t.add(Outcome::Unresolved {
        needed: 400,
        rel: 0.01,
    });
    t.add(Outcome::Opposite);
    assert_eq!(t.verdict(), Verdict::Fail);
    // The easiest unresolved relation is the one that sets the ensemble to quote.
    assert_eq!(t.needed, 9);
    assert!(
        t.describe().contains("about 9 networks"),
        "{}",
        t.describe()
    );
    let mut hard = Tally::default();
    hard.add(Outcome::Unresolved {
        needed: usize::MAX,
        rel: 2e-3,
    });
    assert!(hard.describe().contains("not resolvable at this precision"));
    assert!(hard.describe().contains("0.2 %"), "{}", hard.describe());
}
