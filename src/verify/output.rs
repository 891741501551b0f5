//! The claims table as Markdown and CSV, the +/- gamma data as CSV, and the table read back.

use super::*;

/// `mirror.csv`: the +/- gamma parts of every mirrored kappa.
pub fn mirror_csv(all: &[Series]) -> String {
    let d = Data::new(all);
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
    let cell = |s: &str| s.replace('|', "\\|");
    let mut out = String::from(
        "# The paper's claims, judged on this profile's data\n\nEach row: the claim (Conti & MacKintosh 2009), what we measured on this profile's networks, the threshold it is judged by (set in `src/verify/mod.rs` from physics, not tuned to the verdicts; the finite-size scale of claims 1 and 11 is itself measured, on the seed-spread runs), and the verdict. Orderings (claims 3, 4, 10) are judged on the ensemble means: a relation holds, or fails, where it does so beyond 2 standard errors; in between it is `not resolved`, which is never a pass, and the row says how many networks per point would resolve it at the measured spread. With one network per point there is no error estimate and the point values decide. When the thresholds were set: the 2 standard errors on 2026-12-15, before any ensemble was computed; every other one before that, on single networks (the README's Verify section lists the three reformulated after the quick profile and the finite-size scale measured after the paper profile). `not tested`: the profile does not compute the data the claim needs.\n\n| # | claim | measured | threshold | verdict | data |\n|---|---|---|---|---|---|\n"
    );
    for c in claims {
        let links = c
            .sources
            .split_whitespace()
            .map(|f| format!("[{f}]({f})"))
            .collect::<Vec<_>>()
            .join(" ");
        out.push_str(&format!(
            "| {} | {} | {} | {} | **{}** | {} |\n",
            c.id,
            cell(&c.claim),
            cell(&c.measured),
            cell(&c.threshold),
            c.verdict.label(),
            links
        ));
    }
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    out.push_str(&format!(
        "\n{} pass, {} fail, {} not resolved, {} not tested.\n",
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::NotResolved),
        count(Verdict::NotTested)
    ));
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

/// Read `claims.csv` back (for the exit status of `mikado verify`), naming the bad line.
pub fn read_claims(path: &std::path::Path) -> Result<Vec<Claim>, String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    r.deserialize()
        .enumerate()
        .map(|(i, c)| c.map_err(|e| format!("{}: line {}: {e}", path.display(), i + 2)))
        .collect()
}
