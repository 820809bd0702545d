//! The simulation's parameters: plain data with nothing of the input format in them, each part
//! the type of the module that consumes it (the force field's `force::FieldParams`, the
//! cylinders' `dynamics::{CylinderParams, ContactParams}`) gathered with what the pipeline
//! itself consumes (the lattice to build, the gel-only relaxation, the clock, the outcome's
//! thresholds). `scenario::params` makes them from a scenario (the one place that does); the
//! Rust API may also build them directly.

use crate::dynamics::{BodyParams, ContactParams, CylinderParams};
use crate::force::terms::GelTerms;
use crate::force::FieldParams;
use crate::gel::{LatticeKind, Walls};

/// Everything a `Simulation` is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationParams {
    /// The bead network.
    pub gel: GelParams,
    /// The cylinders, in id order.
    pub cylinders: Vec<CylinderParams>,
    /// Cylinder-cylinder contact.
    pub contact: ContactParams,
    /// Time step of the gel and of Rapier alike.
    pub dt: f64,
    /// The cylinders' x (and rotation) is held until this time.
    pub release_time: f64,
    /// Two cylinders whose gap is below this are in one cluster.
    pub cluster_gap: f64,
    /// Beads and cylinders slower than this are at rest (an arrest needs it).
    pub rest_speed: f64,
}

/// Everything a 3D `Simulation<Dim3>` is built from (docs/model.md, "Three dimensions"): the
/// 2D parameters' meaning, with the slab's extent in z and its walls there, and spheres and
/// rods for cylinders.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabSimulationParams {
    /// The bead network: its bond law, beads and terms as in 2D; `width` the x extent, `depth`
    /// the thickness, `walls` the walls in x. The slab is FCC with close-packed (triangular)
    /// layers, so `lattice` must be `Triangular`, and it is built stress-free (`prestressed`
    /// false).
    pub gel: GelParams,
    /// The z extent: beads fill 0 <= z <= length.
    pub length: f64,
    /// The walls in z.
    pub walls_z: Walls,
    /// The bodies, in id order.
    pub bodies: Vec<BodyParams>,
    /// Body-body contact.
    pub contact: ContactParams,
    /// Time step of the gel and of Rapier alike.
    pub dt: f64,
    /// The bodies' horizontal motion (and rotation) is held until this time.
    pub release_time: f64,
    /// Two bodies whose gap is below this are in one cluster.
    pub cluster_gap: f64,
    /// Beads and bodies slower than this are at rest.
    pub rest_speed: f64,
}

/// The bead network (docs/model.md, "Gel").
#[derive(Debug, Clone, PartialEq)]
pub struct GelParams {
    /// Lattice of the beads.
    pub lattice: LatticeKind,
    /// Side walls (the bottom row is always pinned).
    pub walls: Walls,
    /// Spring constant K of every bond.
    pub stiffness: f64,
    /// L of the bond energy: spring rest length and the r^-6 scale.
    pub bond_length: f64,
    /// Domain width W: beads fill 0 <= x <= W.
    pub width: f64,
    /// Domain depth H: beads fill 0 <= y <= H; the top row is the free surface.
    pub depth: f64,
    /// Build at spacing L (pre-stressed) instead of the stress-free r0.
    pub prestressed: bool,
    /// Viscous damping b of every bead.
    pub damping: f64,
    /// Mass of a bead.
    pub bead_mass: f64,
    /// The optional gel terms (cohesion, gravity: `force::terms`).
    pub terms: GelTerms,
    /// The gel-only relaxation before loading stops below this largest force...
    pub relax_tolerance: f64,
    /// ...or after this many steps.
    pub relax_max_steps: u64,
}

impl GelParams {
    /// The force field's parameters: this gel's bond law, beads and terms, and the soft
    /// cylinder-cylinder pair when `contact` asks for it.
    pub fn field(&self, contact: &ContactParams) -> FieldParams {
        FieldParams {
            stiffness: self.stiffness,
            bond_length: self.bond_length,
            bead_mass: self.bead_mass,
            damping: self.damping,
            terms: self.terms.clone(),
            soft_contact_cutoff: contact.soft_cutoff(),
        }
    }
}

/// How long a run goes, when it stops early, and when observers see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPlan {
    /// Simulated time to run, at most.
    pub duration: f64,
    /// When to stop before `duration`.
    pub stop_when: StopWhen,
    /// Simulated time between output observations (rows of the CSV files).
    pub output_interval: f64,
    /// Simulated time between frames, if any writer wants frames.
    pub frame_interval: Option<f64>,
}

/// When a run stops before its duration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopWhen {
    /// Run for the whole duration.
    Never,
    /// Stop when all cylinders form one cluster.
    Coalesced,
    /// Stop when the outcome is decided: one cluster, or an arrest (docs/model.md, "Outcome").
    Decided,
}
