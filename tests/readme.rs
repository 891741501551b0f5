//! The README's generate, draw and shear examples run as written (only the box made
//! smaller, so that the test is fast): every file a later command reads is one an earlier
//! command wrote.

use std::path::Path;
use std::process::Command;

/// The README's example command lines (`cargo run --release -- ARGS`), in order.
fn readme_commands() -> Vec<Vec<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("README.md")).unwrap();
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix("cargo run --release -- "))
        .map(|args| {
            let args = args.split('#').next().unwrap();
            args.split_whitespace().map(String::from).collect()
        })
        .collect()
}

#[test]
fn the_readme_examples_run_as_written_at_a_small_size() {
    let cmds = readme_commands();
    let wanted = ["generate", "draw", "shear"];
    let examples: Vec<&Vec<String>> = cmds
        .iter()
        .filter(|c| wanted.contains(&c[0].as_str()))
        .collect();
    assert!(examples.len() >= 4, "{cmds:?}");
    let dir = std::env::temp_dir().join(format!("mikado-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for c in examples {
        let mut args = c.clone();
        // W = 2 instead of 7: the same commands in a second.
        if let Some(i) = args.iter().position(|a| a == "--width") {
            args[i + 1] = "2".into();
        }
        let out = Command::new(env!("CARGO_BIN_EXE_mikado"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "mikado {}: {}{}",
            args.join(" "),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        // The step a saved state is announced at is the number in its file name.
        let log = String::from_utf8_lossy(&out.stderr).to_string()
            + &String::from_utf8_lossy(&out.stdout);
        let lines: Vec<&str> = log.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            if let Some(at) = l.find("state-") {
                let file_step: usize = l[at + 6..at + 9].parse().unwrap();
                let step_line = lines[..i]
                    .iter()
                    .rev()
                    .find(|p| p.contains("step "))
                    .unwrap();
                let n = step_line.split("step").nth(1).unwrap().trim_start();
                let printed: usize = n.split('/').next().unwrap().trim().parse().unwrap();
                assert_eq!(file_step, printed, "{step_line} / {l}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
