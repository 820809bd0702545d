//! The bodies on a 3D slab in Rapier (`rapier3d-f64`): spheres (balls) and rods (capsules),
//! each a 6-degree-of-freedom dynamic body. Rapier's world itself (`world`: the sets,
//! `RigidBodies`, and their step) is one source with the 2D cylinders' (`rigid`); this file
//! holds what is 3D's: a body's shape and state (a unit quaternion), its collider with the
//! periodic ghosts in x and z, the axes held while it settles.

use rapier3d_f64::math::{Rotation, Vector};
use rapier3d_f64::prelude::*;

use super::params::{BodyParams, ContactModel, ContactParams, Shape};
use crate::force::Body;

use rapier3d_f64 as rapier;
// One source compiled once per dimension, as Rapier's (world.rs's module doc).
#[allow(clippy::duplicate_mod)]
#[path = "world.rs"]
mod world;

pub use world::RigidBodies;
use world::{Sets, Stepping};

/// The box's periods in x and z.
type Periods = [Option<f64>; 2];

/// A body's static properties, as `world` needs them.
type BodyInfo = StaticBody;

/// A centre outside the periodic box, folded into it.
fn wrap(t: Vector, [px, pz]: Periods) -> Option<Vector> {
    let fold = |v: f64, p: Option<f64>| match p {
        Some(p) if !(0.0..p).contains(&v) => Some(v.rem_euclid(p)),
        _ => None,
    };
    match (fold(t.x, px), fold(t.z, pz)) {
        (None, None) => None,
        (x, z) => Some(Vector::new(x.unwrap_or(t.x), t.y, z.unwrap_or(t.z))),
    }
}

/// A body's rotation that lays the x axis along `angle` (radians from x towards z) in the
/// horizontal plane: a turn of -angle about y.
pub fn lying_at(angle: f64) -> Rotation {
    Rotation::from_rotation_y(-angle)
}

/// Static properties of one body.
#[derive(Debug, Clone)]
pub struct StaticBody {
    /// Sphere or rod.
    pub shape: Shape,
    /// Radius R.
    pub radius: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Weight (force).
    pub weight: f64,
    /// Gel-body length scale sigma of the (sigma/d)^12 wall.
    pub sigma: f64,
    /// Cutoff of that wall.
    pub cutoff: f64,
}

impl StaticBody {
    /// Half a rod's axis segment in the body's own frame (along x); zero for a sphere.
    fn local_half_axis(&self) -> Vector {
        match self.shape {
            Shape::Sphere => Vector::ZERO,
            Shape::Rod { length } => Vector::new(0.5 * length, 0.0, 0.0),
        }
    }

    /// The body in `state`, as the force terms see it.
    pub fn body(&self, state: &BodyState) -> Body<Vector> {
        let half_axis = match self.shape {
            Shape::Sphere => Vector::ZERO,
            Shape::Rod { .. } => state.rotation * self.local_half_axis(),
        };
        Body {
            pos: state.pos,
            half_axis,
            radius: self.radius,
            mass: self.mass,
            weight: self.weight,
            sigma: self.sigma,
            cutoff: self.cutoff,
        }
    }
}

impl From<&BodyParams> for StaticBody {
    fn from(p: &BodyParams) -> Self {
        Self {
            shape: p.shape,
            radius: p.radius,
            mass: p.mass,
            weight: p.weight,
            sigma: p.sigma,
            cutoff: p.cutoff,
        }
    }
}

/// A body's kinematic state as Rapier holds it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// Centre.
    pub pos: Vector,
    /// Orientation, a unit quaternion (a rod's axis is its x axis).
    pub rotation: Rotation,
    /// Velocity of the centre.
    pub vel: Vector,
    /// Angular velocity.
    pub omega: Vector,
}

impl RigidBodies {
    /// The state of body i in Rapier now.
    pub fn state(&self, i: usize) -> BodyState {
        let rb = self.body(i);
        BodyState { pos: rb.translation(), rotation: *rb.rotation(), vel: rb.linvel(), omega: rb.angvel() }
    }

    /// Every body's state now, into `out` (no allocation once it is sized).
    pub fn states_into(&self, out: &mut Vec<BodyState>) {
        out.clear();
        out.extend((0..self.len()).map(|i| self.state(i)));
    }

    /// Moves a state by hand (tests and set-up only).
    pub fn set_state(&mut self, i: usize, state: BodyState) {
        let rb = self.body_mut(i);
        rb.set_translation(state.pos, true);
        rb.set_rotation(state.rotation, true);
        rb.set_linvel(state.vel, true);
        rb.set_angvel(state.omega, true);
        self.realign_ghosts();
    }

