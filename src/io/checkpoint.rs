//! Checkpoint files. `checkpoint.bin` in a run folder holds the engine's whole state
//! (`pipeline::State`), the run folder's `scenario.toml` and the length of every output
//! file, written between two steps (`writers::Checkpointer`: every `output.checkpoint_interval`
//! of simulated time, every `output.checkpoint_wall_seconds` of wall-clock time, and when a
//! signal stops the run). Resuming from one is an operation (`ops::resume`): it truncates each
//! output file to its recorded length, rebuilds the simulation from `scenario.toml`, restores
//! the state and runs on, so every output file then holds the bytes of the uninterrupted run.
//!
//! Encoding: postcard (compact, stable, documented wire format; serde). The file starts with
//! `format::CHECKPOINT_MAGIC`, ends with a checksum of all before it, and is written
//! atomically (`atomic`), so a crash while writing leaves the previous checkpoint; a second
//! signal while one is written waits for its rename (`writing`). A checkpoint also records the
//! build identity of the numerics (`crate::NUMERICS`), the run it belongs to (a digest of its
//! scenario) and a digest of each output file's checkpointed part; `read_checkpoint` and
//! `ops::resume` refuse any mismatch, naming the file and the field.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use super::atomic::write_atomically;
use super::format::{Checkpoint, FileLength, CHECKPOINT_MAGIC, CHECKSUM_BYTES};
use super::gsd;
use super::read::{open_regular, read_bytes, CHECKPOINT_CAP, OUTPUT_CAP};
use crate::dynamics::Dimension;
use crate::error::RunError;
use crate::pipeline::State;
use crate::relax::RelaxProgress;
use crate::util::Fnv64;

/// Raised once the checkpoint a stop asked for is in place (`mark_stop_saved`): until then a
/// second signal must not end the process, whose folder would hold no checkpoint of the stop.
static STOP_SAVED: AtomicBool = AtomicBool::new(false);

/// Whether the checkpoint of a requested stop has been written (read by signal handlers).
pub fn stop_saved() -> bool {
    STOP_SAVED.load(Ordering::SeqCst)
}

/// Says that the stop's checkpoint (or a relaxed folder's files) is in place.
pub fn mark_stop_saved() {
    STOP_SAVED.store(true, Ordering::SeqCst);
}

/// The run identity written into a checkpoint: FNV-1a 64 of the run folder's scenario.toml.
pub fn run_identity(scenario_toml: &str) -> String {
    Fnv64::of(scenario_toml.as_bytes())
}

/// FNV-1a 64 of the checkpointed part of the first `len` bytes of `path` (16 hex digits):
/// all of them, or for a GSD file those after its header (the header is rewritten at every
/// frame: `gsd`); `Err` also when the file is shorter.
pub fn prefix_digest(path: &Path, len: u64) -> std::io::Result<String> {
    let mut h = Fnv64::default();
    hash_range(path, digest_start(path), len, &mut h)?;
    Ok(h.hex())
}

/// Where the checkpointed part of an output file starts: 0, or after a GSD file's header.
fn digest_start(path: &Path) -> u64 {
    let gsd = path.file_name().and_then(|n| n.to_str()).is_some_and(gsd::is_gsd);
    if gsd {
        gsd::HEADER_BYTES
    } else {
        0
    }
}

/// The checkpointed length of the output file `path` of `len` bytes: all of it, or a GSD
/// file's bytes up to its index (the index is rewritten at every frame: `gsd`).
fn checkpointed_len(path: &Path, len: u64) -> std::io::Result<u64> {
    if digest_start(path) > 0 {
        return gsd::checkpointed_range(path).map(|(_, end)| end);
    }
    Ok(len)
}

