//! `Stepper`: what advances a `State` and can be rebuilt from the parameters alone (after
//! Rapier's `PhysicsPipeline`): the force field with the gel kernel and its threads, Rapier's
//! workspaces, the friction laws, the time step and this step's scratch (the per-cylinder
//! `StepRecord`s). Dropping it and building another from the same parameters changes nothing.
//!
//! A step is four named stages (docs/architecture.md, "One step"):
//! 1. `field_forces`    every force term at x(n): bonds (and cohesion, gravity) among the beads,
//!    the (sigma/r)^12 gel-cylinder coupling, equal and opposite, the cylinder-side terms;
//! 2. `friction_stage`  each cylinder's friction model (the one "fix"), and its user force
//!    handed to Rapier;
//! 3. `rigid_step`      one Rapier step of dt (contacts, weight, cylinder motion);
//! 4. `gel_step`        the damped leap-frog of the beads with F(n), fused with the bonds.

use rapier2d_f64::math::Vector;

use super::record::{Stage, StageTimes, StepRecord, Stopwatch};
use super::state::State;
use crate::dynamics::friction::{self, FrictionInput, FrictionModel};
use crate::dynamics::{apply_friction, Cylinder, CylinderState, RigidPipeline};
use crate::error::RunError;
use crate::force::coupling::{per_cylinder, Contact};
use crate::force::field::NonFinite;
use crate::force::{Body, CylinderForces, Energies, ForceField, Mode};

/// Advances a `State` (see the module doc).
pub struct Stepper {
    pub(crate) field: ForceField,
    pub(crate) rigid: RigidPipeline,
    /// One friction law per cylinder (per-cylinder overrides).
    pub(crate) friction: Vec<Box<dyn FrictionModel>>,
    pub(crate) dt: f64,
    pub(crate) dt_bound: f64,
    pub(crate) release_time: f64,
    pub(crate) cluster_gap: f64,
    /// x range of the unloaded gel: a cylinder centre outside it has left the gel.
    pub(crate) gel_span: (f64, f64),
    /// Whether each step also computes the bond energy (`set_energy_tracking`).
    pub(crate) track_energy: bool,
    /// This step: one record per cylinder.
    pub(crate) records: Vec<StepRecord>,
    /// Whether `records` hold a force evaluation of the current state (false until the first,
    /// and after a restore).
    pub(crate) evaluated: bool,
    /// Scratch: the cylinders as the field sees them, the field's forces on them, their
    /// states read from Rapier, a friction model's bead reactions.
    bodies: Vec<Body>,
    forces: CylinderForces,
    states: Vec<CylinderState>,
    reactions: Vec<(u32, Vector)>,
}

/// What a `Stepper` is made of (`SimulationBuilder` makes them).
pub(crate) struct StepperParts {
    pub field: ForceField,
    pub rigid: RigidPipeline,
    pub friction: Vec<Box<dyn FrictionModel>>,
    pub dt: f64,
    pub dt_bound: f64,
    pub release_time: f64,
    pub cluster_gap: f64,
    pub gel_span: (f64, f64),
}

impl Stepper {
    pub(crate) fn new(p: StepperParts) -> Self {
        let n = p.rigid.cylinders().len();
        Self {
            field: p.field,
            rigid: p.rigid,
            friction: p.friction,
            dt: p.dt,
            dt_bound: p.dt_bound,
            release_time: p.release_time,
            cluster_gap: p.cluster_gap,
            gel_span: p.gel_span,
            track_energy: false,
            records: vec![StepRecord::default(); n],
            evaluated: false,
            bodies: Vec::with_capacity(n),
            forces: CylinderForces::default(),
            states: Vec::with_capacity(n),
            reactions: Vec::new(),
        }
    }

    /// Stages 1-2: every force of this step, from the positions of this step.
    pub fn compute_forces(
        &mut self,
        state: &mut State,
        times: Option<&mut StageTimes>,
    ) -> Result<(), RunError> {
        let mut watch = Stopwatch::new(times);
        self.release_if_due(state);
        self.field_forces(state, Mode::Dynamics)?;
        watch.lap(Stage::Field);
        self.friction_stage(state);
        watch.lap(Stage::Friction);
        Ok(())
    }

    /// Stages 3-4: move the cylinders (Rapier) and the beads (leap-frog) with those forces,
    /// then the finiteness checks.
    pub fn advance(&mut self, state: &mut State, times: Option<&mut StageTimes>) -> Result<(), RunError> {
        let mut watch = Stopwatch::new(times);
        self.rigid.step(&mut state.bodies);
        watch.lap(Stage::Rigid);
        self.gel_step(state)?;
        watch.lap(Stage::Gel);
        state.clock.step += 1;
        let checked = self.check_state(state);
        watch.lap(Stage::Checks);
        watch.count_step();
        checked
    }

    fn release_if_due(&mut self, state: &mut State) {
        if !state.released && state.time() >= self.release_time {
            self.rigid.release(&mut state.bodies);
            state.released = true;
        }
    }

