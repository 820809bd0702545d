//! The gel: a bead network (`beads`: `Gel`, the particle system), its beads held as structure
//! of arrays (`store`), its lattice (`lattice`), and plain id-ordered arrays for the generic
//! path (`arrays`). `fcc` builds the 3D slab (FCC).
//!
//! The gel owns its particles. Force terms (`crate::force`) add their forces into the store's
//! accumulator, the structured kernel (`crate::kernel`) adds the bonds and moves the beads in
//! one sweep, and the coupling layer exchanges forces with the cylinders.

mod arrays;
mod beads;
pub mod fcc;
pub mod lattice;
pub mod store;

pub use arrays::ArrayBeads;
pub use beads::{BeadView, Gel};
pub use lattice::{LatticeInfo, LatticeKind, Walls};
