//! One value per network, as the per-network judges read it (an onset, a paired difference,
//! the even and odd parts of a pair), and, on a two-level series, the same quantity at both
//! resolutions, network by network.

use super::*;
use crate::collapse::networks::NetworkRows;

/// One value per network, by seed, as the judges read it; where its series is a two-level
/// estimate (`Series::levels`), also the same quantity at both levels, network by network,
/// so that its mean and standard error are the two-level ones of that quantity
/// ([`estimate_of`], [`below_paired`]) and each value is the network's fine value or its
/// coarse value plus the mean correction (`two_level::TwoLevel::imputed`).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct PerNetwork {
    values: Vec<(u64, f64)>,
    levels: Option<Vec<(u64, two_level::Paired)>>,
}

impl std::ops::Deref for PerNetwork {
    type Target = Vec<(u64, f64)>;
    fn deref(&self) -> &Self::Target {
        &self.values
    }
}

impl FromIterator<(u64, f64)> for PerNetwork {
    fn from_iter<I: IntoIterator<Item = (u64, f64)>>(it: I) -> Self {
        PerNetwork {
            values: it.into_iter().collect(),
            levels: None,
        }
    }
}

impl From<Vec<(u64, f64)>> for PerNetwork {
    fn from(values: Vec<(u64, f64)>) -> Self {
        PerNetwork {
            values,
            levels: None,
        }
    }
}

impl PerNetwork {
    /// A per-network quantity of a series' networks; on a two-level series computed at both
    /// levels and imputed (none where no correction network has it).
    pub(crate) fn over(s: &Series, f: &dyn Fn(&NetworkRows) -> Option<f64>) -> PerNetwork {
        match s.levels {
            None => s
                .networks
                .iter()
                .filter_map(|n| Some((n.seed, f(n)?)))
                .collect(),
            Some(l) => PerNetwork::from_levels(l.paired(f)),
        }
    }

    pub(crate) fn from_levels(levels: Vec<(u64, two_level::Paired)>) -> PerNetwork {
        let pairs: Vec<two_level::Paired> = levels.iter().map(|p| p.1).collect();
        match two_level::estimate(&pairs) {
            None => PerNetwork::default(),
            Some(t) => PerNetwork {
                values: levels.iter().map(|p| p.0).zip(t.imputed).collect(),
                levels: Some(levels),
            },
        }
    }

    /// Whether the values are of a two-level series (both levels carried).
    pub(crate) fn has_levels(&self) -> bool {
        self.levels.is_some()
    }

    /// Each network's own value: on a two-level quantity its fine value where it has one,
    /// else its coarse value (not the imputed one); else the values as read.
    pub(crate) fn own(&self) -> Vec<(u64, f64)> {
        match &self.levels {
            Some(l) => l
                .iter()
                .map(|(seed, p)| (*seed, p.fine.unwrap_or(p.coarse)))
                .collect(),
            None => self.values.clone(),
        }
    }

    /// The same, in the order of the seeds.
    pub(crate) fn sorted_by_seed(mut self) -> PerNetwork {
        self.values.sort_by_key(|p| p.0);
        if let Some(l) = &mut self.levels {
            l.sort_by_key(|p| p.0);
        }
        self
    }

    /// The two-level estimate of its mean (None on a series of its own networks).
    pub(crate) fn two_level(&self) -> Option<two_level::TwoLevel> {
        let l = self.levels.as_ref()?;
        two_level::estimate(&l.iter().map(|p| p.1).collect::<Vec<_>>())
    }

    /// `f` of several per-network quantities, network by network, over the networks any of
    /// them has (in the order of their first appearance): of the values as read, or, where
    /// every part is two-level, at each level and then imputed.
    pub(crate) fn combine(
        parts: &[&PerNetwork],
        f: &dyn Fn(&[Option<f64>]) -> Option<f64>,
    ) -> PerNetwork {
        let mut seeds: Vec<u64> = Vec::new();
        for p in parts {
            for &(seed, _) in p.iter() {
                if !seeds.contains(&seed) {
                    seeds.push(seed);
                }
            }
        }
        // Two-level where any part is: an empty part has no value at either level; a part
        // with values of one level alone cannot be combined with the others' two.
        let empty = Vec::new();
        let two_level = parts.iter().any(|p| p.levels.is_some());
        let levels: Option<Vec<&Vec<(u64, two_level::Paired)>>> = parts
            .iter()
            .map(|p| match &p.levels {
                Some(l) => Some(l),
                None if p.is_empty() => Some(&empty),
                None => None,
            })
            .collect();
        match levels {
            None if two_level => PerNetwork::default(),
            Some(levels) if two_level => {
                let at = |seed: u64, fine: bool| -> Vec<Option<f64>> {
                    levels
                        .iter()
                        .map(|l| {
                            let p = l.iter().find(|p| p.0 == seed)?.1;
                            if fine {
                                p.fine
                            } else {
                                Some(p.coarse)
                            }
                        })
                        .collect()
                };
                let combined = seeds
                    .iter()
                    .filter_map(|&seed| {
                        let coarse = f(&at(seed, false))?;
                        let fine = f(&at(seed, true));
                        Some((seed, two_level::Paired { coarse, fine }))
                    })
                    .collect();
                PerNetwork::from_levels(combined)
            }
            _ => seeds
                .iter()
                .filter_map(|&seed| {
                    let v: Vec<Option<f64>> = parts
                        .iter()
                        .map(|p| p.iter().find(|q| q.0 == seed).map(|q| q.1))
                        .collect();
                    Some((seed, f(&v)?))
                })
                .collect(),
        }
    }
}

/// Observable `c` of each network of a series at row `i` (the networks that have it there).
pub(crate) fn per_network(s: &Series, i: usize, c: usize) -> PerNetwork {
    PerNetwork::over(s, &|n| n.rows.get(i)?.values[c])
}

/// The per-network differences b_i - a_i over the seeds both have.
pub(crate) fn differences(a: &PerNetwork, b: &PerNetwork) -> PerNetwork {
    PerNetwork::combine(&[a, b], &|v| Some(v[1]? - v[0]?))
}
