//! The network directory format: determinism, byte-exact round trip, and the errors for
//! malformed files.

use mikado::network::generate::{generate, GenerateParams};
use mikado::network::io::{read_dir, write_dir, NetworkIoError, NetworkMeta};
use std::path::{Path, PathBuf};

fn small(seed: u64) -> GenerateParams {
    GenerateParams {
        width: 3.0,
        length: 1.0,
        density: 8.0,
        seed,
        midpoints: 1,
        merge_tolerance: 5e-5,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mikado-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn write(p: &GenerateParams, dir: &Path) {
    let (net, r) = generate(p).unwrap();
    write_dir(dir, &net, &NetworkMeta::new(p, &r, &net)).unwrap();
}

fn bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    [
        "network.toml",
        "network.sha256",
        "nodes.csv",
        "segments.csv",
        "bends.csv",
    ]
    .iter()
    .map(|n| (n.to_string(), std::fs::read(dir.join(n)).unwrap()))
    .collect()
}

#[test]
fn same_seed_same_bytes_other_seed_other_network() {
    let (a, b, c) = (scratch("det-a"), scratch("det-b"), scratch("det-c"));
    write(&small(7), &a);
    write(&small(7), &b);
    write(&small(8), &c);
    assert_eq!(bytes(&a), bytes(&b));
    assert_ne!(bytes(&a)[1], bytes(&c)[1]);
    // Pinned: a change to the draw order, the clipping, the pruning or the format changes this
    // digest. Update it only for an intended change of the model (and bump FORMAT_VERSION if
    // the files change meaning).
    let digest = read_dir(&a).unwrap().digest();
    assert_eq!(
        digest,
        "092b946dc39f748156d764611c506a5dca87e927c7138227e78a1849ea4310b8"
    );
}

#[test]
fn write_read_write_is_byte_identical() {
    let (a, b) = (scratch("rt-a"), scratch("rt-b"));
    let mut p = small(3);
    p.density = 30.0; // dense enough to merge anchors, so rest_angle is exercised
    write(&p, &a);
    let stored = read_dir(&a).unwrap();
    assert!(stored.meta.merges > 0);
    write_dir(&b, &stored.net, &stored.meta).unwrap();
    assert_eq!(bytes(&a), bytes(&b));
    assert_eq!(read_dir(&b).unwrap(), stored);
}

/// Replace line `line` (1-based) of `file` with `text`, keeping the hash table unchanged.
fn corrupt(src: &Path, name: &str, file: &str, line: usize, text: &str) -> PathBuf {
    let d = scratch(name);
    std::fs::create_dir_all(&d).unwrap();
    for (n, b) in bytes(src) {
        std::fs::write(d.join(n), b).unwrap();
    }
    let content = std::fs::read_to_string(d.join(file)).unwrap();
    let mut lines: Vec<String> = content.lines().map(String::from).collect();
    lines[line - 1] = text.to_string();
    std::fs::write(d.join(file), lines.join("\n") + "\n").unwrap();
    d
}

#[test]
fn malformed_files_are_rejected_with_file_line_and_expectation() {
    let good = scratch("good");
    write(&small(5), &good);
    let cases = [
        ("nodes.csv", 1, "id,x,role", "nodes.csv:1", "header"),
        ("nodes.csv", 3, "1,0.5,free", "nodes.csv:3", "columns"),
        (
            "nodes.csv",
            3,
            "1,abc,0.5,free",
            "nodes.csv:3",
            "expected a number",
        ),
        ("nodes.csv", 4, "2,NaN,0.5,free", "nodes.csv:4", "finite"),
        ("nodes.csv", 2, "0,0.5,0.5,floating", "nodes.csv:2", "role"),
        ("nodes.csv", 2, "0,9.5,0.5,free", "nodes.csv:2", "outside"),
        (
            "nodes.csv",
            2,
            "5,0.5,0.5,free",
            "nodes.csv:2",
            "expected node id 0",
        ),
        (
            "segments.csv",
            2,
            "0,0,999999,0,0.1",
            "segments.csv:2",
            "not a node id",
        ),
        ("segments.csv", 2, "0,0,1,2,0.1", "segments.csv:2", "shift"),
        (
            "segments.csv",
            2,
            "0,0,1,0,-0.1",
            "segments.csv:2",
            "rest_length > 0",
        ),
        (
            "bends.csv",
            2,
            "0,0,1,2,0,0,0.1,inf",
            "bends.csv:2",
            "finite",
        ),
    ];
    for (file, line, text, at, what) in cases {
        let d = corrupt(
            &good,
            &format!("bad-{file}-{line}-{what}"),
            file,
            line,
            text,
        );
        let err = read_dir(&d).expect_err(text).to_string();
        assert!(
            err.contains(at) && err.contains(what),
            "{text}: got `{err}`"
        );
    }
    // A valid but changed number: every line parses, the hash does not match.
    let d = scratch("bad-hash");
    std::fs::create_dir_all(&d).unwrap();
    for (n, b) in bytes(&good) {
        std::fs::write(d.join(n), b).unwrap();
    }
    let text = std::fs::read_to_string(d.join("segments.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    // (The filament number: a changed rest length is refused earlier, as inconsistent.)
    let changed = lines[1]
        .split_once(',')
        .map(|(f, rest)| format!("{},{rest}", f.parse::<u32>().unwrap() + 1000))
        .unwrap();
    lines[1] = &changed;
    std::fs::write(d.join("segments.csv"), lines.join("\n") + "\n").unwrap();
    match read_dir(&d) {
        Err(e @ NetworkIoError::Hash { .. }) => assert!(e.to_string().contains("segments.csv")),
        other => panic!("expected a hash error, got {other:?}"),
    }
    // Truncation.
    let text = std::fs::read_to_string(good.join("bends.csv")).unwrap();
    let d = scratch("bad-trunc");
    std::fs::create_dir_all(&d).unwrap();
    for (n, b) in bytes(&good) {
        std::fs::write(d.join(n), b).unwrap();
    }
    std::fs::write(d.join("bends.csv"), &text[..text.len() / 2]).unwrap();
    assert!(read_dir(&d).is_err());
    // Unknown key in network.toml.
    let meta = std::fs::read_to_string(good.join("network.toml")).unwrap();
    std::fs::write(d.join("network.toml"), format!("colour = 3\n{meta}")).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains("network.toml") && err.contains("colour"),
        "{err}"
    );
}

#[test]
fn inconsistent_networks_are_rejected_with_file_line_and_expectation() {
    let good = scratch("consistent");
    write(&small(5), &good);
    let line = |file: &str, n: usize| -> Vec<String> {
        let text = std::fs::read_to_string(good.join(file)).unwrap();
        text.lines()
            .nth(n - 1)
            .unwrap()
            .split(',')
            .map(String::from)
            .collect()
    };
    let seg = line("segments.csv", 2);
    let (a, b) = (seg[1].clone(), seg[2].clone());
    let ten_times = format!(
        "{},{a},{b},{},{}",
        seg[0],
        seg[3],
        10.0 * seg[4].parse::<f64>().unwrap()
    );
    let self_loop = format!("{},{a},{a},0,{}", seg[0], seg[4]);
    let bend = line("bends.csv", 2);
    // The bend's last node replaced by its first: no segment b -> a of that shift follows.
    let stray_bend = format!(
        "{},{},{},{},{},{},{},{}",
        bend[0], bend[1], bend[2], bend[1], bend[4], 1, bend[6], bend[7]
    );
    let with = |i: usize, v: String| {
        let mut b = bend.clone();
        b[i] = v;
        b.join(",")
    };
    let bend_long = with(6, format!("{}", 10.0 * bend[6].parse::<f64>().unwrap()));
    let bend_kinked = with(7, "1.0".into());
    // A plate's node relabelled free: it lies on the plate line but would not be held.
    let nodes = std::fs::read_to_string(good.join("nodes.csv")).unwrap();
    let (bottom_line, unheld) = nodes
        .lines()
        .enumerate()
        .find(|(_, l)| l.ends_with(",bottom"))
        .map(|(i, l)| (i + 1, l.replace(",bottom", ",free")))
        .unwrap();
    let at_bottom = format!("nodes.csv:{bottom_line}");
    let cases = [
        (
            "nodes.csv",
            bottom_line,
            unheld,
            at_bottom.as_str(),
            "must be that plate's",
        ),
        (
            "segments.csv",
            2,
            self_loop,
            "segments.csv:2",
            "found a = b",
        ),
        (
            "segments.csv",
            2,
            ten_times,
            "segments.csv:2",
            "stress-free",
        ),
        (
            "segments.csv",
            3,
            seg.join(","),
            "segments.csv:3",
            "already on line 2",
        ),
        ("bends.csv", 2, stray_bend, "bends.csv:2", "no segment"),
        // Derived columns against the geometry they come from.
        (
            "bends.csv",
            2,
            bend_long,
            "bends.csv:2",
            "mean of its two segments",
        ),
        (
            "bends.csv",
            2,
            bend_kinked,
            "bends.csv:2",
            "free of bending stress",
        ),
    ];
    for (file, n, text, at, what) in cases {
        let d = corrupt(
            &good,
            &format!("inconsistent-{file}-{n}-{what}"),
            file,
            n,
            &text,
        );
        let err = read_dir(&d).expect_err(&text).to_string();
        assert!(
            err.contains(at) && err.contains(what),
            "{text}: got `{err}`"
        );
    }
    // network.toml edited: a width that is not the plate separation, an l_c that is not
    // L / (L/l_c).
    let meta = std::fs::read_to_string(good.join("network.toml")).unwrap();
    for (from, to, what) in [
        ("width = 3.0", "width = 3.5", "network.toml's width"),
        ("l_c = ", "l_c = 1", "l_c"),
    ] {
        assert!(meta.contains(from), "{from}");
        let d = corrupt(
            &good,
            &format!("meta-{what}"),
            "nodes.csv",
            1,
            "id,x,y,role",
        );
        std::fs::write(d.join("network.toml"), meta.replacen(from, to, 1)).unwrap();
        let err = read_dir(&d).unwrap_err().to_string();
        assert!(err.contains(what), "{to}: {err}");
    }
    // A network with no free node (both ends of its one segment on the plates).
    let stored = read_dir(&good).unwrap();
    let mut net = stored.net.clone();
    let w = net.width;
    net.nodes = vec![
        mikado::network::Node {
            pos: mikado::geom::Vec2::new(0.5, 0.0),
            role: mikado::network::Role::Bottom,
        },
        mikado::network::Node {
            pos: mikado::geom::Vec2::new(0.5, w),
            role: mikado::network::Role::Top,
        },
    ];
    net.segments = vec![mikado::network::Segment {
        filament: 0,
        a: 0,
        b: 1,
        shift: 0,
        rest_length: w,
    }];
    net.bends.clear();
    let mut meta = stored.meta.clone();
    (meta.nodes, meta.segments, meta.bends) = (2, 1, 0);
    let d = scratch("no-free-node");
    write_dir(&d, &net, &meta).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains("nodes.csv") && err.contains("no free node"),
        "{err}"
    );
}

#[test]
fn network_toml_is_covered_by_a_hash_beside_it_or_by_the_cache_manifest() {
    let good = scratch("sealed");
    write(&small(5), &good);
    let copy = |name: &str| {
        let d = scratch(name);
        std::fs::create_dir_all(&d).unwrap();
        for (n, b) in bytes(&good) {
            std::fs::write(d.join(n), b).unwrap();
        }
        d
    };
    let meta = std::fs::read_to_string(good.join("network.toml")).unwrap();
    assert!(meta.contains("seed = 5"), "{meta}");
    // Provenance edited (every value still valid): refused by network.sha256.
    let d = copy("sealed-seed");
    std::fs::write(
        d.join("network.toml"),
        meta.replacen("seed = 5", "seed = 42", 1),
    )
    .unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains("network.toml") && err.contains("network.sha256") && err.contains("changed"),
        "{err}"
    );
    // Sealed again by hand with `sha256sum network.toml > network.sha256`: accepted, in
    // text and binary mode; another file's line, or no hash, refused saying what is expected.
    std::fs::write(d.join("network.toml"), &meta).unwrap();
    let sum = mikado::hash::sha256_hex(meta.as_bytes());
    for line in [
        format!("{sum}  network.toml\n"),
        format!("{sum} *network.toml\n"),
        format!("{}\n", sum.to_uppercase()),
    ] {
        std::fs::write(d.join("network.sha256"), &line).unwrap();
        assert_eq!(read_dir(&d).unwrap(), read_dir(&good).unwrap(), "{line}");
    }
    for line in [
        format!("{sum}  nodes.csv\n"),
        "not a hash\n".to_string(),
        String::new(),
    ] {
        std::fs::write(d.join("network.sha256"), &line).unwrap();
        let err = read_dir(&d).unwrap_err().to_string();
        assert!(
            err.contains("network.sha256") && err.contains("64 hex digits"),
            "{line}: {err}"
        );
    }
    // No hash at all: refused, saying what was expected.
    std::fs::remove_file(d.join("network.sha256")).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(err.contains("no hash covers it"), "{err}");
    // In a cache, the artifact's manifest records network.toml's sha256 instead.
    let sha = mikado::hash::sha256_hex(meta.as_bytes());
    let manifest =
        |sha: &str| format!("stage = \"generate\"\n[outputs]\n\"network.toml\" = \"{sha}\"\n");
    std::fs::write(d.join("manifest.toml"), manifest(&sha)).unwrap();
    assert_eq!(read_dir(&d).unwrap(), read_dir(&good).unwrap());
    std::fs::write(d.join("manifest.toml"), manifest(&"0".repeat(64))).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(err.contains("manifest.toml says"), "{err}");
    // Its record of a CSV is network.toml's: the battery's edited nodes.csv entry (the CSV
    // itself unchanged) is refused, and the true one is accepted.
    let nodes = mikado::hash::sha256_hex(&std::fs::read(d.join("nodes.csv")).unwrap());
    for (entry, ok) in [(nodes.clone(), true), ("1".repeat(64), false)] {
        std::fs::write(
            d.join("manifest.toml"),
            format!("{}\"nodes.csv\" = \"{entry}\"\n", manifest(&sha)),
        )
        .unwrap();
        match read_dir(&d) {
            Ok(_) => assert!(ok, "an edited nodes.csv entry accepted"),
            Err(e) => {
                let e = e.to_string();
                assert!(!ok, "{e}");
                assert!(
                    e.contains("manifest.toml") && e.contains("nodes.csv") && e.contains("edited"),
                    "{e}"
                );
            }
        }
    }
    std::fs::write(d.join("manifest.toml"), "stage = \"generate\"\n").unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains("manifest.toml") && err.contains("outputs"),
        "{err}"
    );
}

