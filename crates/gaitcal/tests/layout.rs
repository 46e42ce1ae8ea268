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

#[test]
fn imports_follow_the_data_flow_without_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let Some(m) = module_of(&src, f) else {
            continue;
        };
        if f.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        // Unit tests may use anything (the simulator, say): only the code counts.
        let text = std::fs::read_to_string(f).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let deps = imports(code);
        let entry = graph.entry(m.clone()).or_default();
        entry.extend(deps.into_iter().filter(|d| *d != m && d != "numerics"));
    }
    let modules: BTreeSet<String> = graph.keys().cloned().collect();
    for deps in graph.values_mut() {
        deps.retain(|d| modules.contains(d));
    }
    // Depth-first search for a back edge; the path to it is the circle.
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
    for m in graph.keys() {
        if let Some(circle) = visit(m, &graph, &mut state, &mut Vec::new()) {
            panic!("import circle: {}", circle.join(" → "));
        }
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