    /// Stage 1 (also the minimiser's force evaluation, in `Mode::Minimisation`): the field's
    /// forces, and each cylinder's record of its state and of them.
    pub(crate) fn field_forces(&mut self, state: &mut State, mode: Mode) -> Result<(), RunError> {
        state.bodies.states_into(&mut self.states);
        self.bodies.clear();
        let cylinders = self.rigid.cylinders();
        self.bodies.extend(cylinders.iter().zip(&self.states).map(|(c, s)| c.body(s.pos)));
        let computed = self.field.compute(&mut state.gel, &self.bodies, &mut self.forces, mode);
        computed.map_err(|e| non_finite(state, e))?;
        for (i, r) in self.records.iter_mut().enumerate() {
            r.state = self.states[i];
            r.gel_force = self.forces.gel[i];
            r.term_force = self.forces.terms[i];
            r.field_force = self.forces.total[i];
        }
        self.evaluated = true;
        Ok(())
    }

    fn friction_stage(&mut self, state: &mut State) {
        let n = self.records.len();
        for (i, contacts) in per_cylinder(self.field.contacts(), n).enumerate() {
            let cyl = &self.rigid.cylinders()[i];
            let record = &mut self.records[i];
            let input = FrictionInput {
                state: &record.state,
                mass: cyl.mass,
                radius: cyl.radius,
                gel_force: record.gel_force,
                driving_force: self.rigid.driving_force(&state.bodies, i, record.field_force),
                contacts,
                beads: &state.gel.store,
                period: state.gel.period,
                dt: self.dt,
            };
            let out = apply_friction(
                &mut self.rigid,
                &mut state.bodies,
                i,
                self.friction[i].as_ref(),
                &mut state.friction[i],
                &input,
                record.field_force,
                &mut self.reactions,
            );
            let mut power = out.power(&record.state);
            for &(bead, f) in &self.reactions {
                power += f.dot(state.gel.velocity(bead as usize));
                state.gel.store.add_force(bead as usize, f);
            }
            record.friction_power = power;
            record.friction = out;
        }
    }

    /// Stage 4. A bead that jumps by half a spacing in one step means the integration has gone
    /// unstable, and the run stops there rather than fling beads across the domain.
    fn gel_step(&mut self, state: &mut State) -> Result<(), RunError> {
        let report = self.field.advance_gel(&mut state.gel, self.track_energy);
        let (moved, bead) = (report.max_displacement, report.bead);
        state.gel_speed = moved / self.dt;
        if moved.is_nan() || moved > 0.5 * state.gel.lattice.spacing {
            let p = state.gel.position(bead);
            return Err(RunError::Unstable {
                step: state.step(),
                time: state.time(),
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

    fn check_state(&self, state: &State) -> Result<(), RunError> {
        // Beads need no pass here: `gel_step` already stopped on any non-finite or runaway
        // velocity, the only way a position can go bad.
        for i in 0..state.bodies.len() {
            let s = state.bodies.state(i);
            if !(s.pos.is_finite() && s.vel.is_finite() && s.angle.is_finite() && s.omega.is_finite()) {
                return Err(RunError::Unstable {
                    step: state.step(),
                    time: state.time(),
                    particle: format!("cylinder {i}"),
                    term: "Rapier step".into(),
                    detail: "; the state is unstable: try a smaller run.dt".into(),
                });
            }
            // Off the gel (past a side wall, or below the dish) nothing holds a cylinder: it
            // would fall for ever and turn the run's outcome into nonsense.
            let (lo, hi) = self.gel_span;
            if state.gel.period.is_none() && !(lo..=hi).contains(&s.pos.x) || s.pos.y < 0.0 {
                return Err(RunError::LeftGel {
                    step: state.step(),
                    time: state.time(),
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

    /// This step's record of each cylinder (after `compute_forces`).
    pub fn records(&self) -> &[StepRecord] {
        &self.records
    }

    /// The cylinders' static properties (radius, mass, weight, sigma, cutoff), in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        self.rigid.cylinders()
    }

    /// The beads each cylinder touches this step, with their forces on it.
    pub fn contacts(&self) -> &[Contact] {
        self.field.contacts()
    }

    /// Each cylinder's contact radius this step, in id order: the load-weighted distance from
    /// its centre to the beads it touches (the radius it rolls on), if it touches any. An
    /// observable: computed when asked for, from this step's contacts and positions.
    pub fn contact_radii(&self, state: &State) -> Vec<Option<f64>> {
        per_cylinder(self.field.contacts(), self.records.len())
            .zip(&self.records)
            .map(|(mine, r)| friction::contact_radius(r.state.pos, mine, &state.gel.store, state.gel.period))
            .collect()
    }

    /// The energy of each force term at its last evaluation (`ForceField::energies`).
    pub fn energies(&self) -> &Energies {
        self.field.energies()
    }

    /// The time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The stability bound dt was checked against.
    pub fn dt_bound(&self) -> f64 {
        self.dt_bound
    }

    /// The contact gap below which two cylinders are one cluster.
    pub fn cluster_gap(&self) -> f64 {
        self.cluster_gap
    }
}

fn non_finite(state: &State, e: NonFinite) -> RunError {
    let bead = state
        .gel
        .positions()
        .enumerate()
        .find(|(_, p)| !p.is_finite())
        .map(|(i, p)| format!("bead {i} at ({:.4}, {:.4})", p.x, p.y))
        .unwrap_or_else(|| "a bead".into());
    RunError::Unstable {
        step: state.step(),
        time: state.time(),
        particle: bead,
        term: e.term.into(),
        detail: format!(" (energy {}); the state is unstable: try a smaller run.dt", e.energy),
    }
}
