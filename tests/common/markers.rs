//! Numbers in the documentation that come from runs, kept honest.
//!
//! A number in README.md or docs/*.md that a run produced is written between two invisible HTML
//! comments, `<!--m:KEY-->10.10<!--/m-->`. A test computes KEY from a fresh run and compares
//! it at the precision the page prints (`10.10`: two decimals; `7.54e-4`: three significant
//! digits; `4,724`: an integer with thousands separators). With `CHEERIOS_BLESS=1` the test
//! rewrites the numbers in place instead of failing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The environment variable that turns a failing check into a rewrite.
pub const BLESS: &str = "CHEERIOS_BLESS";

pub fn blessing() -> bool {
    std::env::var(BLESS).is_ok_and(|v| !v.is_empty() && v != "0")
}

/// One marked number.
#[derive(Debug, Clone)]
pub struct Marker {
    pub file: PathBuf,
    pub line: usize,
    pub key: String,
    pub printed: String,
    /// Byte range of the printed number in the file.
    pub span: std::ops::Range<usize>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every Markdown file under docs/.
pub fn doc_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let docs = root().join("docs");
    let mut md: Vec<PathBuf> = std::fs::read_dir(&docs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    md.sort();
    files.extend(md);
    files
}

const OPEN: &str = "<!--m:";
const CLOSE: &str = "<!--/m-->";

/// The markers of one file's text; a malformed one is an error naming its line.
pub fn parse(file: &Path, text: &str) -> Result<Vec<Marker>, String> {
    let mut out = Vec::new();
    let mut at = 0;
    let line_of = |i: usize| text[..i].matches('\n').count() + 1;
    // Markers shown as examples, in code spans or fenced blocks, are not markers.
    let in_code = |i: usize| {
        let line_start = text[..i].rfind('\n').map_or(0, |n| n + 1);
        let fences = text[..line_start].lines().filter(|l| l.trim_start().starts_with("```")).count();
        fences % 2 == 1 || text[line_start..i].matches('`').count() % 2 == 1
    };
    while let Some(k) = text[at..].find(OPEN) {
        let start = at + k;
        let line = line_of(start);
        if in_code(start) {
            at = start + OPEN.len();
            continue;
        }
        let bad = |why: &str| format!("{}:{line}: malformed number marker: {why}", file.display());
        let key_end = text[start..].find("-->").map(|e| start + e).ok_or_else(|| bad("no `-->`"))?;
        let key = text[start + OPEN.len()..key_end].trim().to_string();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || "._".contains(c)) {
            return Err(bad(&format!("key `{key}`")));
        }
        let value_start = key_end + 3;
        let value_end =
            text[value_start..].find(CLOSE).map(|e| value_start + e).ok_or_else(|| bad("no `<!--/m-->`"))?;
        let printed = text[value_start..value_end].to_string();
        if printed.contains('\n') || printed.contains("<!--") || format_like(&printed, 1.0).is_none() {
            return Err(bad(&format!("`{printed}` is not a number")));
        }
        out.push(Marker { file: file.to_path_buf(), line, key, printed, span: value_start..value_end });
        at = value_end + CLOSE.len();
    }
    Ok(out)
}

/// Every marker of the documentation.
pub fn all() -> Vec<Marker> {
    let mut out = Vec::new();
    for f in doc_files() {
        let text = std::fs::read_to_string(&f).unwrap();
        out.extend(parse(&f, &text).unwrap_or_else(|e| panic!("{e}")));
    }
    out
}

