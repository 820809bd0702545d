//! The engine's parameters: plain data, owned by the engine, with nothing of the input format
//! in them. `scenario::params` makes them from a scenario (the one place that does); the Rust
//! API may also build them directly.

use crate::dynamics::friction::Friction;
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
    /// Cutoff of the non-bonded -(L/r)^6 cohesion (length units), if it is on.
    pub cohesion_cutoff: Option<f64>,
    /// Gravity on beads (0 for none).
    pub gravity: f64,
    /// The gel-only relaxation before loading stops below this largest force...
    pub relax_tolerance: f64,
    /// ...or after this many steps.
    pub relax_max_steps: u64,
}

/// One cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderParams {
    /// Centre x at the start.
    pub x: f64,
    /// Centre height above the relaxed surface at the start.
    pub height: f64,
    /// Radius R.
    pub radius: f64,
    /// Weight (force, applied as gravity in Rapier).
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Gel-cylinder length scale sigma of the (sigma/r)^12 wall (length units).
    pub sigma: f64,
    /// Cutoff of that wall (length units; the energy is shifted to 0 there).
    pub cutoff: f64,
    /// Friction between this cylinder and the gel.
    pub friction: Friction,
}

/// Cylinder-cylinder contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Rapier's contacts or the soft pair.
    pub model: ContactModel,
    /// Coulomb coefficient of Rapier's contacts.
    pub friction: f64,
    /// Cutoff of the soft pair, in units of the summed radii.
    pub soft_cutoff_factor: f64,
    /// Rapier's substeps per step.
    pub solver_iterations: usize,
}

/// How cylinders touch each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// Rapier's contact pipeline (no overlap, restitution 0, Coulomb friction).
    Rapier,
    /// The paper's pair energy (2R/r)^12 between cylinder centres.
    Soft,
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
