//! The bodies on the gel, in either dimension (`Dimension`: `Dim2`, `Dim3`): rigid bodies in Rapier (`rigid`: the 2D cylinders, their state,
//! `RigidBodies`, and what steps it, `RigidPipeline`; `rigid3`: the same for the spheres and
//! rods of a 3D slab; both over one source for Rapier's world, `world.rs`), their parameters
//! (`params`), and the friction the gel exerts on them (`friction`, one model per file behind
//! one trait). Friction is the engine's one "fix": it acts on a cylinder's velocity after the
//! force field, through `apply_friction`.

mod dimension;
pub mod friction;
mod params;
mod rigid;
pub mod rigid3;

pub use dimension::{BodiesOf, BodyMotion, BodyStateOf, Dim2, Dim3, Dimension, RigidWorld};
pub use params::{BodyParams, ContactModel, ContactParams, CylinderParams, Shape};
pub use rigid::{Cylinder, CylinderState, RigidBodies, RigidPipeline, RigidSetup};

use crate::geometry::SpaceVector;

use friction::{FrictionInput, FrictionMemory, FrictionModel, FrictionOutput};

/// Angular quantities of dimension `D` (a scalar in 2D, a vector in 3D).
type Angular<D> = <<D as Dimension>::V as SpaceVector>::Angular;

/// The friction stage of body `i`, shared by the step and the tests: the model's force for
/// this step, its stick state applied (the horizontal velocity zeroed), and the body's user
/// force set to `other + friction` (`other`: the force field's total on it), its torque to the
/// field's `other_torque` and friction's (`RigidWorld::torque`). Reactions on beads, if the
/// model has any, are left in `reactions` for the caller to apply.
#[allow(clippy::too_many_arguments)] // the stage's inputs, each from another part of the state
pub fn apply_friction<D: Dimension>(
    world: &mut D::World,
    bodies: &mut BodiesOf<D>,
    i: usize,
    model: &dyn FrictionModel<D::V>,
    memory: &mut FrictionMemory,
    input: &FrictionInput<D::V>,
    (other, other_torque): (D::V, Angular<D>),
    reactions: &mut Vec<(u32, D::V)>,
) -> FrictionOutput<D::V> {
    reactions.clear();
    let out = model.apply(input, memory, reactions);
    if out.stick {
        D::World::stop_horizontal(bodies, i);
    }
    let torque = D::World::torque(other_torque, out.torque);
    world.set_user_force(bodies, i, other + out.force, torque);
    out
}
