//! Rapier's world for the bodies on the gel, one source for both dimensions: this file is
//! compiled twice, as `rigid::world` (2D, cylinders) and `rigid3::world` (3D, spheres and rods),
//! as Rapier compiles rapier2d and rapier3d from one source. `super::rapier` is rapier2d-f64 or
//! rapier3d-f64. What differs between the dimensions (the bodies' shapes, their state and
//! orientation, the locked axes, the periodic box) is the parent's; it provides
//! - `rapier`: the crate;
//! - `Periods`: the box's periods, and `wrap(translation, periods)`: a centre folded into it;
//! - `BodyInfo`: a body's static properties, with `mass` and `weight` fields.
//!
//! `RigidBodies` is state: Rapier's sets (bodies, colliders, joints, islands, broad and narrow
//! phase with the contacts' warm-start impulses) and what a step leaves for the next one, all
//! serialisable, so a checkpoint holds it as it is. `Stepping` is what can be rebuilt from the
//! parameters: Rapier's `PhysicsPipeline` and `CCDSolver` (workspaces), the integration
//! parameters and this step's scratch.
//!
//! Settings that matter (docs/model.md, "Rigid bodies in Rapier"): exact mass, no sleeping (a
//! creeping body must not freeze into a fake arrest), Rapier's linear damping off (the drag is
//! a friction-model force, so the drift under F is exactly F / zeta), weight through Rapier's
//! gravity (0, -1) with a per-body scale, user forces reset and set every step.

use serde::{Deserialize, Serialize};

use super::rapier::math::{AngVector, Vector};
use super::rapier::prelude::*;
use super::{wrap, BodyInfo, Periods};

/// The bodies' changing state: Rapier's sets and the contact force of the last step (see the
/// module doc). The parent's `RigidPipeline` builds and moves it.
#[derive(Clone, Serialize, Deserialize)]
pub struct RigidBodies {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    pub(super) bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    /// Each body's Rapier handle, in id order.
    pub(super) handles: Vec<RigidBodyHandle>,
    /// Every body's horizontal position and rotation are held (until `release`).
    pub(super) held: bool,
    /// The periodic ghosts: each one's body, collider and offset in the world frame.
    ghosts: Vec<Ghost>,
    /// The contact force on each body over the last step (see `contact_force`): the next
    /// step's friction reads it.
    contact_force: Vec<Vector>,
}

/// A massless copy of a body's collider one period away, so that Rapier sees contacts across a
/// periodic seam. It is attached to its body, whose frame turns with it, so its offset there is
/// reset after each step to keep it one period away in the world.
#[derive(Clone, Serialize, Deserialize)]
pub(super) struct Ghost {
    pub body: usize,
    pub collider: ColliderHandle,
    pub offset: Vector,
}

/// The bodies with their colliders and periodic ghosts, as the parent builds them.
pub(super) struct Sets {
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    pub handles: Vec<RigidBodyHandle>,
    pub ghosts: Vec<Ghost>,
}

impl Sets {
    pub(super) fn new() -> Self {
        Self {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            handles: Vec::new(),
            ghosts: Vec::new(),
        }
    }

    /// Adds `body` with its `collider` and, one period away at each of `ghost_offsets` (world
    /// frame), massless copies of it (`collider(offset, mass)`).
    pub(super) fn insert(
        &mut self,
        body: RigidBodyBuilder,
        collider: impl Fn(Vector, f64) -> ColliderBuilder,
        mass: f64,
        ghost_offsets: &[Vector],
    ) {
        let handle = self.bodies.insert(body);
        let rotation = *self.bodies[handle].rotation();
        self.colliders.insert_with_parent(collider(Vector::ZERO, mass), handle, &mut self.bodies);
        for &offset in ghost_offsets {
            let local = rotation.inverse() * offset;
            let ghost = self.colliders.insert_with_parent(collider(local, 0.0), handle, &mut self.bodies);
            self.ghosts.push(Ghost { body: self.handles.len(), collider: ghost, offset });
        }
        self.handles.push(handle);
    }
}

impl RigidBodies {
    /// The bodies of `sets`, at rest, their horizontal motion held if `held`.
    pub(super) fn new(sets: Sets, held: bool) -> Self {
        let Sets { bodies, colliders, handles, ghosts } = sets;
        Self {
            ghosts,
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
            held,
        }
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.handles.len()
    }

    /// Whether there is no body.
    pub fn is_empty(&self) -> bool {
        self.handles.is_empty()
    }

    /// Body i in Rapier.
    pub(super) fn body(&self, i: usize) -> &RigidBody {
        &self.bodies[self.handles[i]]
    }

    pub(super) fn body_mut(&mut self, i: usize) -> &mut RigidBody {
        &mut self.bodies[self.handles[i]]
    }

