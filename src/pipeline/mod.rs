//! The coupled simulation and its step, a short pipeline of named stages:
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
//! - `params`: the engine's parameters (what a simulation is built from, and a run plan);
//! - `builder`: `SimulationBuilder`, the simulation made in explicit steps;
//! - `run`: the run loop, observers and the run report;
//! - `snapshot`: the engine's whole changing state, for checkpoints and bitwise resume.

mod builder;
pub mod params;
mod run;
mod snapshot;

pub use builder::{BuildError, Relaxation, SimulationBuilder};
pub use params::{RunPlan, SimulationParams};
pub use run::{Observation, Observer, RunReport, StopReason};
pub use snapshot::EngineState;

use rapier2d_f64::math::Vector;

use crate::compute::{cluster_labels, OutcomeTracker};
use crate::dynamics::friction::{self, FrictionInput, FrictionModel};
use crate::dynamics::{apply_friction, Cylinder, CylinderState, RigidWorld};
use crate::error::RunError;
use crate::force::coupling::Contact;
use crate::force::field::NonFinite;
use crate::force::{Body, CylinderForces, Energies, ForceField, Mode};
use crate::gel::Gel;

/// A gel and its cylinders, stepping together. Build one with `Simulation::new` or
/// `SimulationBuilder`; read it through the accessors (its storage is the engine's own).
pub struct Simulation {
    gel: Gel,
    field: ForceField,
    rigid: RigidWorld,
    /// One friction model per cylinder (per-cylinder overrides; a model may hold state).
    friction: Vec<Box<dyn FrictionModel>>,
    /// This step: the cylinders as the field sees them, and the field's forces on them.
    bodies: Vec<Body>,
    forces: CylinderForces,
    friction_force: Vec<Vector>,
    friction_torque: Vec<f64>,
    /// Power of friction on each cylinder, bead reactions included (always <= 0).
    friction_power: Vec<f64>,
    held: Vec<bool>,
    static_use: Vec<Option<f64>>,
    /// Load-weighted distance from each centre to the beads it touches (the rolling radius).
    contact_radius: Vec<Option<f64>>,
    /// The cylinders' states read from Rapier at the start of this step.
    states: Vec<CylinderState>,
    reactions: Vec<(u32, Vector)>,
    time: f64,
    step: u64,
    dt: f64,
    dt_bound: f64,
    relaxation: Relaxation,
    released: bool,
    release_time: f64,
    cluster_gap: f64,
    outcome: OutcomeTracker,
    /// Largest bead speed of the last leap-frog step (infinite before the first).
    gel_speed: f64,
    /// Whether each step also computes the bond energy (`set_energy_tracking`).
    track_energy: bool,
    /// x range of the beads: a cylinder centre outside it has left the gel.
    gel_span: (f64, f64),
    /// The step the current `run` started from (None outside `run`); a checkpoint taken
    /// inside a run keeps it, so the resumed run ends at the same step and counts the same.
    run_origin: Option<u64>,
}

/// Wall time spent in each stage of the step, summed over `steps` steps
/// (`Simulation::step_timed`).
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// Stage 1: every force term but the bonds (coupling, cohesion, cylinder terms).
    pub field: std::time::Duration,
    /// Stage 2: the friction models.
    pub friction: std::time::Duration,
    /// Stage 3: Rapier's step.
    pub rigid: std::time::Duration,
    /// Stage 4: the bonds and the beads' leap-frog (the gel kernel).
    pub gel: std::time::Duration,
    /// The finiteness checks after the step.
    pub checks: std::time::Duration,
    /// Steps timed.
    pub steps: u64,
}

impl StageTimes {
    /// Every stage's time.
    pub fn total(&self) -> std::time::Duration {
        self.field + self.friction + self.rigid + self.gel + self.checks
    }
}

impl Simulation {
    /// Builds the simulation in the builder's four steps.
    pub fn new(params: SimulationParams) -> Result<Simulation, BuildError> {
        SimulationBuilder::new(params).build()
    }