#[test]
fn a_free_node_on_no_segment_and_a_network_no_plate_holds_are_refused() {
    // Every hash updated, so that only the geometry can refuse it: a free node no segment
    // touches has no stiffness (it panicked Newton's Hessian assembly before).
    let d = scratch("isolated");
    write(&small(5), &d);
    let nodes = std::fs::read_to_string(d.join("nodes.csv")).unwrap();
    let n = nodes.lines().count() - 1;
    let edited = format!("{nodes}{n},0.5,0.5,free\n");
    std::fs::write(d.join("nodes.csv"), &edited).unwrap();
    let sha = |t: &str| mikado::hash::sha256_hex(t.as_bytes());
    let meta = std::fs::read_to_string(d.join("network.toml"))
        .unwrap()
        .replace(&sha(&nodes), &sha(&edited));
    std::fs::write(d.join("network.toml"), &meta).unwrap();
    std::fs::write(d.join("network.sha256"), sha(&meta)).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains(&format!("nodes.csv:{}", n + 2)) && err.contains("on no segment"),
        "{err}"
    );
    // Every top-plate node relabelled free: nothing would hold the network at the top; the
    // first such node is refused at its line, a free node lying on the plate.
    let unheld = nodes.replace(",top", ",free");
    let first_top = nodes.lines().position(|l| l.ends_with(",top")).unwrap() + 1;
    std::fs::write(d.join("nodes.csv"), &unheld).unwrap();
    let meta = meta.replace(&sha(&edited), &sha(&unheld));
    std::fs::write(d.join("network.toml"), &meta).unwrap();
    std::fs::write(d.join("network.sha256"), sha(&meta)).unwrap();
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains(&format!("nodes.csv:{first_top}")) && err.contains("must be that plate's"),
        "{err}"
    );
}

