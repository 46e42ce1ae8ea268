#![allow(clippy::unwrap_used, clippy::panic)]
//! The crate's layout, as `docs/architecture.md` draws it: imports follow the data flow (no
//! circle between the crate's modules) and no source file grows past about 600 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module a file belongs to: `src/fit/search.rs` → `fit`; the shared numerics, which the
/// crate root re-exports, by their own names (`src/numerics/filter.rs` → `filter`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel: Vec<String> = file
        .strip_prefix(src)
        .ok()?
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match rel.as_slice() {
        [root] if root == "lib" => None,
        [n, sub, ..] if n == "numerics" => Some(sub.clone()),
        [first, ..] => Some(first.clone()),
        [] => None,
    }
}

/// The crate modules a file's code names (`crate::fit::…`, `use crate::{a, b}`), comments
/// and doc links left out.
fn imports(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                group.split(['}', ',']).map(str::trim).collect()
            } else {
                vec![rest]
            };
            for n in names {
                let name: String = n
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() && name.chars().next().is_some_and(char::is_lowercase) {
                    out.insert(name);
                }
            }
        }
    }
    out
}

/// A file of a module's unit tests (`tests.rs`, or `X_tests.rs` beside `X.rs`, which `X`
/// includes under `#[cfg(test)]`).
fn is_unit_test_file(f: &Path) -> bool {
    f.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n == "tests.rs" || n.ends_with("_tests.rs"))
}

/// A source file's code, its unit tests (`#[cfg(test)]`, or with a feature) left out.
fn code_of(text: &str) -> &str {
    let end = ["#[cfg(test)]", "#[cfg(all(test"]
        .iter()
        .filter_map(|m| text.find(m))
        .min()
        .unwrap_or(text.len());
    &text[..end]
}

/// Each module's imports of the other modules of the crate whose sources are in `src`.
fn import_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    sources(src, &mut files);
    assert!(!files.is_empty(), "{}", src.display());
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let Some(m) = module_of(src, f) else {
            continue;
        };
        // Unit tests may use anything (the simulator, say): only the code counts.
        if is_unit_test_file(f) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        let code = code_of(&text);
        let deps = imports(code);
        let entry = graph.entry(m.clone()).or_default();
        entry.extend(deps.into_iter().filter(|d| *d != m && d != "numerics"));
    }
    let modules: BTreeSet<String> = graph.keys().cloned().collect();
    for deps in graph.values_mut() {
        deps.retain(|d| modules.contains(d));
    }
    graph
}

/// A circle of imports in `graph`, if there is one (the path to a back edge).
fn circle_in(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match state.get(m) {
            Some(2) => return None,
            Some(1) => {
                let start = path.iter().position(|p| p == m).unwrap_or(0);
                let mut circle = path[start..].to_vec();
                circle.push(m.to_string());
                return Some(circle);
            }
            _ => {}
        }
        state.insert(m.to_string(), 1);
        path.push(m.to_string());
        for d in graph.get(m).into_iter().flatten() {
            if let Some(c) = visit(d, graph, state, path) {
                return Some(c);
            }
        }
        path.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    graph
        .keys()
        .find_map(|m| visit(m, graph, &mut state, &mut Vec::new()))
}

#[test]
fn the_cli_and_the_binding_import_without_a_circle() {
    for dir in ["../gaitcal-cli/src", "../../python/src"] {
        let graph = import_graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join(dir));
        if let Some(circle) = circle_in(&graph) {
            panic!("{dir}: import circle: {}", circle.join(" → "));
        }
    }
}

#[test]
fn the_circle_finder_finds_one() {
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(m, d)| (m.to_string(), d.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(circle_in(&graph).unwrap(), ["a", "b", "c", "a"]);
}

/// The shared numerics reach each other as siblings (`super::stats`), never back up through
/// the crate root's re-exports.
#[test]
fn the_numerics_reach_their_siblings_directly() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src.join("numerics"), &mut files);
    let siblings = [
        "filter",
        "impact",
        "optimize",
        "segment",
        "sensitivity",
        "stats",
        "strapdown",
        "strapdown3d",
        "zupt",
    ];
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for d in imports(&text) {
            assert!(
                !siblings.contains(&d.as_str()),
                "{}: reaches the sibling {d} through the crate root",
                f.display()
            );
        }
    }
}

