//! Friction between a cylinder and the gel: one trait, one file per model.
//!
//! A model sees one cylinder's state, the other forces on it this step and the beads it
//! touches, and returns a force and torque on the cylinder; it may also push back on beads
//! (equal and opposite reactions), so a model acting at the interface conserves momentum.
//! Adding a model is one new file implementing `FrictionModel` and one arm in `build`.

mod viscous;

pub use viscous::Viscous;

use rapier2d_f64::math::Vector;

use super::CylinderState;
use crate::force::coupling::Contact;
use crate::scenario::{FrictionConfig, FrictionKind};

/// What a friction model may look at.
pub struct FrictionInput<'a> {
    pub state: &'a CylinderState,
    pub mass: f64,
    pub radius: f64,
    /// Sum of the gel's (normal) forces on the cylinder this step.
    pub gel_force: Vector,
    /// Every other force this step, weight included (what friction has to hold).
    pub driving_force: Vector,
    /// Beads within the cylinder's cutoff, with their forces on it.
    pub contacts: &'a [Contact],
    pub bead_pos: &'a [Vector],
    pub bead_vel: &'a [Vector],
    pub dt: f64,
}

/// Force and torque on the cylinder.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrictionOutput {
    pub force: Vector,
    pub torque: f64,
}

pub trait FrictionModel: Send + Sync {
    fn name(&self) -> &'static str;
    /// Friction on one cylinder; reactions on beads (if any) go to `bead_reactions`.
    fn apply(&self, input: &FrictionInput, bead_reactions: &mut Vec<(u32, Vector)>) -> FrictionOutput;
}

/// The model a `[friction]` table selects.
pub fn build(config: &FrictionConfig) -> Box<dyn FrictionModel> {
    match config.model {
        FrictionKind::Viscous => Box::new(Viscous { zeta: config.zeta }),
    }
}