/// `file` of network `d` replaced by `text`, with its hash, its row count (`key` of
/// network.toml, when given) and the metadata's hash updated: only the geometry can refuse it.
fn tamper(d: &Path, file: &str, text: &str, count: Option<(&str, i64)>) {
    let sha = |t: &str| mikado::hash::sha256_hex(t.as_bytes());
    let old = std::fs::read_to_string(d.join(file)).unwrap();
    let mut meta = std::fs::read_to_string(d.join("network.toml"))
        .unwrap()
        .replace(&sha(&old), &sha(text));
    if let Some((key, by)) = count {
        let line = meta
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap();
        let n: i64 = line.split(" = ").nth(1).unwrap().parse().unwrap();
        meta = meta.replace(line, &format!("{key} = {}", n + by));
    }
    std::fs::write(d.join(file), text).unwrap();
    std::fs::write(d.join("network.toml"), &meta).unwrap();
    std::fs::write(d.join("network.sha256"), sha(&meta)).unwrap();
}

/// The battery's acceptances: a bend row duplicated or deleted (counts and hashes updated)
/// changed sigma_S, and `midpoints = 3` in a 1-midpoint network's metadata was believed.
#[test]
fn a_duplicated_or_deleted_bend_and_a_false_midpoint_count_are_refused() {
    let good = scratch("joints");
    write(&small(5), &good);
    assert!(read_dir(&good).is_ok());
    let bends = std::fs::read_to_string(good.join("bends.csv")).unwrap();
    let rows: Vec<&str> = bends.lines().collect();
    let case = |name: &str| {
        let d = scratch(name);
        std::fs::create_dir_all(&d).unwrap();
        for f in [
            "network.toml",
            "network.sha256",
            "nodes.csv",
            "segments.csv",
            "bends.csv",
        ] {
            std::fs::copy(good.join(f), d.join(f)).unwrap();
        }
        d
    };

    let d = case("bend-twice");
    let twice = format!("{bends}{}\n", rows[3]);
    tamper(&d, "bends.csv", &twice, Some(("bends", 1)));
    let err = read_dir(&d).unwrap_err().to_string();
    assert!(
        err.contains(&format!("bends.csv:{}", rows.len() + 1)) && err.contains("already on line 4"),
        "{err}"
    );

    let d = case("bend-gone");
    let gone: String = rows
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 3)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    tamper(&d, "bends.csv", &gone, Some(("bends", -1)));
    let err = read_dir(&d).unwrap_err().to_string();
    let f: Vec<&str> = rows[3].split(',').collect();
    assert!(
        err.contains(&format!("filament {} meet at node {}", f[0], f[2]))
            && err.contains("no bend"),
        "{err}"
    );

    for m in [0, 2, 3] {
        let d = case(&format!("midpoints-{m}"));
        let meta = std::fs::read_to_string(d.join("network.toml"))
            .unwrap()
            .replace("midpoints = 1\n", &format!("midpoints = {m}\n"));
        std::fs::write(d.join("network.toml"), &meta).unwrap();
        std::fs::write(
            d.join("network.sha256"),
            mikado::hash::sha256_hex(meta.as_bytes()),
        )
        .unwrap();
        let err = read_dir(&d).unwrap_err().to_string();
        assert!(
            err.contains("network.toml") && err.contains(&format!("`midpoints` = {m}")),
            "{err}"
        );
    }
}

