//! What every writer shares: the settings trait its file implements (`WriterParams`), what it
//! is made with (`WriterContext`), and how it opens its file and names its write errors.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::RunError;
use crate::io::checkpoint::StopFlag;
use crate::pipeline::Observer;
use crate::plugin::PluginParams;

/// Creates a new file, refusing to replace one (run folders are never silently overwritten);
/// or, resuming (`append`), opens the existing one to write on at its end. Neither follows a
/// symbolic link (`create_new` is O_EXCL, which refuses one; an existing file is looked at
/// first), so no write leaves the folder through one. Errors name the file.
pub(crate) fn create(path: &Path, append: bool) -> Result<BufWriter<File>, RunError> {
    if append {
        refuse_link(path)?;
    }
    let file = if append {
        std::fs::OpenOptions::new().append(true).open(path)
    } else {
        std::fs::OpenOptions::new().write(true).create_new(true).open(path)
    };
    let file = file.map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })?;
    Ok(BufWriter::new(file))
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

/// A write error of the file at `path`, named (`RunError::Write`).
pub(crate) fn write_error(path: &Path) -> impl Fn(csv::Error) -> RunError + '_ {
    move |e| RunError::Write { file: path.to_path_buf(), message: e.to_string() }
}

/// What a writer is made with.
pub struct WriterContext<'a> {
    /// The run folder.
    pub dir: &'a Path,
    /// The simulation box for formats that record one: the gel's width (or period), and its
    /// depth plus room for the cylinders above it.
    pub cell: [f64; 2],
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
}