    /// The mean force Rapier's contacts exerted on body i during the last step: what its
    /// momentum change leaves after the user force and the weight (Rapier's own damping is
    /// off, so nothing else acts). Zero with soft contact and while the bodies are held.
    pub fn contact_force(&self, i: usize) -> Vector {
        self.contact_force[i]
    }

    /// Whether the bodies' horizontal motion and rotation are still held.
    pub fn held(&self) -> bool {
        self.held
    }

    /// Replaces the user force and torque on body i (Rapier's persist and accumulate).
    pub(super) fn set_force(&mut self, i: usize, force: Vector, torque: AngVector) {
        let rb = self.body_mut(i);
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(force, true);
        rb.add_torque(torque, true);
    }

    /// Puts each ghost back one period away in the world frame after its body turned (a body
    /// that has not turned keeps its ghosts as they are, untouched).
    pub(super) fn realign_ghosts(&mut self) {
        for g in &self.ghosts {
            let local = self.bodies[self.handles[g.body]].rotation().inverse() * g.offset;
            let collider = &mut self.colliders[g.collider];
            if collider.position_wrt_parent().map(|p| p.translation) != Some(local) {
                collider.set_translation_wrt_parent(local);
            }
        }
    }

    /// Each ghost's offset from its body in the world frame now, with the offset it must have.
    #[cfg(test)]
    pub(super) fn ghost_offsets_now(&self) -> Vec<(Vector, Vector)> {
        let now = |g: &Ghost| {
            let local =
                self.colliders[g.collider].position_wrt_parent().map(|p| p.translation).unwrap_or_default();
            *self.bodies[self.handles[g.body]].rotation() * local
        };
        self.ghosts.iter().map(|g| (now(g), g.offset)).collect()
    }

    /// Sets each body's locked axes (`axes(i)` for body i).
    pub(super) fn lock(&mut self, axes: impl Fn(usize) -> LockedAxes, held: bool) {
        for (i, &h) in self.handles.iter().enumerate() {
            self.bodies[h].set_locked_axes(axes(i), true);
        }
        self.held = held;
    }

    /// Whether the sets hold exactly `n` bodies (a checkpoint read back); `Err` says what
    /// differs.
    pub(super) fn check_count(&self, n: usize, what: &str) -> Result<(), String> {
        if self.len() != n || self.contact_force.len() != n || self.bodies.len() != n {
            return Err(format!(
                "the checkpoint holds {} {what} ({} Rapier bodies), the scenario {n}",
                self.len(),
                self.bodies.len(),
            ));
        }
        Ok(())
    }
}

/// A body on the gel as Rapier holds it (see the module doc): dynamic, undamped, never
/// asleep, its weight `weight` through gravity (0, -1) scaled per body, predictive contacts.
pub(super) fn gel_body(translation: Vector, mass: f64, weight: f64, axes: LockedAxes) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .translation(translation)
        .linear_damping(0.0)
        .angular_damping(0.0)
        .gravity_scale(weight / mass)
        .can_sleep(false)
        .soft_ccd_prediction(1.0)
        .locked_axes(axes)
}

/// A body's collider, `offset` from its centre: of the body's whole `mass`, or of none for a
/// periodic ghost (a copy one period away, so that Rapier sees contacts across the seam);
/// Coulomb `friction`, no restitution, in contact or not (`groups`).
pub(super) fn gel_collider(
    shape: ColliderBuilder,
    offset: Vector,
    mass: f64,
    friction: f64,
    groups: InteractionGroups,
) -> ColliderBuilder {
    shape.translation(offset).mass(mass).friction(friction).restitution(0.0).solver_groups(groups)
}

/// Rapier's interaction groups of the bodies: every pair in contact, or none (`contact =
/// "soft"`, the force field's pair instead).
pub(super) fn contact_groups(contacts: bool) -> InteractionGroups {
    if contacts {
        InteractionGroups::all()
    } else {
        InteractionGroups::none()
    }
}

/// Whether any collider of `rb` (its periodic ghosts included) has an active contact in
/// Rapier's narrow phase.
fn in_contact(b: &RigidBodies, rb: &RigidBody) -> bool {
    rb.colliders().iter().any(|&c| b.narrow_phase.contact_pairs_with(c).any(|p| p.has_any_active_contact()))
}

/// The axes locked once a body is free: none, or its rotation when nothing can turn it.
pub(super) fn free_axes(turns: bool) -> LockedAxes {
    if turns {
        LockedAxes::empty()
    } else {
        LockedAxes::ROTATION_LOCKED
    }
}

/// What steps `RigidBodies` and can be rebuilt from the parameters (see the module doc).
pub struct Stepping {
    params: IntegrationParameters,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    periods: Periods,
    /// Whether Rapier resolves body-body contacts (false with `contact = "soft"`).
    pub(super) contacts: bool,
    /// Whether `step` makes Rapier's substeps one symplectic Euler step (`kick_shift`).
    exact_kick: bool,
    /// This step's user force of each body and its velocity before the step (scratch).
    user_force: Vec<Vector>,
    before: Vec<Vector>,
    /// Each body's velocity shift of this step (`kick_shift`; scratch).
    shift: Vec<(Vector, AngVector)>,
}

