//! Integrators of the gel: the damped leap-frog of docs/model.md on plain arrays (the generic
//! path: the structured kernel's reference and the benchmark's baseline; the engine steps the
//! gel with `crate::kernel`, which fuses the same update into its bond sweep), and the
//! stability bound.

mod leapfrog;
mod stability;

pub use leapfrog::{leapfrog_step, ArrayBeads};
pub(crate) use stability::{
    band_edge_rate, lattice_bond_rate, power_iteration_rate, time_step_bound, BondList, POWER_ITERATIONS,
    POWER_MARGIN,
};
