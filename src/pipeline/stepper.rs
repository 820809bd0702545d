//! `Stepper`: what advances a `State` and can be rebuilt from the parameters alone (after
//! Rapier's `PhysicsPipeline`): the force field with the gel kernel and its threads, Rapier's
//! workspaces, the friction laws, the time step and this step's scratch (the per-body
//! `StepRecord`s). Dropping it and building another from the same parameters changes nothing.
//! It is written once for both dimensions (`Dimension`: 2D cylinders, 3D spheres and rods);
//! what a dimension's bodies do differently is its Rapier world's (`RigidWorld`).
//!
//! A step is four named stages (docs/architecture.md, "One step"):
//! 1. `field_forces`    every force term at x(n): bonds (and cohesion, gravity) among the beads,
//!    the (sigma/r)^12 gel-cylinder coupling, equal and opposite, the cylinder-side terms;
//! 2. `friction_stage`  each cylinder's friction model (the one "fix"), and its user force
//!    handed to Rapier;
//! 3. `rigid_step`      one Rapier step of dt (contacts, weight, cylinder motion);
//! 4. `gel_step`        the damped leap-frog of the beads with F(n), fused with the bonds.

use super::record::{Stage, StageTimes, StepRecord, Stopwatch};
use super::state::State;
use crate::dynamics::friction::{self, FrictionInput, FrictionModel};
use crate::dynamics::{apply_friction, BodyMotion, BodyStateOf, Cylinder, Dim2, Dimension, RigidWorld};
use crate::error::RunError;
use crate::force::coupling::{per_cylinder, Contact};
use crate::force::field::{FieldVector, NonFinite};
use crate::force::{Body, CylinderForces, Energies, ForceField, Mode};
use crate::geometry::SpaceVector;

/// Advances a `State` (see the module doc); `D` the dimension, 2D by default.
pub struct Stepper<D: Dimension = Dim2> {
    pub(crate) field: ForceField<D::V>,
    pub(crate) rigid: D::World,
    /// One friction law per body (per-body overrides).
    pub(crate) friction: Vec<Box<dyn FrictionModel<D::V>>>,
    pub(crate) dt: f64,
    pub(crate) dt_bound: f64,
    pub(crate) release_time: f64,
    pub(crate) cluster_gap: f64,
    /// x and z ranges of the unloaded gel (z: (0, 0) in 2D): a body's centre outside one
    /// along an axis with walls has left the gel.
    pub(crate) gel_span: [(f64, f64); 2],
    /// Whether each step also computes the bond energy (`set_energy_tracking`).
    pub(crate) track_energy: bool,
    /// This step: one record per body.
    pub(crate) records: Vec<StepRecord<D>>,
    /// Whether `records` hold a force evaluation of the current state (false until the first,
    /// and after a restore).
    pub(crate) evaluated: bool,
    /// Scratch: the bodies as the field sees them, the field's forces on them, their
    /// states read from Rapier, a friction model's bead reactions.
    bodies: Vec<Body<D::V>>,
    forces: CylinderForces<D::V>,
    states: Vec<BodyStateOf<D>>,
    reactions: Vec<(u32, D::V)>,
}

/// What a `Stepper` is made of (`SimulationBuilder` makes them).
pub(crate) struct StepperParts<D: Dimension = Dim2> {
    pub field: ForceField<D::V>,
    pub rigid: D::World,
    pub friction: Vec<Box<dyn FrictionModel<D::V>>>,
    pub dt: f64,
    pub dt_bound: f64,
    pub release_time: f64,
    pub cluster_gap: f64,
    pub gel_span: [(f64, f64); 2],
}