impl Stepping {
    /// Rapier's step of `dt` with `solver_iterations` substeps, for `n` bodies; `exact_kick`
    /// as `kick_shift` says.
    pub(super) fn new(
        dt: f64,
        solver_iterations: usize,
        contacts: bool,
        periods: Periods,
        n: usize,
        exact_kick: bool,
    ) -> Self {
        let mut params = IntegrationParameters { dt, ..Default::default() };
        params.num_solver_iterations = solver_iterations;
        Self {
            params,
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            periods,
            contacts,
            exact_kick: exact_kick && solver_iterations > 1,
            user_force: vec![Vector::ZERO; n],
            before: vec![Vector::ZERO; n],
            shift: vec![(Vector::ZERO, AngVector::default()); n],
        }
    }

    /// The velocity shift that makes Rapier's N substeps of one held force a symplectic Euler
    /// step (docs/model.md, "Substeps"). Over N substeps of h = dt/N, `v += a h; x += v h`
    /// gives v + a dt but x + v dt + a dt² (N+1)/(2N): the position receives only part of the
    /// step's kick, which is not symplectic and feeds a mode of frequency w at the rate
    /// (N-1)/(4N) w² dt (a free rod's tilt on the gel grew 3x per 2 time units at N = 4).
    /// Adding `s = a dt (N-1)/(2N)` to the velocity before the step and taking it off after
    /// gives x + v dt + a dt² and v + a dt exactly: the leap-frog in kick-drift form. `a` is
    /// Rapier's own: (user force + weight) times the effective inverse mass (zero on a locked
    /// axis), and the world inverse inertia times the user torque.
    ///
    /// A body with an active contact (Rapier's solver contacts, predictive ones included)
    /// gets no shift: the contact solver would stop the shifted velocity, and taking the shift
    /// off after would leave the body moving off its contact by s every step (a raft held by
    /// static friction then never came to rest). Its contacts dominate its motion anyway.
    fn kick_shift(&mut self, b: &RigidBodies) {
        let n = self.params.num_solver_iterations as f64;
        let share = self.params.dt * (n - 1.0) / (2.0 * n);
        for (s, &h) in self.shift.iter_mut().zip(&b.handles) {
            let rb = &b.bodies[h];
            if self.contacts && in_contact(b, rb) {
                *s = (Vector::ZERO, AngVector::default());
                continue;
            }
            let m = rb.mass_properties();
            let force = rb.user_force() + Vector::NEG_Y * m.effective_mass() * rb.gravity_scale();
            let linear = force * m.effective_inv_mass;
            let angular = m.effective_world_inv_inertia * rb.user_torque();
            *s = (linear * share, angular * share);
        }
    }

    /// Adds (`sign` 1) or takes off (-1) this step's `kick_shift`.
    fn apply_shift(&self, b: &mut RigidBodies, sign: f64) {
        for (&(linear, angular), &h) in self.shift.iter().zip(&b.handles) {
            let rb = &mut b.bodies[h];
            let (v, w) = (rb.linvel() + linear * sign, rb.angvel() + angular * sign);
            rb.set_linvel(v, false);
            rb.set_angvel(w, false);
        }
    }

    /// Sets body i's user force and torque for the coming step.
    pub(super) fn set_force(&mut self, bodies: &mut RigidBodies, i: usize, force: Vector, torque: AngVector) {
        bodies.set_force(i, force, torque);
        self.user_force[i] = force;
    }

    /// One Rapier step of dt with the forces set since the last one; then each body's contact
    /// force over it, and each centre folded into the periodic box.
    pub(super) fn step(&mut self, b: &mut RigidBodies, info: &[BodyInfo]) {
        let measure = self.contacts && !b.held;
        if measure {
            for (v, &h) in self.before.iter_mut().zip(&b.handles) {
                *v = b.bodies[h].linvel();
            }
        }
        if self.exact_kick {
            self.kick_shift(b);
            self.apply_shift(b, 1.0);
        }
        self.pipeline.step(
            Vector::NEG_Y,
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
        if self.exact_kick {
            self.apply_shift(b, -1.0);
        }
        if measure {
            let dt = self.params.dt;
            for (i, c) in info.iter().enumerate() {
                let dv = b.bodies[b.handles[i]].linvel() - self.before[i];
                b.contact_force[i] = dv * (c.mass / dt) - self.user_force[i] + Vector::Y * c.weight;
            }
        }
        for &h in &b.handles {
            let rb = &mut b.bodies[h];
            if let Some(t) = wrap(rb.translation(), self.periods) {
                rb.set_translation(t, true);
            }
        }
        b.realign_ghosts();
    }
}