    /// Advances by one step: the four stages, then the finiteness checks.
    pub fn step(&mut self) -> Result<(), RunError> {
        self.compute_forces()?;
        self.advance()
    }

    /// `step`, with the wall time of each stage added to `times` (the benchmark's breakdown).
    /// The same stages in the same order: the same bits as `step`.
    pub fn step_timed(&mut self, times: &mut StageTimes) -> Result<(), RunError> {
        let clock = std::time::Instant::now();
        self.release_if_due();
        self.field_forces(Mode::Dynamics)?;
        let field = clock.elapsed();
        self.friction_stage();
        let friction = clock.elapsed();
        self.rigid_step();
        let rigid = clock.elapsed();
        self.gel_step()?;
        let gel = clock.elapsed();
        self.step += 1;
        self.time = self.step as f64 * self.dt;
        let result = self.check_state();
        let end = clock.elapsed();
        times.field += field;
        times.friction += friction - field;
        times.rigid += rigid - friction;
        times.gel += gel - rigid;
        times.checks += end - gel;
        times.steps += 1;
        result
    }

    fn release_if_due(&mut self) {
        if !self.released && self.time >= self.release_time {
            self.rigid.release();
            self.released = true;
        }
    }

    /// Stages 1-2: every force of this step, from the positions of this step.
    pub fn compute_forces(&mut self) -> Result<(), RunError> {
        self.release_if_due();
        self.field_forces(Mode::Dynamics)?;
        self.friction_stage();
        Ok(())
    }

    /// Stages 3-4: move the cylinders (Rapier) and the beads (leap-frog) with those forces.
    pub fn advance(&mut self) -> Result<(), RunError> {
        self.rigid_step();
        self.gel_step()?;
        self.step += 1;
        self.time = self.step as f64 * self.dt;
        self.check_state()
    }

    /// Stage 1 (also the minimiser's force evaluation, in `Mode::Minimisation`).
    pub(crate) fn field_forces(&mut self, mode: Mode) -> Result<(), RunError> {
        self.states = self.rigid.states();
        self.bodies.clear();
        let cylinders = self.rigid.cylinders();
        self.bodies.extend(cylinders.iter().zip(&self.states).map(|(c, s)| c.body(s.pos)));
        self.field
            .compute(&mut self.gel, &self.bodies, &mut self.forces, mode)
            .map_err(|e| self.non_finite(e))
    }

    fn friction_stage(&mut self) {
        let contacts = self.field.contacts();
        let mut first = 0;
        for i in 0..self.rigid.len() {
            let count = contacts[first..].iter().take_while(|c| c.cylinder as usize == i).count();
            let cyl = &self.rigid.cylinders()[i];
            let input = FrictionInput {
                state: &self.states[i],
                mass: cyl.mass,
                radius: cyl.radius,
                gel_force: self.forces.gel[i],
                driving_force: self.rigid.driving_force(i, self.forces.total[i]),
                contacts: &contacts[first..first + count],
                beads: &self.gel.store,
                period: self.gel.period,
                dt: self.dt,
            };
            first += count;
            self.contact_radius[i] = friction::contact_radius(&input);
            let other = self.forces.total[i];
            let out = apply_friction(
                &mut self.rigid,
                i,
                self.friction[i].as_mut(),
                &input,
                other,
                &mut self.reactions,
            );
            let mut power = out.power(&self.states[i]);
            for &(bead, f) in &self.reactions {
                power += f.dot(self.gel.velocity(bead as usize));
                self.gel.store.add_force(bead as usize, f);
            }
            self.friction_power[i] = power;
            self.friction_force[i] = out.force;
            self.friction_torque[i] = out.torque;
            self.held[i] = out.held;
            self.static_use[i] = out.static_use();
        }
    }

    fn rigid_step(&mut self) {
        self.rigid.step();
    }

