//! The run folder, whole: how it is created and replaced (`folder`), what is written into it
//! and how (`writers`, LAMMPS's dumps: one file and one registry line per format), the serde
//! types of every file, shared by writers and readers (`format`; GSD's layout: `gsd`), checkpoint files
//! (`checkpoint`), crash-safe whole-file writes (`atomic`), the run folder's lock (`lock`), the seal of an ended run
//! (`seal`) and the one bounded reader of every file the program reads (`read`).
//!
//! This layer writes and reads files; it runs no simulation and knows no scenario schema
//! (the resolved scenario reaches it as text). Running into a folder, resuming one and the
//! lone-cylinder law of a summary are operations (`crate::ops`).

pub mod atomic;
pub mod checkpoint;
mod folder;
pub mod format;
pub mod gsd;
pub mod lock;
pub mod read;
pub mod seal;
pub mod writers;

pub use checkpoint::{has_checkpoint, StopFlag, CHECKPOINT_FILE};
pub use folder::{RunFolder, SCENARIO_FILE};
pub use format::{BodySummary, CylinderSummary, RunStatus, Summary};
pub use writers::{OutputTable, WriterContext};
