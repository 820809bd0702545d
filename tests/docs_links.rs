//! The documentation's links hold: every relative link in README.md and the Markdown files of
//! docs/ and assets/ names a file of the repository, and every `#anchor` names a heading of its
//! target (GitHub's slugs). And nothing in the repository points outside it: a clone has no
//! shared folder beside it.
//! No simulation: this runs in milliseconds.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every Markdown file under docs/ and assets/.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut stack = vec![root().join("docs"), root().join("assets")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "md") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The text outside fenced code blocks, line by line (code lines become empty, so line numbers
/// stay right).
fn prose_lines(text: &str) -> Vec<String> {
    let mut fenced = false;
    // An indented code block: lines of 4+ spaces that start after a blank line.
    let (mut indented, mut after_blank) = (false, true);
    text.lines()
        .map(|line| {
            let t = line.trim_start();
            if t.starts_with("```") || t.starts_with("~~~") {
                fenced = !fenced;
                return String::new();
            }
            if fenced {
                return String::new();
            }
            let blank = t.is_empty();
            indented = !blank && line.starts_with("    ") && (indented || after_blank);
            after_blank = blank;
            if indented {
                String::new()
            } else {
                line.to_string()
            }
        })
        .collect()
}

/// `line` without its inline code spans and HTML comments.
fn strip_code_and_comments(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    loop {
        let tick = rest.find('`');
        let comment = rest.find("<!--");
        match (tick, comment) {
            (Some(t), c) if c.is_none_or(|c| t < c) => {
                out.push_str(&rest[..t]);
                let run = rest[t..].chars().take_while(|&c| c == '`').count();
                let fence = &rest[t..t + run];
                match rest[t + run..].find(fence) {
                    Some(end) => rest = &rest[t + run + end + run..],
                    None => {
                        out.push_str(&rest[t..]);
                        break;
                    }
                }
            }
            (_, Some(c)) => {
                out.push_str(&rest[..c]);
                match rest[c..].find("-->") {
                    Some(end) => rest = &rest[c + end + 3..],
                    None => break,
                }
            }
            _ => {
                out.push_str(rest);
                break;
            }
        }
    }
    out
}

/// Link targets of one line: inline links and images `[text](target)`, and reference
/// definitions `[label]: target`.
fn link_targets(line: &str) -> Vec<String> {
    let line = strip_code_and_comments(line);
    let mut targets = Vec::new();
    let t = line.trim_start();
    if t.starts_with('[') {
        if let Some(close) = t.find("]:") {
            if !t[1..close].contains(']') {
                if let Some(target) = t[close + 2..].split_whitespace().next() {
                    targets.push(target.trim_matches(['<', '>']).to_string());
                }
            }
        }
    }
    let bytes = line.as_bytes();
    let mut i = 0;
    while let Some(k) = line[i..].find("](") {
        let start = i + k + 2;
        // The target runs to the matching parenthesis (targets may hold balanced ones).
        let mut depth = 1;
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'(' => depth += 1,
                b')' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        if let Some(target) = line[start..end].split_whitespace().next() {
            targets.push(target.trim_matches(['<', '>']).to_string());
        }
        i = end.min(line.len());
    }
    targets
}

/// GitHub's anchor for a heading: the rendered text, lower-cased, with every character that is
/// not a letter, digit, space, hyphen or underscore removed and spaces turned into hyphens.
fn slug(heading: &str) -> String {
    let text = strip_code_keep_text(heading);
    text.to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphabetic() || c.is_ascii_digit() => Some(c),
            _ => None,
        })
        .collect()
}

/// A heading's rendered text: code spans keep their content, links their text, comments go.
fn strip_code_keep_text(heading: &str) -> String {
    let mut s = String::new();
    let mut rest = heading;
    while let Some(c) = rest.find("<!--") {
        s.push_str(&rest[..c]);
        rest = rest[c..].find("-->").map_or("", |e| &rest[c + e + 3..]);
    }
    s.push_str(rest);
    // [text](url) -> text
    let mut out = String::new();
    let mut rest = s.as_str();
    while let Some(k) = rest.find("](") {
        let open = rest[..k].rfind('[').unwrap_or(k);
        out.push_str(&rest[..open]);
        out.push_str(&rest[open + 1..k]);
        let close = rest[k..].find(')').map_or(rest.len(), |e| k + e + 1);
        rest = &rest[close..];
    }
    out.push_str(rest);
    out.trim().to_string()
}

