//! The structure is a test: the layers docs/architecture.md lists (between its `layers`
//! markers) are read from there, and the code must keep to them:
//! - every `crate::module` path in `src/` (and in `python/src/`, against its own list) names a
//!   module of the importer's layer or a lower one, and the top-level modules form no cycle;
//! - inside each module's folder, no two files need each other (file-level cycles), where a
//!   file needs the sibling whose item it names (an item `mod.rs` only re-exports belongs to
//!   the file that defines it);
//! - no function in `src/` is longer than `MAX_FUNCTION_LINES` unless a comment just above it
//!   starting `// Long:` says why it cannot be split.
//!
//! The checks read the source as text with comments, strings and `#[cfg(test)]` modules
//! stripped, so they need no parser; a path built by a macro from pieces would escape them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_FUNCTION_LINES: usize = 60;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The layer list of docs/architecture.md between `<!-- layers NAME -->` and `<!-- /layers -->`:
/// each numbered line `N. name: a, b, c` is one layer, lowest first.
fn layers(name: &str) -> Vec<Vec<String>> {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).expect("docs/architecture.md");
    let open = format!("<!-- layers {name} -->");
    let start = doc.find(&open).unwrap_or_else(|| panic!("docs/architecture.md has no `{open}` block"));
    let block = &doc[start + open.len()..];
    let block = &block[..block.find("<!-- /layers -->").expect("the layers block is closed")];
    let list: Vec<Vec<String>> = block
        .lines()
        .filter_map(|l| l.trim().split_once(". ").filter(|(n, _)| n.chars().all(|c| c.is_ascii_digit())))
        .map(|(_, rest)| {
            let modules = rest.split_once(':').map_or(rest, |(_, m)| m);
            modules
                .split(',')
                .map(|m| m.trim().trim_matches('`').to_string())
                .filter(|m| !m.is_empty())
                .collect()
        })
        .collect();
    assert!(list.len() >= 3, "the `{name}` layers block of docs/architecture.md lists {} layers", list.len());
    list
}

/// Source text with comments, string and char literals and `#[cfg(test)]` modules removed.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
            }
            b'r' if matches!(b.get(i + 1), Some(b'#') | Some(b'"')) && !ident_char(b, i.wrapping_sub(1)) => {
                let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
                if b.get(i + 1 + hashes) != Some(&b'"') {
                    out.push('r');
                    i += 1;
                    continue;
                }
                let close: Vec<u8> = std::iter::once(b'"').chain(std::iter::repeat_n(b'#', hashes)).collect();
                i += 2 + hashes;
                while i < b.len() && !b[i..].starts_with(&close) {
                    keep_newline(&mut out, b[i]);
                    i += 1;
                }
                i += close.len();
                out.push_str("\"\"");
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    keep_newline(&mut out, b[i]);
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
                out.push_str("\"\"");
            }
            // A char literal ('x', '\n', '"'); a lifetime ('a) has no closing quote after one char.
            b'\'' if b.get(i + 2) == Some(&b'\'') || b.get(i + 1) == Some(&b'\\') => {
                i += 1;
                while i < b.len() && b[i] != b'\'' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
                out.push_str("' '");
            }
            c => {
                out.push(c as char);
                i += 1;
            }
        }
    }
    out
}

fn ident_char(b: &[u8], i: usize) -> bool {
    b.get(i).is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
}

fn keep_newline(out: &mut String, c: u8) {
    if c == b'\n' {
        out.push('\n');
    }
}

/// Every name that follows `prefix` in `code`, including each name of a `prefix{a, b::c}` group.
fn names_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find(prefix) {
        let before = rest[..at].chars().next_back();
        rest = &rest[at + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `foo_crate::`, not `crate::`
        }
        if let Some(group) = rest.strip_prefix('{') {
            let body = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(body.split(',').filter_map(|p| first_ident(p.trim())));
        } else if let Some(name) = first_ident(rest) {
            out.push(name);
        }
    }
    out
}

fn first_ident(s: &str) -> Option<String> {
    let name: String = s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
    (!name.is_empty()).then_some(name)
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())).flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The top-level module a file of `src` belongs to (`main` and `lib` for the crate roots).
fn top_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel.components().next().unwrap().as_os_str().to_string_lossy().into_owned();
    first.trim_end_matches(".rs").to_string()
}

/// What the crate root re-exports (`pub use scenario::Scenario;` makes `crate::Scenario` a
/// path into `scenario`).
fn root_reexports(root_file: &Path) -> BTreeMap<String, String> {
    let code = code_of(&std::fs::read_to_string(root_file).unwrap());
    let mut map = BTreeMap::new();
    for stmt in code.split(';') {
        let Some(path) = stmt.trim().strip_prefix("pub use ") else { continue };
        let Some((module, items)) = path.split_once("::") else { continue };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let item = item.trim();
            let name = item.rsplit(" as ").next().unwrap().rsplit("::").next().unwrap().trim();
            if !name.is_empty() {
                map.insert(name.to_string(), module.trim().to_string());
            }
        }
    }
    map
}

