//! The engine's whole changing state, for checkpoints (`output::checkpoint`): what a
//! `Simulation` built anew from the same scenario needs to continue exactly where another one
//! stopped, bit for bit.
//!
//! Taken between steps (after `advance`, before the next `compute_forces`), where every
//! per-step array (forces, friction outputs, contacts, the cylinders' states) is about to be
//! recomputed from the state below and needs no saving. What is saved:
//! - the beads' moving arrays, padding and ghosts included (`gel::store::BeadArrays`);
//! - Rapier's world and our per-step records in it (`dynamics::RigidSnapshot`): the contact
//!   force of the last Rapier step feeds the next step's friction;
//! - each friction model's state (`FrictionModel::state`; none keeps any so far);
//! - step, time, whether the cylinders are released, the last leap-frog speed (the outcome's
//!   rest test reads it before the next step sets it), the outcome tracker, the gel's x span,
//!   the relaxation and stability bound as built (summary.json reports them), energy tracking,
//!   and the step the run loop started from (its end step and `steps` count from it).
//!
//! Not saved, rebuilt instead: the coupling's cell grid and the cohesion pair list. Both only
//! limit a search (the coupling sorts its contacts by bead, the cohesion list is sorted and
//! skips pairs beyond the cutoff), so rebuilding them at another step gives the same bits.

use serde::{Deserialize, Serialize};

use super::{Relaxation, Simulation};
use crate::compute::OutcomeTracker;
use crate::dynamics::RigidSnapshot;
use crate::gel::store::BeadArrays;

/// A simulation's changing state (see the module doc). Opaque: take it with
/// `Simulation::snapshot`, give it back with `Simulation::restore`.
#[derive(Clone, Serialize, Deserialize)]
pub struct EngineState {
    step: u64,
    time: f64,
    released: bool,
    gel_speed: f64,
    outcome: OutcomeTracker,
    gel_span: (f64, f64),
    relaxation: Relaxation,
    dt: f64,
    dt_bound: f64,
    track_energy: bool,
    run_origin: Option<u64>,
    beads: BeadArrays,
    rigid: RigidSnapshot,
    friction: Vec<Vec<f64>>,
}

impl EngineState {
    /// Steps taken when it was taken.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Simulated time when it was taken.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The gel-only relaxation the simulation was built with (a resumed build skips it).
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }
}

impl Simulation {
    /// The changing state now (call between steps: from an observer's `after_step`, or
    /// outside `run`).
    pub fn snapshot(&self) -> EngineState {
        EngineState {
            step: self.step,
            time: self.time,
            released: self.released,
            gel_speed: self.gel_speed,
            outcome: self.outcome.clone(),
            gel_span: self.gel_span,
            relaxation: self.relaxation,
            dt: self.dt,
            dt_bound: self.dt_bound,
            track_energy: self.track_energy,
            run_origin: self.run_origin,
            beads: self.gel.store.arrays(),
            rigid: self.rigid.snapshot(),
            friction: self.friction.iter().map(|f| f.state()).collect(),
        }
    }

    /// Continues from `state`, taken from a simulation built from the same parameters; `Err`
    /// names what does not match (then nothing is changed that the caller would keep using:
    /// drop the simulation).
    pub fn restore(&mut self, state: EngineState) -> Result<(), String> {
        if state.dt.to_bits() != self.dt.to_bits() {
            return Err(format!("the checkpoint has dt = {}, the scenario {}", state.dt, self.dt));
        }
        if state.friction.len() != self.friction.len() {
            return Err(format!(
                "the checkpoint holds {} friction models, the scenario {}",
                state.friction.len(),
                self.friction.len()
            ));
        }
        self.gel.store.restore_arrays(&state.beads)?;
        self.rigid.restore(state.rigid)?;
        for (model, saved) in self.friction.iter_mut().zip(&state.friction) {
            model.restore_state(saved)?;
        }
        self.step = state.step;
        self.time = state.time;
        self.released = state.released;
        self.gel_speed = state.gel_speed;
        self.outcome = state.outcome;
        self.gel_span = state.gel_span;
        self.relaxation = state.relaxation;
        self.dt_bound = state.dt_bound;
        self.track_energy = state.track_energy;
        self.run_origin = state.run_origin;
        self.states = self.rigid.states();
        // The beads are where the checkpoint left them: spatial queries start afresh.
        self.field.beads_moved();
        Ok(())
    }
}
