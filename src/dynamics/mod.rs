//! The bodies on the gel: rigid bodies in Rapier (`rigid`: the 2D cylinders, their state,
//! `RigidBodies`, and what steps it, `RigidPipeline`; `rigid3`: the same for the spheres and
//! rods of a 3D slab; both over one source for Rapier's world, `world.rs`), their parameters
//! (`params`), and the friction the gel exerts on them (`friction`, one model per file behind
//! one trait). Friction is the engine's one "fix": it acts on a cylinder's velocity after the
//! force field, through `apply_friction`.

pub mod friction;
mod params;
mod rigid;
pub mod rigid3;

pub use params::{BodyParams, ContactModel, ContactParams, CylinderParams, Shape};
pub use rigid::{Cylinder, CylinderState, RigidBodies, RigidPipeline, RigidSetup};

use rapier2d_f64::math::Vector;

use friction::{FrictionInput, FrictionMemory, FrictionModel, FrictionOutput};

/// The friction stage of cylinder `i`, shared by the step and the tests: the model's force
/// for this step, its stick state applied (the x velocity zeroed), and the cylinder's user
/// force set to `other + friction` (`other`: the force field's total on it). Reactions on
/// beads, if the model has any, are left in `reactions` for the caller to apply.
#[allow(clippy::too_many_arguments)] // the stage's inputs, each from another part of the state
pub fn apply_friction(
    pipeline: &mut RigidPipeline,
    bodies: &mut RigidBodies,
    i: usize,
    model: &dyn FrictionModel,
    memory: &mut FrictionMemory,
    input: &FrictionInput,
    other: Vector,
    reactions: &mut Vec<(u32, Vector)>,
) -> FrictionOutput {
    reactions.clear();
    let out = model.apply(input, memory, reactions);
    if out.stick {
        bodies.stop_x(i);
    }
    pipeline.set_force(bodies, i, other + out.force, out.torque);
    out
}
