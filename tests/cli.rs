//! Command-line input the tool refuses before doing anything, each with a message that names
//! the flag and what was expected (and exits non-zero).

use std::path::PathBuf;
use std::process::Command;

fn mikado(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mikado"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// What a command printed to stdout, where `tell` writes (it must succeed).
fn told(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_mikado"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mikado-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn refused(args: &[&str], words: &[&str]) {
    let (ok, err) = mikado(args);
    assert!(!ok, "{args:?} was accepted");
    for w in words {
        assert!(err.contains(w), "{args:?}: {err}");
    }
}

#[test]
fn generate_refuses_no_midpoints_and_an_existing_network_unless_forced() {
    let dir = scratch("generate");
    let out = dir.join("net");
    let out_s = out.to_str().unwrap();
    let base = ["generate", "--width", "3", "--density", "8", "--out", out_s];
    refused(
        &[&base[..], &["--midpoints", "0"]].concat(),
        &["--midpoints 0", "at least 1"],
    );
    // A negative number is a value, refused by the check that knows what it means.
    refused(
        &[
            "generate",
            "--width",
            "-3",
            "--density",
            "8",
            "--out",
            out_s,
        ],
        &["width", "got -3"],
    );
    assert!(!out.exists(), "nothing written");
    assert!(mikado(&base).0);
    let before = std::fs::read(out.join("nodes.csv")).unwrap();
    refused(
        &[&base[..], &["--seed", "2"]].concat(),
        &["--out", "--force"],
    );
    assert_eq!(
        std::fs::read(out.join("nodes.csv")).unwrap(),
        before,
        "kept"
    );
    // What a killed generate left (the battery's kG1: `.nodes.csv.tmp.PID` of a process that
    // is gone) goes with the next write; a live process's, or a file of the user's, stays.
    let dead = out.join(".nodes.csv.tmp.4000001");
    let alive = out.join(format!(".nodes.csv.tmp.{}", std::process::id()));
    let theirs = out.join(".notes.txt.tmp.4000002");
    for p in [&dead, &alive, &theirs] {
        std::fs::write(p, "half").unwrap();
    }
    assert!(mikado(&[&base[..], &["--seed", "2", "--force"]].concat()).0);
    assert_ne!(
        std::fs::read(out.join("nodes.csv")).unwrap(),
        before,
        "replaced"
    );
    assert!(!dead.exists() && alive.exists() && theirs.exists());
    std::fs::remove_file(&alive).unwrap();
    // A user's own nodes.csv, with no network beside it, is kept too.
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("nodes.csv"), "id,x,y,role\nmine\n").unwrap();
    let other = ["generate", "--width", "3", "--density", "8", "--out"];
    refused(
        &[&other[..], &[mine.to_str().unwrap()]].concat(),
        &["nodes.csv", "--force"],
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("nodes.csv")).unwrap(),
        "id,x,y,role\nmine\n"
    );
    refused(
        &[
            "draw",
            "--network",
            out_s,
            "--out",
            dir.join("x.svg").to_str().unwrap(),
            "--size",
            "0",
        ],
        &["--size"],
    );
    // shear: bad strains to save, a kappa double precision cannot minimize, a strain where
    // the model means nothing, more strains than a run may have and more halvings than double
    // precision resolves; none writes.
    let run = dir.join("run.csv");
    let shear = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["shear", "--network", out_s, "--out", run.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        if !extra.contains(&"--kappa") {
            v.extend(["--kappa".to_string(), "1e-3".to_string()]);
        }
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let call = |extra: &[&str], words: &[&str]| {
        let v = shear(extra);
        let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
        refused(&args, words);
    };
    call(&["--save-states", "5"], &["--save-states 5", "--gamma-max"]);
    call(&["--save-states", "-0.1"], &["--save-states -0.1"]);
    call(
        &["--kappa", "-1e-5"],
        &["--kappa", "a finite number > 0", "-1e-5"],
    );
    call(&["--kappa", "1e300"], &["--kappa", "kappa/mu"]);
    call(&["--kappa", "1e-300"], &["--kappa", "kappa/mu"]);
    // The battery's: --mu 1e300 was refused showing "got 1e-5", the kappa alone, and then
    // naming --kappa alone: the ratio of the two names both.
    call(
        &["--mu", "1e300"],
        &[
            "--kappa with --mu",
            "kappa/mu",
            "mu = 1e300",
            "kappa/mu = 1e-303",
        ],
    );
    call(&["--gamma-max", "1e6"], &["--gamma-max", "at most 10"]);
    // The battery's: 1e300 was blamed on --gamma-max, and shown as 301 digits.
    call(
        &["--gamma-min", "1e300"],
        &["--gamma-min", "at most 10", "got 1e300"],
    );
    call(&["--ftol", "1e300"], &["--ftol", "got 1e300"]);
    call(&["--save-states", "1e300"], &["--save-states 1e300"]);
    call(&["--steps", "100000000"], &["--steps", "at most 100000"]);
    call(
        &["--max-halvings", "4000000000"],
        &["--max-halvings", "at most 52"],
    );
    // The battery's s85: a strain to save beyond the window's end saved nothing, silently.
    call(
        &[
            "--steps",
            "5",
            "--gamma-max",
            "0.1",
            "--window",
            "2",
            "--save-states",
            "0.05",
        ],
        &["--save-states 0.05", "the run reaches", "--window 2"],
    );
    // The battery's panic: a time limit beyond what a Duration holds.
    call(
        &["--step-time-limit", "1e300"],
        &["--step-time-limit", "a year"],
    );
    assert!(!run.exists(), "nothing written");
    // A run already at --out is kept: refused without --resume or --force; --force
    // replaces it and its saved states.
    let small = [
        "--steps",
        "3",
        "--gamma-max",
        "0.01",
        "--save-states",
        "0.01",
    ];
    let v = shear(&small);
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    // What the run costs is said before its first strain (the battery's `--solver cg` ran
    // for minutes without a word); for the other minimizers, their iteration cap.
    let said = told(&args);
    assert!(
        said.lines().next().is_some_and(
            |l| l.starts_with("3 strains, newton: ") && l.ends_with("by the cost model")
        ),
        "{said}"
    );
    let cg = dir.join("cg.csv");
    let said = told(&[
        "shear",
        "--network",
        out_s,
        "--kappa",
        "1e-3",
        "--steps",
        "3",
        "--gamma-max",
        "0.01",
        "--solver",
        "cg",
        "--max-iter",
        "5",
        "--out",
        cg.to_str().unwrap(),
    ]);
    assert!(
        said.lines()
            .next()
            .is_some_and(|l| l.starts_with("3 strains, cg: at most 5 iterations per minimization")),
        "{said}"
    );
    // The battery's litter: a kill between a write and its rename left `.NAME.tmp.PID`.
    // The next command on the run (here a resume with nothing left) removes the run's own,
    // under its lock, and no other file of the folder.
    let litter = [
        (dir.join(".run.csv.tmp.4000001"), false),
        (dir.join(".run.toml.tmp.4000002"), false),
        (dir.join("run.states/.state-001.csv.tmp.4000003"), false),
        (dir.join(".notes.txt.tmp.4000004"), true),
        (dir.join(".other.csv.tmp.4000005"), true),
    ];
    for (p, _) in &litter {
        std::fs::write(p, "half").unwrap();
    }
    let resumed = [&args[..], &["--resume"]].concat();
    let (ok, err) = mikado(&resumed);
    assert!(ok, "{err}");
    for (p, kept) in &litter {
        assert_eq!(p.exists(), *kept, "{}", p.display());
    }
    let before = std::fs::read(&run).unwrap();
    let other = [&small[..], &["--kappa", "1e-4"]].concat();
    call(&other, &["--out", "--resume", "--force"]);
    assert_eq!(std::fs::read(&run).unwrap(), before);
    let v = shear(
        &[
            &["--steps", "3", "--gamma-max", "0.01", "--kappa", "1e-4"][..],
            &["--force"],
        ]
        .concat(),
    );
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    let (ok, err) = mikado(&args);
    assert!(ok, "{err}");
    assert!(
        !dir.join("run.states").exists(),
        "the old run's saved states are gone"
    );
    // --force removes saved states only: a file of the user's in run.states is refused, and
    // kept, with the run.
    std::fs::create_dir_all(dir.join("run.states")).unwrap();
    std::fs::write(dir.join("run.states/mine.txt"), "notes").unwrap();
    let before = std::fs::read(&run).unwrap();
    call(
        &[&small[..], &["--force"]].concat(),
        &["mine.txt", "--force removes only"],
    );
    assert!(dir.join("run.states/mine.txt").exists());
    assert_eq!(std::fs::read(&run).unwrap(), before);
    std::fs::remove_dir_all(dir.join("run.states")).unwrap();
    // A run's state file alone (its run.csv gone) is not written over either.
    let lone = dir.join("lone.csv");
    std::fs::write(dir.join("lone.state.csv"), "dof,u,u_prev\n").unwrap();
    let with_out = |out: &std::path::Path| -> Vec<String> {
        let mut v = shear(&small);
        let at = v.iter().position(|a| a == "--out").unwrap();
        v[at + 1] = out.display().to_string();
        v
    };
    let v = with_out(&lone);
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["lone.state.csv", "--force replaces it"]);
    // One process per run: while another holds the run's lock, a second is refused.
    let lock = std::fs::File::create(dir.join(".run.lock")).unwrap();
    lock.try_lock().unwrap();
    call(
        &[&small[..], &["--force"]].concat(),
        &["another process is writing this run"],
    );
    drop(lock);
    assert_eq!(std::fs::read(&run).unwrap(), before);
    // --out names the run's CSV: another extension would make RUN.toml the CSV itself.
    let v = with_out(&dir.join("run.toml"));
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["run.toml", "ending in .csv"]);
    // --force replaces a run only: beside a network, network.csv's record would be the
    // network's network.toml, which is kept.
    let net_toml = std::fs::read(out.join("network.toml")).unwrap();
    let mut v = with_out(&out.join("network.csv"));
    v.push("--force".into());
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["network.toml", "not the record of a run"]);
    assert_eq!(std::fs::read(out.join("network.toml")).unwrap(), net_toml);
    // ... nor a network's CSV or a table of the user's at --out.
    for table in [out.join("nodes.csv"), dir.join("data.csv")] {
        if !table.exists() {
            std::fs::write(&table, "x,y\n1,2\n").unwrap();
        }
        let before = std::fs::read(&table).unwrap();
        let mut v = with_out(&table);
        v.push("--force".into());
        let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
        refused(&args, &["is not a run's file", "kept"]);
        assert_eq!(std::fs::read(&table).unwrap(), before);
        // Without --force, refused as a file already there, and not told that --force would
        // replace it (the battery's s43); neither refusal leaves a lock file in the user's
        // folder (the battery's `.nodes.lock` in a network).
        let v = with_out(&table);
        let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
        refused(
            &args,
            &[
                "expected a path without a run",
                "neither --resume nor --force",
            ],
        );
        let stem = table.file_stem().unwrap().to_string_lossy().to_string();
        assert!(
            !table.with_file_name(format!(".{stem}.lock")).exists(),
            "a lock left beside {}",
            table.display()
        );
    }
    // ... and does not follow a link where the saved states go.
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(theirs.join("state-001.csv"), "another run's").unwrap();
    std::os::unix::fs::symlink(&theirs, dir.join("run.states")).unwrap();
    call(
        &[&small[..], &["--force"]].concat(),
        &["run.states", "a link or a file"],
    );
    assert!(theirs.join("state-001.csv").exists());
    std::fs::remove_file(dir.join("run.states")).unwrap();
    // A lone state is not a run to resume.
    let v = with_out(&lone);
    let mut args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    args.push("--resume");
    refused(&args, &["lone.toml", "lone.state.csv is there"]);
    // The battery's s79: `--out .csv` was told to end in .csv.
    let v = with_out(&dir.join(".csv"));
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["a run's name before .csv"]);
    // A first strain below round-off.
    let mut v = with_out(&dir.join("fresh.csv"));
    v.extend(["--gamma-min".to_string(), "1e-20".to_string()]);
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["--gamma-min", "at least 1e-10"]);
    // draw writes an SVG, and never over another file.
    for target in [out.join("nodes.csv"), dir.join("run.svg")] {
        let before = std::fs::read(&run).unwrap();
        if target.extension().is_some_and(|x| x == "svg") {
            std::fs::copy(&run, &target).unwrap();
        }
        let t = target.to_str().unwrap();
        refused(&["draw", "--network", out_s, "--out", t], &["--out", t]);
        assert_eq!(std::fs::read(&run).unwrap(), before);
    }
    // An SVG already there (a published figure, another drawing) is replaced only with
    // --force (the battery's x01: a published fig2.svg was replaced).
    let svg = dir.join("net.svg");
    let s = svg.to_str().unwrap();
    let (ok, err) = mikado(&["draw", "--network", out_s, "--out", s]);
    assert!(ok, "{err}");
    std::fs::write(&svg, "<svg>a published figure</svg>").unwrap();
    refused(
        &["draw", "--network", out_s, "--out", s],
        &["--out", "only with --force"],
    );
    assert_eq!(
        std::fs::read_to_string(&svg).unwrap(),
        "<svg>a published figure</svg>"
    );
    let (ok, err) = mikado(&["draw", "--network", out_s, "--out", s, "--force"]);
    assert!(
        ok && std::fs::read_to_string(&svg).unwrap().len() > 100,
        "{err}"
    );
    // cost --fit writes over a calibration only (the battery's co7: over a pipeline.toml),
    // and its date is a date.
    let mine = dir.join("mine.toml");
    std::fs::write(&mine, "[profiles.x]\n").unwrap();
    let m = mine.to_str().unwrap();
    refused(
        &["cost", "--fit", "--cache", "no-cache", "--out", m],
        &["--out", "not a cost calibration"],
    );
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "[profiles.x]\n");
    refused(
        &["cost", "--fit", "--date", "notadate", "--out", m],
        &["--date notadate", "YYYY-MM-DD"],
    );
    // cost --save-runs writes over saved runs only; --runs names the file it cannot read.
    refused(
        &[
            "cost",
            "--runs",
            "assets/cost-runs/quick-2026-12-24.csv",
            "--save-runs",
            m,
        ],
        &["--save-runs", "not a table of saved runs"],
    );
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "[profiles.x]\n");
    refused(&["cost", "--runs", m], &[m, "expected at least one run"]);
    // bench --out replaces only a table of its own part (the battery's: a user's file was
    // overwritten), and its generate part refuses the network flags it would ignore.
    let bench = [
        "bench",
        "--only",
        "minimize",
        "--width",
        "2",
        "--density",
        "8",
        "--kappa",
        "1e-3",
        "--solvers",
        "newton",
        "--work-limit",
        "50",
        "--out",
        m,
    ];
    refused(
        &bench,
        &["--out", "a table of `bench --only minimize`", "--force"],
    );
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "[profiles.x]\n");
    let table = dir.join("bench.csv");
    let t = table.to_str().unwrap();
    let again = [&bench[..bench.len() - 1], &[t]].concat();
    for _ in 0..2 {
        let (ok, err) = mikado(&again);
        assert!(ok, "{err}");
    }
    refused(
        &["bench", "--only", "generate", "--width", "1e6"],
        &["--width", "the generate part times its own networks"],
    );
    // The battery's: a day the calendar does not have, and a size that is no box (it was
    // blamed on --cache).
    refused(
        &["cost", "--fit", "--date", "2026-02-30", "--out", m],
        &["--date 2026-02-30", "a date of the calendar"],
    );
    for size in ["nan,1", "0,0"] {
        refused(
            &["cost", "--cache", "no-cache", "--size", size],
            &["--size", "two finite numbers > 0"],
        );
    }
    // The battery's: a run's resume state given to draw asked for a .toml it never had.
    let resume_state = dir.join("run.state.csv");
    assert!(resume_state.exists());
    let svg = dir.join("state.svg");
    refused(
        &[
            "draw",
            "--network",
            out_s,
            "--state",
            resume_state.to_str().unwrap(),
            "--out",
            svg.to_str().unwrap(),
        ],
        &["not a state saved by", "a run resumes from"],
    );
    // An --out in a folder that does not exist is named.
    let v = with_out(&dir.join("no-such-folder/run.csv"));
    let args: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
    refused(&args, &["no-such-folder", "existing folder"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn status_and_audit_refuse_what_would_check_nothing() {
    let dir = scratch("status");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml");
    // status with --cache or --out naming a file.
    let status_with = |flag: &str, words: &[&str]| {
        let f = file.to_str().unwrap();
        refused(
            &["status", "--profile", "quick", "--config", config, flag, f],
            words,
        )
    };
    status_with("--cache", &["--cache", "a file"]);
    // An audit manifest of the quick profile, as `run` writes it (no artifacts needed to
    // refuse these).
    let file_text = std::fs::read_to_string(config).unwrap();
    let pf = mikado::pipeline::config::PipelineFile::parse(&file_text, config.as_ref()).unwrap();
    let profile = &pf.profiles["quick"];
    // Of Fig. 2 alone, so that another figure of the profile is not in it.
    let fig2 = ["fig2".to_string()];
    let plan = mikado::pipeline::plan::Plan::new("quick", profile, &fig2).unwrap();
    let outcome = mikado::pipeline::Outcome {
        fates: vec![],
        manifests: vec![None; plan.tasks.len()],
        seconds: 0.0,
        jobs: 1,
    };
    let store = mikado::pipeline::store::Store::new(dir.join("no-cache"));
    let m = mikado::pipeline::audit::AuditManifest::new("quick", profile, &plan, &outcome, &store);
    // In a folder of its own: the folder of an audit.toml is a published one, where no
    // cache may go.
    std::fs::create_dir_all(dir.join("published")).unwrap();
    let path = dir.join("published/audit.toml");
    std::fs::write(&path, toml::to_string(&m).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    refused(
        &["audit", p, "--sample", "0"],
        &["--sample 0", "at least 1"],
    );
    refused(
        &["audit", p, "--files-only", "--figure", "fig3"],
        &["--figure fig3", "fig2"],
    );
    refused(
        &["audit", p, "--files-only", "--sample", "3"],
        &["--sample", "--files-only", "cannot be used with"],
    );
    refused(
        &["audit", p, "-j", "0"],
        &["--jobs", "0 is not in 1..=1024"],
    );
    status_with("--out", &["--out", "got a file"]);
    // run refuses an --out that is a file before computing anything; audit a scratch that
    // already holds a cache (it would pass unrecomputed) or is a file.
    let f = file.to_str().unwrap();
    let args = ["run", "--profile", "quick", "--config", config, "--cache"];
    let cache = dir.join("run-cache");
    let cache = cache.to_str().unwrap();
    refused(
        &[&args[..], &[cache, "--out", f]].concat(),
        &["--out", "got a file"],
    );
    assert!(!std::path::Path::new(cache).exists(), "nothing computed");
    let full = dir.to_str().unwrap();
    refused(
        &["audit", p, "--scratch", full],
        &["--scratch", "holds files"],
    );
    refused(&["audit", p, "--scratch", f], &["--scratch", "a file"]);
    // The battery's r66: a file as --cache skipped the comparison with the cache silently.
    refused(&["audit", p, "--cache", f], &["--cache", "found a file"]);
    // The SLURM flags without --executor slurm: refused (the review's: --dry-run alone ran
    // and published the whole profile here).
    for flag in [
        &["--dry-run"][..],
        &["--bundle-seconds", "60"],
        &["--sbatch-arg=--partition=x"],
    ] {
        let said = &flag[0][..flag[0].find('=').unwrap_or(flag[0].len())];
        refused(
            &[&args[..], &[cache], flag].concat(),
            &[said, "--executor slurm", "nothing was run"],
        );
    }
    assert!(!std::path::Path::new(cache).exists(), "nothing computed");
    // A safety factor whose --time overflows what sbatch takes (the battery's r48b:
    // --time-factor 1e300 gave --time=18446744073709551615).
    refused(
        &[
            &args[..],
            &[
                cache,
                "--executor",
                "slurm",
                "--dry-run",
                "--time-factor",
                "1e300",
            ],
        ]
        .concat(),
        &["--time-factor", "from 1 to 100"],
    );
    assert!(!std::path::Path::new(cache).exists(), "nothing computed");
    // A file where the cache keeps a stage's folder: one error naming it, before anything is
    // computed (every artifact of the stage failed with "File exists" on its lock).
    let odd = dir.join("odd-cache");
    std::fs::create_dir_all(&odd).unwrap();
    std::fs::write(odd.join("observe"), "mine").unwrap();
    let odd = odd.to_str().unwrap();
    let out = dir.join("odd-out");
    refused(
        &[
            &args[..],
            &[odd, "--figure", "fig2", "--out", out.to_str().unwrap()],
        ]
        .concat(),
        &["odd-cache/observe", "a file where the cache keeps a folder"],
    );
    assert!(
        !std::path::Path::new(odd).join("generate").exists(),
        "nothing computed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
