//! `checksums.json`, the seal of a run that has ended (finished or failed): the size and
//! FNV-1a digest of every file the run left in its folder, written last. What reads a run
//! back (`analyze`, `render`, `reproduce`'s studies) checks the files it reads against it,
//! so a digit edited in a finished run's CSV or `summary.json` is refused, naming the file,
//! instead of being measured. A folder without a seal (an older version's, or one killed
//! before its last write) is read as it is; an interrupted run has no seal (its files still
//! grow), and its checkpoint digests their prefixes instead (`checkpoint`).
//!
//! The seal detects accidental change (an editor, a copy cut short, a bit flip), not tampering:
//! whoever edits on purpose removes `checksums.json`, and the folder then reads as unsealed.

use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

use super::read::{open_regular, read_text, JSON_CAP, OUTPUT_CAP};
use crate::error::RunError;
use crate::util::Fnv64;

/// The seal's file name in a run folder.
pub const SEAL_FILE: &str = "checksums.json";

/// One file as it was sealed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileDigest {
    /// File name inside the folder.
    pub name: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// FNV-1a 64 of its content, 16 hex digits.
    pub fnv1a64: String,
}

/// `checksums.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Seal {
    /// Always "cheerios-seal-1".
    format: String,
    /// Every regular file of the folder but the seal and temporary files, by name.
    files: Vec<FileDigest>,
}

const FORMAT: &str = "cheerios-seal-1";

/// The size and FNV-1a digest of the file at `path`, read in 64 kB blocks.
pub fn digest_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut f = open_regular(path, OUTPUT_CAP)?;
    let mut h = Fnv64::default();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            return Ok((bytes, h.hex()));
        }
        bytes += n as u64;
        h.update(&buf[..n]);
    }
}

/// Every regular file of `dir` but `skip` and temporary files (`.NAME.PID.tmp`), each synced
/// to disk and digested, in name order.
pub fn digest_folder(dir: &Path, skip: &[&str]) -> std::io::Result<Vec<FileDigest>> {
    let mut names: Vec<String> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !skip.contains(&n.as_str()) && !n.ends_with(".tmp"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let path = dir.join(&name);
            std::fs::File::open(&path)?.sync_all()?;
            let (bytes, fnv1a64) = digest_file(&path)?;
            Ok(FileDigest { name, bytes, fnv1a64 })
        })
        .collect()
}

/// Seals the run folder `dir` (atomically, after every other file is written).
pub fn write(dir: &Path) -> Result<(), RunError> {
    let path = dir.join(SEAL_FILE);
    let error = |e: std::io::Error| RunError::Write { file: path.clone(), message: e.to_string() };
    let seal = Seal { format: FORMAT.into(), files: digest_folder(dir, &[SEAL_FILE]).map_err(error)? };
    let text = serde_json::to_string_pretty(&seal).expect("a seal serialises") + "\n";
    super::atomic::write_text_atomically(&path, &text)
}

/// Removes the seal of `dir` (a folder about to be written again); none is no error.
pub fn remove(dir: &Path) -> Result<(), RunError> {
    super::atomic::remove_if_present(&dir.join(SEAL_FILE))
}

/// A file of a sealed folder that is not as sealed (or the seal itself, unreadable).
#[derive(Debug, Clone, PartialEq)]
pub struct SealError {
    /// The file at fault.
    pub file: std::path::PathBuf,
    /// What is wrong with it, and what to do.
    pub message: String,
}

impl std::fmt::Display for SealError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.message)
    }
}

/// Checks the files `names` of the run folder `dir` against its seal: `Ok` when they match
/// or the folder has no seal; `Err` names the first file that changed (or the seal itself,
/// when it is unreadable) and says what to do. A name the seal does not list (a file written
/// after the run, as `analysis.json`) is not checked.
pub fn verify(dir: &Path, names: &[&str]) -> Result<(), SealError> {
    let path = dir.join(SEAL_FILE);
    let fault = |file: &Path, message: String| SealError { file: file.to_path_buf(), message };
    let text = match read_text(&path, JSON_CAP) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(fault(&path, format!("cannot read: {e}"))),
    };
    let seal: Seal =
        serde_json::from_str(&text).ok().filter(|s: &Seal| s.format == FORMAT).ok_or_else(|| {
            fault(&path, format!("not a cheerios seal ({FORMAT}): the folder cannot be checked"))
        })?;
    for f in seal.files.iter().filter(|f| names.contains(&f.name.as_str())) {
        let file = dir.join(&f.name);
        let changed = |now: String| {
            let message = format!(
                "changed after the run ended ({now}; {SEAL_FILE} records {} bytes, FNV-1a {}). \
                 Run it again, or remove {SEAL_FILE} to read the edited files as they are",
                f.bytes, f.fnv1a64
            );
            fault(&file, message)
        };
        match digest_file(&file) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(changed("it is gone".into())),
            Err(e) => return Err(fault(&file, format!("cannot read: {e}"))),
            Ok((bytes, digest)) if bytes != f.bytes || digest != f.fnv1a64 => {
                return Err(changed(format!("now {bytes} bytes, FNV-1a {digest}")))
            }
            Ok(_) => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sealed folder verifies; one changed byte, a cut, or a removed file is refused naming
    /// that file; a file written after the seal and an unsealed folder are read as they are.
    #[test]
    fn a_seal_catches_every_change_of_a_sealed_file() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("a.csv"), "t,x\n0,1\n").unwrap();
        std::fs::write(d.join("summary.json"), "{}\n").unwrap();
        assert_eq!(verify(d, &["a.csv"]), Ok(()), "an unsealed folder is read as it is");
        let message = |r: Result<(), SealError>| r.unwrap_err().to_string();
        write(d).unwrap();
        assert_eq!(verify(d, &["a.csv", "summary.json"]), Ok(()));
        std::fs::write(d.join("analysis.json"), "{}").unwrap();
        assert_eq!(verify(d, &["analysis.json"]), Ok(()), "a file written later is not sealed");
        for (bad, why) in [("t,x\n0,2\n", "FNV-1a"), ("t,x\n0,1", "7 bytes"), ("", "0 bytes")] {
            std::fs::write(d.join("a.csv"), bad).unwrap();
            let e = message(verify(d, &["a.csv"]));
            assert!(
                e.contains("a.csv") && e.contains("changed after the run ended") && e.contains(why),
                "{e}"
            );
            assert_eq!(verify(d, &["summary.json"]), Ok(()), "only the files asked for are checked");
        }
        std::fs::remove_file(d.join("a.csv")).unwrap();
        assert!(message(verify(d, &["a.csv"])).contains("it is gone"));
        std::fs::write(d.join(SEAL_FILE), "{\"format\": \"x\", \"files\": []}").unwrap();
        assert!(message(verify(d, &["a.csv"])).contains("not a cheerios seal"));
        remove(d).unwrap();
        assert_eq!(verify(d, &["a.csv"]), Ok(()));
    }
}
