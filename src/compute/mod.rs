//! Computes: observables derived from the state (docs/model.md, "Observables"), no side
//! effects.

mod clusters;
mod outcome;
mod surface;

pub use clusters::{cluster_labels, neighbour_gaps, pair_gap};
pub use outcome::{Outcome, OutcomeTracker};
pub use surface::{surface_profile, SurfacePoint};
