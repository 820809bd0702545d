//! The cylinders: rigid bodies in Rapier (`rigid`) and the friction the gel exerts on them
//! (`friction`, one model per file behind one trait). Friction is the engine's one "fix": it
//! acts on a cylinder's velocity after the force field, through `apply_friction`.

pub mod friction;
mod rigid;

pub use rigid::{Cylinder, CylinderState, RigidSetup, RigidSnapshot, RigidWorld};

use rapier2d_f64::math::Vector;

use friction::{FrictionInput, FrictionModel, FrictionOutput};

/// The friction stage of cylinder `i`, shared by the step and the tests: the model's force
/// for this step, its stick state applied (the x velocity zeroed), and the cylinder's user
/// force set to `other + friction` (`other`: the force field's total on it). Reactions on
/// beads, if the model has any, are left in `reactions` for the caller to apply.
pub fn apply_friction(
    world: &mut RigidWorld,
    i: usize,
    model: &mut dyn FrictionModel,
    input: &FrictionInput,
    other: Vector,
    reactions: &mut Vec<(u32, Vector)>,
) -> FrictionOutput {
    reactions.clear();
    let out = model.apply(input, reactions);
    if out.stick {
        world.stop_x(i);
    }
    world.set_force(i, other + out.force, out.torque);
    out
}
