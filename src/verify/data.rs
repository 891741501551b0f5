//! The data the claims are judged on (series by source, the mirrored and
//! seed-spread runs, the finite-size scale), and `Judge`, which turns a measurement into a
//! `Claim`.

use super::*;

pub(crate) struct Data<'a> {
    pub(crate) all: &'a [Series<'a>],
    /// The spread pairs' linear odd coefficients (see [`Data::spreads`]), computed once.
    pub(crate) spread: Vec<(f64, Vec<f64>, f64)>,
    /// The same over the scale seeds, disjoint from the judged networks (empty without).
    pub(crate) scale: Vec<(f64, Vec<f64>, f64)>,
    /// The thresholds of this judgement.
    pub(crate) t: Thresholds,
    /// The scene that draws each source (the stem of its files).
    pub(crate) names: Names,
}

/// The series of `set` with each point (length, density, kappa, networks, whether
/// symmetrized) once, the longest kept, in the order of their first appearance.
pub(crate) fn once_per_point<'a>(set: Vec<&'a Series<'a>>) -> Vec<&'a Series<'a>> {
    let point = |s: &Series| {
        let m = s.meta;
        (
            m.length.to_bits(),
            m.target_density.to_bits(),
            m.kappa.to_bits(),
            m.seeds.clone(),
            m.pair,
        )
    };
    let mut out: Vec<&Series> = Vec::new();
    for s in set {
        match out.iter_mut().find(|o| point(o) == point(s)) {
            Some(o) if s.rows.len() > o.rows.len() => *o = s,
            Some(_) => {}
            None => out.push(s),
        }
    }
    out
}

