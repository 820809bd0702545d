//! The coupled simulation: its changing state (`State`), what advances it (`Stepper`, whose
//! step is a short pipeline of named stages), and the run loop with its observers.
//!
//! 1. `field_forces`    every force term at x(n) (`force::ForceField`): bonds (and cohesion,
//!    gravity) among the beads, the (sigma/r)^12 gel-cylinder coupling, equal and opposite,
//!    and the cylinder-side terms;
//! 2. `friction_stage`  each cylinder's friction model (the one "fix"), and its user force
//!    handed to Rapier;
//! 3. `rigid_step`      one Rapier step of dt (contacts, weight, cylinder motion);
//! 4. `gel_step`        the damped leap-frog of the beads with F(n).
//!
//! Coupling order and accuracy: every force of step n is computed from positions at step n,
//! on both sides, before either side moves (synchronous coupling: neither sees the other's
//! future), so the exchange itself is exact in momentum and second order in dt. The beads
//! integrate with the centred damped leap-frog (second order). Rapier integrates the cylinders
//! with symplectic Euler, which is the leap-frog in kick-drift form, so positions are second
//! order too; the drag -zeta v uses Rapier's stored velocity v(n-1/2), an explicit damping
//! whose error against the centred form is O(zeta dt / m) in the transient decay rate (10 %
//! at the defaults, over a transient of 1/zeta = 0.1 time units) and zero in the steady drift.
//!
//! - `params`: what a simulation is built from (each consumer's own parameter types,
//!   gathered), and a run plan;
//! - `state`: `State`, everything that changes, serialisable (a checkpoint is this value);
//! - `stepper`: `Stepper`, everything rebuilt from the parameters, and the stages;
//! - `record`: a `StepRecord` per cylinder per step, and stage timings;
//! - `builder`: `SimulationBuilder`, the simulation made in explicit steps;
//! - `slab`: a 3D simulation (`Simulation<Dim3>`) made from `SlabSimulationParams`, through the
//!   same steps;
//! - `simulation`: `Simulation`, a state and its stepper held together;
//! - `run`: the run loop, observers and the run report, written once over `RunDimension`;
//! - `run_2d`, `run_3d`: each dimension's observation, outcome input, sanity checks and final
//!   layout.

mod builder;
pub mod params;
mod record;
mod run;
mod run_2d;
mod run_3d;
mod simulation;
mod slab;
mod state;
mod stepper;

pub use builder::{BuildError, SimulationBuilder};
pub use params::{GelParams, RunPlan, SimulationParams, SlabSimulationParams, StopWhen};
pub use record::{Stage, StageTimes, StepRecord};
pub use run::{FinalLayout, ObservedAt, Observer, RunDimension, RunReport, StopReason};
pub use run_2d::Observation;
pub use run_3d::SlabObservation;
pub use simulation::Simulation;
pub use state::{Clock, Relaxation, State};
pub use stepper::Stepper;
