//! Rapier's side of the coupling: one dynamic body with a ball collider per cylinder.
//!
//! Settings that matter (docs/model.md, "Rigid bodies in Rapier"): exact mass, no sleeping (a
//! creeping cylinder must not freeze into a fake arrest), Rapier's linear damping off (the drag is a
//! friction-model force, so the drift under F is exactly F / zeta), weight through Rapier's
//! gravity with a per-body scale, user forces reset and set every step.

use rapier2d_f64::prelude::*;

use crate::force::Body;
use crate::pipeline::params::{ContactModel, ContactParams, CylinderParams};

/// Static properties of one cylinder.
#[derive(Debug, Clone)]
pub struct Cylinder {
    pub(crate) handle: RigidBodyHandle,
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
            radius: self.radius,
            mass: self.mass,
            weight: self.weight,
            sigma: self.sigma,
            cutoff: self.cutoff,
        }
    }
}

/// A cylinder's kinematic state as Rapier holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// The cylinders in Rapier: one dynamic body each, stepped by Rapier's pipeline.
pub struct RigidWorld {
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    period: Option<f64>,
    /// Whether Rapier resolves cylinder-cylinder contacts (false with `contact = "soft"`).
    contacts: bool,
    held_x: bool,
    /// The user force of each cylinder for the coming step, and its velocity before it.
    user_force: Vec<Vector>,
    before: Vec<Vector>,
    /// The contact force on each cylinder over the last step (see `contact_force`).
    contact_force: Vec<Vector>,
    /// Rotation locked for good: nothing exerts a torque on the cylinder (see `RigidSetup`).
    no_rotation: bool,
    pub(crate) cylinders: Vec<Cylinder>,
}

/// Everything of the Rapier world that changes as it steps (checkpoints): Rapier's own sets
/// (bodies, colliders, joints, islands, broad and narrow phase with the contacts' warm-start
/// impulses, integration parameters), serialised by Rapier's `serde-serialize`, and our
/// per-step records. `PhysicsPipeline` and `CCDSolver` are workspace only and made anew.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct RigidSnapshot {
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    held_x: bool,
    user_force: Vec<Vector>,
    before: Vec<Vector>,
    contact_force: Vec<Vector>,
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