impl<D: Dimension> Stepper<D> {
    pub(crate) fn new(p: StepperParts<D>) -> Self {
        let n = p.rigid.count();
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
        state: &mut State<D>,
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
    pub fn advance(&mut self, state: &mut State<D>, times: Option<&mut StageTimes>) -> Result<(), RunError> {
        let mut watch = Stopwatch::new(times);
        self.rigid.step_bodies(&mut state.bodies);
        watch.lap(Stage::Rigid);
        self.gel_step(state)?;
        watch.lap(Stage::Gel);
        state.clock.step += 1;
        let checked = self.check_state(state);
        watch.lap(Stage::Checks);
        watch.count_step();
        checked
    }

    fn release_if_due(&mut self, state: &mut State<D>) {
        if !state.released && state.time() >= self.release_time {
            self.rigid.release_hold(&mut state.bodies);
            state.released = true;
        }
    }

    /// Stage 1 (also the minimiser's force evaluation, in `Mode::Minimisation`): the field's
    /// forces, and each cylinder's record of its state and of them.
    pub(crate) fn field_forces(&mut self, state: &mut State<D>, mode: Mode) -> Result<(), RunError> {
        D::World::read_states(&state.bodies, &mut self.states);
        self.bodies.clear();
        let rigid = &self.rigid;
        self.bodies.extend(self.states.iter().enumerate().map(|(i, s)| rigid.body_at(i, s)));
        let computed = self.field.compute(&mut state.gel, &self.bodies, &mut self.forces, mode);
        computed.map_err(|e| non_finite(state, e))?;
        for (i, r) in self.records.iter_mut().enumerate() {
            r.state = self.states[i];
            r.gel_force = self.forces.gel[i];
            r.term_force = self.forces.terms[i];
            r.field_force = self.forces.total[i];
            r.field_torque = self.forces.torque[i];
        }
        self.evaluated = true;
        Ok(())
    }

    fn friction_stage(&mut self, state: &mut State<D>) {
        let n = self.records.len();
        let periods = D::V::periods(&state.gel);
        for (i, contacts) in per_cylinder(self.field.contacts(), n).enumerate() {
            let body = &self.bodies[i];
            let record = &mut self.records[i];
            let motion = &record.state;
            let input = FrictionInput {
                pos: motion.position(),
                vel: motion.velocity(),
                omega: motion.angular_velocity(),
                mass: body.mass,
                radius: body.radius,
                gel_force: record.gel_force,
                driving_force: self.rigid.drive(&state.bodies, i, record.field_force),
                contacts,
                beads: D::V::beads(&state.gel.store),
                periods,
                dt: self.dt,
            };
            let out = apply_friction::<D>(
                &mut self.rigid,
                &mut state.bodies,
                i,
                self.friction[i].as_ref(),
                &mut state.friction[i],
                &input,
                (record.field_force, record.field_torque),
                &mut self.reactions,
            );
            let mut power = out.power(input.vel, input.omega);
            for &(bead, f) in &self.reactions {
                power += f.dot(D::V::beads(&state.gel.store).bead_velocity(bead as usize));
                D::V::add_bead_force(&mut state.gel.store, bead as usize, f);
            }
            record.friction_power = power;
            record.friction = out;
        }
    }

    /// Stage 4. A bead that jumps by half a spacing in one step means the integration has gone
    /// unstable, and the run stops there rather than fling beads across the domain.
    fn gel_step(&mut self, state: &mut State<D>) -> Result<(), RunError> {
        let report = self.field.advance_gel(&mut state.gel, self.track_energy);
        let (moved, bead) = (report.max_displacement, report.bead);
        state.gel_speed = moved / self.dt;
        if moved.is_nan() || moved > 0.5 * state.gel.lattice.spacing {
            let p = D::V::beads(&state.gel.store).bead_position(bead);
            return Err(RunError::Unstable {
                step: state.step(),
                time: state.time(),
                particle: format!("bead {bead} at {}", point(p)),
                term: "leap-frog".into(),
                detail: format!(
                    ": it moved {moved:.3e} in one step (more than half a lattice spacing), so the run is \
                     unstable; try a smaller run.dt or lighter cylinders"
                ),
            });
        }
        Ok(())
    }

    fn check_state(&self, state: &State<D>) -> Result<(), RunError> {
        // Beads need no pass here: `gel_step` already stopped on any non-finite or runaway
        // velocity, the only way a position can go bad.
        let periods = D::V::axis_periods(D::V::periods(&state.gel));
        for i in 0..self.records.len() {
            let s = D::World::read_state(&state.bodies, i);
            if !s.is_finite() {
                return Err(RunError::Unstable {
                    step: state.step(),
                    time: state.time(),
                    particle: format!("{} {i}", body_noun::<D>()),
                    term: "Rapier step".into(),
                    detail: "; the state is unstable: try a smaller run.dt".into(),
                });
            }
            // Off the gel (past a side wall, or below the dish) nothing holds a body: it would
            // fall for ever and turn the run's outcome into nonsense.
            let [x, y, z] = s.position().xyz();
            let horizontal = [(x, periods[0], self.gel_span[0]), (z, periods[2], self.gel_span[1])];
            for (axis, &(c, period, (lo, hi))) in horizontal.iter().enumerate().take(D::V::DIM - 1) {
                if period.is_none() && !(lo..=hi).contains(&c) || y < 0.0 {
                    let (step, time) = (state.step(), state.time());
                    return Err(match axis {
                        0 => RunError::LeftGel { step, time, cylinder: i, x, y, lo, hi },
                        _ => RunError::LeftSlab { step, time, body: i, z, y, lo, hi },
                    });
                }
            }
        }
        Ok(())
    }

    /// This step's record of each body (after `compute_forces`).
    pub fn records(&self) -> &[StepRecord<D>] {
        &self.records
    }

    /// Each body as the force terms see it at the start of this step, in id order.
    pub fn bodies(&self) -> &[Body<D::V>] {
        &self.bodies
    }

    /// The beads each body touches this step, with their forces on it.
    pub fn contacts(&self) -> &[Contact<D::V>] {
        self.field.contacts()
    }

    /// Each body's contact radius this step, in id order: the load-weighted distance from its
    /// centre to the beads it touches (the radius it rolls on), if it touches any. An
    /// observable: computed when asked for, from this step's contacts and positions.
    pub fn contact_radii(&self, state: &State<D>) -> Vec<Option<f64>> {
        let (beads, periods) = (D::V::beads(&state.gel.store), D::V::periods(&state.gel));
        per_cylinder(self.field.contacts(), self.records.len())
            .zip(&self.records)
            .map(|(mine, r)| friction::contact_radius(r.state.position(), mine, beads, periods))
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

    /// The contact gap below which two bodies are one cluster.
    pub fn cluster_gap(&self) -> f64 {
        self.cluster_gap
    }
}

impl Stepper<Dim2> {
    /// The cylinders' static properties (radius, mass, weight, sigma, cutoff), in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        self.rigid.cylinders()
    }
}

/// What a dimension's bodies are called in messages.
fn body_noun<D: Dimension>() -> &'static str {
    if D::V::DIM == 2 {
        "cylinder"
    } else {
        "body"
    }
}

/// A point as messages print it: `(x, y)` in 2D, `(x, y, z)` in 3D.
fn point<V: SpaceVector>(p: V) -> String {
    let c = p.xyz();
    match V::DIM {
        2 => format!("({:.4}, {:.4})", c[0], c[1]),
        _ => format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2]),
    }
}

fn non_finite<D: Dimension>(state: &State<D>, e: NonFinite) -> RunError {
    let beads = D::V::beads(&state.gel.store);
    let bead = (0..beads.bead_count())
        .map(|i| (i, beads.bead_position(i)))
        .find(|(_, p)| !p.xyz().iter().all(|c| c.is_finite()))
        .map(|(i, p)| format!("bead {i} at {}", point(p)))
        .unwrap_or_else(|| "a bead".into());
    RunError::Unstable {
        step: state.step(),
        time: state.time(),
        particle: bead,
        term: e.term.into(),
        detail: format!(" (energy {}); the state is unstable: try a smaller run.dt", e.energy),
    }
}