/// Feeds bytes `from..to` of `path` to `h`.
fn hash_range(path: &Path, from: u64, to: u64, h: &mut Fnv64) -> std::io::Result<()> {
    use std::io::{Seek, SeekFrom};
    let mut file = open_regular(path, OUTPUT_CAP)?;
    file.seek(SeekFrom::Start(from))?;
    let mut rest = file.take(to - from);
    let mut buf = vec![0u8; 1 << 16];
    let mut seen = from;
    loop {
        let n = rest.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
        seen += n as u64;
    }
    if seen < to {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            "shorter than its recorded length",
        ));
    }
    Ok(())
}

/// The prefix digests of a run's output files, carried from one checkpoint to the next so that
/// each checkpoint reads only what was appended since the last (the files only grow).
#[derive(Debug, Default)]
pub struct PrefixDigests(Vec<(String, u64, Fnv64)>);

impl PrefixDigests {
    /// The digest of the checkpointed part of the first `len` bytes of `dir/name`.
    fn digest(&mut self, dir: &Path, name: &str, len: u64) -> std::io::Result<String> {
        let path = dir.join(name);
        let start = digest_start(&path);
        let at = match self.0.iter().position(|(n, _, _)| n == name) {
            Some(i) => i,
            None => {
                self.0.push((name.to_string(), start, Fnv64::default()));
                self.0.len() - 1
            }
        };
        let (_, done, h) = &mut self.0[at];
        if *done > len {
            (*done, *h) = (start, Fnv64::default());
        }
        hash_range(&path, *done, len, h)?;
        *done = len;
        Ok(h.hex())
    }
}

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// A request to stop a run between two steps, with a checkpoint: shared by whoever asks (the
/// CLI's signal handlers, the Python front) and the run's `writers::Checkpointer`, which looks at
/// it after every step. It holds the number of the signal that asked (0: nobody asked).
#[derive(Debug, Clone, Default)]
pub struct StopFlag(pub Arc<AtomicUsize>);

impl StopFlag {
    /// A flag nobody has raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the run to stop, for `signal` (2 SIGINT, 15 SIGTERM; it sets the exit status).
    pub fn request(&self, signal: i32) {
        self.0.store(signal.max(1) as usize, Ordering::SeqCst);
    }

