//! Rapier's side of the coupling: one dynamic body with a ball collider per cylinder, split as
//! Rapier splits it. `RigidBodies` is state: Rapier's sets (bodies, colliders, joints, islands,
//! broad and narrow phase with the contacts' warm-start impulses) and what a step leaves for the
//! next one, all serialisable, so a checkpoint holds it as it is. `RigidPipeline` holds what can
//! be rebuilt from the parameters: Rapier's `PhysicsPipeline` and `CCDSolver` (workspaces), the
//! integration parameters, each cylinder's static properties and this step's scratch.
//!
//! Settings that matter (docs/model.md, "Rigid bodies in Rapier"): exact mass, no sleeping (a
//! creeping cylinder must not freeze into a fake arrest), Rapier's linear damping off (the drag
//! is a friction-model force, so the drift under F is exactly F / zeta), weight through Rapier's
//! gravity with a per-body scale, user forces reset and set every step.

use rapier2d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use super::params::{ContactModel, ContactParams, CylinderParams};
use crate::force::Body;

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

/// The cylinders' changing state: Rapier's sets and the contact force of the last step (see
/// the module doc). Read and change it through its methods; `RigidPipeline::step` moves it.
#[derive(Clone, Serialize, Deserialize)]
pub struct RigidBodies {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    /// Each cylinder's body, in id order.
    handles: Vec<RigidBodyHandle>,
    /// Every cylinder's x and rotation are held (until `release`).
    held_x: bool,
    /// The contact force on each cylinder over the last step (see `contact_force`): the next
    /// step's friction reads it.
    contact_force: Vec<Vector>,
}

impl RigidBodies {
    /// Number of cylinders.
    pub fn len(&self) -> usize {
        self.handles.len()
    }

    /// Whether there is no cylinder.
    pub fn is_empty(&self) -> bool {
        self.handles.is_empty()
    }

    /// The state of cylinder i in Rapier now.
    pub fn state(&self, i: usize) -> CylinderState {
        let rb = &self.bodies[self.handles[i]];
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
        let rb = &mut self.bodies[self.handles[i]];
        rb.set_translation(state.pos, true);
        rb.set_rotation(Rotation::new(state.angle), true);
        rb.set_linvel(state.vel, true);
        rb.set_angvel(state.omega, true);
    }

    /// The mean force Rapier's contacts exerted on cylinder i during the last step: what its
    /// momentum change leaves after the user force and the weight (Rapier's own damping is
    /// off, so nothing else acts). Zero with soft contact and while x is held.
    pub fn contact_force(&self, i: usize) -> Vector {
        self.contact_force[i]
    }

    /// Whether the cylinders' x and rotation are still held.
    pub fn held(&self) -> bool {
        self.held_x
    }

    /// Zeroes cylinder i's x velocity (static friction holding it; see `FrictionOutput::stick`).
    pub fn stop_x(&mut self, i: usize) {
        let rb = &mut self.bodies[self.handles[i]];
        let v = rb.linvel();
        rb.set_linvel(Vector::new(0.0, v.y), true);
    }

    /// Replaces the user force and torque on cylinder i (Rapier's persist and accumulate).
    fn set_force(&mut self, i: usize, force: Vector, torque: f64) {
        let rb = &mut self.bodies[self.handles[i]];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(force, true);
        rb.add_torque(torque, true);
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
    params: IntegrationParameters,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    period: Option<f64>,
    /// Whether Rapier resolves cylinder-cylinder contacts (false with `contact = "soft"`).
    contacts: bool,
    /// Rotation locked for good: nothing exerts a torque on the cylinders (see `new`).
    no_rotation: bool,
    cylinders: Vec<Cylinder>,
    /// This step's user force of each cylinder and its velocity before the step (scratch).
    user_force: Vec<Vector>,
    before: Vec<Vector>,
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
        let mut params = IntegrationParameters { dt: s.dt, ..Default::default() };
        params.num_solver_iterations = s.contact.solver_iterations;
        let n = s.cylinders.len();
        Self {
            params,
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            period: s.period,
            contacts: s.contact.model == ContactModel::Rapier,
            no_rotation: !rotation,
            cylinders: s.cylinders.iter().map(Cylinder::from).collect(),
            user_force: vec![Vector::ZERO; n],
            before: vec![Vector::ZERO; n],
        }
    }

