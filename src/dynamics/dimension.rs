//! The dimension of a simulation as a type: `Dim2` (cylinders on a 2D gel) and `Dim3` (spheres
//! and rods on a 3D slab). The engine's state and stepper (`crate::pipeline`) are generic over
//! `Dimension` and written once; what differs between the dimensions is named here, as the
//! associated types and the few operations of each dimension's Rapier world (`RigidWorld`,
//! implemented by `rigid::RigidPipeline` and `rigid3::RigidPipeline`).

use std::fmt::Debug;

use rapier2d_f64::math::Vector as Vector2;
use rapier3d_f64::math::Vector as Vector3;
use serde::de::DeserializeOwned;
use serde::Serialize;

use super::{rigid, rigid3};
use crate::force::field::FieldVector;
use crate::force::Body;
use crate::geometry::SpaceVector;

/// A dimension: its vector, its Rapier world.
pub trait Dimension: Copy + Debug + Default + PartialEq + Send + Sync + 'static {
    /// The dimension's vector (Rapier's).
    type V: FieldVector;
    /// What steps its bodies (Rapier's workspaces and the bodies' static properties).
    type World: RigidWorld<V = Self::V>;
}

/// Cylinders on a 2D gel: the paper's model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dim2;

/// Spheres and rods on a 3D slab.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dim3;

impl Dimension for Dim2 {
    type V = Vector2;
    type World = rigid::RigidPipeline;
}

impl Dimension for Dim3 {
    type V = Vector3;
    type World = rigid3::RigidPipeline;
}

/// The state of dimension `D`'s bodies (Rapier's sets).
pub type BodiesOf<D> = <<D as Dimension>::World as RigidWorld>::Bodies;
/// One body's kinematic state in dimension `D`.
pub type BodyStateOf<D> = <<D as Dimension>::World as RigidWorld>::State;

/// A body's kinematic state, as the stepper reads it.
pub trait BodyMotion<V: SpaceVector>: Copy + Debug + Default + PartialEq + Send + Sync + 'static {
    /// Centre.
    fn position(&self) -> V;
    /// Velocity of the centre.
    fn velocity(&self) -> V;
    /// Angular velocity.
    fn angular_velocity(&self) -> V::Angular;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
}

/// What the stepper asks of a dimension's Rapier world: the static bodies as the force terms
/// see them, the states, the forces set for a step, the step itself.
pub trait RigidWorld: Send + 'static {
    /// The dimension's vector.
    type V: SpaceVector;
    /// Rapier's sets: the bodies' changing state, part of the simulation's.
    type Bodies: Clone + Send + Serialize + DeserializeOwned;
    /// One body's kinematic state.
    type State: BodyMotion<Self::V>;
    /// Number of bodies.
    fn count(&self) -> usize;
    /// Whether `bodies` (from a checkpoint) are this world's; `Err` says what differs.
    fn check_bodies(&self, bodies: &Self::Bodies) -> Result<(), String>;
    /// Body `i` in `state`, as the force terms see it.
    fn body_at(&self, i: usize, state: &Self::State) -> Body<Self::V>;
    /// Every body's state now, into `out`.
    fn read_states(bodies: &Self::Bodies, out: &mut Vec<Self::State>);
    /// Body `i`'s state now.
    fn read_state(bodies: &Self::Bodies, i: usize) -> Self::State;
    /// Frees the motion held while the bodies settle.
    fn release_hold(&self, bodies: &mut Self::Bodies);
    /// What friction has to hold on body `i`: the field's forces `other`, the contact force
    /// of the last step and the weight.
    fn drive(&self, bodies: &Self::Bodies, i: usize, other: Self::V) -> Self::V;
    /// Sets body `i`'s user force and torque for the coming step.
    fn set_user_force(
        &mut self,
        bodies: &mut Self::Bodies,
        i: usize,
        force: Self::V,
        torque: <Self::V as SpaceVector>::Angular,
    );
    /// Zeroes body `i`'s horizontal velocity (static friction holding it).
    fn stop_horizontal(bodies: &mut Self::Bodies, i: usize);
    /// One Rapier step of dt with the forces set since the last one.
    fn step_bodies(&mut self, bodies: &mut Self::Bodies);
    /// The torque handed to Rapier from the field's torque about the centre and friction's.
    /// In 2D every field force acts through a cylinder's centre: friction's alone (so the
    /// field's zero cannot turn the sign of a zero torque).
    fn torque(
        field: <Self::V as SpaceVector>::Angular,
        friction: <Self::V as SpaceVector>::Angular,
    ) -> <Self::V as SpaceVector>::Angular;
}

