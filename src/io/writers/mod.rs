//! Writers of a run folder (LAMMPS's dumps), each an `Observer`, each in its own file. Every
//! row is flushed at the interval it belongs to, so a run stopped by Ctrl-C or a crash leaves
//! valid files up to its last interval.
//!
//! A new format is one new file and one registry line: the file defines the writer's settings
//! (a struct whose fields are its keys of `[output]`, with their defaults: `WriterParams`), its
//! constructor and the `Observer` that writes; the line in `writers!` below names it. The
//! `[output]` table is typed once, when the file is read (`OutputTable`: `interval` and each
//! writer's settings struct), each value's type checked as it is read.

mod writer;

pub use checkpoints::Checkpointer;
pub use cylinders_csv::CylindersCsv;
pub use gsd::{GsdParticles, GsdWriter};
pub use surface_csv::SurfaceCsv;
pub(crate) use writer::{create, end_rows, refuse_link, row_file, write_error, WholeWrites};
pub use writer::{WriterContext, WriterParams};
pub use xyz::ExtendedXyz;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::pipeline::Observer;
use crate::plugin::{deserialize_flat, read_params, union, values_of, PluginParams};

/// The key of `[output]` every writer shares: the interval of rows.
const INTERVAL: &str = "interval";
/// Its default.
const DEFAULT_INTERVAL: f64 = 1.0;

