//! The cylinders in Rapier (2D): one dynamic body with a ball collider per cylinder. Rapier's
//! world itself (`world`: the sets, `RigidBodies`, and their step) is one source with the 3D
//! bodies' (`rigid3`); this file holds what is 2D's: a cylinder's static properties and state
//! (an angle), its collider with the periodic ghosts in x, the axes held while it settles.

use rapier2d_f64::prelude::*;

use super::params::{ContactModel, ContactParams, CylinderParams};
use crate::force::Body;

use rapier2d_f64 as rapier;
// One source compiled once per dimension, as Rapier's (world.rs's module doc).
#[allow(clippy::duplicate_mod)]
#[path = "world.rs"]
mod world;

pub use world::RigidBodies;
use world::{Sets, Stepping};

/// The box's period in x, with periodic walls.
type Periods = Option<f64>;

/// A cylinder's static properties, as `world` needs them.
type BodyInfo = Cylinder;

/// A centre outside the periodic box, folded into it.
fn wrap(t: Vector, period: Periods) -> Option<Vector> {
    let p = period?;
    (!(0.0..p).contains(&t.x)).then(|| Vector::new(t.x.rem_euclid(p), t.y))
}

/// Static properties of one cylinder.
#[derive(Debug, Clone)]
pub struct Cylinder {
    /// Radius R.
    pub radius: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Weight (force).
    pub weight: f64,
    /// Gel-cylinder length scale sigma of the (sigma/r)^12 wall.
    pub sigma: f64,
    /// Cutoff of that wall.
    pub cutoff: f64,
}

impl Cylinder {
    /// The cylinder at `pos`, as the force terms see it.
    pub fn body(&self, pos: Vector) -> Body {
        Body {
            pos,
            half_axis: Vector::ZERO,
            radius: self.radius,
            mass: self.mass,
            weight: self.weight,
            sigma: self.sigma,
            cutoff: self.cutoff,
        }
    }
}

/// A cylinder's kinematic state as Rapier holds it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderState {
    /// Centre.
    pub pos: Vector,
    /// Rotation angle.
    pub angle: f64,
    /// Velocity of the centre.
    pub vel: Vector,
    /// Angular velocity.
    pub omega: f64,
}

impl RigidBodies {
    /// The state of cylinder i in Rapier now.
    pub fn state(&self, i: usize) -> CylinderState {
        let rb = self.body(i);
        CylinderState {
            pos: rb.translation(),
            angle: rb.rotation().angle(),
            vel: rb.linvel(),
            omega: rb.angvel(),
        }
    }

    /// Every cylinder's state in Rapier now, in id order.
    pub fn states(&self) -> Vec<CylinderState> {
        (0..self.len()).map(|i| self.state(i)).collect()
    }

    /// Every cylinder's state now, into `out` (no allocation once it is sized).
    pub fn states_into(&self, out: &mut Vec<CylinderState>) {
        out.clear();
        out.extend((0..self.len()).map(|i| self.state(i)));
    }

    /// Moves a state by hand (tests and set-up only).
    pub fn set_state(&mut self, i: usize, state: CylinderState) {
        let rb = self.body_mut(i);
        rb.set_translation(state.pos, true);
        rb.set_rotation(Rotation::new(state.angle), true);
        rb.set_linvel(state.vel, true);
        rb.set_angvel(state.omega, true);
        self.realign_ghosts();
    }

    /// Zeroes cylinder i's x velocity (static friction holding it; see `FrictionOutput::stick`).
    pub fn stop_x(&mut self, i: usize) {
        let rb = self.body_mut(i);
        let v = rb.linvel();
        rb.set_linvel(Vector::new(0.0, v.y), true);
    }
}

/// How the world is built.
pub struct RigidSetup<'a> {
    /// The cylinders, in id order.
    pub cylinders: &'a [CylinderParams],
    /// Cylinder-cylinder contact.
    pub contact: &'a ContactParams,
    /// y of the surface the cylinders' heights are measured from.
    pub surface_y: f64,
    /// Rapier's time step.
    pub dt: f64,
    /// Hold every cylinder's x and rotation until `release`.
    pub hold_x: bool,
    /// Period of the gel in x, with periodic walls.
    pub period: Option<f64>,
}

/// What steps the cylinders and can be rebuilt from the parameters (see the module doc).
pub struct RigidPipeline {
    stepping: Stepping,
    /// Rotation locked for good: nothing exerts a torque on the cylinders (see `new`).
    no_rotation: bool,
    cylinders: Vec<Cylinder>,
}

impl RigidPipeline {
    /// The pipeline of `s` (no bodies: `bodies` makes them, a checkpoint restores them).
    ///
    /// The rotation is locked when nothing exerts a torque on the cylinders (no friction
    /// model with a torque, no friction in cylinder-cylinder contacts): it is then no degree
    /// of freedom of the model, and Rapier's contact solver was seen to spin periodic
    /// cylinders (5e-6 to 5e-5 rad per time unit after an impact; the ghost colliders one
    /// period away are involved) with nothing to stop them.
    pub fn new(s: &RigidSetup) -> Self {
        let rotation = s.cylinders.iter().any(|c| c.friction.exerts_torque())
            || (s.contact.model == ContactModel::Rapier && s.contact.friction > 0.0);
        let contacts = s.contact.model == ContactModel::Rapier;
        Self {
            // Rapier's own substepped kick, which the golden trajectories hold (docs/model.md, "Substeps").
            stepping: Stepping::new(
                s.dt,
                s.contact.solver_iterations,
                contacts,
                s.period,
                s.cylinders.len(),
                false,
            ),
            no_rotation: !rotation,
            cylinders: s.cylinders.iter().map(Cylinder::from).collect(),
        }
    }

