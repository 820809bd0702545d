//! Scenario files: the TOML schema, its defaults, command-line overrides and validation.
//!
//! Every default of the program lives here, once, in the `Default` impls below; the README's
//! scenario reference documents the same values, and every run echoes the resolved scenario
//! (all defaults filled in, cylinders listed one by one) into its output folder.

mod estimate;
pub mod limits;
mod load;
mod overrides;
mod params;
mod physical;
mod schema;
mod shape;
mod slab;
mod validate;

pub use crate::dynamics::ContactModel;
pub use crate::gel::{LatticeKind, Walls};
pub use crate::pipeline::StopWhen;
pub use estimate::{TrajectoryEstimate, LARGE_TRAJECTORY_BYTES, XYZ_BYTES_PER_PARTICLE};
pub use load::default_run_dir;
pub use overrides::apply_override;
pub use schema::{
    BodyEntry, BodyShape, BodySpec, CylinderEntry, CylinderSpec, CylindersConfig, GelConfig, RunConfig,
    Scenario, UnitsConfig,
};
