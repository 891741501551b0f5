//! The library's modules form layers: ARCHITECTURE.md lists them bottom to top (and lib.rs
//! gives the same list), no module imports one listed above it, and no two sibling files
//! import each other. Read from the `crate::` and `super::` paths of every source file,
//! whole: test modules and test files included (a test module may import what its parent
//! may), comments and string literals left out. A parent and its child may use each other
//! (the parent's types are the folder's vocabulary, its re-exports the children's); such
//! circles are counted, and the count ARCHITECTURE.md declares is a bound. The checks are
//! functions of a source tree, and the last tests prove they can fail: an upward import
//! injected into a copy of `src/`, at the top of a file or after its test module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const LAYERS_LINE: &str = "Layers, bottom to top:";
const CIRCLES_LINE: &str = "Parent/child circles:";

/// The backticked names after `marker` in `text`, to the first parenthesis (the list may
/// run over several lines, of a doc comment too).
fn listed_after(text: &str, marker: &str, file: &str) -> Vec<String> {
    let joined: String = text
        .lines()
        .map(|l| l.trim_start_matches("//!").trim())
        .collect::<Vec<_>>()
        .join(" ");
    let start = joined
        .find(marker)
        .unwrap_or_else(|| panic!("{file} has no {marker:?}"));
    let list = &joined[start..];
    let list = &list[..list.find(" (").unwrap_or(list.len())];
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(String::from)
        .collect()
}