    /// The signal that asked, if one did.
    pub fn requested(&self) -> Option<i32> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

/// Whether `dir` holds a checkpoint (a run that can be resumed).
pub fn has_checkpoint(dir: &Path) -> bool {
    dir.join(CHECKPOINT_FILE).is_file()
}

/// Writes `dir/checkpoint.bin` for `state` (between two steps), with the current length and
/// prefix digest of each of the run's output files `outputs` that exists (the writers flush
/// whole rows at every output time, so these are whole intervals), and `relax`, the progress
/// of an interrupted minimisation (`None` for a run).
pub fn write_checkpoint<D: Dimension>(
    dir: &Path,
    state: &State<D>,
    scenario_toml: &str,
    outputs: &[&str],
    digests: &mut PrefixDigests,
    relax: Option<&RelaxProgress>,
) -> Result<(), RunError> {
    let mut files = Vec::new();
    for name in outputs.iter().filter(|&&n| n != CHECKPOINT_FILE) {
        let named = |e: std::io::Error| RunError::Write { file: dir.join(name), message: e.to_string() };
        match std::fs::symlink_metadata(dir.join(name)) {
            Ok(m) => {
                let bytes = checkpointed_len(&dir.join(name), m.len()).map_err(named)?;
                let fnv1a64 = digests.digest(dir, name, bytes).map_err(named)?;
                files.push(FileLength { file: name.to_string(), bytes, fnv1a64 });
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(named(e)),
        }
    }
    let checkpoint = CheckpointRef {
        cheerios_version: crate::VERSION,
        numerics: crate::NUMERICS,
        run: &run_identity(scenario_toml),
        scenario_toml,
        files: &files,
        state,
        relax,
    };
    let mut bytes = CHECKPOINT_MAGIC.to_vec();
    postcard::to_io(&checkpoint, &mut bytes).map_err(|e| RunError::Write {
        file: dir.join(CHECKPOINT_FILE),
        message: format!("cannot encode the state: {e}"),
    })?;
    let mut h = Fnv64::default();
    h.update(&bytes);
    bytes.extend_from_slice(&h.value().to_le_bytes());
    let _writing = super::atomic::Writing::start();
    write_atomically(&dir.join(CHECKPOINT_FILE), |out| out.write_all(&bytes))
}

/// `format::Checkpoint` by reference, field for field (the same bytes): writing a checkpoint
/// copies no state.
#[derive(serde::Serialize)]
#[serde(bound = "")]
struct CheckpointRef<'a, D: Dimension> {
    cheerios_version: &'a str,
    numerics: &'a str,
    run: &'a str,
    scenario_toml: &'a str,
    files: &'a [FileLength],
    state: &'a State<D>,
    relax: Option<&'a RelaxProgress>,
}

/// Reads `dir/checkpoint.bin` of a 2D run (`read_checkpoint_of`).
pub fn read_checkpoint(dir: &Path) -> Result<Checkpoint, RunError> {
    read_checkpoint_of(dir)
}

/// Reads `dir/checkpoint.bin` of a run in dimension `D`; every failure is a `RunError::Resume`
/// naming the file and, for a mismatch, the field that differs (a checkpoint of the other
/// dimension does not decode: it is refused as damaged, after its checksum held).
pub fn read_checkpoint_of<D: Dimension>(dir: &Path) -> Result<Checkpoint<D>, RunError> {
    let path = dir.join(CHECKPOINT_FILE);
    let bad = |message: String| RunError::Resume { path: path.clone(), message };
    let bytes = read_bytes(&path, CHECKPOINT_CAP).map_err(|e| {
        bad(if e.kind() == std::io::ErrorKind::NotFound {
            "no checkpoint: the run wrote none (it finished, or was killed before its first checkpoint; run \
             it again)"
                .into()
        } else {
            format!("cannot read: {e}")
        })
    })?;
    if !bytes.starts_with(CHECKPOINT_MAGIC.as_slice()) {
        return Err(bad("not a cheerios checkpoint (or one of another format version)".into()));
    }
    let Some(split) = bytes.len().checked_sub(CHECKSUM_BYTES).filter(|&s| s >= CHECKPOINT_MAGIC.len()) else {
        return Err(bad("damaged: cut short (no checksum); run again".into()));
    };
    let (payload, sum) = bytes.split_at(split);
    let mut h = Fnv64::default();
    h.update(payload);
    let recorded = u64::from_le_bytes(sum.try_into().expect("8 bytes"));
    if h.value() != recorded {
        return Err(bad(format!(
            "damaged: its checksum is {recorded:016x} but its bytes give {}; run again",
            h.hex()
        )));
    }
    let checkpoint: Checkpoint<D> = postcard::from_bytes(&payload[CHECKPOINT_MAGIC.len()..])
        .map_err(|e| bad(format!("damaged ({e}); run again")))?;
    check_identity(&checkpoint).map_err(bad)?;
    Ok(checkpoint)
}

/// The version, build and run identities of a decoded checkpoint.
fn check_identity<D: Dimension>(c: &Checkpoint<D>) -> Result<(), String> {
    if c.cheerios_version != crate::VERSION {
        return Err(format!(
            "field cheerios_version: written by cheerios {}, this is {}: only the same program promises the \
             same bits",
            c.cheerios_version,
            crate::VERSION
        ));
    }
    if c.numerics != crate::NUMERICS {
        return Err(format!(
            "field numerics: written by a build of cheerios {} with other numerics (build identity {}, this \
             build {}): only the same build promises the same bits; resume with that build, or run again",
            c.cheerios_version,
            c.numerics,
            crate::NUMERICS
        ));
    }
    if c.run != run_identity(&c.scenario_toml) {
        return Err(format!(
            "field run: the run identity {} is not its scenario's ({}): damaged",
            c.run,
            run_identity(&c.scenario_toml)
        ));
    }
    Ok(())
}

/// The checkpoint of `dir` (for messages).
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join(CHECKPOINT_FILE)
}
