//! cheerios: the elastic Cheerios effect, simulated. Heavy rigid cylinders (Rapier bodies) sink
//! into a bead-network gel (ours), and the dents they make pull their neighbours in.
//!
//! Layout, after Rapier and LAMMPS (the layers and a step's data flow: docs/architecture.md):
//! - `scenario`: the input: the TOML schema, every default, overrides, validation, and the one
//!   conversion into the engine's parameters;
//! - `gel`: the particle system (the beads' arrays behind accessors) and its lattice;
//! - `force`: force terms (bond, cohesion, gravity, gel-cylinder coupling, soft cylinder
//!   contact) and `ForceField`, all of them built and evaluated in one place;
//! - `integrate`: the damped leap-frog on plain arrays (the generic path: the kernel's
//!   reference and the benchmark's baseline) and the stability bound;
//! - `kernel`: the structured lattice kernel (bonds and leap-frog fused, SIMD, bands of rows);
//! - `dynamics`: the dimension as a type (`Dimension`: `Dim2`, `Dim3`), the bodies in Rapier
//!   (2D cylinders, 3D spheres and rods, one source for Rapier's world in both) and the
//!   friction models (one file each, one law for both dimensions);
//! - `pipeline`: the engine's parameters, `SimulationBuilder` (and `Simulation::new_3d`),
//!   `Simulation<D>` with its step as named stages, and the run loop with observers;
//! - `compute`: observables (surface profile, gaps, clusters, outcome, predicted contacts);
//! - `io`: the run folder: its writers (CSV, extended XYZ, GSD, checkpoints; one file each),
//!   `scenario.toml` and `summary.json`, the serde types of every file in it (`io::format`),
//!   checkpoints and bitwise resume (`io::checkpoint`), crash-safe writes;
//! - `ops`: a run, a resume and a relaxation into a run folder, as the fronts call them;
//! - `analysis`: reading a run folder back and measuring it (profile fit, Figs. 2C, 2D, 3),
//!   with the lone-cylinder reference a many-cylinder analysis needs (`analysis::lone`);
//! - `relax`: static equilibria by FIRE energy minimisation on the same force field;
//! - `plot`: figures and movies;
//! - `report`: `cheerios reproduce`, every simulated result of the paper and REPORT.md;
//! - `sweep`: parameter sweeps over a grid (parallel, resumable) and their phase diagram;
//! - `units`: the lattices' elastic constants and the map from physical units to the model's;
//! - `plugin`: flat TOML tables whose keys plug-ins declare (friction models, writers);
//! - `geometry`: spatial queries (crate-internal); `error`: the error types; `util`: small
//!   helpers (the seeded generator).

#![warn(missing_docs)]

pub mod analysis;
pub mod compute;
pub mod dynamics;
pub mod error;
pub mod force;
pub mod gel;
pub(crate) mod geometry;
pub mod integrate;
pub mod io;
pub mod kernel;
pub mod ops;
pub mod pipeline;
pub mod plot;
pub mod plugin;
pub mod relax;
pub mod report;
pub mod scenario;
pub mod sweep;
pub mod units;
pub mod util;

pub use error::{InputError, RunError};
pub use pipeline::{Observation, Observer, RunReport, Simulation};
pub use scenario::Scenario;

/// The program version stamped into every run folder.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The build identity of the numerics (`build.rs`: a digest of the numerics modules' source,
/// the compiler, the target and its CPU features, the optimisation settings); a checkpoint
/// records it and `resume` refuses one written by another build.
pub const NUMERICS: &str = env!("CHEERIOS_NUMERICS");
