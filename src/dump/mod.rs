//! Dumps: writers of a run folder, each an `Observer`, each in its own file. Every row is
//! flushed at the interval it belongs to, so a run stopped by Ctrl-C or a crash leaves valid
//! files up to its last interval.
//!
//! A new format is one new file and one registry line: the file defines the writer's settings
//! (a struct whose fields are its keys of `[output]`, with their defaults: `WriterParams`), its
//! constructor and the `Observer` that writes; the line in `writers!` below names it.

pub use checkpoint::Checkpointer;
pub use cylinders_csv::CylindersCsv;
pub use surface_csv::SurfaceCsv;
pub use xyz::ExtendedXyz;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::RunError;
use crate::pipeline::Observer;
use crate::plugin::{read_params, union, KeyRegistry, KeyTable, PluginParams};

/// Creates a new file, refusing to replace one (run folders are never silently overwritten);
/// or, resuming (`append`), opens the existing one to write on at its end. Errors name the file.
pub(crate) fn create(path: &Path, append: bool) -> Result<BufWriter<File>, RunError> {
    let file = if append {
        std::fs::OpenOptions::new().append(true).open(path)
    } else {
        std::fs::OpenOptions::new().write(true).create_new(true).open(path)
    };
    let file = file.map_err(|e| RunError::Write { file: path.to_path_buf(), message: e.to_string() })?;
    Ok(BufWriter::new(file))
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
    pub stop: Option<crate::output::checkpoint::StopFlag>,
}

/// A writer's settings, defined in the writer's own file.
pub trait WriterParams: PluginParams {
    /// The file it writes in the run folder.
    const FILE: &'static str;
    /// Whether these settings turn it on.
    fn enabled(&self) -> bool;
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

/// The key of `[output]` every writer shares: the interval of rows.
const INTERVAL: &str = "interval";

/// The registry: one line per writer (its file and its settings struct). It declares the
/// writer's module and makes the `[output]` keys and the dispatch over the writers.
macro_rules! writers {
    ($($module:ident::$params:ident),* $(,)?) => {
        $(
            mod $module;
            pub use $module::$params;
        )*

        /// The keys of `[output]`: `interval`, then every writer's keys in registry order.
        pub struct OutputKeys;

        impl KeyRegistry for OutputKeys {
            fn keys() -> Vec<&'static str> {
                union([&[INTERVAL][..], $(<$params>::KEYS),*])
            }

            fn defaults() -> Vec<(&'static str, toml::Value)> {
                let mut d = vec![(INTERVAL, toml::Value::Float(1.0))];
                $(d.extend(crate::plugin::values_of(&<$params>::default()));)*
                d
            }
        }

        impl KeyTable<OutputKeys> {
            /// The writers these settings turn on, each on a new file in `ctx.dir`.
            pub fn writers(&self, ctx: &WriterContext) -> Result<Vec<Box<dyn Observer>>, RunError> {
                let values = self.filled().entries().to_vec();
                let mut out: Vec<Box<dyn Observer>> = Vec::new();
                $(
                    let p: $params = read_params(&values).map_err(|(k, m)| bad_setting(&k, &m))?;
                    if p.enabled() {
                        out.push(p.create(ctx)?);
                    }
                )*
                Ok(out)
            }

            /// The frame interval of the first writer that writes frames, if one is on.
            pub fn frame_interval(&self) -> Option<f64> {
                let values = self.filled().entries().to_vec();
                let interval = self.interval();
                let mut frames = None;
                $(
                    if let Ok(p) = read_params::<$params>(&values) {
                        if p.enabled() {
                            frames = frames.or(p.frame_interval(interval));
                        }
                    }
                )*
                frames
            }

            /// Problems with the writers' settings, each named by key; `dt` is the time step.
            pub fn problems(&self, dt: f64) -> Vec<(String, String)> {
                let values = self.filled().entries().to_vec();
                let mut out: Vec<(String, String)> = Vec::new();
                $(
                    match read_params::<$params>(&values) {
                        Ok(p) => {
                            let mut v = Vec::new();
                            p.check(dt, &mut v);
                            out.extend(v.into_iter().map(|(k, m)| (k.to_string(), m)));
                        }
                        Err(e) => out.push(e),
                    }
                )*
                out
            }

            /// Every writer's keys with their values, typed.
            fn typed_values(&self) -> Vec<(&'static str, toml::Value)> {
                let values = self.filled().entries().to_vec();
                let mut out = Vec::new();
                $(
                    if let Ok(p) = read_params::<$params>(&values) {
                        out.extend(crate::plugin::values_of(&p.resolved(self.interval())));
                    }
                )*
                out
            }

            /// The files the writers of these settings write (the ones that are on).
            pub fn files(&self) -> Vec<&'static str> {
                let values = self.filled().entries().to_vec();
                let mut files = Vec::new();
                $(
                    if read_params::<$params>(&values).is_ok_and(|p| p.enabled()) {
                        files.push(<$params>::FILE);
                    }
                )*
                files
            }
        }

        /// Every file a writer may write, whatever the settings.
        pub(crate) const ALL_FILES: &[&str] = &[$(<$params>::FILE),*];
    };
}

writers! {
    cylinders_csv::CylinderRows,
    surface_csv::SurfaceRows,
    xyz::Frames,
    checkpoint::Checkpoints,
}

/// The `[output]` table.
pub type OutputTable = KeyTable<OutputKeys>;

impl KeyTable<OutputKeys> {
    /// Simulated time between rows.
    pub fn interval(&self) -> f64 {
        self.number(INTERVAL).unwrap_or(f64::NAN)
    }

    /// The table with every key, each value re-written from the typed settings (so `5` reads
    /// back as `5.0`) and every default that depends on the interval written out, as a resolved
    /// scenario holds it. Call on a table whose settings read.
    pub fn normalised(&self) -> OutputTable {
        let mut t = self.filled();
        t.set(INTERVAL, toml::Value::Float(self.interval())).expect("a registered key");
        for (k, v) in self.typed_values() {
            t.set(k, v).expect("a registered key");
        }
        t
    }
}

fn bad_setting(key: &str, message: &str) -> RunError {
    RunError::Output(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("output.{key}: {message}"),
    ))
}
