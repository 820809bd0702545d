//! What every writer shares: the settings trait its file implements (`WriterParams`), what it
//! is made with (`WriterContext`), and how it opens its file and names its write errors.

use std::fs::File;
use std::io::Write;
use std::path::Path;

use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::io::checkpoint::StopFlag;
use crate::pipeline::Observer;
use crate::plugin::PluginParams;

/// Creates a new file, refusing to replace one (run folders are never silently overwritten);
/// or, resuming (`append`), opens the existing one to write on at its end. Neither follows a
/// symbolic link (`create_new` is O_EXCL, which refuses one; an existing file is looked at
/// first), so no write leaves the folder through one. Errors name the file.
pub(crate) fn create(path: &Path, append: bool) -> Result<WholeWrites, RunError> {
    if append {
        refuse_link(path)?;
    }
    // O_APPEND in both cases: after a failed write is cut back, the next write lands at the end.
    let file = if append {
        std::fs::OpenOptions::new().append(true).open(path)
    } else {
        std::fs::OpenOptions::new().append(true).create_new(true).open(path)
    };
    let named = |e: std::io::Error| RunError::Write { file: path.to_path_buf(), message: e.to_string() };
    let file = file.map_err(named)?;
    let whole = file.metadata().map_err(named)?.len();
    Ok(WholeWrites { file, buf: Vec::with_capacity(CHUNK), whole, pending: 0 })
}

/// Bytes buffered before they go to the file (a frame of a big gel is written in chunks).
const CHUNK: usize = 1 << 20;

/// A row file written whole records at a time: what is written between two `flush`es (an
/// output interval's rows, a frame) reaches the file whole, or, when a write fails (a full
/// disk, a file size limit), the file is cut back to its length at the last `flush`, so it
/// never ends in a torn row; the error says so (or that the cut failed too).
pub(crate) struct WholeWrites {
    file: File,
    buf: Vec<u8>,
    /// The file's length at the last whole record.
    whole: u64,
    /// Bytes of the current record already in the file.
    pending: u64,
}

impl WholeWrites {
    /// Writes the buffer to the file; on failure cuts the file back to its last whole record.
    fn drain(&mut self) -> std::io::Result<()> {
        match self.file.write_all(&self.buf) {
            Ok(()) => {
                self.pending += self.buf.len() as u64;
                self.buf.clear();
                Ok(())
            }
            Err(e) => {
                self.buf.clear();
                self.pending = 0;
                let note = match self.file.set_len(self.whole) {
                    Ok(()) => "the file is cut back to its last whole row".to_string(),
                    Err(cut) => format!("and it cannot be cut back to its last whole row ({cut})"),
                };
                Err(std::io::Error::new(e.kind(), format!("{e}; {note}")))
            }
        }
    }
}

impl Write for WholeWrites {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() >= CHUNK {
            self.drain()?;
        }
        Ok(bytes.len())
    }

    /// Ends a whole record: the rest of it goes to the file.
    fn flush(&mut self) -> std::io::Result<()> {
        self.drain()?;
        self.whole += std::mem::take(&mut self.pending);
        Ok(())
    }
}

/// `Err` when `path` is a symbolic link (or anything but a regular file): a run folder's
/// output files are its own, and writing through a link would write outside it.
pub(crate) fn refuse_link(path: &Path) -> Result<(), RunError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.is_file() => Err(RunError::Write {
            file: path.to_path_buf(),
            message: if m.file_type().is_symlink() {
                "is a symbolic link: output files are written only as regular files inside the run folder \
                 (remove the link)"
                    .into()
            } else {
                "is not a regular file (remove it)".into()
            },
        }),
        _ => Ok(()),
    }
}

/// A row file: new with its `header`, or (`append`, resuming) the existing one written on at
/// its end.
pub(crate) fn row_file(
    path: &Path,
    append: bool,
    header: &[&str],
) -> Result<csv::Writer<WholeWrites>, RunError> {
    let mut out = csv::Writer::from_writer(create(path, append)?);
    if !append {
        out.write_record(header).map_err(write_error(path))?;
        end_rows(&mut out, path)?;
    }
    Ok(out)
}

/// Ends an interval's rows: they reach the file together (a crash leaves whole intervals).
pub(crate) fn end_rows(out: &mut csv::Writer<WholeWrites>, path: &Path) -> Result<(), RunError> {
    out.flush().map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })
}

/// A write error of the file at `path`, named (`RunError::Write`).
pub(crate) fn write_error(path: &Path) -> impl Fn(csv::Error) -> RunError + '_ {
    move |e| RunError::Write { file: path.to_path_buf(), message: e.to_string() }
}

/// What a writer is made with.
pub struct WriterContext<'a> {
    /// The run folder.
    pub dir: &'a Path,
    /// The simulation box for formats that record one: the gel's width (or period), its
    /// depth plus room for the bodies above it, and in 3D its length (or z period; 0 in 2D).
    pub cell: [f64; 3],
    /// Resuming from a checkpoint: write on at the end of the existing files (truncated to the
    /// checkpoint), without headers.
    pub append: bool,
    /// The stop flag the checkpointer watches (a signal, the Python front).
    pub stop: Option<StopFlag>,
    /// The files this run's writers write (the checkpointer records their lengths); the
    /// registry fills it in.
    pub outputs: &'a [&'static str],
}

/// A writer's settings, defined in the writer's own file.
pub trait WriterParams: PluginParams {
    /// The file it writes in the run folder.
    const FILE: &'static str;
    /// Whether these settings turn it on.
    fn enabled(&self) -> bool;
    /// The key of its frame interval (frame writers share one cadence: `OutputTable::problems`).
    const INTERVAL_KEY: &'static str = "frame_interval";
    /// The interval of the frames it writes, if it writes frames (it is then called at frame
    /// times; rows are written at the output interval).
    fn frame_interval(&self, _output_interval: f64) -> Option<f64> {
        None
    }
    /// The settings with every default that depends on the output interval written out (a
    /// resolved scenario records them).
    fn resolved(&self, _output_interval: f64) -> Self {
        self.clone()
    }
    /// Range checks; `dt` is the time step.
    fn check(&self, _dt: f64, _out: &mut Vec<(&'static str, String)>) {}
    /// The writer, on a new file.
    fn create(&self, ctx: &WriterContext) -> Result<Box<dyn Observer>, RunError>;
    /// The file its 3D form writes; `None`: it has no 3D form (a 3D scenario that turns it on
    /// is refused, naming it).
    const FILE_3D: Option<&'static str> = None;
    /// Its 3D form, on a new file (called only when `FILE_3D` is set).
    fn create_3d(&self, ctx: &WriterContext) -> Result<Box<dyn Observer<Dim3>>, RunError> {
        Err(RunError::Write { file: ctx.dir.join(Self::FILE), message: "this format has no 3D form".into() })
    }
}