    /// Zeroes body i's horizontal velocity (static friction holding it).
    pub fn stop_horizontal(&mut self, i: usize) {
        let rb = self.body_mut(i);
        let v = rb.linvel();
        rb.set_linvel(Vector::new(0.0, v.y, 0.0), true);
    }
}

/// How the world is built.
pub struct RigidSetup<'a> {
    /// The bodies, in id order.
    pub bodies: &'a [BodyParams],
    /// Body-body contact.
    pub contact: &'a ContactParams,
    /// y of the surface the bodies' heights are measured from.
    pub surface_y: f64,
    /// Rapier's time step.
    pub dt: f64,
    /// Hold every body's x, z and rotation until `release`.
    pub hold: bool,
    /// Periods of the slab in x and z.
    pub periods: Periods,
}

/// What steps the bodies and can be rebuilt from the parameters.
pub struct RigidPipeline {
    stepping: Stepping,
    /// Whether anything can turn each body (see `new`); its rotation is locked if not.
    turns: Vec<bool>,
    statics: Vec<StaticBody>,
    periods: Periods,
}

impl RigidPipeline {
    /// The pipeline of `s` (no bodies: `bodies` makes them, a checkpoint restores them).
    ///
    /// A body's rotation is free when something can turn it: the coupling turns a rod, and
    /// friction in Rapier's contacts any body. Otherwise (a sphere in frictionless or soft
    /// contact) it is locked, as the 2D cylinders' is, and for the same reason (Rapier's
    /// contact solver spins bodies next to their periodic ghosts with nothing to stop them).
    pub fn new(s: &RigidSetup) -> Self {
        let contacts = s.contact.model == ContactModel::Rapier;
        let rubbing = contacts && s.contact.friction > 0.0;
        Self {
            // The exact kick: a rod's tilt is too weakly damped for Rapier's (docs/model.md, "Substeps").
            stepping: Stepping::new(
                s.dt,
                s.contact.solver_iterations,
                contacts,
                s.periods,
                s.bodies.len(),
                true,
            ),
            turns: s.bodies.iter().map(|b| rubbing || matches!(b.shape, Shape::Rod { .. })).collect(),
            statics: s.bodies.iter().map(StaticBody::from).collect(),
            periods: s.periods,
        }
    }

    /// The bodies of `s` at rest in Rapier: a dynamic body each with its ball or capsule, and
    /// on a periodic slab massless ghost copies one period away along each periodic axis and
    /// both (up to 8).
    pub fn bodies(&self, s: &RigidSetup) -> RigidBodies {
        let groups = world::contact_groups(self.stepping.contacts);
        let ghosts = ghost_offsets(self.periods);
        let mut sets = Sets::new();
        for (spec, &turns) in s.bodies.iter().zip(&self.turns) {
            let axes = if s.hold { held_axes() } else { world::free_axes(turns) };
            let centre = Vector::new(spec.x, s.surface_y + spec.height, spec.z);
            let body = world::gel_body(centre, spec.mass, spec.weight, axes)
                .rotation(lying_at(spec.angle).to_scaled_axis());
            let collider = |offset: Vector, mass: f64| {
                world::gel_collider(shape_of(spec), offset, mass, s.contact.friction, groups)
            };
            sets.insert(body, collider, spec.mass, &ghosts);
        }
        RigidBodies::new(sets, s.hold)
    }

    /// Whether `bodies` (from a checkpoint) are this pipeline's; `Err` says what differs.
    pub fn check(&self, bodies: &RigidBodies) -> Result<(), String> {
        bodies.check_count(self.statics.len(), "bodies")
    }

    /// The bodies' static properties, in id order.
    pub fn statics(&self) -> &[StaticBody] {
        &self.statics
    }

    /// Whether Rapier resolves the bodies' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.stepping.contacts
    }

    /// What friction has to hold on body i: the field's forces `other`, the contact force of
    /// the last step and the weight.
    pub fn driving_force(&self, bodies: &RigidBodies, i: usize, other: Vector) -> Vector {
        other + bodies.contact_force(i) - Vector::new(0.0, self.statics[i].weight, 0.0)
    }

    /// Sets body i's user force and torque for the coming step.
    pub fn set_force(&mut self, bodies: &mut RigidBodies, i: usize, force: Vector, torque: Vector) {
        self.stepping.set_force(bodies, i, force, torque);
    }

    /// Frees the bodies' horizontal motion and rotation after the settling hold.
    pub fn release(&self, bodies: &mut RigidBodies) {
        bodies.lock(|i| world::free_axes(self.turns[i]), false);
    }

    /// One Rapier step of dt with the forces set since the last one.
    pub fn step(&mut self, b: &mut RigidBodies) {
        self.stepping.step(b, &self.statics);
    }
}

