//! The claims table as Markdown and CSV, the +/- gamma data as CSV, and the table read back.

use super::*;

/// `mirror.csv`: the +/- gamma parts of every mirrored kappa.
pub fn mirror_csv(all: &[Series]) -> String {
    // The mirrored runs are no figure's: no names are needed.
    let d = Data::new(all, Thresholds::REGISTERED, |_| "");
    let mut out = String::from(
        "kappa,gamma,sigma_n_plus,sigma_n_minus,sigma_n_even,sigma_n_odd,sigma_s_odd\n",
    );
    for (kap, p, m) in d.mirrors() {
        for r in mirror_parts(p, m) {
            out.push_str(&format!(
                "{kap:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ));
        }
    }
    out
}

/// `claims.md`: the table, then what the verdicts mean.
pub fn claims_md(claims: &[Claim]) -> String {
    table_md(
        "# The paper's claims, judged on this profile's data\n\nEach row: the claim, the sentence of the paper (Conti & MacKintosh 2009) it tests, what we measured on this profile's networks, the threshold it is judged by (set in `src/verify/mod.rs` from physics, not tuned to the verdicts; the finite-size scale of claims 1 and 11 is itself measured, on the seed-spread runs), the verdict, and whether the verdict is `robust` (the same with each threshold in turn scaled by 0.8 and by 1.2) or `marginal` (and which scaling changes it). Every ensemble point is each network sheared by +gamma and by -gamma, symmetrized (sigma_S odd, sigma_N and the energies even): the finite-size odd terms cancel exactly. Orderings (claims 3, 4, 10) are judged on the ensemble means: a relation holds, or fails, where it does so beyond 2 standard errors; in between it is `not resolved`, which is never a pass, and the row says how many networks per point would resolve the easiest such relation at the measured spread. Points on the same networks (the kappa of one density, B's and K's onsets) are compared by their per-network differences; other densities are independent networks. With one network per point there is no error estimate and the point values decide. `registered` rows are the formalizations set before the data: the 2 standard errors on 2026-12-15, before any ensemble was computed, every other threshold before that, on single networks (docs/claims.md lists the three reformulated after the quick profile and the finite-size scale measured after the paper profile). A `revised` row is a reading added beside its registered one, dated, with its reason; it never replaces it. `not tested`: the profile does not compute the data the claim needs. `networks.csv` holds every network's own steps, from which each number here can be recomputed. `m`: the midpoints per inter-crosslink segment of the networks judged (1: the paper's model); where the profile also judges the claims at a converged resolution (`verify.converged_midpoints`, chosen from Fig. 9, every network at that resolution; or `verify.correction`, the two-level estimate: every network at the paper's model plus the mean paired correction on a few of them, its error over both, docs/claims.md), each row is followed by the same claim at that resolution and both say whether the verdict changes; the `resolution` column says which estimate it is.",
        claims,
    )
}

/// A table of claims: `intro` (a Markdown heading and its paragraph), the rows, then the
/// counts of the verdicts.
pub fn table_md(intro: &str, claims: &[Claim]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut out = format!(
        "{intro}\n\n| # | reading | m | claim | the paper's sentence | measured | threshold | verdict | robustness | data |\n|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for c in claims {
        let links = c
            .sources
            .split_whitespace()
            .map(|f| format!("[{f}]({f})"))
            .collect::<Vec<_>>()
            .join(" ");
        let m = if c.resolution.is_empty() {
            c.midpoints.to_string()
        } else {
            c.resolution.clone()
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | **{}** | {} | {} |\n",
            c.id,
            cell(&c.reading),
            cell(&m),
            cell(&c.claim),
            cell(&c.paper),
            cell(&c.measured),
            cell(&c.threshold),
            c.verdict.label(),
            cell(&c.robustness),
            links
        ));
    }
    out.push('\n');
    let mut resolutions: Vec<u32> = Vec::new();
    for c in claims {
        if !resolutions.contains(&c.midpoints) {
            resolutions.push(c.midpoints);
        }
    }
    for &m in &resolutions {
        let at = if resolutions.len() > 1 {
            format!(" at m = {m}")
        } else {
            String::new()
        };
        for (name, registered) in [("Registered readings", true), ("Revised readings", false)] {
            let set: Vec<&Claim> = claims
                .iter()
                .filter(|c| c.midpoints == m && (c.reading == "registered") == registered)
                .collect();
            let count = |v: Verdict| set.iter().filter(|c| c.verdict == v).count();
            // Only a judged row can be marginal (a row not tested has robustness `n/a`).
            let marginal = set
                .iter()
                .filter(|c| c.robustness.starts_with("marginal"))
                .count();
            out.push_str(&format!(
                "{name}{at}: {} pass, {} fail, {} not resolved, {} not tested; {marginal} marginal.\n",
                count(Verdict::Pass),
                count(Verdict::Fail),
                count(Verdict::NotResolved),
                count(Verdict::NotTested)
            ));
        }
    }
    let changed: Vec<String> = claims
        .iter()
        .filter(|c| c.resolution.contains("VERDICT CHANGES") && c.midpoints == claims[0].midpoints)
        .map(|c| format!("{} ({})", c.id, c.reading.split(':').next().unwrap_or("")))
        .collect();
    if resolutions.len() > 1 {
        out.push_str(&if changed.is_empty() {
            "No verdict changes with the resolution.\n".to_string()
        } else {
            format!(
                "Verdicts that change with the resolution: {}.\n",
                changed.join(", ")
            )
        });
    }
    out
}

/// `claims.csv`: one row per claim (the csv crate quotes what needs quoting).
pub fn claims_csv(claims: &[Claim]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for c in claims {
        w.serialize(c)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    // The csv crate writes the UTF-8 of the claims' strings.
    Ok(String::from_utf8(bytes).expect("CSV of UTF-8 strings"))
}

/// A claims table that could not be read back: the file, the line (where one is at fault)
/// and the CSV reader's complaint.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {}{source}", .line.map_or(String::new(), |l| format!("line {l}: ")))]
pub struct ClaimsReadError {
    pub path: String,
    pub line: Option<usize>,
    pub source: csv::Error,
}

/// Read `claims.csv` back (for the exit status of `mikado verify`), naming the bad line.
pub fn read_claims(path: &std::path::Path) -> Result<Vec<Claim>, ClaimsReadError> {
    let at = |line: Option<usize>| {
        move |source| ClaimsReadError {
            path: path.display().to_string(),
            line,
            source,
        }
    };
    let mut r = csv::Reader::from_path(path).map_err(at(None))?;
    r.deserialize()
        .enumerate()
        .map(|(i, c)| c.map_err(at(Some(i + 2))))
        .collect()
}