/// `value` printed the way `printed` is: same sign convention, decimals, exponent form or
/// thousands separators. None if `printed` is not a number this understands.
pub fn format_like(printed: &str, value: f64) -> Option<String> {
    let plus = printed.starts_with('+');
    let body = printed.trim_start_matches(['+', '-']);
    if body.is_empty() || !body.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    let decimals = |s: &str| s.split_once('.').map_or(0, |(_, d)| d.len());
    let text = if let Some((mantissa, exp)) = body.split_once('e') {
        let ok = mantissa.chars().all(|c| c.is_ascii_digit() || c == '.')
            && exp.trim_start_matches('-').chars().all(|c| c.is_ascii_digit())
            && !exp.trim_start_matches('-').is_empty();
        if !ok {
            return None;
        }
        format!("{value:.*e}", decimals(mantissa))
    } else if body.contains(',') {
        if !body.chars().all(|c| c.is_ascii_digit() || c == ',') {
            return None;
        }
        let digits = format!("{:.0}", value.abs());
        let mut grouped = String::new();
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i) % 3 == 0 {
                grouped.push(',');
            }
            grouped.push(c);
        }
        if value < 0.0 {
            format!("-{grouped}")
        } else {
            grouped
        }
    } else {
        if !body.chars().all(|c| c.is_ascii_digit() || c == '.') || body.matches('.').count() > 1 {
            return None;
        }
        format!("{value:.*}", decimals(body))
    };
    Some(if plus && !text.starts_with('-') { format!("+{text}") } else { text })
}

static FILES: Mutex<()> = Mutex::new(());

/// Checks every marker whose key `owns` against `values`: a marker whose key is owned but has
/// no value, or whose printed number differs from the fresh value at its precision, fails the
/// test, listing them all, unless CHEERIOS_BLESS is set, in which case the files are rewritten.
/// `how` is the command that checks these numbers (for the message).
pub fn check(values: &BTreeMap<String, f64>, owns: &dyn Fn(&str) -> bool, how: &str) {
    let _guard = FILES.lock().unwrap_or_else(|e| e.into_inner());
    let mut unknown = Vec::new();
    let mut stale: Vec<(Marker, String)> = Vec::new();
    let mut checked = 0;
    for m in all().into_iter().filter(|m| owns(&m.key)) {
        let rel = m.file.strip_prefix(root()).unwrap().display().to_string();
        let Some(&v) = values.get(&m.key) else {
            unknown.push(format!("{rel}:{}: `{}` has no value (known: {})", m.line, m.key, keys(values)));
            continue;
        };
        checked += 1;
        let fresh = format_like(&m.printed, v).unwrap();
        if fresh != m.printed {
            stale.push((m, fresh));
        }
    }
    assert!(unknown.is_empty(), "number markers with unknown keys:\n  {}", unknown.join("\n  "));
    eprintln!("{checked} marked numbers checked, {} stale", stale.len());
    if stale.is_empty() {
        return;
    }
    let list: Vec<String> = stale
        .iter()
        .map(|(m, fresh)| {
            format!(
                "{}:{}: {} printed {}, a fresh run gives {fresh} ({})",
                m.file.strip_prefix(root()).unwrap().display(),
                m.line,
                m.key,
                m.printed,
                values[&m.key]
            )
        })
        .collect();
    if blessing() {
        let mut by_file: BTreeMap<PathBuf, Vec<(std::ops::Range<usize>, String)>> = BTreeMap::new();
        for (m, fresh) in &stale {
            by_file.entry(m.file.clone()).or_default().push((m.span.clone(), fresh.clone()));
        }
        for (file, mut edits) in by_file {
            let mut text = std::fs::read_to_string(&file).unwrap();
            edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
            for (range, fresh) in edits {
                text.replace_range(range, &fresh);
            }
            std::fs::write(&file, text).unwrap();
        }
        eprintln!("{BLESS}: rewrote {} numbers:\n  {}", stale.len(), list.join("\n  "));
    } else {
        panic!(
            "{} documented numbers no longer match a fresh run:\n  {}\nIf the change is intended, \
             rewrite them in place with\n  {BLESS}=1 {how}\nand review the diff.",
            stale.len(),
            list.join("\n  ")
        );
    }
}

fn keys(values: &BTreeMap<String, f64>) -> String {
    let k: Vec<&str> = values.keys().map(String::as_str).collect();
    k.join(", ")
}
