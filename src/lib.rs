//! cheerios: the elastic Cheerios effect, simulated. Heavy rigid cylinders (Rapier bodies) sink
//! into a bead-network gel (ours), and the dents they make pull their neighbours in.
//!
//! Layout, after Rapier and LAMMPS:
//! - `scenario`: the TOML schema, every default, overrides and validation;
//! - `gel`: the particle system (flat arrays) and its lattice;
//! - `force`: force terms (bond, cohesion, gel-cylinder coupling, soft cylinder contact);
//! - `integrate`: the gel's damped leap-frog and its stability bound;
//! - `kernel`: the structured lattice kernel (bonds and leap-frog fused, SIMD, bands of rows);
//! - `dynamics`: the cylinders in Rapier and the friction models;
//! - `pipeline`: `Simulation`, its step as named stages, and the run loop with observers;
//! - `analysis`: reading a run folder back and measuring it (profile fit, Figs. 2C, 2D, 3);
//! - `compute`: observables (surface profile, gaps, clusters, outcome);
//! - `report`: `cheerios reproduce`, every simulated result of the paper and REPORT.md;
//! - `relax`: static equilibria by FIRE energy minimisation;
//! - `dump`: writers of the run folder (CSV, extended XYZ, JSON);
//! - `output`: the run folder itself;
//! - `sweep`: parameter sweeps over a grid (parallel, resumable) and their phase diagram.

pub mod analysis;
pub mod compute;
pub mod dump;
pub mod dynamics;
pub mod error;
pub mod force;
pub mod gel;
pub mod geometry;
pub mod integrate;
pub mod kernel;
pub mod output;
pub mod pipeline;
pub mod plot;
pub mod relax;
pub mod report;
pub mod scenario;
pub mod sweep;
pub mod util;

pub use error::{InputError, RunError};
pub use pipeline::{Observation, Observer, RunReport, Simulation};
pub use scenario::Scenario;

/// The program version stamped into every run folder.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