    /// The cylinders of `s` at rest in Rapier: one dynamic body with a ball collider each (and,
    /// with periodic walls, ghost copies one period to either side).
    pub fn bodies(&self, s: &RigidSetup) -> RigidBodies {
        let groups = world::contact_groups(self.stepping.contacts);
        let axes = if s.hold_x { held_axes() } else { world::free_axes(!self.no_rotation) };
        let ghosts: Vec<Vector> =
            s.period.map_or(vec![], |p| vec![Vector::new(-p, 0.0), Vector::new(p, 0.0)]);
        let mut sets = Sets::new();
        for spec in s.cylinders {
            let centre = Vector::new(spec.x, s.surface_y + spec.height);
            let ball = |offset: Vector, mass: f64| {
                world::gel_collider(
                    ColliderBuilder::ball(spec.radius),
                    offset,
                    mass,
                    s.contact.friction,
                    groups,
                )
            };
            sets.insert(world::gel_body(centre, spec.mass, spec.weight, axes), ball, spec.mass, &ghosts);
        }
        RigidBodies::new(sets, s.hold_x)
    }

    /// Whether `bodies` (from a checkpoint) are this pipeline's cylinders; `Err` says what differs.
    pub fn check(&self, bodies: &RigidBodies) -> Result<(), String> {
        bodies.check_count(self.cylinders.len(), "cylinders")
    }

    /// The cylinders' static properties, in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        &self.cylinders
    }

    /// Whether Rapier resolves the cylinders' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.stepping.contacts
    }

    /// What friction has to hold on cylinder i: the field's forces `other`, the contact force
    /// of the last step and the weight.
    pub fn driving_force(&self, bodies: &RigidBodies, i: usize, other: Vector) -> Vector {
        other + bodies.contact_force(i) - Vector::new(0.0, self.cylinders[i].weight)
    }

    /// Sets cylinder i's user force and torque for the coming step.
    pub fn set_force(&mut self, bodies: &mut RigidBodies, i: usize, force: Vector, torque: f64) {
        self.stepping.set_force(bodies, i, force, torque);
    }

    /// Frees the cylinders' x and rotation after the settling hold.
    pub fn release(&self, bodies: &mut RigidBodies) {
        bodies.lock(|_| world::free_axes(!self.no_rotation), false);
    }

    /// One Rapier step of dt with the forces set since the last one.
    pub fn step(&mut self, b: &mut RigidBodies) {
        self.stepping.step(b, &self.cylinders);
    }
}

impl From<&CylinderParams> for Cylinder {
    fn from(p: &CylinderParams) -> Self {
        Self { radius: p.radius, mass: p.mass, weight: p.weight, sigma: p.sigma, cutoff: p.cutoff }
    }
}

fn held_axes() -> LockedAxes {
    LockedAxes::TRANSLATION_LOCKED_X | LockedAxes::ROTATION_LOCKED
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::friction::Friction;

    /// A periodic cylinder that turns (contact friction frees its rotation) keeps its two ghosts
    /// one period away along x: attached to the body, they would turn with it, and Rapier would
    /// see the cylinder's image where it is not.
    #[test]
    fn ghosts_stay_one_period_away_as_a_cylinder_turns() {
        let cylinder = CylinderParams {
            x: 1.0,
            height: 0.0,
            radius: 1.0,
            weight: 1.0,
            mass: 1.0,
            sigma: 2.0,
            cutoff: 4.0,
            friction: Friction::default(),
        };
        let contact = ContactParams {
            model: ContactModel::Rapier,
            friction: 0.5,
            soft_cutoff_factor: 2.0,
            solver_iterations: 1,
        };
        let setup = RigidSetup {
            cylinders: std::slice::from_ref(&cylinder),
            contact: &contact,
            surface_y: 5.0,
            dt: 0.01,
            hold_x: false,
            period: Some(20.0),
        };
        let mut pipeline = RigidPipeline::new(&setup);
        let mut bodies = pipeline.bodies(&setup);
        assert_eq!(bodies.ghost_offsets_now().len(), 2);
        for _ in 0..300 {
            pipeline.set_force(&mut bodies, 0, Vector::new(0.0, 1.0), 1.0);
            pipeline.step(&mut bodies);
            for (now, offset) in bodies.ghost_offsets_now() {
                // One rotation and its inverse of a 20-long vector: a few ulps of 20.
                assert!((now - offset).length() < 1e-12, "ghost at {now:?}, expected {offset:?}");
            }
        }
        assert!(bodies.state(0).angle.abs() > 1.0, "the cylinder must have turned");
    }
}