/// The registry: one line per writer (its file and its settings struct). It declares the
/// writer's module and makes the typed `[output]` table, `OutputTable`, with the dispatch
/// over the writers.
macro_rules! writers {
    ($($module:ident::$params:ident),* $(,)?) => {
        $(
            mod $module;
            pub use $module::$params;
        )*

        /// The `[output]` table, typed: the interval of rows and each writer's settings.
        #[derive(Debug, Clone, PartialEq)]
        pub struct OutputTable {
            /// Simulated time between rows.
            pub interval: f64,
            $(
                #[doc = concat!("`", stringify!($params), "`: the settings of `", stringify!($module), "`.")]
                pub $module: $params,
            )*
        }

        impl Default for OutputTable {
            fn default() -> Self {
                Self { interval: DEFAULT_INTERVAL, $($module: <$params>::default(),)* }
            }
        }

        impl OutputTable {
            /// The keys of `[output]`: `interval`, then every writer's keys in registry order.
            pub fn keys() -> Vec<&'static str> {
                union([&[INTERVAL][..], $(<$params>::keys()),*])
            }

            /// Whether `value` has the type `key` takes (every writer that declares it reads it).
            fn check_value(key: &str, value: &toml::Value) -> Result<(), String> {
                if key == INTERVAL {
                    return f64::deserialize(value.clone()).map(|_| ()).map_err(|e| e.to_string());
                }
                let one = [(key.to_string(), value.clone())];
                $(
                    if <$params>::keys().contains(&key) {
                        read_params::<$params>(&one).map_err(|(_, m)| m)?;
                    }
                )*
                Ok(())
            }

            /// The table of `values` (checked; a missing key takes its default).
            fn from_values(values: &[(String, toml::Value)]) -> Result<Self, (String, String)> {
                let interval = match values.iter().find(|(k, _)| k == INTERVAL) {
                    Some((_, v)) => f64::deserialize(v.clone()).map_err(|e| (INTERVAL.to_string(), e.to_string()))?,
                    None => DEFAULT_INTERVAL,
                };
                Ok(Self { interval, $($module: read_params(values)?,)* })
            }

            /// Every key with its value, in order; `resolved` writes out the defaults that
            /// depend on the interval (a resolved scenario records them).
            pub fn values(&self, resolved: bool) -> Vec<(&'static str, toml::Value)> {
                let mut out = vec![(INTERVAL, toml::Value::Float(self.interval))];
                $(
                    let p = if resolved { self.$module.resolved(self.interval) } else { self.$module.clone() };
                    for (k, v) in values_of(&p) {
                        if !out.iter().any(|(o, _)| *o == k) {
                            out.push((k, v));
                        }
                    }
                )*
                out
            }

            /// The table with every default that depends on the interval written out.
            pub fn resolved(&self) -> Self {
                Self { interval: self.interval, $($module: self.$module.resolved(self.interval),)* }
            }

            /// The writers these settings turn on, each on a new file in `ctx.dir`.
            pub fn writers(&self, ctx: &WriterContext) -> Result<Vec<Box<dyn Observer>>, RunError> {
                let outputs = self.files();
                let ctx = &WriterContext { outputs: &outputs, stop: ctx.stop.clone(), ..*ctx };
                let mut out: Vec<Box<dyn Observer>> = Vec::new();
                $(
                    if self.$module.enabled() {
                        out.push(self.$module.create(ctx)?);
                    }
                )*
                Ok(out)
            }

            /// The 3D forms of the writers these settings turn on, each on a new file in
            /// `ctx.dir` (those without one are refused by `unsupported_3d` before a run).
            pub fn writers_3d(&self, ctx: &WriterContext) -> Result<Vec<Box<dyn Observer<Dim3>>>, RunError> {
                let outputs = self.files_3d();
                let ctx = &WriterContext { outputs: &outputs, stop: ctx.stop.clone(), ..*ctx };
                let mut out: Vec<Box<dyn Observer<Dim3>>> = Vec::new();
                $(
                    if self.$module.enabled() && <$params>::FILE_3D.is_some() {
                        out.push(self.$module.create_3d(ctx)?);
                    }
                )*
                Ok(out)
            }

            /// The files the 3D forms of these settings' writers write.
            pub fn files_3d(&self) -> Vec<&'static str> {
                let mut files = Vec::new();
                $(
                    if let (true, Some(file)) = (self.$module.enabled(), <$params>::FILE_3D) {
                        files.push(file);
                    }
                )*
                files
            }

            /// The files of the writers these settings turn on that have no 3D form.
            pub fn unsupported_3d(&self) -> Vec<&'static str> {
                let mut files = Vec::new();
                $(
                    if self.$module.enabled() && <$params>::FILE_3D.is_none() {
                        files.push(<$params>::FILE);
                    }
                )*
                files
            }

            /// The frame interval of the first writer that writes frames, if one is on.
            pub fn frame_interval(&self) -> Option<f64> {
                let mut frames = None;
                $(
                    if self.$module.enabled() {
                        frames = frames.or(self.$module.frame_interval(self.interval));
                    }
                )*
                frames
            }

            /// Problems with the writers' settings, each named by key; `dt` is the time step.
            pub fn problems(&self, dt: f64) -> Vec<(String, String)> {
                let mut out: Vec<(String, String)> = Vec::new();
                let mut cadences: Vec<(&str, &str, f64)> = Vec::new();
                $(
                    let mut v = Vec::new();
                    self.$module.check(dt, &mut v);
                    out.extend(v.into_iter().map(|(k, m)| (k.to_string(), m)));
                    if let Some(f) = self.$module.frame_interval(self.interval).filter(|_| self.$module.enabled()) {
                        cadences.push((<$params>::INTERVAL_KEY, <$params>::FILE, f));
                    }
                )*
                out.extend(cadence_problem(&cadences));
                out
            }

            /// The files the writers of these settings write (the ones that are on).
            pub fn files(&self) -> Vec<&'static str> {
                let mut files = Vec::new();
                $(
                    if self.$module.enabled() {
                        files.push(<$params>::FILE);
                    }
                )*
                files
            }
        }

        /// Every file a writer may write, whatever the settings and the dimension.
        pub(crate) fn all_files() -> Vec<&'static str> {
            let mut files = vec![$(<$params>::FILE),*];
            files.extend([$(<$params>::FILE_3D),*].into_iter().flatten().filter(|f| !files.contains(f)).collect::<Vec<_>>());
            files
        }
    };
}

mod bodies_csv;
mod height_csv;

writers! {
    cylinders_csv::CylinderRows,
    surface_csv::SurfaceRows,
    xyz::Frames,
    gsd::GsdFrames,
    checkpoints::Checkpoints,
}

/// The run has one frame cadence: frame writers that are on must share their interval.
fn cadence_problem(cadences: &[(&str, &str, f64)]) -> Option<(String, String)> {
    let (key0, file0, f0) = cadences.first()?;
    let (key, file, f) = cadences.iter().find(|c| c.2 != *f0)?;
    Some((
        key.to_string(),
        format!(
            "{file} and {file0} are written at one frame cadence: got {key} = {f} and {key0} = {f0} \
             (give them the same interval)"
        ),
    ))
}

impl Serialize for OutputTable {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.values(false))
    }
}

impl<'de> Deserialize<'de> for OutputTable {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let values = deserialize_flat(d, &Self::keys(), Self::check_value)?;
        Self::from_values(&values).map_err(|(k, m)| serde::de::Error::custom(format!("`{k}`: {m}")))
    }
}
