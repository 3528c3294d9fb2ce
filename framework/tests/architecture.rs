//! The framework's shape, checked: no import circles between its files, and no file too long.
//!
//! The file graph has an edge a → b when file a names a path into file b, `crate::x::y` or
//! `super::y` (in a `use` or in code, string paths of attributes included; comments do not
//! count). A path is resolved to the longest prefix that is a module file, so `crate::record::Summary`
//! is an edge to `record/mod.rs`, which re-exports it. A circle in that graph is two files that
//! each need the other: neither can be read, tested or moved alone.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use petgraph::algo::tarjan_scc;
use petgraph::graphmap::DiGraphMap;

/// The longest a source file may be, in lines.
const MAX_LINES: usize = 600;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the framework is a workspace member").to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A file's module path under `src/` (`record/summary/types.rs` → `record::summary::types`,
/// `record/mod.rs` → `record`, `lib.rs` → the crate root).
fn module_of(relative: &str) -> Vec<String> {
    let mut parts: Vec<String> = relative.trim_end_matches(".rs").split('/').map(String::from).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The text without its `//` comments (doc comments included).
fn without_comments(text: &str) -> String {
    text.lines().map(|l| l.find("//").map_or(l, |k| &l[..k])).collect::<Vec<_>>().join("\n")
}

/// Every path a use tree starting at `rest` names, as segments (`a::{b, c::d}` → `a::b`, `a::c::d`).
fn use_tree(rest: &str) -> Vec<Vec<String>> {
    fn ident(s: &str) -> (&str, &str) {
        let end = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
        (&s[..end], &s[end..])
    }
    fn tree(s: &str, prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
        let s0 = s.len();
        let mut s = s.trim_start();
        let mut path = prefix;
        loop {
            if let Some(inner) = s.strip_prefix('{') {
                let mut t = inner;
                loop {
                    let used = tree(t, path.clone(), out);
                    t = t[used..].trim_start();
                    if let Some(next) = t.strip_prefix(',') {
                        t = next;
                        if let Some(end) = t.trim_start().strip_prefix('}') {
                            t = end;
                            break;
                        }
                    } else {
                        t = t.strip_prefix('}').unwrap_or(t);
                        break;
                    }
                }
                return s0 - t.len();
            }
            let (name, after) = ident(s);
            if name.is_empty() {
                if !path.is_empty() {
                    out.push(path);
                }
                return s0 - s.len();
            }
            path.push(name.to_string());
            match after.strip_prefix("::") {
                Some(next) => s = next,
                None => {
                    out.push(path);
                    return s0 - after.len();
                }
            }
        }
    }
    let mut out = Vec::new();
    tree(rest, Vec::new(), &mut out);
    out
}

/// The files each framework file names, as (from, to) relative paths.
fn file_edges(src: &Path) -> (Vec<String>, Vec<(String, String)>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let relative: Vec<String> =
        files.iter().map(|f| f.strip_prefix(src).unwrap().to_string_lossy().replace('\\', "/")).collect();
    let modules: BTreeMap<Vec<String>, String> = relative.iter().map(|r| (module_of(r), r.clone())).collect();
    let resolve = |segments: &[String]| (1..=segments.len()).rev().find_map(|k| modules.get(&segments[..k]).cloned());
    let mut edges = Vec::new();
    for (file, rel) in files.iter().zip(&relative) {
        let text = without_comments(&std::fs::read_to_string(file).unwrap());
        let module = module_of(rel);
        // an inline module (a file's tests) is one level below the file: its `super` is the file
        let inline_from = text.find("mod tests {").unwrap_or(text.len());
        for (at, _) in text.match_indices("crate::").chain(text.match_indices("super::")) {
            let before = text[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$' || c == ':') {
                continue; // `$crate::`, `my_crate::`, or the second `super::` of a chain
            }
            let (base, rest) = if text[at..].starts_with("crate::") {
                (Vec::new(), &text[at + "crate::".len()..])
            } else {
                let mut rest = &text[at..];
                let mut ups = usize::from(at >= inline_from).wrapping_neg();
                while let Some(r) = rest.strip_prefix("super::") {
                    rest = r;
                    ups = ups.wrapping_add(1);
                }
                if ups == 0 || ups > module.len() {
                    continue; // `super` of an inline module: the file itself
                }
                (module[..module.len() - ups].to_vec(), rest)
            };
            for path in use_tree(rest) {
                let segments: Vec<String> = base.iter().cloned().chain(path).collect();
                if let Some(to) = resolve(&segments)
                    && to != *rel
                {
                    edges.push((rel.clone(), to));
                }
            }
        }
    }
    edges.sort();
    edges.dedup();
    (relative, edges)
}

/// One circle through the files of a strongly connected component, as `a → b → a`.
fn circle(component: &[&str], graph: &DiGraphMap<&str, ()>) -> String {
    let start = component[0];
    let mut previous: BTreeMap<&str, &str> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(node) = queue.pop_front() {
        for next in graph.neighbors(node).filter(|n| component.contains(n)) {
            if next == start {
                let mut path = vec![start, node];
                let mut at = node;
                while at != start {
                    at = previous[at];
                    path.push(at);
                }
                path.reverse();
                return path.join(" → ");
            }
            if !previous.contains_key(next) && next != start {
                previous.insert(next, node);
                queue.push_back(next);
            }
        }
    }
    component.join(", ")
}

#[test]
fn the_framework_files_import_one_another_without_a_circle() {
    let (files, edges) = file_edges(&workspace().join("framework/src"));
    assert!(files.len() > 50, "found only {} files", files.len());
    // the graph is read right: edges that are known to exist are found
    for known in [("plant.rs", "build/mod.rs"), ("record/summary/accumulator.rs", "record/mod.rs")] {
        assert!(edges.iter().any(|(a, b)| (a.as_str(), b.as_str()) == known), "no edge {known:?}");
    }
    let mut graph: DiGraphMap<&str, ()> = DiGraphMap::new();
    for f in &files {
        graph.add_node(f);
    }
    for (a, b) in &edges {
        graph.add_edge(a, b, ());
    }
    let circles: Vec<String> = tarjan_scc(&graph)
        .into_iter()
        .filter(|c| c.len() > 1)
        .map(|mut c| {
            c.sort();
            circle(&c, &graph)
        })
        .collect();
    assert!(circles.is_empty(), "import circles between framework files:\n  {}", circles.join("\n  "));
}

#[test]
fn no_source_file_is_longer_than_600_lines() {
    let root = workspace();
    let mut long = Vec::new();
    for dir in ["framework", "plugins", "src", "macros", "tests", "benches", "examples"] {
        if !root.join(dir).is_dir() {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&root.join(dir), &mut files);
        for f in files {
            let rel = f.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
            let lines = std::fs::read_to_string(&f).unwrap().lines().count();
            if lines > MAX_LINES {
                long.push(format!("{rel}: {lines} lines"));
            }
        }
    }
    assert!(long.is_empty(), "files over {MAX_LINES} lines:\n  {}", long.join("\n  "));
}

#[test]
fn use_trees_are_read_into_paths() {
    let paths = |s: &str| use_tree(s).into_iter().map(|p| p.join("::")).collect::<Vec<_>>();
    assert_eq!(paths("record::Summary;"), ["record::Summary"]);
    assert_eq!(paths("{build::{Part, Port}, signal::Bus};"), ["build::Part", "build::Port", "signal::Bus"]);
    assert_eq!(paths("{scatter, ulps,};"), ["scatter", "ulps"]);
    assert_eq!(paths("plant::Plant::measure_state`]"), ["plant::Plant::measure_state"]);
    assert_eq!(module_of("record/summary/mod.rs"), ["record", "summary"]);
    assert_eq!(module_of("lib.rs"), Vec::<String>::new());
}