/// The ghosts' offsets on a slab with these periods: one period along each periodic axis and
/// along both, either way.
fn ghost_offsets([px, pz]: Periods) -> Vec<Vector> {
    let steps = |p: Option<f64>| p.map_or(vec![0.0], |p| vec![-p, 0.0, p]);
    let mut out = Vec::new();
    for &dx in &steps(px) {
        for &dz in &steps(pz) {
            if (dx, dz) != (0.0, 0.0) {
                out.push(Vector::new(dx, 0.0, dz));
            }
        }
    }
    out
}

fn held_axes() -> LockedAxes {
    LockedAxes::TRANSLATION_LOCKED_X | LockedAxes::TRANSLATION_LOCKED_Z | LockedAxes::ROTATION_LOCKED
}

/// A body's collider shape: a ball, or a capsule along its local x axis.
fn shape_of(spec: &BodyParams) -> ColliderBuilder {
    match spec.shape {
        Shape::Sphere => ColliderBuilder::ball(spec.radius),
        Shape::Rod { length } => ColliderBuilder::capsule_x(0.5 * length, spec.radius),
    }
}

impl BodyParams {
    /// The body's smallest principal moment of inertia, from the mass properties Rapier gives
    /// its collider (the ghosts across a seam are massless): 2 m R^2 / 5 for a sphere, a rod's
    /// about its axis. The rolling drag's stability bound goes with it.
    pub fn least_inertia(&self) -> f64 {
        let i = shape_of(self).mass(self.mass).build().mass_properties().principal_inertia();
        i.x.min(i.y).min(i.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The least moment of inertia against the solids' formulas: a ball's 2 m R^2 / 5, and a
    /// capsule's about its axis, its mass shared by volume between the cylinder (m R^2 / 2)
    /// and the two half balls (2 m R^2 / 5). To rounding (1e-12).
    #[test]
    fn least_inertia_is_the_solids() {
        let body = |shape: Shape, radius: f64, mass: f64| BodyParams {
            shape,
            x: 0.0,
            z: 0.0,
            height: 0.0,
            angle: 0.3,
            radius,
            weight: 1.0,
            mass,
            sigma: 2.0 * radius,
            cutoff: 4.0 * radius,
            friction: Default::default(),
        };
        let sphere = body(Shape::Sphere, 2.0, 3.0).least_inertia();
        assert!((sphere / (0.4 * 3.0 * 4.0) - 1.0).abs() < 1e-12, "{sphere}");
        let (r, l, m) = (1.5_f64, 6.0_f64, 2.0_f64);
        let (cylinder, balls) =
            (std::f64::consts::PI * r * r * l, 4.0 / 3.0 * std::f64::consts::PI * r.powi(3));
        let rho = m / (cylinder + balls);
        let axis = rho * (cylinder * r * r / 2.0 + balls * 0.4 * r * r);
        let rod = body(Shape::Rod { length: l }, r, m).least_inertia();
        assert!((rod / axis - 1.0).abs() < 1e-12, "{rod} against {axis}");
    }

    /// A rod turning next to the seams of a slab periodic in x and z: its 8 ghosts stay one
    /// period away in the world frame, however far it has turned (attached to the body, they
    /// would turn with it, and Rapier would see the rod's image where it is not).
    #[test]
    fn ghosts_stay_one_period_away_as_a_rod_turns() {
        let rod = BodyParams {
            shape: Shape::Rod { length: 5.0 },
            x: 1.0,
            z: 1.0,
            height: 0.0,
            angle: 0.4,
            radius: 1.0,
            weight: 1.0,
            mass: 1.0,
            sigma: 2.0,
            cutoff: 4.0,
            friction: Default::default(),
        };
        let contact = ContactParams {
            model: ContactModel::Rapier,
            friction: 0.0,
            soft_cutoff_factor: 2.0,
            solver_iterations: 1,
        };
        let setup = RigidSetup {
            bodies: std::slice::from_ref(&rod),
            contact: &contact,
            surface_y: 5.0,
            dt: 0.01,
            hold: false,
            periods: [Some(20.0), Some(20.0)],
        };
        let mut pipeline = RigidPipeline::new(&setup);
        let mut bodies = pipeline.bodies(&setup);
        assert_eq!(bodies.ghost_offsets_now().len(), 8);
        for _ in 0..300 {
            pipeline.set_force(&mut bodies, 0, Vector::new(0.0, 1.0, 0.0), Vector::new(0.1, 1.0, 0.0));
            pipeline.step(&mut bodies);
            for (now, offset) in bodies.ghost_offsets_now() {
                // One rotation and its inverse of a 20-long vector: a few ulps of 20.
                assert!((now - offset).length() < 1e-12, "ghost at {now:?}, expected {offset:?}");
            }
        }
        assert!(bodies.state(0).omega.length() > 1.0, "the rod must have turned");
    }
}