/// The battery's acceptances of edited counts in network.toml (hash updated): the crosslinks
/// and the filaments kept are what the segments show, and the filaments deposited are those
/// kept and removed; each edit is refused naming the key. (The seed and the merge tolerance
/// say how the network was made and cannot be checked without generating it again.)
#[test]
fn counts_of_network_toml_that_the_segments_contradict_are_refused() {
    let good = scratch("counts");
    write(&small(5), &good);
    let text = std::fs::read_to_string(good.join("network.toml")).unwrap();
    let value = |key: &str| -> u64 {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap();
        line.split(" = ").nth(1).unwrap().parse().unwrap()
    };
    assert!(read_dir(&good).is_ok());
    // The network's CSVs with `meta` for its network.toml (its hash updated): the error.
    let read_with = |name: &str, meta: &str| -> String {
        assert_ne!(meta, text, "{name}");
        let d = scratch(&format!("counts-{name}"));
        std::fs::create_dir_all(&d).unwrap();
        for f in ["nodes.csv", "segments.csv", "bends.csv"] {
            std::fs::copy(good.join(f), d.join(f)).unwrap();
        }
        std::fs::write(d.join("network.toml"), meta).unwrap();
        std::fs::write(
            d.join("network.sha256"),
            mikado::hash::sha256_hex(meta.as_bytes()),
        )
        .unwrap();
        read_dir(&d).unwrap_err().to_string()
    };
    for key in ["crosslinks", "filaments_kept", "filaments_deposited"] {
        let was = value(key);
        let meta = text.replace(
            &format!("\n{key} = {was}\n"),
            &format!("\n{key} = {}\n", was + 1),
        );
        let err = read_with(key, &meta);
        assert!(
            err.contains("network.toml") && err.contains(&format!("`{key}` = {}", was + 1)),
            "{key}: {err}"
        );
    }
    // The battery of 2026-12-24: `shortest_segment` edited (hash updated) is the segments'
    // shortest rest length, exactly.
    let line = text
        .lines()
        .find(|l| l.starts_with("shortest_segment = "))
        .unwrap();
    let err = read_with("shortest", &text.replace(line, "shortest_segment = 0.1"));
    assert!(
        err.contains("network.toml") && err.contains("`shortest_segment` = 1e-1"),
        "{err}"
    );
    // What no CSV can tell (the battery's last acceptances): the seed, the crossings and
    // merges counted, the merge tolerance. Generating again from the record tells them:
    // the untouched network regenerates, each edit (its hash updated) does not.
    read_dir(&good).unwrap().check_regenerates(&good).unwrap();
    let line_of = |key: &str| {
        text.lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap()
            .to_string()
    };
    for (key, value) in [
        ("seed", "2"),
        ("crossings", "999"),
        ("merges", "3"),
        ("merge_tolerance", "0.001"),
    ] {
        let meta = text.replace(&line_of(key), &format!("{key} = {value}"));
        assert_ne!(meta, text, "{key}");
        let d = scratch(&format!("regen-{key}"));
        std::fs::create_dir_all(&d).unwrap();
        for f in ["nodes.csv", "segments.csv", "bends.csv"] {
            std::fs::copy(good.join(f), d.join(f)).unwrap();
        }
        std::fs::write(d.join("network.toml"), &meta).unwrap();
        std::fs::write(
            d.join("network.sha256"),
            mikado::hash::sha256_hex(meta.as_bytes()),
        )
        .unwrap();
        let stored = read_dir(&d).unwrap();
        let err = stored.check_regenerates(&d).unwrap_err().to_string();
        assert!(
            err.contains("network.toml") && err.contains("generating again with its own record"),
            "{key}: {err}"
        );
    }
    // Two segment rows swapped (hashes updated): the same network to every check that reads
    // it, but not the bytes generating writes; the row is named.
    let d = scratch("regen-swapped");
    std::fs::create_dir_all(&d).unwrap();
    for f in ["nodes.csv", "bends.csv"] {
        std::fs::copy(good.join(f), d.join(f)).unwrap();
    }
    let segs = std::fs::read_to_string(good.join("segments.csv")).unwrap();
    let mut lines: Vec<&str> = segs.lines().collect();
    lines.swap(3, 4);
    let swapped = lines.join("\n") + "\n";
    std::fs::write(d.join("segments.csv"), &swapped).unwrap();
    let meta = text.replace(
        &mikado::hash::sha256_hex(segs.as_bytes()),
        &mikado::hash::sha256_hex(swapped.as_bytes()),
    );
    assert_ne!(meta, text);
    std::fs::write(d.join("network.toml"), &meta).unwrap();
    std::fs::write(
        d.join("network.sha256"),
        mikado::hash::sha256_hex(meta.as_bytes()),
    )
    .unwrap();
    let err = read_dir(&d)
        .unwrap()
        .check_regenerates(&d)
        .unwrap_err()
        .to_string();
    assert!(err.contains("segments.csv line 4"), "{err}");
}
