//! `State`: everything of a simulation that changes as it runs, in plain serialisable parts,
//! after Rapier's sets: the clock, whether the cylinders are released, the outcome so far, the
//! beads (`gel::Gel`), Rapier's world (`dynamics::RigidBodies`), each friction model's memory,
//! the last leap-frog speed (the outcome's rest test reads it before the next step sets it)
//! and the record of the gel-only relaxation it was built with.
//!
//! A checkpoint is this value serialised, and nothing else: what `Stepper` holds (the force
//! field, the kernel's threads, Rapier's workspaces, this step's scratch) is rebuilt from the
//! parameters, and the coupling's cell grid and the cohesion pair list only limit a search, so
//! rebuilding them at another step gives the same bits.

use serde::{Deserialize, Serialize};

use crate::compute::OutcomeTracker;
use crate::dynamics::friction::FrictionMemory;
use crate::dynamics::{BodiesOf, CylinderState, Dim2, Dimension, RigidBodies};
use crate::gel::Gel;

/// What the gel-only relaxation before loading did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Relaxation {
    /// Leap-frog steps taken (0 for a stress-free lattice).
    pub steps: u64,
    /// Largest force on a mobile bead at the end.
    pub residual_force: f64,
    /// Whether the residual fell below `relax_tolerance` before `relax_max_steps`.
    pub converged: bool,
}

/// Simulated time as steps of a fixed dt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Steps taken since the simulation was built.
    pub step: u64,
    /// The time step.
    pub dt: f64,
    /// The step the current `Simulation::run` started from (None outside a run): a run
    /// restored from a checkpoint taken inside it ends at the same step and counts the same.
    pub run_origin: Option<u64>,
}

impl Clock {
    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }
}

/// A simulation's changing state (see the module doc); `D` the dimension, 2D by default.
#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
pub struct State<D: Dimension = Dim2> {
    pub(crate) clock: Clock,
    pub(crate) released: bool,
    pub(crate) outcome: OutcomeTracker,
    pub(crate) gel: Gel,
    pub(crate) bodies: BodiesOf<D>,
    pub(crate) friction: Vec<FrictionMemory>,
    /// Largest bead speed of the last leap-frog step (infinite before the first).
    pub(crate) gel_speed: f64,
    pub(crate) relaxation: Relaxation,
}

impl<D: Dimension> Clone for State<D> {
    fn clone(&self) -> Self {
        Self {
            clock: self.clock,
            released: self.released,
            outcome: self.outcome.clone(),
            gel: self.gel.clone(),
            bodies: self.bodies.clone(),
            friction: self.friction.clone(),
            gel_speed: self.gel_speed,
            relaxation: self.relaxation,
        }
    }
}

impl<D: Dimension> State<D> {
    /// The clock.
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// Steps taken.
    pub fn step(&self) -> u64 {
        self.clock.step
    }

    /// The beads.
    pub fn gel(&self) -> &Gel {
        &self.gel
    }

    /// The bodies in Rapier.
    pub fn bodies(&self) -> &BodiesOf<D> {
        &self.bodies
    }

    /// Whether the cylinders' x has been released (`release_time`).
    pub fn released(&self) -> bool {
        self.released
    }

    /// The outcome tracker (when the outcome was decided).
    pub fn outcome(&self) -> &OutcomeTracker {
        &self.outcome
    }

    /// Largest bead speed of the last step.
    pub fn gel_speed(&self) -> f64 {
        self.gel_speed
    }

    /// What the gel-only relaxation before loading did.
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }
}

impl State<Dim2> {
    /// Every cylinder's state in Rapier now, in id order.
    pub fn cylinder_states(&self) -> Vec<CylinderState> {
        self.bodies.states()
    }

    /// The cylinders in Rapier.
    pub fn rigid_bodies(&self) -> &RigidBodies {
        &self.bodies
    }
}
