//! Checks of the values of a `pipeline.toml` section, each naming the key at fault.

/// A refused value: (key, expected, got).
pub type Refusal = (String, String, String);

pub fn refuse(key: String, expected: &str, got: impl std::fmt::Debug) -> Refusal {
    (key, expected.to_string(), format!("{got:?}"))
}

pub fn positive(key: String, v: f64) -> Result<(), Refusal> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(refuse(key, "a positive finite number", v))
    }
}

/// The last strain of a window: on the profile's grid, from its first strain to its last.
pub fn window_end(key: String, v: f64, (lo, hi): (f64, f64)) -> Result<(), Refusal> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(refuse(
            key,
            &format!("a strain on the profile's grid, from shear.gamma_min = {lo:e} to shear.gamma_max = {hi:e}"),
            v,
        ))
    }
}

pub fn positives(key: String, v: &[f64]) -> Result<(), Refusal> {
    if v.is_empty() {
        return Err(refuse(key, "a non-empty list", v));
    }
    for (i, &x) in v.iter().enumerate() {
        positive(format!("{key}[{i}]"), x)?;
    }
    distinct(key, v)
}

/// Bending stiffnesses: positive, distinct, and each one a shear run can minimize against the
/// profile's mu (the check `mikado shear --kappa` makes).
pub fn kappas(key: String, v: &[f64], ctx: &super::Context) -> Result<(), Refusal> {
    positives(key.clone(), v)?;
    for (i, &k) in v.iter().enumerate() {
        kappa(format!("{key}[{i}]"), k, ctx)?;
    }
    Ok(())
}

/// One bending stiffness, as `kappas` checks each.
pub fn kappa(key: String, k: f64, ctx: &super::Context) -> Result<(), Refusal> {
    crate::shear::ShearParams::check_kappa(k, ctx.mu).map_err(|e| {
        refuse(
            key,
            &format!(
                "{} (with the profile's shear.mu = {:e})",
                e.expected, ctx.mu
            ),
            k,
        )
    })
}

/// No value twice: a repeated kappa or density is the same point counted twice.
fn distinct(key: String, v: &[f64]) -> Result<(), Refusal> {
    for (i, x) in v.iter().enumerate() {
        if v[..i].contains(x) {
            return Err(refuse(
                format!("{key}[{i}]"),
                "distinct values (a repeated one is the same point counted twice)",
                x,
            ));
        }
    }
    Ok(())
}

pub fn density(key: String, v: f64) -> Result<(), Refusal> {
    if v.is_finite() && v > 1.0 {
        Ok(())
    } else {
        Err(refuse(
            key,
            "a density L/l_c above 1 (below, no network spans the plates)",
            v,
        ))
    }
}

pub fn densities(key: String, v: &[f64]) -> Result<(), Refusal> {
    if v.is_empty() {
        return Err(refuse(key, "a non-empty list", v));
    }
    for (i, &x) in v.iter().enumerate() {
        density(format!("{key}[{i}]"), x)?;
    }
    distinct(key, v)
}

pub fn length(key: String, v: Option<f64>) -> Result<(), Refusal> {
    v.map_or(Ok(()), |v| positive(key, v))
}

pub fn has_repeats(seeds: &[u64]) -> bool {
    let mut s = seeds.to_vec();
    s.sort_unstable();
    s.windows(2).any(|w| w[0] == w[1])
}

/// Seeds of networks that no point of the profile judges: distinct, at least `min` of them
/// (or none, where `may_be_empty`), and none of the profile's `seeds`; `why` says what they
/// are for.
pub fn unjudged_seeds(
    key: String,
    seeds: &[u64],
    min: usize,
    may_be_empty: bool,
    ctx: &super::Context,
    why: &str,
) -> Result<(), Refusal> {
    if may_be_empty && seeds.is_empty() {
        return Ok(());
    }
    if has_repeats(seeds) || seeds.len() < min {
        let none = if may_be_empty { ", or none" } else { "" };
        return Err(refuse(
            key,
            &format!("at least {min} distinct seeds{none}"),
            seeds,
        ));
    }
    let judged: Vec<u64> = seeds
        .iter()
        .copied()
        .filter(|s| ctx.seeds.contains(s))
        .collect();
    if !judged.is_empty() {
        return Err(refuse(
            key,
            &format!("seeds disjoint from the profile's `seeds` ({why})"),
            format!("{judged:?} in both"),
        ));
    }
    Ok(())
}

