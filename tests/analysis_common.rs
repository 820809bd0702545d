//! Helpers shared by the analysis, figure and relax tests (included with `#[path]`; as a test
//! crate of its own it holds no tests).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's scenarios folder.
pub fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// Runs `cheerios ARGS`, returning (exit code, stdout, stderr).
pub fn cheerios(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cheerios")).args(args).output().expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `cheerios run FILE --out DIR -q --force --set ...`; panics with stderr when it fails.
pub fn run_into(file: &Path, out: &Path, sets: &[&str]) {
    let mut args =
        vec!["run".to_string(), file.display().to_string(), "--out".into(), out.display().to_string()];
    args.push("-q".into());
    args.push("--force".into());
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = cheerios(&refs);
    assert_eq!(code, 0, "cheerios run {} failed: {err}", file.display());
}

/// Width and height of a PNG from its IHDR chunk.
pub fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).expect("the PNG exists");
    assert!(b.len() > 24 && &b[1..4] == b"PNG", "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}
