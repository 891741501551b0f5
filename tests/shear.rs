//! Issue 4: shear runs, checked against physics and against themselves.

mod common;

use common::{generated, stored};
use mikado::minimize::Solver;
use mikado::shear::observe::{g_aff, g_affine_measured, g_affine_stretch};
use mikado::shear::run_files::{run_to_files, run_to_files_recorded};
use mikado::shear::{Predictor, Shear, ShearParams};

#[test]
fn shear_stress_is_the_strain_derivative_of_the_relaxed_energy() {
    let net = generated(3.0, 10.0, 2);
    let w2 = net.width * net.width;
    for kappa in [1e-3, 1e-5] {
        let mut shear = Shear::new(
            &net,
            ShearParams {
                kappa,
                ..ShearParams::default()
            },
        );
        for gamma in [0.01, 0.1, 0.3] {
            let d = 1e-3 * gamma;
            let before = shear.step_to(gamma - d);
            let here = shear.step_to(gamma);
            let after = shear.step_to(gamma + d);
            assert!(before.converged && here.converged && after.converged);
            let de = (after.energy - before.energy) / (2.0 * d);
            let rel = (de / w2 / here.sigma_s - 1.0).abs();
            assert!(
                rel < 1e-3,
                "kappa {kappa} gamma {gamma}: dE/dgamma/W^2 {} vs sigma_s {} ({rel:.1e})",
                de / w2,
                here.sigma_s
            );
        }
    }
}

#[test]
fn plate_and_virial_stresses_agree_along_a_run() {
    let net = generated(3.0, 10.0, 2);
    let params = ShearParams {
        kappa: 1e-5,
        steps: 8,
        gamma_max: 1.0,
        ..ShearParams::default()
    };
    let mut shear = Shear::new(&net, params.clone());
    for gamma in params.schedule() {
        let step = shear.step_to(gamma);
        assert!(step.converged);
        let s = shear.energy.stresses(gamma, &shear.u);
        let scale = s.sigma_s.abs().max(s.sigma_n.abs());
        assert!(
            (s.virial_s - s.sigma_s).abs() < 1e-6 * scale,
            "gamma {gamma}: {s:?}"
        );
        assert!(
            (s.virial_n - s.sigma_n).abs() < 1e-6 * scale,
            "gamma {gamma}: {s:?}"
        );
    }
}

#[test]
fn small_strain_modulus_is_bounded_by_the_affine_one_and_reaches_it_for_stiff_filaments() {
    // (G0, measured affine modulus, its stretch part, G_AFF)
    let g0 = |net: &mikado::network::Network, l_c: f64, kappa: f64| {
        let mut shear = Shear::new(
            net,
            ShearParams {
                kappa,
                ..ShearParams::default()
            },
        );
        let step = shear.step_to(1e-3);
        assert!(step.converged);
        let e = &shear.energy;
        (
            step.sigma_s / step.gamma,
            g_affine_measured(e),
            g_affine_stretch(e),
            g_aff(1.0, 1.0, l_c),
        )
    };
    let s = stored(3.0, 10.0, 2);
    for kappa in [1e-7, 1e-5, 1e-3, 1e-1] {
        let (g, aff, _, _) = g0(&s.net, s.meta.l_c, kappa);
        assert!(g > 0.0 && g < aff, "kappa {kappa}: G0 {g} vs affine {aff}");
    }
    // Dense and stiff: G0 reaches the affine modulus of the paper's formula and of the
    // stretching of this network. (The full affine energy also bends the kinks left by merged
    // crosslinks, a cost ~kappa/l' that relaxes locally: at kappa = 0.1 it makes the exact
    // bound ~100x G0, so it is only checked as a bound here.)
    let dense = stored(2.0, 40.0, 5);
    let (g, aff, stretch, gaff) = g0(&dense.net, dense.meta.l_c, 1e-1);
    assert!(g < aff);
    assert!(g / gaff >= 0.9, "dense, stiff: G0/G_AFF = {}", g / gaff);
    assert!(
        g / stretch >= 0.9,
        "dense, stiff: G0/stretch-affine = {}",
        g / stretch
    );
}

#[test]
fn the_kappa_exponent_of_g0_is_the_bending_share_of_the_energy() {
    // Envelope theorem: at the relaxed state dE/dkappa = E_bend/kappa (the state's own change
    // does not enter), so d ln G0 / d ln kappa = E_bend/E at small strain. `verify` (claim 4)
    // reads the exponent off E_bend/E; here it is checked against G0 at two nearby kappa.
    let net = generated(3.0, 10.0, 2);
    let run = |kappa: f64| {
        let mut shear = Shear::new(
            &net,
            ShearParams {
                kappa,
                ..ShearParams::default()
            },
        );
        let step = shear.step_to(1e-5);
        assert!(step.converged, "kappa {kappa}");
        (step.sigma_s / step.gamma, step.e_bend / step.energy)
    };
    for kappa in [1e-7, 1e-5, 1e-3] {
        let h: f64 = 0.02;
        let (g_lo, _) = run(kappa * (-h).exp());
        let (g_hi, _) = run(kappa * h.exp());
        let (_, f) = run(kappa);
        // Central difference: error O(h^2); measured |exponent - f| ~ 2e-5.
        let exponent = (g_hi.ln() - g_lo.ln()) / (2.0 * h);
        assert!(
            (exponent - f).abs() < 5e-4,
            "kappa {kappa}: d ln G0/d ln kappa {exponent} against E_bend/E {f}"
        );
        assert!(f > 0.0 && f < 1.0, "kappa {kappa}: E_bend/E {f}");
    }
}