    /// The leap-frog; a bead that jumps by half a spacing in one step means the integration has
    /// gone unstable, and the run stops there rather than fling beads across the domain.
    fn gel_step(&mut self) -> Result<(), RunError> {
        let report = self.field.advance_gel(&mut self.gel, self.track_energy);
        let (moved, bead) = (report.max_displacement, report.bead);
        self.gel_speed = moved / self.dt;
        if moved.is_nan() || moved > 0.5 * self.gel.lattice.spacing {
            let p = self.gel.position(bead);
            return Err(RunError::Unstable {
                step: self.step,
                time: self.time,
                particle: format!("bead {bead} at ({:.4}, {:.4})", p.x, p.y),
                term: "leap-frog".into(),
                detail: format!(
                    ": it moved {moved:.3e} in one step (more than half a lattice spacing), so the run is \
                     unstable; try a smaller run.dt or lighter cylinders"
                ),
            });
        }
        Ok(())
    }

    fn non_finite(&self, e: NonFinite) -> RunError {
        let bead = self
            .gel
            .positions()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
            .map(|(i, p)| format!("bead {i} at ({:.4}, {:.4})", p.x, p.y))
            .unwrap_or_else(|| "a bead".into());
        RunError::Unstable {
            step: self.step,
            time: self.time,
            particle: bead,
            term: e.term.into(),
            detail: format!(" (energy {}); the state is unstable: try a smaller run.dt", e.energy),
        }
    }