impl BodyMotion<Vector2> for rigid::CylinderState {
    fn position(&self) -> Vector2 {
        self.pos
    }
    fn velocity(&self) -> Vector2 {
        self.vel
    }
    fn angular_velocity(&self) -> f64 {
        self.omega
    }
    fn is_finite(&self) -> bool {
        self.pos.is_finite() && self.vel.is_finite() && self.angle.is_finite() && self.omega.is_finite()
    }
}

impl BodyMotion<Vector3> for rigid3::BodyState {
    fn position(&self) -> Vector3 {
        self.pos
    }
    fn velocity(&self) -> Vector3 {
        self.vel
    }
    fn angular_velocity(&self) -> Vector3 {
        self.omega
    }
    fn is_finite(&self) -> bool {
        self.pos.is_finite() && self.vel.is_finite() && self.rotation.is_finite() && self.omega.is_finite()
    }
}

impl RigidWorld for rigid::RigidPipeline {
    type V = Vector2;
    type Bodies = rigid::RigidBodies;
    type State = rigid::CylinderState;
    fn count(&self) -> usize {
        self.cylinders().len()
    }
    fn check_bodies(&self, bodies: &Self::Bodies) -> Result<(), String> {
        self.check(bodies)
    }
    fn body_at(&self, i: usize, state: &Self::State) -> Body<Vector2> {
        self.cylinders()[i].body(state.pos)
    }
    fn read_states(bodies: &Self::Bodies, out: &mut Vec<Self::State>) {
        bodies.states_into(out);
    }
    fn read_state(bodies: &Self::Bodies, i: usize) -> Self::State {
        bodies.state(i)
    }
    fn release_hold(&self, bodies: &mut Self::Bodies) {
        self.release(bodies);
    }
    fn drive(&self, bodies: &Self::Bodies, i: usize, other: Vector2) -> Vector2 {
        self.driving_force(bodies, i, other)
    }
    fn set_user_force(&mut self, bodies: &mut Self::Bodies, i: usize, force: Vector2, torque: f64) {
        self.set_force(bodies, i, force, torque);
    }
    fn stop_horizontal(bodies: &mut Self::Bodies, i: usize) {
        bodies.stop_x(i);
    }
    fn step_bodies(&mut self, bodies: &mut Self::Bodies) {
        self.step(bodies);
    }
    fn torque(_field: f64, friction: f64) -> f64 {
        friction
    }
}

impl RigidWorld for rigid3::RigidPipeline {
    type V = Vector3;
    type Bodies = rigid3::RigidBodies;
    type State = rigid3::BodyState;
    fn count(&self) -> usize {
        self.statics().len()
    }
    fn check_bodies(&self, bodies: &Self::Bodies) -> Result<(), String> {
        self.check(bodies)
    }
    fn body_at(&self, i: usize, state: &Self::State) -> Body<Vector3> {
        self.statics()[i].body(state)
    }
    fn read_states(bodies: &Self::Bodies, out: &mut Vec<Self::State>) {
        bodies.states_into(out);
    }
    fn read_state(bodies: &Self::Bodies, i: usize) -> Self::State {
        bodies.state(i)
    }
    fn release_hold(&self, bodies: &mut Self::Bodies) {
        self.release(bodies);
    }
    fn drive(&self, bodies: &Self::Bodies, i: usize, other: Vector3) -> Vector3 {
        self.driving_force(bodies, i, other)
    }
    fn set_user_force(&mut self, bodies: &mut Self::Bodies, i: usize, force: Vector3, torque: Vector3) {
        self.set_force(bodies, i, force, torque);
    }
    fn stop_horizontal(bodies: &mut Self::Bodies, i: usize) {
        bodies.stop_horizontal(i);
    }
    fn step_bodies(&mut self, bodies: &mut Self::Bodies) {
        self.step(bodies);
    }
    fn torque(field: Vector3, friction: Vector3) -> Vector3 {
        field + friction
    }
}