/// The minimizers of a benchmark figure, their work budget and its weights.
/// The most gradient evaluations a step may be given in a benchmark or a stability map: a
/// gradient evaluation of the paper's networks takes about a millisecond (1.3 ms at 50,000
/// degrees of freedom), so 1e6 is some 20 minutes per step and minimizer; beyond it a map
/// of 64 steps and several minimizers would run for weeks.
pub const MAX_WORK_LIMIT: f64 = 1e6;

pub fn methods(
    at: &str,
    solvers: &[crate::minimize::Solver],
    work_limit: f64,
    costs: &Option<crate::minimize::work::WorkCosts>,
) -> Result<(), Refusal> {
    if solvers.is_empty() {
        return Err(refuse(format!("{at}.solvers"), "a non-empty list", solvers));
    }
    if let Some(i) = (1..solvers.len()).find(|&i| solvers[..i].contains(&solvers[i])) {
        return Err(refuse(
            format!("{at}.solvers[{i}]"),
            "distinct solvers (a repeated one is the same benchmark run twice)",
            solvers,
        ));
    }
    if !(work_limit.is_finite() && (1.0..=MAX_WORK_LIMIT).contains(&work_limit)) {
        return Err(refuse(
            format!("{at}.work_limit"),
            &format!("a number of gradient evaluations per step from 1 to {MAX_WORK_LIMIT:e}"),
            work_limit,
        ));
    }
    if let Some(bad) = costs.as_ref().and_then(|c| c.invalid()) {
        return Err(refuse(
            format!("{at}.costs.{bad}"),
            "a finite cost >= 0 (in gradient evaluations)",
            costs,
        ));
    }
    Ok(())
}

/// A `declared` key: the date a set of networks (and the readings it is judged by) was
/// declared, before it was computed.
pub fn declared(at: &str, date: &str) -> Result<(), Refusal> {
    if !is_calendar_date(date) {
        return Err(refuse(
            format!("{at}.declared"),
            "the date the set was declared, before it was computed (YYYY-MM-DD)",
            date,
        ));
    }
    // A declaration is in the past: a date after today's (UTC) declares nothing yet (the
    // battery's p84: "2099-01-01" was accepted). A date valid once stays valid.
    if date > today_utc().as_str() {
        return Err(refuse(
            format!("{at}.declared"),
            &format!(
                "the date the set was declared, not after today ({})",
                today_utc()
            ),
            date,
        ));
    }
    Ok(())
}

/// Whether `date` is a day of the calendar written YYYY-MM-DD: "2026-02-30" is not (the
/// battery's case), "2024-02-29" is.
pub fn is_calendar_date(date: &str) -> bool {
    let b = date.as_bytes();
    let shape = b.len() == 10
        && b.iter().enumerate().all(|(i, c)| {
            if i == 4 || i == 7 {
                *c == b'-'
            } else {
                c.is_ascii_digit()
            }
        });
    if !shape {
        return false;
    }
    let num = |r: std::ops::Range<usize>| date[r].parse::<u32>().unwrap_or(0);
    let (year, month, day) = (num(0..4), num(5..7), num(8..10));
    let leap = year % 4 == 0 && (year % 100 != 0 || year % 400 == 0);
    let days = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return false,
    };
    (1..=days).contains(&day)
}

/// Today's date in UTC as YYYY-MM-DD, from the system clock.
fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    civil_date((secs / 86_400) as i64)
}

/// The date `days` after 1970-01-01, as YYYY-MM-DD (the proleptic Gregorian calendar, Howard
/// Hinnant's civil-from-days).
fn civil_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates_of_known_days_and_a_declaration_after_today_is_refused() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
        assert_eq!(civil_date(20_811), "2026-12-24");
        assert_eq!(civil_date(47_541), "2100-03-01");
        assert!(declared("x", "2026-12-21").is_ok());
        assert!(declared("x", "2999-01-01").is_err());
        assert!(declared("x", &today_utc()).is_ok());
        for bad in [
            "2026-02-30",
            "2025-02-29",
            "2026-13-01",
            "2026-00-10",
            "2026-04-31",
            "2026-1-01",
        ] {
            assert!(declared("x", bad).is_err(), "{bad}");
        }
        for good in ["2024-02-29", "2000-02-29", "2026-12-31"] {
            assert!(is_calendar_date(good), "{good}");
        }
        assert!(!is_calendar_date("1900-02-29"));
    }
}