#[test]
fn imports_follow_the_data_flow_without_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let graph = import_graph(&src);
    if let Some(circle) = circle_in(&graph) {
        panic!("import circle: {}", circle.join(" → "));
    }
    // The shared numerics sit beneath both wings: they import neither.
    for shared in [
        "filter",
        "segment",
        "strapdown",
        "strapdown3d",
        "optimize",
        "stats",
        "sensitivity",
    ] {
        let deps = &graph[shared];
        for wing in [
            "trial",
            "fit",
            "recording",
            "strides",
            "stairs",
            "lab",
            "sensor",
        ] {
            assert!(!deps.contains(wing), "{shared} imports {wing}");
        }
    }
    assert!(graph["strides"].contains("recording") && !graph["recording"].contains("strides"));
    assert!(graph["fit"].contains("trial") && !graph["trial"].contains("fit"));
}

#[test]
fn no_source_file_is_over_about_600_lines() {
    for dir in ["src", "../gaitcal-cli/src", "../../python/src"] {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let mut files = Vec::new();
        sources(&root, &mut files);
        assert!(!files.is_empty(), "{}", root.display());
        for f in files {
            let lines = std::fs::read_to_string(&f).unwrap().lines().count();
            assert!(lines <= 620, "{}: {lines} lines", f.display());
        }
    }
}

#[test]
fn the_import_reader_sees_groups_and_paths() {
    let deps =
        imports("use crate::{fit, io::read_input};\nlet x = crate::stats::mean(&v); // crate::lab");
    assert_eq!(deps, ["fit", "io", "stats"].map(String::from).into());
}

/// The front ends write no default of their own: gravity, the paper's cut-off and the
/// detector's figures are the core's (`GaitOptions::default()`, `PrepareOptions::default()`,
/// `StanceConfig::SHOE`), and a keyword left out (None) takes them.
#[test]
fn no_default_figure_outside_the_core() {
    let figures = ["9.80665", "9.81", "15.0", "30.0", "0.025", "1e5", "0.03"];
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["../gaitcal-cli/src", "../../python/src"] {
        sources(&root.join(dir), &mut files);
    }
    for f in std::fs::read_dir(root.join("../../python/py_src/gaitcal")).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|e| e == "py" || e == "pyi") {
            files.push(p);
        }
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let comment = if f.extension().is_some_and(|e| e == "rs") {
            "//"
        } else {
            "#"
        };
        for (k, line) in text.lines().enumerate() {
            let code = line.split(comment).next().unwrap_or("");
            for figure in figures {
                let hit = code.match_indices(figure).any(|(i, _)| {
                    let before = code[..i].chars().next_back();
                    let after = code[i + figure.len()..].chars().next();
                    !before.is_some_and(|c| c.is_ascii_digit() || c == '.')
                        && !after.is_some_and(|c| c.is_ascii_digit())
                });
                assert!(!hit, "{}:{}: the default {figure}", f.display(), k + 1);
            }
        }
    }
}

/// The binding takes each operation's options as one object or as keyword arguments over it,
/// never as a long list of parameters: no function of it needs clippy's leave.
#[test]
fn no_binding_function_takes_too_many_arguments() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("../../python/src"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for (k, line) in text.lines().enumerate() {
            assert!(
                !line.contains("too_many_arguments"),
                "{}:{}: a function with too many arguments: take an options object",
                f.display(),
                k + 1
            );
        }
    }
}

/// The core's messages name no front end's option: a flag (`--rate`) or a keyword written for
/// one ("Python: rate_hz=") is a `Hint` marker that each front end renders (`gaitcal::hint`).
#[test]
fn no_core_string_names_a_front_end_option() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    for f in files {
        if is_unit_test_file(&f) {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let code = code_of(&text);
        for (k, line) in code.lines().enumerate() {
            let trimmed = line.trim_start();
            if trimmed.starts_with("//") {
                continue;
            }
            // The string literals of the line (a literal continued from the line before counts
            // from the line's start).
            let strings: Vec<&str> = line.split('"').skip(1).step_by(2).collect();
            let continued = trimmed.split('"').next().unwrap_or("");
            for s in strings.iter().copied().chain([continued]) {
                let flag = s.match_indices("--").any(|(i, _)| {
                    s[i + 2..]
                        .chars()
                        .next()
                        .is_some_and(|c| c.is_ascii_lowercase())
                });
                assert!(
                    !flag && !s.contains("Python:"),
                    "{}:{}: {s:?} names a front end's option: write a Hint",
                    f.display(),
                    k + 1
                );
            }
        }
    }
}
