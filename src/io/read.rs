//! The one way the program reads a file: only regular files (a FIFO would block for ever,
//! `/dev/zero` never ends, a folder is no file), each kind of file under a size cap checked
//! before anything is read, every refusal naming the file and the cap. Errors keep their
//! `std::io::ErrorKind` (a missing file stays `NotFound`), so callers keep their messages.

use std::fs::File;
use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// Cap of `checkpoint.bin`: the state of the largest gel (`MAX_BEADS`, 16 Mi beads, about 100
/// bytes each in postcard) with room to spare.
pub const CHECKPOINT_CAP: u64 = 8 << 30;
/// Cap of `summary.json`, a sweep's `plan.json`, a point's `record.json`: a summary of
/// 10,000 cylinders is about 3 MB.
pub const JSON_CAP: u64 = 64 << 20;
/// Cap of a sweep's `manifest.tsv` (10,000 points of a few hundred bytes).
pub const MANIFEST_CAP: u64 = 64 << 20;
/// Cap of a TOML file: a scenario file (`scenario::limits::MAX_SCENARIO_BYTES` is this), a
/// run folder's `scenario.toml`, a plan's `source.toml`.
pub const TOML_CAP: u64 = 1 << 20;
/// Cap of an output CSV or XYZ read back by analysis (streamed, never held whole).
pub const OUTPUT_CAP: u64 = 1 << 40;

fn refused(path: &Path, message: String) -> Error {
    Error::new(ErrorKind::InvalidData, format!("{message} ({})", path.display()))
}

/// Opens `path` for reading if it is a regular file of at most `cap` bytes; the type is
/// checked before opening (opening a FIFO blocks until a writer comes).
pub fn open_regular(path: &Path, cap: u64) -> std::io::Result<File> {
    let meta = std::fs::metadata(path)?;
    let check = |meta: &std::fs::Metadata| {
        if !meta.is_file() {
            return Err(refused(
                path,
                "not a regular file (a folder, FIFO, socket or device): only regular files are read".into(),
            ));
        }
        if meta.len() > cap {
            return Err(refused(
                path,
                format!("{} bytes, more than the {cap} bytes a file of its kind may hold", meta.len()),
            ));
        }
        Ok(())
    };
    check(&meta)?;
    let file = File::open(path)?;
    // The name may have been replaced between the two looks: check what was opened.
    check(&file.metadata()?)?;
    Ok(file)
}

/// The bytes of `path`, a regular file of at most `cap` bytes (read with the cap too: a file
/// that grows while read is cut off and refused).
pub fn read_bytes(path: &Path, cap: u64) -> std::io::Result<Vec<u8>> {
    let file = open_regular(path, cap)?;
    let mut bytes = Vec::new();
    file.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(refused(
            path,
            format!("grew past the {cap} bytes a file of its kind may hold while read"),
        ));
    }
    Ok(bytes)
}

/// `read_bytes` as UTF-8 text.
pub fn read_text(path: &Path, cap: u64) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path, cap)?).map_err(|e| {
        refused(path, format!("not UTF-8 text (invalid byte at {})", e.utf8_error().valid_up_to()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder and a device are refused without reading, a file over its cap is refused
    /// whole, a missing file keeps `NotFound`, a small file is read.
    #[test]
    fn only_small_regular_files_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let err = read_bytes(dir.path(), 10).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        let err = read_bytes(Path::new("/dev/zero"), 10).unwrap_err();
        assert!(err.to_string().contains("/dev/zero"), "{err}");
        let f = dir.path().join("a.txt");
        std::fs::write(&f, "12345").unwrap();
        assert!(read_bytes(&f, 4).unwrap_err().to_string().contains("more than the 4 bytes"));
        assert_eq!(read_text(&f, 5).unwrap(), "12345");
        assert_eq!(read_bytes(&dir.path().join("none"), 5).unwrap_err().kind(), ErrorKind::NotFound);
    }
}