impl RigidWorld {
    /// One dynamic body with a ball collider (and, with periodic walls, ghost copies one
    /// period to either side) per cylinder.
    ///
    /// The rotation is locked when nothing exerts a torque on the cylinders (no friction
    /// model with a torque, no friction in cylinder-cylinder contacts): it is then no degree
    /// of freedom of the model, and Rapier's contact solver was seen to spin periodic
    /// cylinders (5e-6 to 5e-5 rad per time unit after an impact; the ghost colliders one
    /// period away are involved) with nothing to stop them.
    pub fn new(s: RigidSetup) -> Self {
        let rotation = s.cylinders.iter().any(|c| c.friction.build().exerts_torque())
            || (s.contact.model == ContactModel::Rapier && s.contact.friction > 0.0);
        let mut params = IntegrationParameters { dt: s.dt, ..Default::default() };
        params.num_solver_iterations = s.contact.solver_iterations;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let contacts = match s.contact.model {
            ContactModel::Rapier => InteractionGroups::all(),
            ContactModel::Soft => InteractionGroups::none(),
        };
        let mut cylinders = Vec::with_capacity(s.cylinders.len());
        for spec in s.cylinders {
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(spec.x, s.surface_y + spec.height))
                .linear_damping(0.0)
                .angular_damping(0.0)
                // Weight = mass * |gravity| * scale with gravity (0, -1).
                .gravity_scale(spec.weight / spec.mass)
                .can_sleep(false)
                .soft_ccd_prediction(1.0)
                .locked_axes(if s.hold_x { held_axes() } else { free_axes(!rotation) });
            let handle = bodies.insert(body);
            let ball = |offset: f64, mass: f64| {
                ColliderBuilder::ball(spec.radius)
                    .translation(Vector::new(offset, 0.0))
                    .mass(mass)
                    .friction(s.contact.friction)
                    .restitution(0.0)
                    .solver_groups(contacts)
            };
            colliders.insert_with_parent(ball(0.0, spec.mass), handle, &mut bodies);
            // Periodic walls: massless copies one period to either side, so that Rapier sees
            // contacts across the seam.
            if let Some(p) = s.period {
                for offset in [-p, p] {
                    colliders.insert_with_parent(ball(offset, 0.0), handle, &mut bodies);
                }
            }
            cylinders.push(Cylinder {
                handle,
                radius: spec.radius,
                mass: spec.mass,
                weight: spec.weight,
                sigma: spec.sigma,
                cutoff: spec.cutoff,
            });
        }
        Self {
            params,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            period: s.period,
            contacts: s.contact.model == ContactModel::Rapier,
            held_x: s.hold_x,
            user_force: vec![Vector::ZERO; cylinders.len()],
            before: vec![Vector::ZERO; cylinders.len()],
            contact_force: vec![Vector::ZERO; cylinders.len()],
            no_rotation: !rotation,
            cylinders,
        }
    }

    /// The world's changing state, copied (see `RigidSnapshot`).
    pub fn snapshot(&self) -> RigidSnapshot {
        RigidSnapshot {
            params: self.params,
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            impulse_joints: self.impulse_joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            soft_bodies: self.soft_bodies.clone(),
            held_x: self.held_x,
            user_force: self.user_force.clone(),
            before: self.before.clone(),
            contact_force: self.contact_force.clone(),
        }
    }

    /// Replaces the world's changing state by `s` (a snapshot of a world built from the same
    /// parameters: the cylinders' handles stay valid); fresh workspaces for the pipeline.
    pub fn restore(&mut self, s: RigidSnapshot) -> Result<(), String> {
        let n = self.cylinders.len();
        if s.contact_force.len() != n || s.bodies.len() != self.bodies.len() {
            return Err(format!(
                "the checkpoint holds {} cylinders ({} Rapier bodies), the scenario {n} ({})",
                s.contact_force.len(),
                s.bodies.len(),
                self.bodies.len()
            ));
        }
        self.params = s.params;
        self.islands = s.islands;
        self.broad_phase = s.broad_phase;
        self.narrow_phase = s.narrow_phase;
        self.bodies = s.bodies;
        self.colliders = s.colliders;
        self.impulse_joints = s.impulse_joints;
        self.multibody_joints = s.multibody_joints;
        self.soft_bodies = s.soft_bodies;
        self.held_x = s.held_x;
        self.user_force = s.user_force;
        self.before = s.before;
        self.contact_force = s.contact_force;
        self.ccd = CCDSolver::new();
        self.pipeline = PhysicsPipeline::new();
        Ok(())
    }

    /// The cylinders' static properties, in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        &self.cylinders
    }

    /// What friction has to hold on cylinder i: the field's forces `other`, the contact force
    /// of the last step and the weight.
    pub fn driving_force(&self, i: usize, other: Vector) -> Vector {
        other + self.contact_force[i] - Vector::new(0.0, self.cylinders[i].weight)
    }

    /// Whether Rapier resolves the cylinders' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.contacts
    }

    /// Number of cylinders.
    pub fn len(&self) -> usize {
        self.cylinders.len()
    }

    /// Whether there is no cylinder.
    pub fn is_empty(&self) -> bool {
        self.cylinders.is_empty()
    }

    /// The state of cylinder i in Rapier now.
    pub fn state(&self, i: usize) -> CylinderState {
        let rb = &self.bodies[self.cylinders[i].handle];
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

    /// Replaces the user force and torque on cylinder i (Rapier's persist and accumulate).
    pub fn set_force(&mut self, i: usize, force: Vector, torque: f64) {
        let rb = &mut self.bodies[self.cylinders[i].handle];
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(force, true);
        rb.add_torque(torque, true);
        self.user_force[i] = force;
    }

    /// The mean force Rapier's contacts exerted on cylinder i during the last step: what its
    /// momentum change leaves after the user force and the weight (Rapier's own damping is
    /// off, so nothing else acts). Zero with soft contact and while x is held.
    pub fn contact_force(&self, i: usize) -> Vector {
        self.contact_force[i]
    }

    /// Zeroes cylinder i's x velocity (static friction holding it; see `FrictionOutput::stick`).
    pub fn stop_x(&mut self, i: usize) {
        let rb = &mut self.bodies[self.cylinders[i].handle];
        let v = rb.linvel();
        rb.set_linvel(Vector::new(0.0, v.y), true);
    }

    /// Frees the cylinders' x and rotation after the settling hold.
    pub fn release(&mut self) {
        let axes = free_axes(self.no_rotation);
        for c in &self.cylinders {
            self.bodies[c.handle].set_locked_axes(axes, true);
        }
        self.held_x = false;
    }

    /// Moves a state by hand (tests and set-up only).
    pub fn set_state(&mut self, i: usize, state: CylinderState) {
        let rb = &mut self.bodies[self.cylinders[i].handle];
        rb.set_translation(state.pos, true);
        rb.set_rotation(Rotation::new(state.angle), true);
        rb.set_linvel(state.vel, true);
        rb.set_angvel(state.omega, true);
    }

    /// One Rapier step of dt with the forces set since the last one.
    pub fn step(&mut self) {
        let measure = self.contacts && !self.held_x;
        if measure {
            for (v, c) in self.before.iter_mut().zip(&self.cylinders) {
                *v = self.bodies[c.handle].linvel();
            }
        }
        self.pipeline.step(
            Vector::new(0.0, -1.0),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        if measure {
            let dt = self.params.dt;
            for (i, c) in self.cylinders.iter().enumerate() {
                let dv = self.bodies[c.handle].linvel() - self.before[i];
                self.contact_force[i] = dv * (c.mass / dt) - self.user_force[i] + Vector::new(0.0, c.weight);
            }
        }
        if let Some(p) = self.period {
            for c in &self.cylinders {
                let rb = &mut self.bodies[c.handle];
                let t = rb.translation();
                if !(0.0..p).contains(&t.x) {
                    rb.set_translation(Vector::new(t.x.rem_euclid(p), t.y), true);
                }
            }
        }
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