    /// The cylinders of `s` at rest in Rapier: one dynamic body with a ball collider each (and,
    /// with periodic walls, ghost copies one period to either side).
    pub fn bodies(&self, s: &RigidSetup) -> RigidBodies {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let groups = if self.contacts { InteractionGroups::all() } else { InteractionGroups::none() };
        let mut handles = Vec::with_capacity(s.cylinders.len());
        for spec in s.cylinders {
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(spec.x, s.surface_y + spec.height))
                .linear_damping(0.0)
                .angular_damping(0.0)
                // Weight = mass * |gravity| * scale with gravity (0, -1).
                .gravity_scale(spec.weight / spec.mass)
                .can_sleep(false)
                .soft_ccd_prediction(1.0)
                .locked_axes(if s.hold_x { held_axes() } else { free_axes(self.no_rotation) });
            let handle = bodies.insert(body);
            let ball = |offset: f64, mass: f64| {
                ColliderBuilder::ball(spec.radius)
                    .translation(Vector::new(offset, 0.0))
                    .mass(mass)
                    .friction(s.contact.friction)
                    .restitution(0.0)
                    .solver_groups(groups)
            };
            colliders.insert_with_parent(ball(0.0, spec.mass), handle, &mut bodies);
            // Periodic walls: massless copies one period to either side, so that Rapier sees
            // contacts across the seam.
            if let Some(p) = s.period {
                for offset in [-p, p] {
                    colliders.insert_with_parent(ball(offset, 0.0), handle, &mut bodies);
                }
            }
            handles.push(handle);
        }
        RigidBodies {
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            contact_force: vec![Vector::ZERO; handles.len()],
            handles,
            held_x: s.hold_x,
        }
    }

    /// Whether `bodies` (from a checkpoint) are this pipeline's cylinders; `Err` says what differs.
    pub fn check(&self, bodies: &RigidBodies) -> Result<(), String> {
        let n = self.cylinders.len();
        if bodies.len() != n || bodies.contact_force.len() != n || bodies.bodies.len() != n {
            return Err(format!(
                "the checkpoint holds {} cylinders ({} Rapier bodies), the scenario {n}",
                bodies.len(),
                bodies.bodies.len(),
            ));
        }
        Ok(())
    }

    /// The cylinders' static properties, in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        &self.cylinders
    }

    /// Whether Rapier resolves the cylinders' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.contacts
    }

    /// What friction has to hold on cylinder i: the field's forces `other`, the contact force
    /// of the last step and the weight.
    pub fn driving_force(&self, bodies: &RigidBodies, i: usize, other: Vector) -> Vector {
        other + bodies.contact_force[i] - Vector::new(0.0, self.cylinders[i].weight)
    }

    /// Sets cylinder i's user force and torque for the coming step.
    pub fn set_force(&mut self, bodies: &mut RigidBodies, i: usize, force: Vector, torque: f64) {
        bodies.set_force(i, force, torque);
        self.user_force[i] = force;
    }

    /// Frees the cylinders' x and rotation after the settling hold.
    pub fn release(&self, bodies: &mut RigidBodies) {
        let axes = free_axes(self.no_rotation);
        for &h in &bodies.handles {
            bodies.bodies[h].set_locked_axes(axes, true);
        }
        bodies.held_x = false;
    }

    /// One Rapier step of dt with the forces set since the last one.
    pub fn step(&mut self, b: &mut RigidBodies) {
        let measure = self.contacts && !b.held_x;
        if measure {
            for (v, &h) in self.before.iter_mut().zip(&b.handles) {
                *v = b.bodies[h].linvel();
            }
        }
        self.pipeline.step(
            Vector::new(0.0, -1.0),
            &self.params,
            &mut b.islands,
            &mut b.broad_phase,
            &mut b.narrow_phase,
            &mut b.bodies,
            &mut b.colliders,
            &mut b.impulse_joints,
            &mut b.multibody_joints,
            &mut b.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        if measure {
            let dt = self.params.dt;
            for (i, c) in self.cylinders.iter().enumerate() {
                let dv = b.bodies[b.handles[i]].linvel() - self.before[i];
                b.contact_force[i] = dv * (c.mass / dt) - self.user_force[i] + Vector::new(0.0, c.weight);
            }
        }
        if let Some(p) = self.period {
            for &h in &b.handles {
                let rb = &mut b.bodies[h];
                let t = rb.translation();
                if !(0.0..p).contains(&t.x) {
                    rb.set_translation(Vector::new(t.x.rem_euclid(p), t.y), true);
                }
            }
        }
    }
}

impl From<&CylinderParams> for Cylinder {
    fn from(p: &CylinderParams) -> Self {
        Self { radius: p.radius, mass: p.mass, weight: p.weight, sigma: p.sigma, cutoff: p.cutoff }
    }
}

/// The axes locked once a cylinder is free: none, or its rotation when nothing can turn it.
fn free_axes(no_rotation: bool) -> LockedAxes {
    if no_rotation {
        LockedAxes::ROTATION_LOCKED
    } else {
        LockedAxes::empty()
    }
}

fn held_axes() -> LockedAxes {
    LockedAxes::TRANSLATION_LOCKED_X | LockedAxes::ROTATION_LOCKED
}