#[test]
fn negative_shear_flips_the_shear_stress_and_keeps_the_normal_stress() {
    let net = generated(3.0, 10.0, 2);
    let run = |negative: bool| {
        let params = ShearParams {
            kappa: 1e-5,
            steps: 12,
            gamma_max: 0.5,
            negative,
            ..ShearParams::default()
        };
        let mut shear = Shear::new(&net, params.clone());
        params
            .schedule()
            .into_iter()
            .map(|g| shear.step_to(g))
            .collect::<Vec<_>>()
    };
    let (plus, minus) = (run(false), run(true));
    for (p, m) in plus.iter().zip(&minus) {
        assert!(p.converged && m.converged);
        assert!((p.gamma + m.gamma).abs() < 1e-15);
        assert!(
            p.sigma_s > 0.0 && m.sigma_s < 0.0,
            "gamma {}: {} {}",
            p.gamma,
            p.sigma_s,
            m.sigma_s
        );
        if p.gamma >= 0.1 {
            assert!(
                p.sigma_n < 0.0 && m.sigma_n < 0.0,
                "gamma {}: {} {}",
                p.gamma,
                p.sigma_n,
                m.sigma_n
            );
        }
    }
}

/// The CSV without its wall-time column.
fn without_seconds(text: &str) -> String {
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "seconds").unwrap();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != col)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn same_inputs_give_the_same_csv_and_a_resumed_run_matches_an_uninterrupted_one() {
    let s = stored(3.0, 10.0, 2);
    let dir = std::env::temp_dir().join(format!("mikado-shear-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Both Newton methods (the trust region keeps a factor from iteration to iteration) and
    // the tangent predictor (a factorization at each relaxed state) must depend on the
    // state alone.
    let variants = [
        (Solver::Newton, Predictor::Affine),
        (Solver::NewtonLs, Predictor::Affine),
        (Solver::Newton, Predictor::Tangent),
    ];
    for (solver, predictor) in variants {
        let params = ShearParams {
            kappa: 1e-5,
            steps: 10,
            gamma_max: 0.5,
            solver,
            predictor,
            ..ShearParams::default()
        };
        let quiet = |_: &str| {};
        let a = dir.join("a.csv");
        let b = dir.join("b.csv");
        let c = dir.join("c.csv");
        run_to_files(&s, &params, &[], false, &a, None, quiet).unwrap();
        run_to_files(&s, &params, &[], false, &b, None, quiet).unwrap();
        let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
        assert_eq!(without_seconds(&read(&a)), without_seconds(&read(&b)));
        // Interrupted after 4 steps, then resumed.
        let partial = run_to_files(&s, &params, &[], false, &c, Some(4), quiet).unwrap();
        assert_eq!(partial.steps_done, 4);
        assert!(!partial.complete);
        let done = run_to_files(&s, &params, &[], true, &c, None, quiet).unwrap();
        assert!(done.complete);
        assert_eq!(
            without_seconds(&read(&a)),
            without_seconds(&read(&c)),
            "{solver} {predictor:?}"
        );
        // Resuming a complete run changes nothing and reports its own record.
        let before = read(&c);
        let mut said = Vec::new();
        let again = run_to_files(&s, &params, &[], true, &c, None, |m: &str| {
            said.push(m.to_string())
        })
        .unwrap();
        assert_eq!(read(&c), before);
        assert_eq!((again.g0, again.seconds), (done.g0, done.seconds));
        assert!(
            said.iter().any(|m| m.contains("nothing to resume")),
            "{said:?}"
        );
        // A resume from a changed state file is refused, naming it.
        let partial = run_to_files(&s, &params, &[], false, &c, Some(4), quiet).unwrap();
        assert_eq!(partial.steps_done, 4);
        let state = dir.join("c.state.csv");
        let text = std::fs::read_to_string(&state).unwrap();
        // One displacement (`dof,u,u_prev`: the middle column) moved by 1e-9.
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let f: Vec<String> = lines[1].split(',').map(String::from).collect();
        lines[1] = format!("{},{},{}", f[0], f[1].parse::<f64>().unwrap() + 1e-9, f[2]);
        std::fs::write(&state, lines.join("\n") + "\n").unwrap();
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.state.csv") && err.contains("changed"),
            "{err}"
        );
        // The same file edited with its sha256 updated is still refused: the state must be
        // the one the run recorded (its energy in c.csv, its stress in c.toml). Both the
        // state and the previous one (the secant predictor's) are checked, by a moved dof
        // of 1e-3 (a thousandth of the filament length).
        let sha = dir.join("c.state.sha256");
        for column in [1, 2] {
            let mut lines: Vec<String> = text.lines().map(String::from).collect();
            let mut f: Vec<String> = lines[1].split(',').map(String::from).collect();
            f[column] = format!("{:?}", f[column].parse::<f64>().unwrap() + 1e-3);
            lines[1] = f.join(",");
            let edited = lines.join("\n") + "\n";
            std::fs::write(&state, &edited).unwrap();
            std::fs::write(&sha, mikado::hash::sha256_hex(edited.as_bytes())).unwrap();
            let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("c.state.csv") && err.contains("edited after the run wrote it"),
                "column {column}: {err}"
            );
        }
        // Its hash file gone: refused as missing, not as a mismatch.
        std::fs::write(&state, &text).unwrap();
        std::fs::remove_file(&sha).unwrap();
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(err.contains("c.state.sha256 is missing"), "{err}");
        // Restored with its own hash (here as `sha256sum` writes it, upper case), it resumes
        // to the uninterrupted run's steps.
        std::fs::write(&state, &text).unwrap();
        let line = format!(
            "{}  c.state.csv\n",
            mikado::hash::sha256_hex(text.as_bytes()).to_uppercase()
        );
        std::fs::write(&sha, line).unwrap();
        run_to_files(&s, &params, &[], true, &c, None, quiet).unwrap();
        assert_eq!(without_seconds(&read(&a)), without_seconds(&read(&c)));
        // A resume whose record (run.toml) is gone is refused, not started over the steps.
        let record = dir.join("c.toml");
        std::fs::remove_file(&record).unwrap();
        let steps = read(&c);
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.toml") && err.contains("cannot be resumed"),
            "{err}"
        );
        assert_eq!(read(&c), steps);
        run_to_files(&s, &params, &[], false, &c, None, quiet).unwrap();
        // A resume with other parameters is refused, naming the file.
        let other = ShearParams {
            kappa: 1e-4,
            ..params.clone()
        };
        let err = run_to_files(&s, &other, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.toml") && err.contains("parameters differ"),
            "{err}"
        );
        // ... each difference named, one the record leaves out (no window) included.
        let windowed = ShearParams {
            window: Some(3),
            ..params.clone()
        };
        let err = run_to_files(&s, &windowed, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("window: run.toml has none, this run 3"),
            "{err}"
        );
        // A stress edited into run.csv (its derived columns left) is refused on resume.
        run_to_files(&s, &params, &[], false, &c, Some(4), quiet).unwrap();
        let text = read(&c);
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let col = header.iter().position(|h| *h == "sigma_s").unwrap();
        let mut cells: Vec<String> = lines[2].split(',').map(String::from).collect();
        cells[col] = "999.0".into();
        lines[2] = cells.join(",");
        std::fs::write(&c, lines.join("\n") + "\n").unwrap();
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.csv: cannot resume: line")
                && err.contains("edited after it was written"),
            "{err}"
        );
        // The battery's: run.toml's steps_done lowered from 8 to 5 resumed steps 6-8 from the
        // state of step 8 (rows off by up to 1.6%); refused.
        run_to_files(&s, &params, &[], false, &c, Some(8), quiet).unwrap();
        let meta = read(&dir.join("c.toml"));
        assert!(meta.contains("steps_done = 8\n"));
        std::fs::write(
            dir.join("c.toml"),
            meta.replace("steps_done = 8\n", "steps_done = 5\n"),
        )
        .unwrap();
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.toml: cannot resume: steps_done = 5") && err.contains("edited"),
            "{err}"
        );
        // The battery's: run.toml's ftol edited and the resume asked at the edited value. Tighter
        // than the steps were computed at: refused (a looser one every row still meets).
        let meta8 = meta.clone();
        let ftol = format!("ftol = {:e}", params.ftol);
        // Half the largest residual of a converged step: at least that step is beyond it.
        let csv = read(&c);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let (res, conv) = (
            header.iter().position(|h| *h == "residual").unwrap(),
            header.iter().position(|h| *h == "converged").unwrap(),
        );
        let largest = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|r| r[conv] == "true")
            .map(|r| r[res].parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        assert!(largest > 0.0 && largest <= params.ftol);
        let tight = format!("ftol = {:e}", largest / 2.0);
        let toml_ftol = meta8
            .lines()
            .find(|l| l.starts_with("ftol = "))
            .unwrap()
            .to_string();
        std::fs::write(dir.join("c.toml"), meta8.replace(&toml_ftol, &tight)).unwrap();
        let mut tighter = params.clone();
        tighter.ftol = largest / 2.0;
        let err = run_to_files(&s, &tighter, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.toml: cannot resume: ftol") && err.contains("another tolerance"),
            "{err} ({ftol})"
        );
        std::fs::write(dir.join("c.toml"), &meta8).unwrap();
        // The battery's: run.csv's last rows cut off blamed a derived column ("k is ...,
        // the run was edited"); refused as truncated, before the derived columns are read.
        std::fs::write(dir.join("c.toml"), &meta).unwrap();
        let text = read(&c);
        let kept: Vec<&str> = text.lines().take(1 + 6).collect();
        std::fs::write(&c, kept.join("\n") + "\n").unwrap();
        let err = run_to_files(&s, &params, &[], true, &c, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("6 rows but")
                && err.contains("8 steps are done")
                && err.contains("run.csv lost rows, or run.toml's steps_done was raised"),
            "{err}"
        );
        // The battery's: the saved states removed, then a resume, was accepted (and the run
        // ended without the state it was asked for); refused, naming the state.
        let d = dir.join("d.csv");
        run_to_files(&s, &params, &[0.1], false, &d, Some(9), quiet).unwrap();
        let states = dir.join("d.states");
        let saved: Vec<_> = std::fs::read_dir(&states)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert_eq!(saved.len(), 2, "{saved:?}");
        for f in &saved {
            std::fs::remove_file(f).unwrap();
        }
        let err = run_to_files(&s, &params, &[0.1], true, &d, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("state-008.csv: cannot resume") && err.contains("missing"),
            "{err}"
        );
        // The battery of 2026-12-24: a complete run's resume ('nothing to resume') stood for
        // a saved state deleted, and for a schedule edited into its record; both refused.
        let _ = std::fs::remove_dir_all(&states);
        let e = dir.join("e.csv");
        run_to_files(&s, &params, &[0.1], false, &e, None, quiet).unwrap();
        let e_states = dir.join("e.states");
        let first = std::fs::read_dir(&e_states)
            .unwrap()
            .map(|x| x.unwrap().path())
            .find(|p| p.extension().is_some_and(|x| x == "csv"))
            .unwrap();
        let kept = std::fs::read(&first).unwrap();
        std::fs::remove_file(&first).unwrap();
        let err = run_to_files(&s, &params, &[0.1], true, &e, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("cannot resume") && err.contains("missing"),
            "{err}"
        );
        std::fs::write(&first, kept).unwrap();
        run_to_files(&s, &params, &[0.1], true, &e, None, quiet).unwrap();
        let record = dir.join("e.toml");
        let text = std::fs::read_to_string(&record).unwrap();
        let at = text.find("schedule = [").unwrap() + "schedule = [".len();
        let end = at + text[at..].find(',').unwrap();
        let edited = format!("{}2e-5{}", &text[..at], &text[end..]);
        assert_ne!(edited, text);
        std::fs::write(&record, edited).unwrap();
        let err = run_to_files(&s, &params, &[0.1], true, &e, None, quiet)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("e.toml") && err.contains("its schedule of") && err.contains("edited"),
            "{err}"
        );
        std::fs::write(&record, &text).unwrap();
        // The battery of 2026-12-24 (second): a complete run keeps no record, so its resume
        // checks what its rows and states tell. Each edit is refused, naming its file; the
        // run as written still resumes to "nothing to resume".
        let csv = dir.join("e.csv");
        let rows = std::fs::read_to_string(&csv).unwrap();
        let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let with_cell = |line: usize, c: usize, value: &str| -> String {
            let mut lines: Vec<String> = rows.lines().map(String::from).collect();
            let mut cells: Vec<String> = lines[line].split(',').map(String::from).collect();
            cells[c] = value.to_string();
            lines[line] = cells.join(",");
            lines.join("\n") + "\n"
        };
        let state_toml = first.with_extension("toml");
        let state_meta = std::fs::read_to_string(&state_toml).unwrap();
        let positions = std::fs::read_to_string(&first).unwrap();
        let g0_line = text.lines().find(|l| l.starts_with("g0 = ")).unwrap();
        let moved = {
            let mut lines: Vec<String> = positions.lines().map(String::from).collect();
            let node = lines.len() / 2;
            let cells: Vec<&str> = lines[node].split(',').collect();
            let x: f64 = cells[1].parse().unwrap();
            lines[node] = format!("{},{:?},{}", cells[0], x + 1e-3, cells[2]);
            lines.join("\n") + "\n"
        };
        let extra = e_states.join("state-002.csv");
        let edits: Vec<(&std::path::Path, String, &str)> = vec![
            (
                &record,
                text.replace(g0_line, "g0 = 0.07"),
                "g0 = 7.0000e-2",
            ),
            // A record forged onto a pipeline's complete run is checked, and fails: its
            // first part, the rows, is not theirs.
            (
                &record,
                format!("{text}\n[record]\ncsv = \"00\"\n"),
                "e.csv: cannot resume: is not the file the run wrote",
            ),
            (&csv, with_cell(1, col("seconds"), "99"), "add up to"),
            (
                &csv,
                with_cell(1, col("termination"), "max_iter"),
                "termination max_iter",
            ),
            (
                &state_toml,
                state_meta.replacen("gamma = ", "gamma = 1", 1),
                "gamma",
            ),
            (&first, moved, "its energy is"),
            (&extra, positions.clone(), "but step 2 of"),
        ];
        for (path, edited, said) in edits {
            let before = std::fs::read(path).ok();
            std::fs::write(path, &edited).unwrap();
            if path == extra.as_path() {
                std::fs::write(extra.with_extension("toml"), &state_meta).unwrap();
            }
            let err = run_to_files(&s, &params, &[0.1], true, &e, None, quiet)
                .unwrap_err()
                .to_string();
            // A saved state is named by its positions' file (the .toml is "its .toml").
            let named = if path == state_toml.as_path() {
                first.as_path()
            } else if said.starts_with("e.csv") {
                csv.as_path()
            } else {
                path
            };
            let name = named.file_name().unwrap().to_str().unwrap();
            assert!(
                err.contains(name) && err.contains(said) && err.contains("edited"),
                "{name} ({said}): {err}"
            );
            match before {
                Some(b) => std::fs::write(path, b).unwrap(),
                None => {
                    std::fs::remove_file(path).unwrap();
                    std::fs::remove_file(extra.with_extension("toml")).unwrap();
                }
            }
        }
        run_to_files(&s, &params, &[0.1], true, &e, None, quiet).unwrap();
        // Resumed with other --save-states, or none: run.toml does not record which it
        // saved, so the states there are checked, not counted against this resume's.
        run_to_files(&s, &params, &[], true, &e, None, quiet).unwrap();
        // A run of `mikado shear` keeps its record once complete: what no row can tell (a
        // row's iterations or halvings, the tolerance loosened in run.toml and asked for
        // alike) is refused too, naming the file.
        let f = dir.join("f.csv");
        run_to_files_recorded(&s, &params, &[0.1], false, &f, quiet).unwrap();
        let f_rows = std::fs::read_to_string(&f).unwrap();
        let f_toml = dir.join("f.toml");
        let f_meta = std::fs::read_to_string(&f_toml).unwrap();
        assert!(f_meta.contains("[record]"), "{f_meta}");
        let cell = |c: usize, value: &str| -> String {
            let mut lines: Vec<String> = f_rows.lines().map(String::from).collect();
            let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
            cells[c] = value.to_string();
            lines[1] = cells.join(",");
            lines.join("\n") + "\n"
        };
        let looser = ShearParams {
            ftol: params.ftol * 100.0,
            ..params.clone()
        };
        let ftol_line = f_meta.lines().find(|l| l.starts_with("ftol = ")).unwrap();
        let cases: [(&std::path::Path, String, &ShearParams); 3] = [
            (&f, cell(col("iterations"), "999"), &params),
            (&f, cell(col("retries"), "3"), &params),
            (
                &f_toml,
                f_meta.replace(ftol_line, &format!("ftol = {:e}", looser.ftol)),
                &looser,
            ),
        ];
        for (path, edited, asked) in cases {
            let before = std::fs::read(path).unwrap();
            std::fs::write(path, &edited).unwrap();
            let err = run_to_files_recorded(&s, asked, &[0.1], true, &f, quiet)
                .unwrap_err()
                .to_string();
            assert!(err.contains("edited"), "{}: {err}", path.display());
            std::fs::write(path, before).unwrap();
        }
        run_to_files_recorded(&s, &params, &[0.1], true, &f, quiet).unwrap();
        let _ = std::fs::remove_dir_all(dir.join("f.states"));
        let _ = std::fs::remove_dir_all(&e_states);
        for f in ["d", "e", "f"] {
            for ext in [
                "csv",
                "toml",
                "state.csv",
                "state.csv.sha256",
                "state.sha256",
            ] {
                let _ = std::fs::remove_file(dir.join(format!("{f}.{ext}")));
            }
        }
        for f in ["a", "b", "c"] {
            for ext in ["csv", "toml", "state.csv"] {
                let _ = std::fs::remove_file(dir.join(format!("{f}.{ext}")));
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_tangent_predictor_errs_at_second_order_in_the_increment_the_affine_one_at_first() {
    // Linear response of a relaxed state: the equilibrium u*(gamma0 + h) is u* + h du/dgamma
    // + O(h^2). The tangent guess must approach it as h^2 (error ratio 4 when h doubles),
    // the affine guess only as h (ratio 2).
    let net = generated(3.0, 10.0, 2);
    let params = ShearParams {
        kappa: 1e-3,
        ..ShearParams::default()
    };
    let gamma0 = 0.01;
    let errors = |predictor: Predictor| -> Vec<f64> {
        [1e-4, 2e-4]
            .iter()
            .map(|&h| {
                let p = ShearParams {
                    predictor,
                    ..params.clone()
                };
                let mut shear = Shear::new(&net, p);
                assert!(shear.step_to(gamma0).converged);
                let guess = shear.predict(gamma0 + h);
                assert!(shear.step_to(gamma0 + h).converged);
                guess
                    .iter()
                    .zip(&shear.u)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    };
    let tangent = errors(Predictor::Tangent);
    let affine = errors(Predictor::Affine);
    let (rt, ra) = (tangent[1] / tangent[0], affine[1] / affine[0]);
    assert!((rt - 4.0).abs() < 0.4, "tangent: {tangent:?}, ratio {rt}");
    assert!((ra - 2.0).abs() < 0.2, "affine: {affine:?}, ratio {ra}");
    assert!(tangent[0] < 0.05 * affine[0], "{tangent:?} vs {affine:?}");
}

#[test]
fn bad_saved_strains_and_unwritable_outputs_fail_before_the_first_step() {
    let s = stored(3.0, 10.0, 2);
    let params = ShearParams {
        kappa: 1e-3,
        steps: 3,
        ..ShearParams::default()
    };
    let dir = std::env::temp_dir().join(format!("mikado-shear-early-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run.csv");
    let err = run_to_files(&s, &params, &[f64::NAN], false, &out, None, |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("save_states") && err.contains("NaN"), "{err}");
    // An output directory that does not exist: refused before any minimization, so no
    // step is logged.
    let mut logged = 0;
    let missing = dir.join("no/such/dir/run.csv");
    let err = run_to_files(&s, &params, &[], false, &missing, None, |_| logged += 1)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no/such/dir"), "{err}");
    assert_eq!(logged, 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn impossible_parameters_are_refused_with_their_key() {
    let ok = ShearParams::default();
    assert!(ok.validate().is_ok());
    for (p, key) in [
        (
            ShearParams {
                kappa: 0.0,
                ..ok.clone()
            },
            "kappa",
        ),
        (
            ShearParams {
                kappa: f64::NAN,
                ..ok.clone()
            },
            "kappa",
        ),
        (
            ShearParams {
                gamma_min: -1e-3,
                ..ok.clone()
            },
            "gamma_min",
        ),
        (
            ShearParams {
                gamma_max: 1e-4,
                ..ok.clone()
            },
            "gamma_max",
        ),
        (
            // Equal strains with several steps: K and B would be 0/0.
            ShearParams {
                gamma_min: 0.1,
                gamma_max: 0.1,
                steps: 3,
                ..ok.clone()
            },
            "gamma_max",
        ),
        (
            ShearParams {
                steps: 0,
                ..ok.clone()
            },
            "steps",
        ),
        (
            ShearParams {
                ftol: 0.0,
                ..ok.clone()
            },
            "ftol",
        ),
    ] {
        let err = p.validate().unwrap_err();
        assert_eq!(err.key, key);
        assert!(err.to_string().starts_with(key));
    }
    let s = ShearParams { steps: 40, ..ok };
    let sched = s.schedule();
    assert_eq!(sched.len(), 40);
    assert_eq!(sched[0], 1e-3);
    assert_eq!(sched[39], 2.0);
    let ratios: Vec<f64> = sched.windows(2).map(|w| w[1] / w[0]).collect();
    assert!(ratios.iter().all(|r| (r / ratios[0] - 1.0).abs() < 1e-12));
}

#[test]
fn failed_steps_are_flagged_and_never_feed_the_derived_columns_or_the_next_step() {
    use mikado::shear::observe::rows;
    let net = generated(3.0, 10.0, 2);
    // A time cap no minimization can meet: every step fails, after its halvings.
    let params = ShearParams {
        kappa: 1e-5,
        steps: 5,
        gamma_max: 0.1,
        max_halvings: 1,
        step_time_limit: 1e-12,
        ..ShearParams::default()
    };
    let mut shear = Shear::new(&net, params.clone());
    let steps: Vec<_> = params
        .schedule()
        .into_iter()
        .map(|g| shear.step_to(g))
        .collect();
    for s in &steps {
        assert!(!s.converged);
        assert_eq!(s.termination, mikado::minimize::Termination::TimeLimit);
        assert_eq!(s.retries, 1);
    }
    // The run stays at the last relaxed state (the reference), not at a failed one.
    assert_eq!(shear.gamma, 0.0);
    for r in rows(&steps) {
        assert!(r.k.is_none() && r.b.is_none(), "{r:?}");
    }
    // One good step among bad ones: only stencils free of failed points give k.
    let mut mixed = steps.clone();
    for s in mixed.iter_mut().take(2) {
        s.converged = true;
    }
    let r = rows(&mixed);
    assert!(r[0].k.is_some() && r[1].k.is_none() && r[4].k.is_none());
}

#[test]
fn a_run_killed_at_any_point_of_writing_a_step_resumes_to_the_uninterrupted_run() {
    // The files after 4 and after 5 steps, combined as a kill at each point of writing step
    // 5 leaves them (write_progress: run.csv, the next state and its sha256, run.toml, then
    // the sha256 and the state renamed in). Every combination resumes to the run done in
    // one go.
    let s = stored(3.0, 10.0, 2);
    let dir = std::env::temp_dir().join(format!("mikado-kill-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let params = ShearParams {
        kappa: 1e-5,
        steps: 8,
        gamma_max: 0.5,
        ..ShearParams::default()
    };
    let quiet = |_: &str| {};
    let whole = dir.join("whole.csv");
    run_to_files(&s, &params, &[], false, &whole, None, quiet).unwrap();
    let (four, five) = (dir.join("four.csv"), dir.join("five.csv"));
    run_to_files(&s, &params, &[], false, &four, Some(4), quiet).unwrap();
    run_to_files(&s, &params, &[], false, &five, Some(5), quiet).unwrap();
    let file = |run: &str, ext: &str| dir.join(format!("{run}.{ext}"));
    // Each window: run.toml and run.state.sha256 from the run after 4 or after 5 steps, and
    // whether the next state and its sha256 are there (as the run after 5 wrote them);
    // run.csv is always the one after 5, run.state.csv the one after 4.
    // A kill before the first run.toml leaves an empty run.csv (and perhaps a next
    // state): nothing was computed, and a resume starts the run.
    let first = file("first", "csv");
    std::fs::write(&first, "").unwrap();
    std::fs::copy(file("four", "state.csv"), file("first", "state.next.csv")).unwrap();
    run_to_files(&s, &params, &[], true, &first, None, quiet).unwrap();
    assert_eq!(
        without_seconds(&std::fs::read_to_string(&whole).unwrap()),
        without_seconds(&std::fs::read_to_string(&first).unwrap())
    );
    let windows = [
        ("four", "four", false, false), // run.csv written, nothing else
        ("four", "four", true, true),   // ... and the next state with its sha256
        ("five", "four", true, true),   // ... and run.toml: committed, not renamed
        ("five", "five", true, false),  // ... and the sha256 renamed, not the state
    ];
    let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    for (w, &(toml, sha, next, next_sha)) in windows.iter().enumerate() {
        let killed = format!("killed{w}");
        let mut files = vec![
            ("csv", file("five", "csv")),
            ("toml", file(toml, "toml")),
            ("state.csv", file("four", "state.csv")),
            ("state.sha256", file(sha, "state.sha256")),
        ];
        if next {
            files.push(("state.next.csv", file("five", "state.csv")));
        }
        if next_sha {
            files.push(("state.next.sha256", file("five", "state.sha256")));
        }
        for (ext, src) in files {
            std::fs::copy(src, file(&killed, ext)).unwrap();
        }
        let csv = file(&killed, "csv");
        let done = run_to_files(&s, &params, &[], true, &csv, None, quiet)
            .unwrap_or_else(|e| panic!("window {w}: {e}"));
        assert!(done.complete, "window {w}");
        assert_eq!(
            without_seconds(&read(&whole)),
            without_seconds(&read(&csv)),
            "window {w}"
        );
        for ext in ["state.next.csv", "state.next.sha256"] {
            assert!(!file(&killed, ext).exists(), "window {w}: {ext} left");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The battery's: a saved state edited (a position, or its strain in its .toml) was drawn
/// without complaint. A state is checked against its run: the strain of its step, the plate
/// nodes where that strain puts them, the energy its row records.
#[test]
fn a_saved_state_is_checked_against_its_run_before_it_is_drawn() {
    use mikado::shear::run_files::{check_saved_state, read_state};
    let s = stored(3.0, 10.0, 2);
    let dir = std::env::temp_dir().join(format!("mikado-saved-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = ShearParams {
        kappa: 1e-5,
        steps: 6,
        gamma_max: 0.2,
        ..ShearParams::default()
    };
    let csv = dir.join("r.csv");
    run_to_files(&s, &params, &[0.1], false, &csv, None, |_: &str| {}).unwrap();
    let state = std::fs::read_dir(dir.join("r.states"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "csv"))
        .unwrap();
    let check = |state: &std::path::Path| {
        let (sm, pos) = read_state(state, s.net.nodes.len()).unwrap();
        check_saved_state(state, &s, &sm, &pos).map_err(|e| e.to_string())
    };
    check(&state).unwrap();
    let text = std::fs::read_to_string(&state).unwrap();
    let meta = std::fs::read_to_string(state.with_extension("toml")).unwrap();
    let role = |i: usize| s.net.nodes[i].role;
    let free = (0..s.net.nodes.len())
        .find(|&i| role(i) == mikado::network::Role::Free)
        .unwrap();
    let plate = (0..s.net.nodes.len())
        .find(|&i| role(i) != mikado::network::Role::Free)
        .unwrap();
    // One position moved by 1e-4 (of a free node, of a plate node).
    let moved = |node: usize| -> String {
        text.lines()
            .enumerate()
            .map(|(k, l)| {
                if k == node + 1 {
                    let f: Vec<&str> = l.split(',').collect();
                    let x: f64 = f[1].parse().unwrap();
                    format!("{},{:?},{}\n", f[0], x + 1e-4, f[2])
                } else {
                    format!("{l}\n")
                }
            })
            .collect()
    };
    for (what, node) in [("energy", free), ("plate node", plate)] {
        std::fs::write(&state, moved(node)).unwrap();
        let err = check(&state).unwrap_err();
        assert!(
            err.contains(what) && err.contains("edited"),
            "{what}: {err}"
        );
    }
    std::fs::write(&state, &text).unwrap();
    // Its strain edited in the .toml.
    let g_line = meta.lines().find(|l| l.starts_with("gamma = ")).unwrap();
    std::fs::write(
        state.with_extension("toml"),
        meta.replace(g_line, "gamma = 0.11"),
    )
    .unwrap();
    let err = check(&state).unwrap_err();
    assert!(
        err.contains("gamma 1.1e-1") && err.contains("edited"),
        "{err}"
    );
    std::fs::write(state.with_extension("toml"), &meta).unwrap();
    check(&state).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The battery's e01, e11, e12, e23, e24 and ss6: a partial run's files edited where no
/// other check can see it (a row's iterations or termination, run.toml's ftol loosened with
/// the resume asked at it, a saved state's positions or its strain) were resumed. Each is
/// refused now, naming the file, by the run's record (run.toml's `record`: the sha256 of each
/// file as the run wrote it); the untouched run resumes to the uninterrupted one, and a
/// complete run keeps no record (its bytes are those of a run written before records).
#[test]
fn a_partial_run_whose_files_are_not_the_ones_it_recorded_is_refused() {
    let s = stored(3.0, 10.0, 2);
    let dir = std::env::temp_dir().join(format!("mikado-record-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let params = ShearParams {
        kappa: 1e-5,
        steps: 10,
        gamma_max: 0.5,
        ..ShearParams::default()
    };
    let quiet = |_: &str| {};
    let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    let whole = dir.join("whole.csv");
    run_to_files(&s, &params, &[0.1], false, &whole, None, quiet).unwrap();
    assert!(!read(&dir.join("whole.toml")).contains("record"));
    let run = dir.join("r.csv");
    let meta = dir.join("r.toml");
    // A fresh partial run each time (its states folder too, as `shear --force` removes it).
    let partial = || {
        let _ = std::fs::remove_dir_all(dir.join("r.states"));
        run_to_files(&s, &params, &[0.1], false, &run, Some(9), quiet).unwrap();
    };
    let refused = |params: &ShearParams| {
        run_to_files(&s, params, &[0.1], true, &run, None, quiet)
            .unwrap_err()
            .to_string()
    };
    // One cell of an earlier row, in a column no derived one reads.
    let edit_cell = |column: &str, value: &str| {
        let text = read(&run);
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let col = lines[0].split(',').position(|h| h == column).unwrap();
        let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
        assert_ne!(cells[col], value);
        cells[col] = value.into();
        lines[3] = cells.join(",");
        std::fs::write(&run, lines.join("\n") + "\n").unwrap();
    };
    for (column, value) in [
        ("iterations", "1"),
        ("termination", "max_iter"),
        ("retries", "3"),
    ] {
        partial();
        edit_cell(column, value);
        let err = refused(&params);
        assert!(
            err.contains("r.csv: cannot resume: is not the file the run wrote"),
            "{column}: {err}"
        );
    }
    // run.toml's ftol loosened, the resume asked at the looser one.
    partial();
    let text = read(&meta);
    let line = text
        .lines()
        .find(|l| l.starts_with("ftol = "))
        .unwrap()
        .to_string();
    std::fs::write(&meta, text.replace(&line, "ftol = 0.000001")).unwrap();
    let looser = ShearParams {
        ftol: 1e-6,
        ..params.clone()
    };
    let err = refused(&looser);
    assert!(
        err.contains("r.toml: cannot resume: is not the file"),
        "{err}"
    );
    // A saved state's position, or the strain in its .toml, edited.
    partial();
    let state = dir.join("r.states").join("state-008.csv");
    let text = read(&state);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let f: Vec<&str> = lines[5].split(',').collect();
    lines[5] = format!(
        "{},{:?},{}",
        f[0],
        f[1].parse::<f64>().unwrap() + 1e-3,
        f[2]
    );
    std::fs::write(&state, lines.join("\n") + "\n").unwrap();
    let err = refused(&params);
    assert!(
        err.contains("state-008.csv: cannot resume: is not the file"),
        "{err}"
    );
    partial();
    let state_toml = state.with_extension("toml");
    let text = read(&state_toml);
    let line = text
        .lines()
        .find(|l| l.starts_with("gamma = "))
        .unwrap()
        .to_string();
    std::fs::write(&state_toml, text.replace(&line, "gamma = 0.2")).unwrap();
    let err = refused(&params);
    assert!(err.contains("state-008.toml: cannot resume"), "{err}");
    // A state saved by hand at a step done, which the run did not save.
    partial();
    std::fs::copy(&state, dir.join("r.states").join("state-003.csv")).unwrap();
    let err = refused(&params);
    assert!(
        err.contains("state-003.csv: cannot resume: is not one the run wrote"),
        "{err}"
    );
    // A partial run without its record: refused, not trusted.
    partial();
    let text = read(&meta);
    let at = text.find("[record]").unwrap();
    std::fs::write(&meta, &text[..at]).unwrap();
    let err = refused(&params);
    assert!(
        err.contains("r.toml: cannot resume: it has no record"),
        "{err}"
    );
    // `complete = true` typed into a partial run, so that nothing would check its record.
    partial();
    let text = read(&meta);
    std::fs::write(&meta, text.replace("complete = false", "complete = true")).unwrap();
    let err = refused(&params);
    assert!(
        err.contains("r.toml: cannot resume: complete = true, but 9 of its 10"),
        "{err}"
    );
    // Untouched, it resumes to the run computed in one go, and keeps no record; a state
    // file of a step not yet done (a kill after the state, before its step's record, or a
    // file put there) is removed, and the state of a step the run saves is its own.
    partial();
    let states = dir.join("r.states");
    std::fs::copy(&state, states.join("state-010.csv")).unwrap();
    std::fs::copy(&state, states.join("state-012.csv")).unwrap();
    run_to_files(&s, &params, &[0.1], true, &run, None, quiet).unwrap();
    assert_eq!(without_seconds(&read(&whole)), without_seconds(&read(&run)));
    assert!(!read(&meta).contains("record"));
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&states), names(&dir.join("whole.states")));
    for n in names(&states) {
        assert_eq!(
            read(&states.join(&n)),
            read(&dir.join("whole.states").join(&n)),
            "{n}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The small-strain steps where the trust region once shrank to nothing (issue 32): W = 7,
/// L = 2, L/l_c = 7, -gamma, seed 4 at kappa = 0.1 and seed 7 at kappa = 0.01, at the second
/// strain of Fig. 7's G0 runs. There the energy (about 7e-10) moves by its round-off (about
/// 4e-21) on a step predicted to lower it by 2e-22, and the trust region, judging by the
/// energy alone, rejected its 40 trial steps. Judged by the gradients, every step converges,
/// and in linear response: sigma_S / gamma the same at the three strains, as newton-ls
/// finds it (an independent route: a line search on the same Hessian).
#[test]
fn the_trust_region_converges_where_the_energy_change_is_below_its_round_off() {
    use mikado::minimize::Termination;
    use mikado::network::generate::{generate, GenerateParams};
    for (seed, kappa) in [(4, 0.1), (7, 0.01)] {
        let p = GenerateParams {
            width: 7.0,
            length: 2.0,
            density: 7.0,
            seed,
            midpoints: 1,
            merge_tolerance: GenerateParams::default_merge_tolerance(2.0),
        };
        let net = generate(&p).expect("valid parameters").0;
        let moduli = |solver: Solver| -> Vec<f64> {
            let params = ShearParams {
                kappa,
                negative: true,
                gamma_min: 1e-5,
                gamma_max: 2.0,
                steps: 64,
                window: Some(3),
                solver,
                ..ShearParams::default()
            };
            let mut shear = Shear::new(&net, params.clone());
            params
                .schedule()
                .into_iter()
                .map(|g| {
                    let s = shear.step_to(g);
                    assert_eq!(
                        s.termination,
                        Termination::Converged,
                        "seed {seed} kappa {kappa} {solver} gamma {g:e}"
                    );
                    assert_eq!(s.retries, 0, "seed {seed} kappa {kappa} {solver}");
                    s.sigma_s / s.gamma
                })
                .collect()
        };
        let tr = moduli(Solver::Newton);
        let ls = moduli(Solver::NewtonLs);
        for (a, b) in tr.iter().zip(&ls) {
            assert!(
                (a / b - 1.0).abs() < 1e-6,
                "seed {seed} kappa {kappa}: {tr:?} against newton-ls {ls:?}"
            );
            assert!((a / tr[0] - 1.0).abs() < 1e-4, "seed {seed}: {tr:?}");
        }
    }
}
