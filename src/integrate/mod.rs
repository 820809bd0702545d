//! Integrators of the gel: the damped leap-frog of docs/model.md on plain arrays (the generic
//! path: the structured kernel's reference and the benchmark's baseline; the engine steps the
//! gel with `crate::kernel`, which fuses the same update into its bond sweep). The time-step
//! bound of the force terms is `force::stability`.

mod leapfrog;

pub use crate::gel::ArrayBeads;
pub use leapfrog::leapfrog_step;