impl<'a> Data<'a> {
    pub(crate) fn new(all: &'a [Series<'a>], t: Thresholds, names: Names) -> Self {
        let mut d = Data {
            all,
            spread: Vec::new(),
            scale: Vec::new(),
            t,
            names,
        };
        d.spread = d.spreads(Source::SpreadPlus, Source::SpreadMinus);
        d.scale = d.spreads(Source::ScalePlus, Source::ScaleMinus);
        d
    }

    /// The same data with the finite-size scale measured on the scale seeds instead of the
    /// spread seeds; None without scale seeds.
    pub(crate) fn with_disjoint_scale(&self) -> Option<Data<'a>> {
        (!self.scale.is_empty()).then(|| Data {
            all: self.all,
            spread: self.scale.clone(),
            scale: self.scale.clone(),
            t: self.t,
            names: self.names,
        })
    }

    /// The name of the figure that draws `source`.
    pub(crate) fn name(&self, source: Source) -> &'static str {
        (self.names)(source)
    }

    /// The files beside the table that a claim reads, space separated: a figure's only where
    /// it is drawn with the table (a series of its source is judged here), so that a table
    /// published without it cites no file it lacks.
    pub(crate) fn files(&self, files: &[File]) -> String {
        let drawn = |s: Source| self.all.iter().any(|x| x.source == s);
        files
            .iter()
            .filter_map(|f| match *f {
                File::Drawn(s) => drawn(s).then(|| format!("{0}.svg {0}.csv", self.name(s))),
                File::Data(s) => drawn(s).then(|| format!("{}.csv", self.name(s))),
                File::Mirror => Some(MIRROR_CSV.to_string()),
                File::Networks => Some(NETWORKS_CSV.to_string()),
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The series of one source, sorted by kappa then density.
    pub(crate) fn of(&self, source: Source) -> Vec<&'a Series<'a>> {
        let mut v: Vec<&Series> = self.all.iter().filter(|s| s.source == source).collect();
        v.sort_by(|a, b| {
            (a.meta.kappa, a.meta.target_density)
                .partial_cmp(&(b.meta.kappa, b.meta.target_density))
                .expect("finite parameters")
        });
        v
    }

    /// Every +gamma series beyond linear response, each point once: two figures may draw
    /// the same networks at one kappa to different strains, and the longer series stands
    /// for both (its first strains are the shorter one's).
    pub(crate) fn full(&self) -> Vec<&'a Series<'a>> {
        once_per_point(self.all.iter().filter(|s| s.source.full_plus()).collect())
    }

    /// The linear odd coefficients sigma_N(odd)/sigma_S at the first strain of the
    /// small-strain pairs of `plus` and `minus` (the spread or the scale seeds), by kappa:
    /// (kappa, coefficients over seeds, N_f of those networks).
    pub(crate) fn spreads(&self, plus: Source, minus: Source) -> Vec<(f64, Vec<f64>, f64)> {
        let plus = self.of(plus);
        let minus = self.of(minus);
        let mut out: Vec<(f64, Vec<f64>, f64)> = Vec::new();
        for p in &plus {
            let Some(m) = minus
                .iter()
                .find(|m| m.meta.kappa == p.meta.kappa && m.meta.seeds == p.meta.seeds)
            else {
                continue;
            };
            let Some(r) = mirror_parts(p, m).first().copied() else {
                continue;
            };
            let c = r[4] / r[5];
            match out.iter_mut().find(|o| o.0 == p.meta.kappa) {
                Some(o) => o.1.push(c),
                None => out.push((p.meta.kappa, vec![c], filaments(p.meta))),
            }
        }
        out
    }

    /// The finite-size scale b of |sigma_N(odd)| / |sigma_S| for the networks of `m` (see
    /// [`FINITE_SIZE_SIGMAS`]): of one network, over sqrt(n) for the mean of n networks,
    /// whose odd terms are independent with mean zero.
    pub(crate) fn finite_size(&self, m: &SeriesMeta) -> f64 {
        // A symmetrized +/- gamma pair has no odd part at all.
        if m.pair {
            return 0.0;
        }
        self.finite_size_one(m) / (m.seeds.len().max(1) as f64).sqrt()
    }

    fn finite_size_one(&self, m: &SeriesMeta) -> f64 {
        let spreads: Vec<(f64, f64)> = self
            .spread
            .iter()
            .filter(|s| s.1.len() >= 3)
            .map(|(kap, c, nf)| (*kap, rms(c) * (nf / filaments(m)).sqrt()))
            .collect();
        // The spread at the network's kappa, else the largest measured.
        let measured = spreads
            .iter()
            .find(|s| s.0 == m.kappa)
            .map(|s| s.1)
            .or_else(|| spreads.iter().map(|s| s.1).reduce(f64::max));
        self.t.finite_size_sigmas * measured.unwrap_or_else(|| 1.0 / filaments(m).sqrt())
    }

    /// How the finite-size scale was set, for the measured column.
    pub(crate) fn finite_size_source(&self) -> String {
        let s: Vec<&(f64, Vec<f64>, f64)> = self.spread.iter().filter(|s| s.1.len() >= 3).collect();
        if s.is_empty() {
            return "finite-size scale: the orientation estimate 3/sqrt(N_f) (no spread seeds)"
                .into();
        }
        format!(
            "finite-size scale: rms over {} seeds of the linear odd coefficient (N_f = {:.0}): {}",
            s[0].1.len(),
            s[0].2,
            s.iter()
                .map(|(kap, c, _)| format!("kappa {}: {:.4}", k(*kap), rms(c)))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    /// The +gamma and -gamma series of each mirrored kappa: (kappa, plus, minus).
    pub(crate) fn mirrors(&self) -> Vec<(f64, &'a Series<'a>, &'a Series<'a>)> {
        let plus = self.of(Source::Plus);
        let minus = self.of(Source::Minus);
        plus.into_iter()
            .filter_map(|p| {
                let m = minus.iter().find(|m| m.meta.kappa == p.meta.kappa)?;
                Some((p.meta.kappa, p, *m))
            })
            .collect()
    }
}

/// Even and odd parts of sigma_N and the odd part of sigma_S at each |gamma| both runs
/// converged: (|gamma|, sigma_N(+), sigma_N(-), even, odd, sigma_S odd).
pub fn mirror_parts(plus: &Series, minus: &Series) -> Vec<[f64; 6]> {
    let (cs, cn) = (Obs::SigmaS.index(), Obs::SigmaN.index());
    plus.rows
        .iter()
        .zip(minus.rows)
        .filter(|(a, b)| (a.gamma + b.gamma).abs() <= 1e-12 * a.gamma.abs())
        .filter_map(|(a, b)| {
            let (np, nm) = (a.mean[cn]?, b.mean[cn]?);
            let (sp, sm) = (a.mean[cs]?, b.mean[cs]?);
            Some([
                a.gamma.abs(),
                np,
                nm,
                0.5 * (np + nm),
                0.5 * (np - nm),
                0.5 * (sp - sm),
            ])
        })
        .collect()
}

/// A claim being judged: what it says, its threshold and the files it is judged on.
pub(crate) struct Judge {
    pub(crate) id: u32,
    pub(crate) claim: &'static str,
    pub(crate) threshold: String,
    pub(crate) sources: String,
}

/// A revised reading of a claim: why it was revised, and when.
pub(crate) struct Revised {
    pub(crate) judge: Judge,
    pub(crate) why: &'static str,
    /// When the reading was written ([`REVISED_ON`] for the first revisions).
    pub(crate) on: &'static str,
}

impl Revised {
    pub(crate) fn claim(self, measured: String, verdict: Verdict) -> Claim {
        Claim {
            reading: format!("revised on {}: {}", self.on, self.why),
            ..self.judge.claim(measured, verdict)
        }
    }
    pub(crate) fn no_data(self, why: &str) -> Claim {
        self.claim(format!("no data: {why}"), Verdict::NotTested)
    }
}

impl Judge {
    pub(crate) fn claim(self, measured: String, verdict: Verdict) -> Claim {
        let (sentence, place) = super::table::sentence(self.id);
        Claim {
            id: self.id,
            reading: "registered".into(),
            claim: self.claim.into(),
            paper: format!("{sentence} ({place})"),
            measured,
            threshold: self.threshold,
            verdict,
            robustness: String::new(),
            sources: self.sources,
            midpoints: 1,
            resolution: String::new(),
        }
    }
    pub(crate) fn verdict(self, measured: String, ok: bool) -> Claim {
        self.claim(measured, Verdict::of(ok))
    }
    /// A claim of several parts: passes when all hold; the measured text names those that
    /// do not.
    pub(crate) fn parts(self, mut measured: String, parts: &[(&str, bool)]) -> Claim {
        let unmet: Vec<&str> = parts.iter().filter(|p| !p.1).map(|p| p.0).collect();
        if !unmet.is_empty() {
            measured.push_str(&format!("; not met: {}", unmet.join(", ")));
        }
        self.verdict(measured, unmet.is_empty())
    }
    /// A claim of several parts judged on an ensemble: fails if a part fails, is not resolved
    /// if a part is not (and none fails), passes when all pass; the measured text names the
    /// parts that did not pass.
    pub(crate) fn judged_parts(self, mut measured: String, parts: &[(&str, Verdict)]) -> Claim {
        let named =
            |v: Verdict| -> Vec<&str> { parts.iter().filter(|p| p.1 == v).map(|p| p.0).collect() };
        let (failed, open) = (named(Verdict::Fail), named(Verdict::NotResolved));
        if !failed.is_empty() {
            measured.push_str(&format!("; not met: {}", failed.join(", ")));
        }
        if !open.is_empty() {
            measured.push_str(&format!("; not resolved: {}", open.join(", ")));
        }
        let verdict = if !failed.is_empty() {
            Verdict::Fail
        } else if !open.is_empty() {
            Verdict::NotResolved
        } else {
            Verdict::Pass
        };
        self.claim(measured, verdict)
    }
    /// The profile does not compute what the claim needs: never a pass.
    pub(crate) fn no_data(self, why: &str) -> Claim {
        self.claim(format!("no data: {why}"), Verdict::NotTested)
    }
}