    fn check_state(&self) -> Result<(), RunError> {
        let err = |particle: String, term: &str| RunError::Unstable {
            step: self.step,
            time: self.time,
            particle,
            term: term.into(),
            detail: "; the state is unstable: try a smaller run.dt".into(),
        };
        // Beads need no pass here: `gel_step` already stopped on any non-finite or runaway
        // velocity, the only way a position can go bad.
        for i in 0..self.rigid.len() {
            let s = self.rigid.state(i);
            if !(s.pos.is_finite() && s.vel.is_finite() && s.angle.is_finite() && s.omega.is_finite()) {
                return Err(err(format!("cylinder {i}"), "Rapier step"));
            }
            // Off the gel (past a side wall, or below the dish) nothing holds a cylinder: it
            // would fall for ever and turn the run's outcome into nonsense.
            let (lo, hi) = self.gel_span;
            if self.gel.period.is_none() && !(lo..=hi).contains(&s.pos.x) || s.pos.y < 0.0 {
                return Err(RunError::LeftGel {
                    step: self.step,
                    time: self.time,
                    cylinder: i,
                    x: s.pos.x,
                    y: s.pos.y,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// The time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The stability bound dt was checked against.
    pub fn dt_bound(&self) -> f64 {
        self.dt_bound
    }

    /// What the gel-only relaxation before loading did.
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }

    /// Which path the gel's bonds take, with the structured kernel's SIMD path:
    /// `structured avx512`, `structured scalar`, `generic`.
    pub fn bond_path_name(&self) -> String {
        self.field.bond_path_name()
    }

    /// The gel.
    pub fn gel(&self) -> &Gel {
        &self.gel
    }

    /// The cylinders' static properties (radius, mass, weight, sigma, cutoff), in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        self.rigid.cylinders()
    }

    /// Whether Rapier resolves the cylinders' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.rigid.rapier_contacts()
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.rigid.len()
    }

    /// The cylinders' states at the start of this step (after `compute_forces`, the states
    /// the forces were computed from).
    pub fn cylinder_states(&self) -> &[CylinderState] {
        &self.states
    }

    /// The state of cylinder `i` in Rapier now.
    pub fn cylinder_state(&self, i: usize) -> CylinderState {
        self.rigid.state(i)
    }

    /// Every cylinder's state in Rapier now.
    pub fn current_states(&self) -> Vec<CylinderState> {
        self.rigid.states()
    }

    /// The gel's force on each cylinder this step.
    pub fn gel_forces_on_cylinders(&self) -> &[Vector] {
        &self.forces.gel
    }

    /// The friction force on each cylinder this step.
    pub fn friction_forces(&self) -> &[Vector] {
        &self.friction_force
    }

    /// The friction torque on each cylinder this step.
    pub fn friction_torques(&self) -> &[f64] {
        &self.friction_torque
    }

    /// The power of friction on each cylinder this step, bead reactions included (<= 0).
    pub fn friction_power(&self) -> &[f64] {
        &self.friction_power
    }

    /// Whether static friction holds each cylinder this step (`FrictionOutput::held`).
    pub fn held(&self) -> &[bool] {
        &self.held
    }

    /// The fraction of static friction each held cylinder uses this step.
    pub fn static_use(&self) -> &[Option<f64>] {
        &self.static_use
    }

    /// The beads each cylinder touches this step, with their forces on it.
    pub fn contacts(&self) -> &[Contact] {
        self.field.contacts()
    }

    /// The energy of each force term at its last evaluation: the coupling and the
    /// cylinder-side terms at every `compute_forces`; the bonds at each step only with
    /// `set_energy_tracking(true)` (the sweep that computes them is the one that moves the
    /// beads, so after `advance` the bond energy is that of the positions the step started from).
    pub fn energies(&self) -> &Energies {
        self.field.energies()
    }

    /// Whether each step also sums the bond energy (off by default: nothing in a run needs it,
    /// and the sweep is faster without it).
    pub fn set_energy_tracking(&mut self, on: bool) {
        self.track_energy = on;
    }

    /// The gel kernel's threads from now on (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) {
        self.field.set_threads(threads.max(1));
    }

    /// Largest bead speed of the last step.
    pub fn gel_speed(&self) -> f64 {
        self.gel_speed
    }

    /// The contact gap below which two cylinders are one cluster.
    pub fn cluster_gap(&self) -> f64 {
        self.cluster_gap
    }

    /// Slip ratio of cylinder i: (v_x + omega r_c) / v_x, r_c its contact radius; 0 when it
    /// rolls without slipping, 1 when it slides without turning. None at rest or off the gel.
    pub fn slip_ratio(&self, i: usize) -> Option<f64> {
        let s = self.states[i];
        let r = self.contact_radius[i]?;
        (s.vel.x.abs() > 1e-12).then(|| (s.vel.x + s.omega * r) / s.vel.x)
    }

    /// Each cylinder's radius.
    pub fn radii(&self) -> Vec<f64> {
        self.rigid.cylinders().iter().map(|c| c.radius).collect()
    }

    /// Cluster label of each cylinder now.
    pub fn clusters(&self) -> Vec<usize> {
        self.clusters_of(&self.rigid.states())
    }

    /// Cluster labels of the given cylinder states (the run loop passes this step's `states`,
    /// read once in the field stage, instead of reading Rapier again).
    pub(crate) fn clusters_of(&self, states: &[CylinderState]) -> Vec<usize> {
        let pos: Vec<Vector> = states.iter().map(|s| s.pos).collect();
        cluster_labels(&pos, &self.radii(), self.cluster_gap, self.gel.period)
    }

    /// Whether the cylinders' x has been released (`release_time`).
    pub fn released(&self) -> bool {
        self.released
    }

    /// Bead-steps of work per step (for throughput figures).
    pub fn beads(&self) -> usize {
        self.gel.len()
    }

    /// Moves cylinder `i` by hand (set-up and tests; the next step starts from it).
    pub fn set_cylinder_state(&mut self, i: usize, state: CylinderState) {
        self.rigid.set_state(i, state);
        self.states[i] = state;
    }

    /// Engine-internal access for the minimiser (which moves beads by hand: the field's
    /// spatial queries start afresh).
    pub(crate) fn parts_mut(&mut self) -> (&mut Gel, &mut RigidWorld) {
        self.field.beads_moved();
        (&mut self.gel, &mut self.rigid)
    }

    /// Every bead's total force at the last minimisation evaluation (`Mode::Minimisation`).
    pub(crate) fn bead_forces(&self) -> &[Vector] {
        self.field.bead_forces()
    }

    /// The field's forces on the cylinders at the last evaluation.
    pub(crate) fn field_cylinder_forces(&self) -> &CylinderForces {
        &self.forces
    }
}
