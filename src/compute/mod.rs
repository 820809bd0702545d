//! Computes: observables derived from the state (docs/model.md, "Observables"), no side
//! effects.

mod clusters;
mod outcome;
pub mod prediction;
pub mod sanity;
mod surface;

pub use clusters::{
    body_cluster_labels, body_gap, cluster_labels, neighbour_gaps, neighbour_pairs, pair_gap,
};
pub use outcome::{Outcome, OutcomeInput, OutcomeTracker};
pub use surface::{surface_profile, SurfacePoint};