/// Top-level edges `from -> to` of the crate in `src`, each with a file that makes it.
fn module_edges(src: &Path, modules: &BTreeSet<String>) -> BTreeMap<(String, String), PathBuf> {
    let mut roots = root_reexports(&src.join("lib.rs"));
    if src.join("main.rs").exists() && !src.join("lib.rs").exists() {
        roots = root_reexports(&src.join("main.rs"));
    }
    let mut edges = BTreeMap::new();
    for f in rust_files(src) {
        let from = top_module(src, &f);
        for name in names_after(&code_of(&std::fs::read_to_string(&f).unwrap()), "crate::") {
            let to = if modules.contains(&name) {
                name
            } else if let Some(m) = roots.get(&name) {
                m.clone()
            } else {
                continue;
            };
            if to != from && modules.contains(&from) {
                edges.entry((from.clone(), to)).or_insert_with(|| f.clone());
            }
        }
    }
    edges
}

/// Strongly connected components with more than one node (Tarjan).
fn cycles(nodes: &BTreeSet<String>, edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    struct T<'a> {
        adj: BTreeMap<&'a str, Vec<&'a str>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for w in t.adj.get(v).cloned().unwrap_or_default() {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        adj: BTreeMap::new(),
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for (a, b) in edges {
        t.adj.entry(a.as_str()).or_default().push(b.as_str());
    }
    for v in nodes {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The layering of the crate in `src` against the `name` list of docs/architecture.md.
fn check_layers(src: &Path, name: &str) -> Vec<String> {
    let layers = layers(name);
    let rank: BTreeMap<String, usize> =
        layers.iter().enumerate().flat_map(|(i, l)| l.iter().map(move |m| (m.clone(), i))).collect();
    let modules: BTreeSet<String> = std::fs::read_dir(src)
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            let n = p.file_name()?.to_string_lossy().into_owned();
            (p.is_dir() || n.ends_with(".rs")).then(|| n.trim_end_matches(".rs").to_string())
        })
        .filter(|m| m != "lib")
        .collect();
    let mut problems = Vec::new();
    for m in &modules {
        if !rank.contains_key(m) {
            problems.push(format!("{}: module `{m}` is in no layer of docs/architecture.md", src.display()));
        }
    }
    let edges = module_edges(src, &modules);
    for ((from, to), file) in &edges {
        if let (Some(a), Some(b)) = (rank.get(from), rank.get(to)) {
            if b > a {
                problems.push(format!(
                    "{}: `{from}` (layer {}) uses `{to}` (layer {}), a higher layer",
                    file.display(),
                    a + 1,
                    b + 1
                ));
            }
        }
    }
    let edge_set: BTreeSet<(String, String)> = edges.keys().cloned().collect();
    for c in cycles(&modules, &edge_set) {
        problems.push(format!(
            "{}: the modules {} import each other in a cycle",
            src.display(),
            c.join(", ")
        ));
    }
    problems
}

/// Items `mod.rs` re-exports from a child file: `pub use child::{A, B}` makes `super::A` the
/// child's.
fn child_reexports(code: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for stmt in code.split(';') {
        let stmt = stmt.trim();
        let Some(path) = stmt.strip_prefix("pub use ").or_else(|| stmt.strip_prefix("pub(crate) use "))
        else {
            continue;
        };
        let path = path.trim().trim_start_matches("self::");
        let Some((child, items)) = path.split_once("::") else { continue };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let name = item.trim().rsplit(" as ").next().unwrap().rsplit("::").next().unwrap().trim();
            if !name.is_empty() {
                map.insert(name.to_string(), child.to_string());
            }
        }
    }
    map
}

/// File-level cycles inside each module folder of `src` (see the module doc).
fn check_file_cycles(src: &Path) -> Vec<String> {
    let mut dirs: BTreeSet<PathBuf> =
        rust_files(src).iter().map(|f| f.parent().unwrap().to_path_buf()).collect();
    dirs.remove(src);
    let mut problems = Vec::new();
    for dir in dirs {
        let files: Vec<PathBuf> = rust_files(&dir).into_iter().filter(|f| f.parent() == Some(&dir)).collect();
        let stem = |f: &Path| f.file_stem().unwrap().to_string_lossy().into_owned();
        let siblings: BTreeSet<String> = files
            .iter()
            .map(|f| stem(f))
            .chain(
                std::fs::read_dir(&dir)
                    .unwrap()
                    .flatten()
                    .filter(|e| e.path().is_dir())
                    .map(|e| e.file_name().to_string_lossy().into_owned()),
            )
            .collect();
        let module_path = dir.strip_prefix(src).unwrap().to_string_lossy().replace('/', "::");
        let mod_code = std::fs::read_to_string(dir.join("mod.rs")).map(|t| code_of(&t)).unwrap_or_default();
        let owners = child_reexports(&mod_code);
        let mut edges = BTreeSet::new();
        for f in &files {
            let me = stem(f);
            let code = code_of(&std::fs::read_to_string(f).unwrap());
            let mut named = names_after(&code, &format!("crate::{module_path}::"));
            if me != "mod" {
                named.extend(names_after(&code, "super::"));
            }
            let mut needs: BTreeSet<String> =
                named
                    .into_iter()
                    .map(|n| {
                        if siblings.contains(&n) {
                            n
                        } else {
                            owners.get(&n).cloned().unwrap_or("mod".into())
                        }
                    })
                    .collect();
            if me == "mod" {
                // mod.rs needs a child whose items its own code (not its `mod` and `pub use`
                // lines) names.
                let body: String = code
                    .split(';')
                    .filter(|s| {
                        let s = s.trim_start();
                        !(s.starts_with("pub use")
                            || s.starts_with("pub(crate) use")
                            || s.starts_with("mod ")
                            || s.starts_with("pub mod ")
                            || s.starts_with("pub(crate) mod "))
                    })
                    .collect::<Vec<_>>()
                    .join(";");
                for s in &siblings {
                    if names_after(&body, &format!("{s}::")).is_empty() {
                        continue;
                    }
                    needs.insert(s.clone());
                }
            }
            needs.remove(&me);
            for n in needs {
                edges.insert((me.clone(), n));
            }
        }
        let nodes: BTreeSet<String> = files.iter().map(|f| stem(f)).collect();
        for c in cycles(&nodes, &edges) {
            problems.push(format!(
                "{}: the files {} need each other in a cycle",
                dir.display(),
                c.join(", ")
            ));
        }
    }
    problems
}

