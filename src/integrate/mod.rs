//! Integrators of the gel: the damped leap-frog of docs/model.md and its stability bound.

mod leapfrog;
mod stability;

pub(crate) use leapfrog::leapfrog_step;
pub(crate) use stability::{power_iteration_rate, time_step_bound};
