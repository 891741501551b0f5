//! The library's modules form layers: ARCHITECTURE.md lists them bottom to top, and no
//! module imports one listed above it; no two sibling files import each other. Read from the
//! `crate::` and `super::` paths of the sources (test code excluded).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const LAYERS_LINE: &str = "Layers, bottom to top:";

/// The layer list of ARCHITECTURE.md: the backticked names on its `Layers` line.
fn layers() -> Vec<String> {
    let text = std::fs::read_to_string("ARCHITECTURE.md").unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with(LAYERS_LINE))
        .unwrap_or_else(|| panic!("ARCHITECTURE.md has no line starting {LAYERS_LINE:?}"));
    // The list ends at the first parenthesis.
    let list = &line[..line.find(" (").unwrap_or(line.len())];
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(String::from)
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path: src/network/generate.rs -> ["network", "generate"], mod.rs -> its folder.
fn module_of(p: &Path) -> Vec<String> {
    let rel = p.strip_prefix("src").unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    parts
}

/// The source without its test code (files of tests, everything from `#[cfg(test)]` on)
/// and without comment lines.
fn library_code(p: &Path) -> Option<String> {
    let name = p.file_name()?.to_string_lossy();
    if name.ends_with("tests.rs") {
        return None;
    }
    let text = std::fs::read_to_string(p).ok()?;
    let code = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => &text,
    };
    // Comments (doc links name modules too) are not imports.
    let lines = code.lines().filter(|l| !l.trim_start().starts_with("//"));
    Some(lines.collect::<Vec<_>>().join("\n"))
}

/// The paths a file names: `crate::a::b` and `super::x` (resolved against its module).
fn named_paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    // `super` is the parent of the file's module (of the folder, for a mod.rs).
    let parent = module[..module.len().saturating_sub(1)].to_vec();
    for (prefix, base) in [("crate::", Vec::new()), ("super::", parent)] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            // `crate::{a::X, b}` names a and b.
            if let Some(inner) = rest.strip_prefix('{') {
                let body = &inner[..inner.find('}').unwrap_or(inner.len())];
                for item in body.split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != "self" {
                        let mut full = base.clone();
                        full.push(name);
                        out.push(full);
                    }
                }
                continue;
            }
            let path: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let mut full = base.clone();
            full.extend(path.split("::").filter(|s| !s.is_empty()).map(String::from));
            out.push(full);
        }
    }
    out
}

#[test]
fn no_module_imports_one_above_it_in_the_architecture_list() {
    let layers = layers();
    assert!(layers.len() >= 8, "layers: {layers:?}");
    let rank: BTreeMap<&str, usize> = layers
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    let mut listed = BTreeSet::new();
    let mut wrong = Vec::new();
    for f in &files {
        let module = module_of(f);
        let Some(top) = module.first() else { continue };
        let Some(&own) = rank.get(top.as_str()) else {
            // The binary (main.rs, cli/) sits above the library.
            assert!(
                top == "main" || top == "cli",
                "{} is in no layer",
                f.display()
            );
            continue;
        };
        listed.insert(top.clone());
        let Some(code) = library_code(f) else {
            continue;
        };
        for path in named_paths(&code, &module) {
            let Some(target) = path.first() else { continue };
            if let Some(&r) = rank.get(target.as_str()) {
                if r > own {
                    wrong.push(format!("{} uses {}", f.display(), path.join("::")));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
    // Every layer listed is a module, so the list cannot drift from the tree.
    for l in &layers {
        assert!(
            listed.contains(l),
            "ARCHITECTURE.md lists `{l}`, no such module"
        );
    }
}

#[test]
fn no_two_sibling_files_import_each_other() {
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f)).collect();
    let mut edges: BTreeSet<(Vec<String>, Vec<String>)> = BTreeSet::new();
    for f in &files {
        let module = module_of(f);
        let Some(code) = library_code(f) else {
            continue;
        };
        for path in named_paths(&code, &module) {
            // The longest prefix that is a file of its own.
            let target = (1..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p));
            if let Some(t) = target {
                if t != module {
                    edges.insert((module.clone(), t));
                }
            }
        }
    }
    let parent = |a: &Vec<String>, b: &Vec<String>| b.len() > a.len() && b.starts_with(a);
    let cycles: Vec<String> = edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .filter(|(a, b)| !parent(a, b) && !parent(b, a))
        .map(|(a, b)| format!("{} <-> {}", a.join("::"), b.join("::")))
        .collect();
    assert!(
        cycles.is_empty(),
        "files that import each other:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_library_knows_nothing_of_the_command_line() {
    // clap and anyhow live in the binary (main.rs, cli/) only; the library's errors are
    // typed.
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    let mut found = Vec::new();
    for f in &files {
        let top = module_of(f);
        if top.first().is_some_and(|t| t == "main" || t == "cli") {
            continue;
        }
        let Some(code) = library_code(f) else {
            continue;
        };
        for word in ["clap::", "anyhow"] {
            if code.contains(word) {
                found.push(format!("{} uses {word}", f.display()));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}