/// The layer list of ARCHITECTURE.md.
fn layers() -> Vec<String> {
    let text = std::fs::read_to_string("ARCHITECTURE.md").unwrap();
    listed_after(&text, LAYERS_LINE, "ARCHITECTURE.md")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path under `root`: network/generate.rs -> ["network", "generate"],
/// mod.rs -> its folder; a test file `X_tests.rs` beside `X.rs` is the test module of X
/// (X declares it by `#[path]`): ["network", "generate", "tests"].
fn module_of(root: &Path, p: &Path) -> Vec<String> {
    let rel = p.strip_prefix(root).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    if let Some(owner) = parts.last().and_then(|l| l.strip_suffix("_tests")) {
        if p.with_file_name(format!("{owner}.rs")).exists() {
            let owner = owner.to_string();
            parts.pop();
            parts.push(owner);
            parts.push("tests".into());
        }
    }
    parts
}

/// The source with comments and the contents of string and character literals blanked
/// (doc links and messages name modules too, and are not imports).
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c == b'r' && matches!(b.get(i + 1), Some(b'#') | Some(b'"')) {
            // A raw string r#"..."#: skip to the quote and as many hashes.
            let mut j = i + 1;
            while b.get(j) == Some(&b'#') {
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push('r');
                i += 1;
                continue;
            }
            let hashes = j - i - 1;
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            let start = j + 1;
            let end = b[start..]
                .windows(close.len())
                .position(|w| w == close.as_slice())
                .map_or(b.len(), |k| start + k + close.len());
            out.push_str("\"\"");
            i = end;
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == b'\'' {
            // A character literal ('x', '\n', '\''), else a lifetime.
            let lit = if b.get(i + 1) == Some(&b'\\') {
                b[i + 2..]
                    .iter()
                    .position(|&x| x == b'\'')
                    .map(|k| i + 2 + k + 1)
            } else {
                let ch_len = text[i + 1..].chars().next().map_or(1, char::len_utf8);
                (b.get(i + 1 + ch_len) == Some(&b'\'')).then_some(i + 2 + ch_len)
            };
            match lit {
                Some(end) => {
                    out.push_str("' '");
                    i = end;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            let ch = text[i..].chars().next().unwrap();
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

/// The byte ranges of a file's inline modules (`mod tests { ... }`), in code without comments
/// or strings: inside one, `super` is the file's own module.
fn inline_modules(code: &str) -> Vec<(usize, usize)> {
    let b = code.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find("mod ") {
        let at = from + k;
        from = at + 4;
        if at > 0 && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_') {
            continue;
        }
        let name_end = at
            + 4
            + code[at + 4..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(code.len() - at - 4);
        let after = code[name_end..].trim_start();
        if !after.starts_with('{') {
            continue;
        }
        let open = code.len() - after.len();
        let mut depth = 0usize;
        let mut end = code.len();
        for (j, &c) in b.iter().enumerate().skip(open) {
            match c {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = j;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push((open, end));
    }
    out
}

/// The paths a file names: `crate::a::b` and `super::x` (resolved against its module).
fn named_paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    // `super` is the parent of the file's module (of the folder, for a mod.rs), or, inside
    // an inline module (a test module), the file's own.
    let parent = module[..module.len().saturating_sub(1)].to_vec();
    let inline = inline_modules(code);
    for (prefix, outer) in [("crate::", Vec::new()), ("super::", parent)] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let at = code.len() - rest.len() + i;
            let base = if prefix == "super::" && inline.iter().any(|&(a, b)| a < at && at < b) {
                module.to_vec()
            } else {
                outer.clone()
            };
            let before = code[..at].chars().last();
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
            // Each further leading `super` (`super::super::x`) is one module up.
            let mut full = base.clone();
            let mut segments = path.split("::").filter(|s| !s.is_empty()).peekable();
            while segments.next_if_eq(&"super").is_some() {
                full.pop();
            }
            full.extend(segments.map(String::from));
            out.push(full);
        }
    }
    out
}

/// One source file: its module and the paths it names.
struct Source {
    file: PathBuf,
    module: Vec<String>,
    paths: Vec<Vec<String>>,
    /// The code, comments and literals blanked.
    code: String,
}

/// Whether `code` names `name::` as a path of its own (not the tail of another path).
fn names_child(code: &str, name: &str) -> bool {
    let pat = format!("{name}::");
    code.match_indices(&pat).any(|(i, _)| {
        let before = code[..i].chars().last();
        !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
    })
}

fn sources(root: &Path) -> Vec<Source> {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    files
        .into_iter()
        .map(|f| {
            let module = module_of(root, &f);
            let code = code_only(&std::fs::read_to_string(&f).unwrap());
            let paths = named_paths(&code, &module);
            Source {
                file: f,
                module,
                paths,
                code,
            }
        })
        .collect()
}

/// Every import of a module listed above the importing one, and the layers that are no
/// module of `root`.
fn upward_imports(root: &Path, layers: &[String]) -> (Vec<String>, Vec<String>) {
    let rank: BTreeMap<&str, usize> = layers
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let mut listed = BTreeSet::new();
    let mut wrong = Vec::new();
    for s in sources(root) {
        let Some(top) = s.module.first() else {
            continue;
        };
        let Some(&own) = rank.get(top.as_str()) else {
            // The binary (main.rs, cli/) sits above the library.
            assert!(
                top == "main" || top == "cli",
                "{} is in no layer",
                s.file.display()
            );
            continue;
        };
        listed.insert(top.clone());
        for path in &s.paths {
            let Some(target) = path.first() else { continue };
            if let Some(&r) = rank.get(target.as_str()) {
                if r > own {
                    wrong.push(format!("{} uses {}", s.file.display(), path.join("::")));
                }
            }
        }
    }
    let missing = layers
        .iter()
        .filter(|l| !listed.contains(*l))
        .cloned()
        .collect();
    (wrong, missing)
}

/// Pairs of files that import each other: (siblings, parent and child).
fn circles(root: &Path) -> (Vec<String>, Vec<String>) {
    let all = sources(root);
    let modules: BTreeSet<Vec<String>> = all.iter().map(|s| s.module.clone()).collect();
    let mut edges: BTreeSet<(Vec<String>, Vec<String>)> = BTreeSet::new();
    for s in &all {
        for path in &s.paths {
            // The longest prefix that is a file of its own.
            let target = (1..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p));
            if let Some(t) = target {
                if t != s.module {
                    edges.insert((s.module.clone(), t));
                }
            }
        }
        // A parent names its children by their own names (`use data::*`, `claims::x`).
        for m in &modules {
            let child = m.len() == s.module.len() + 1 && m.starts_with(&s.module);
            if child && names_child(&s.code, m.last().unwrap()) {
                edges.insert((s.module.clone(), m.clone()));
            }
        }
    }
    let parent = |a: &Vec<String>, b: &Vec<String>| b.len() > a.len() && b.starts_with(a);
    let (mut siblings, mut family) = (Vec::new(), Vec::new());
    for (a, b) in &edges {
        if a < b && edges.contains(&(b.clone(), a.clone())) {
            let pair = format!("{} <-> {}", a.join("::"), b.join("::"));
            if parent(a, b) || parent(b, a) {
                family.push(pair);
            } else {
                siblings.push(pair);
            }
        }
    }
    (siblings, family)
}

#[test]
fn no_module_imports_one_above_it_in_the_architecture_list() {
    let layers = layers();
    assert!(layers.len() >= 8, "layers: {layers:?}");
    let (wrong, missing) = upward_imports(Path::new("src"), &layers);
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
    // Every layer listed is a module, so the list cannot drift from the tree.
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md lists {missing:?}: no such module"
    );
}

#[test]
fn lib_rs_gives_the_layers_of_architecture_md() {
    let lib = std::fs::read_to_string("src/lib.rs").unwrap();
    assert_eq!(listed_after(&lib, LAYERS_LINE, "src/lib.rs"), layers());
}

#[test]
fn no_two_sibling_files_import_each_other_and_parent_child_circles_are_bounded() {
    let (siblings, family) = circles(Path::new("src"));
    assert!(
        siblings.is_empty(),
        "files that import each other:\n{}",
        siblings.join("\n")
    );
    let text = std::fs::read_to_string("ARCHITECTURE.md").unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with(CIRCLES_LINE))
        .expect("ARCHITECTURE.md declares its parent/child circles");
    let declared: usize = line[CIRCLES_LINE.len()..]
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .expect("a count after the marker");
    assert!(
        family.len() <= declared,
        "{} parent/child circles, ARCHITECTURE.md declares at most {declared}:\n{}",
        family.len(),
        family.join("\n")
    );
}

#[test]
fn the_library_knows_nothing_of_the_command_line() {
    // clap and anyhow live in the binary (main.rs, cli/) only; the library's errors are
    // typed.
    let mut found = Vec::new();
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    for f in &files {
        let top = module_of(Path::new("src"), f);
        if top.first().is_some_and(|t| t == "main" || t == "cli") {
            continue;
        }
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        for word in ["clap::", "anyhow"] {
            if code.contains(word) {
                found.push(format!("{} uses {word}", f.display()));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// A copy of `src/` in a scratch directory, with `edit` applied to one file.
fn tree_with(name: &str, file: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let root = std::env::temp_dir().join(format!("mikado-layers-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    for f in files {
        let to = root.join(f.strip_prefix("src").unwrap());
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        let text = std::fs::read_to_string(&f).unwrap();
        let text = if f == Path::new("src").join(file) {
            edit(&text)
        } else {
            text
        };
        std::fs::write(&to, text).unwrap();
    }
    root
}

#[test]
fn an_upward_import_anywhere_in_a_lower_file_fails_the_check() {
    let layers = layers();
    // At the top of the lowest layer.
    let top = tree_with("top", "geom.rs", |t| {
        format!("use crate::pipeline::plan::Plan;\n{t}")
    });
    // After the test module of a file whose test module comes before its last items.
    let late = tree_with("late", "network/generate/mod.rs", |t| {
        format!("{t}\nfn late() {{ let _ = crate::scene::names(); }}\n")
    });
    // Inside a test file.
    let test = tree_with("test", "network/generate/tests.rs", |t| {
        format!("{t}\nuse crate::verify::Verdict;\n")
    });
    for (root, file, path) in [
        (&top, "geom.rs", "pipeline::plan::Plan"),
        (&late, "generate/mod.rs", "scene::names"),
        (&test, "generate/tests.rs", "verify::Verdict"),
    ] {
        let (wrong, _) = upward_imports(root, &layers);
        let _ = std::fs::remove_dir_all(root);
        let expected = format!("{file} uses {path}");
        assert!(
            wrong.iter().any(|w| w.ends_with(&expected)),
            "{expected} not found: {wrong:?}"
        );
    }
    // A comment or a string naming a higher module is no import.
    let quiet = tree_with("quiet", "geom.rs", |t| {
        format!("// crate::pipeline::plan\nconst _S: &str = \"crate::pipeline\";\n{t}")
    });
    assert!(upward_imports(&quiet, &layers).0.is_empty());
    let _ = std::fs::remove_dir_all(&quiet);
}

#[test]
fn two_siblings_importing_each_other_fail_the_check() {
    // verify::claims::revised imports verify::claims::onset; make onset import revised.
    let root = tree_with("siblings", "verify/claims/onset.rs", |t| {
        format!("{t}\nuse super::revised::weighted_slope;\n")
    });
    let (siblings, _) = circles(&root);
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        siblings
            .iter()
            .any(|c| c == "verify::claims::onset <-> verify::claims::revised"),
        "{siblings:?}"
    );
}

/// Inside an inline module (a file's test module), `super` is the file's own module, not its
/// parent: a test module's `use super::*` imports nothing from the folder.
#[test]
fn super_inside_a_test_module_is_the_file_itself() {
    let module: Vec<String> = ["pipeline", "audit", "diff"].map(String::from).to_vec();
    let code = "use super::published::x;\nfn f() {}\n#[cfg(test)]\nmod tests {\n    use super::*;\n    fn g() { let _ = super::f(); }\n}\n";
    let paths = named_paths(code, &module);
    let as_text: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        as_text,
        vec![
            "pipeline::audit::published::x",
            "pipeline::audit::diff",
            "pipeline::audit::diff::f"
        ]
    );
}

/// `super::super::x` is two modules up: in pipeline/runner/build.rs, pipeline's `x`, not a
/// path through `pipeline::runner` (which counted a circle of runner and each child).
#[test]
fn each_further_super_is_one_module_up() {
    let module: Vec<String> = ["pipeline", "runner", "build"].map(String::from).to_vec();
    let code = "use super::super::store::Manifest;
use super::queue::run_all;
fn f() { super::super::plan::g(); }
";
    let paths = named_paths(code, &module);
    let as_text: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        as_text,
        vec![
            "pipeline::store::Manifest",
            "pipeline::runner::queue::run_all",
            "pipeline::plan::g"
        ]
    );
}