/// Functions longer than `MAX_FUNCTION_LINES` without a `// Long:` comment above them.
fn check_function_lengths(src: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    for f in rust_files(src) {
        let text = std::fs::read_to_string(&f).unwrap();
        let code = code_of(&text);
        let lines: Vec<&str> = code.lines().collect();
        let raw: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let is_fn = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub(super) fn ",
                "const fn ",
                "pub const fn ",
                "unsafe fn ",
                "pub unsafe fn ",
            ]
            .iter()
            .any(|p| t.starts_with(p));
            if !is_fn || t.trim_end().ends_with(';') {
                continue;
            }
            let (mut depth, mut started, mut end) = (0i64, false, i);
            for (j, l) in lines.iter().enumerate().skip(i) {
                for c in l.chars() {
                    match c {
                        '{' => {
                            depth += 1;
                            started = true;
                        }
                        '}' => depth -= 1,
                        _ => {}
                    }
                }
                if (started && depth <= 0) || (!started && l.trim_end().ends_with(';')) {
                    end = j;
                    break;
                }
            }
            let length = end - i + 1;
            if length <= MAX_FUNCTION_LINES {
                continue;
            }
            let justified = raw[..i]
                .iter()
                .rev()
                .take_while(|l| {
                    let l = l.trim_start();
                    l.starts_with("//") || l.starts_with("#[")
                })
                .any(|l| l.trim_start().starts_with("// Long:"));
            if !justified {
                let name = first_ident(t.split("fn ").nth(1).unwrap_or("")).unwrap_or_default();
                problems.push(format!("{}:{}: fn {name} is {length} lines", f.display(), i + 1));
            }
        }
    }
    problems
}

fn report(problems: Vec<String>) {
    assert!(problems.is_empty(), "{} problem(s):\n{}", problems.len(), problems.join("\n"));
}

#[test]
fn modules_import_downwards_only_and_form_no_cycle() {
    report(check_layers(&root().join("src"), "src"));
}

#[test]
fn python_front_modules_import_downwards_only() {
    report(check_layers(&root().join("python/src"), "python"));
}

#[test]
fn no_two_files_of_a_module_need_each_other() {
    let mut problems = check_file_cycles(&root().join("src"));
    problems.extend(check_file_cycles(&root().join("python/src")));
    report(problems);
}

#[test]
fn functions_are_short_or_say_why() {
    report(check_function_lengths(&root().join("src")));
}

/// The checks themselves, on text made to break them.
#[test]
fn the_checks_see_what_they_must() {
    let code = code_of("use crate::{a, b::c}; // crate::hidden\nlet s = \"crate::nope\"; x = crate::d::e;");
    assert_eq!(names_after(&code, "crate::"), ["a", "b", "d"]);
    let nodes: BTreeSet<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let edges: BTreeSet<(String, String)> =
        [("a", "b"), ("b", "c"), ("c", "a")].iter().map(|(x, y)| (x.to_string(), y.to_string())).collect();
    assert_eq!(cycles(&nodes, &edges), vec![vec!["a".to_string(), "b".to_string(), "c".to_string()]]);
    let acyclic: BTreeSet<(String, String)> =
        [("a", "b"), ("b", "c")].iter().map(|(x, y)| (x.to_string(), y.to_string())).collect();
    assert!(cycles(&nodes, &acyclic).is_empty());
    assert_eq!(child_reexports("pub use x::{A, B as C}; pub use y::D"), {
        let mut m = BTreeMap::new();
        m.insert("A".to_string(), "x".to_string());
        m.insert("C".to_string(), "x".to_string());
        m.insert("D".to_string(), "y".to_string());
        m
    });
}