/// Every anchor a Markdown file offers: its headings' slugs (repeats get -1, -2, ... as on
/// GitHub) and explicit `id="..."` / `name="..."` attributes.
fn anchors(path: &Path) -> HashSet<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut seen: HashSet<String> = HashSet::new();
    let mut out = HashSet::new();
    for line in prose_lines(&text) {
        let t = line.trim_start();
        if t.starts_with('#') {
            let level = t.chars().take_while(|&c| c == '#').count();
            if level <= 6 && t[level..].starts_with(' ') {
                let base = slug(t[level..].trim().trim_end_matches('#').trim());
                let mut name = base.clone();
                let mut k = 1;
                while seen.contains(&name) {
                    name = format!("{base}-{k}");
                    k += 1;
                }
                seen.insert(name.clone());
                out.insert(name);
            }
        }
        for attr in ["id=\"", "name=\""] {
            let mut rest = line.as_str();
            while let Some(k) = rest.find(attr) {
                rest = &rest[k + attr.len()..];
                if let Some(end) = rest.find('"') {
                    out.insert(rest[..end].to_string());
                }
            }
        }
    }
    out
}

#[test]
fn github_slugs_follow_githubs_rules() {
    assert_eq!(slug("Deviations from the paper, and decisions"), "deviations-from-the-paper-and-decisions");
    assert_eq!(slug("Two cylinders: Fig. 2C and Fig. 2D"), "two-cylinders-fig-2c-and-fig-2d");
    assert_eq!(slug("`[gel]` and friction_model"), "gel-and-friction_model");
    assert_eq!(slug("Gel-cylinder coupling"), "gel-cylinder-coupling");
    assert_eq!(slug("A [link](x.md) in it"), "a-link-in-it");
    assert_eq!(slug("Time – stepping"), "time--stepping");
    assert_eq!(
        link_targets("see [a](docs/a.md#b), ![f](figures/f.png) and `[c](not/a/link.md)`"),
        vec!["docs/a.md#b".to_string(), "figures/f.png".to_string()]
    );
    assert_eq!(link_targets("[ref]: other.md#x \"title\""), vec!["other.md#x".to_string()]);
}

#[test]
fn every_relative_link_in_the_docs_resolves() {
    let root = root();
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let rel = file.strip_prefix(&root).unwrap().display().to_string();
        for (n, line) in prose_lines(&text).iter().enumerate() {
            for target in link_targets(line) {
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (path, fragment) = match target.split_once('#') {
                    Some((p, f)) => (p, Some(f)),
                    None => (target.as_str(), None),
                };
                let dest = if path.is_empty() { file.clone() } else { file.parent().unwrap().join(path) };
                let Ok(dest) = dest.canonicalize() else {
                    problems.push(format!("{rel}:{}: `{target}`: no such file", n + 1));
                    continue;
                };
                if !dest.starts_with(&root) {
                    problems.push(format!("{rel}:{}: `{target}` points outside the repository", n + 1));
                    continue;
                }
                if let Some(fragment) = fragment {
                    if dest.extension().is_none_or(|e| e != "md") {
                        problems
                            .push(format!("{rel}:{}: `{target}`: an anchor into a non-Markdown file", n + 1));
                    } else if !anchors(&dest).contains(fragment) {
                        problems.push(format!(
                            "{rel}:{}: `{target}`: {} has no heading with the anchor `#{fragment}`",
                            n + 1,
                            dest.strip_prefix(&root).unwrap().display()
                        ));
                    }
                }
            }
        }
    }
    assert!(checked > 20, "only {checked} relative links found: is the parser broken?");
    assert!(problems.is_empty(), "broken links:\n  {}", problems.join("\n  "));
}

/// Files a clone of the repository holds as text, under the given folders.
fn text_files(dirs: &[&str]) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack: Vec<PathBuf> = dirs.iter().map(|d| root().join(d)).collect();
    while let Some(p) = stack.pop() {
        if p.is_dir() {
            for entry in std::fs::read_dir(&p).unwrap() {
                stack.push(entry.unwrap().path());
            }
        } else if p.extension().is_some_and(|e| ["md", "rs", "toml", "csv", "txt"].iter().any(|x| e == *x)) {
            files.push(p);
        }
    }
    files.sort();
    files
}

#[test]
fn nothing_points_outside_the_repository() {
    // Spelled in pieces so that this file does not match itself.
    let forbidden = [format!("../{}", "shared"), format!("/work/{}", "shared"), format!("{}.md", "MODEL")];
    let mut hits = Vec::new();
    let mut files = text_files(&["docs", "src", "scenarios", "examples", "benches", "assets", "tests"]);
    files.extend(["README.md", "Cargo.toml"].map(|f| root().join(f)));
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            for f in &forbidden {
                if line.contains(f.as_str()) {
                    hits.push(format!("{}:{}: `{f}`", file.strip_prefix(root()).unwrap().display(), n + 1));
                }
            }
        }
    }
    assert!(
        hits.is_empty(),
        "these point at files a clone of the repository does not have (use docs/model.md, or \
         copy what is needed into the repository):\n  {}",
        hits.join("\n  ")
    );
}
