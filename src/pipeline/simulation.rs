//! `Simulation`: a `State` and the `Stepper` that advances it, held together for the fronts.
//! The state is read through `state()` (and `gel()`, `time()`, ...); what the last step
//! computed for each cylinder through `records()`. Taking and giving back the state is a
//! checkpoint and a resume (`snapshot`, `restore`).

use rapier2d_f64::math::Vector;

use super::record::{StageTimes, StepRecord};
use super::state::{Relaxation, State};
use super::stepper::Stepper;
use crate::compute::cluster_labels;
use crate::dynamics::{Cylinder, CylinderState, Dim2, Dimension, RigidWorld};
use crate::error::RunError;
use crate::force::coupling::Contact;
use crate::force::{Energies, Mode};
use crate::gel::Gel;

/// A gel and its bodies, stepping together (`D` the dimension, 2D by default). Build a 2D one
/// with `Simulation::new` or `SimulationBuilder`, a 3D one with `Simulation::new_3d`.
pub struct Simulation<D: Dimension = Dim2> {
    pub(crate) state: State<D>,
    pub(crate) stepper: Stepper<D>,
}

impl<D: Dimension> Simulation<D> {
    /// Advances by one step: the four stages, then the finiteness checks.
    pub fn step(&mut self) -> Result<(), RunError> {
        self.step_with(None)
    }

    /// `step`, with the wall time of each stage added to `times` if given (the benchmark's
    /// breakdown): the same stages in the same order, the same bits.
    pub fn step_with(&mut self, mut times: Option<&mut StageTimes>) -> Result<(), RunError> {
        self.stepper.compute_forces(&mut self.state, times.as_deref_mut())?;
        self.stepper.advance(&mut self.state, times)
    }

    /// Stages 1-2: every force of this step, from the positions of this step.
    pub fn compute_forces(&mut self) -> Result<(), RunError> {
        self.stepper.compute_forces(&mut self.state, None)
    }

    /// Stages 3-4: move the cylinders (Rapier) and the beads (leap-frog) with those forces.
    pub fn advance(&mut self) -> Result<(), RunError> {
        self.stepper.advance(&mut self.state, None)
    }

    /// The changing state.
    pub fn state(&self) -> &State<D> {
        &self.state
    }

    /// What advances it.
    pub fn stepper(&self) -> &Stepper<D> {
        &self.stepper
    }

    /// The changing state now, copied (call between steps: from an observer's `after_step`,
    /// or outside `run`): a checkpoint.
    pub fn snapshot(&self) -> State<D> {
        self.state.clone()
    }

    /// Continues from `state`, taken from a simulation built from the same parameters; `Err`
    /// names what does not match (and nothing is changed).
    pub fn restore(&mut self, state: State<D>) -> Result<(), String> {
        let dt = self.stepper.dt;
        if state.clock.dt.to_bits() != dt.to_bits() {
            return Err(format!("the checkpoint has dt = {}, the scenario {dt}", state.clock.dt));
        }
        if state.friction.len() != self.stepper.friction.len() {
            return Err(format!(
                "the checkpoint holds {} friction models, the scenario {}",
                state.friction.len(),
                self.stepper.friction.len()
            ));
        }
        self.state.gel.check_layout(&state.gel)?;
        self.stepper.rigid.check_bodies(&state.bodies)?;
        self.state = state;
        // The beads are where the checkpoint left them: spatial queries start afresh, and the
        // records are of another state until the next evaluation.
        self.stepper.field.beads_moved();
        self.stepper.evaluated = false;
        Ok(())
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.state.time()
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.state.step()
    }

    /// The time step.
    pub fn dt(&self) -> f64 {
        self.stepper.dt
    }

    /// The stability bound dt was checked against.
    pub fn dt_bound(&self) -> f64 {
        self.stepper.dt_bound
    }

    /// What the gel-only relaxation before loading did.
    pub fn relaxation(&self) -> Relaxation {
        self.state.relaxation
    }

    /// Which path the gel's bonds take, with the structured kernel's SIMD path:
    /// `structured avx512`, `structured scalar`, `generic`.
    pub fn bond_path_name(&self) -> String {
        self.stepper.field.bond_path_name()
    }

    /// The structured kernel's SIMD path and bond evaluations per step, in lanes
    /// (`ForceField::kernel_divider_load`).
    pub fn kernel_divider_load(&self) -> Option<(crate::kernel::SimdPath, usize)> {
        self.stepper.field.kernel_divider_load()
    }

    /// The gel.
    pub fn gel(&self) -> &Gel {
        &self.state.gel
    }

    /// What the last step computed for each cylinder (after `compute_forces`: for the step
    /// about to be taken): its state then, the forces on it by term, its friction.
    pub fn records(&self) -> &[StepRecord<D>] {
        &self.stepper.records
    }

    /// Each cylinder's contact radius at this step's force evaluation (`Stepper::contact_radii`).
    pub fn contact_radii(&self) -> Vec<Option<f64>> {
        self.stepper.contact_radii(&self.state)
    }

    /// Whether `records` come from a force evaluation of this state (none before the first
    /// step, nor right after `restore`).
    pub fn forces_evaluated(&self) -> bool {
        self.stepper.evaluated
    }

    /// The beads each cylinder touches this step, with their forces on it.
    pub fn contacts(&self) -> &[Contact<D::V>] {
        self.stepper.contacts()
    }

    /// The energy of each force term at its last evaluation: the coupling and the
    /// cylinder-side terms at every `compute_forces`; the bonds at each step only with
    /// `set_energy_tracking(true)` (the sweep that computes them is the one that moves the
    /// beads, so after `advance` the bond energy is that of the positions the step started from).
    pub fn energies(&self) -> &Energies {
        self.stepper.energies()
    }

    /// Whether each step also sums the bond energy (off by default: nothing in a run needs it,
    /// and the sweep is faster without it).
    pub fn set_energy_tracking(&mut self, on: bool) {
        self.stepper.track_energy = on;
    }

    /// The gel kernel's threads now.
    pub fn threads(&self) -> usize {
        self.stepper.field.threads()
    }

    /// The last thread trial, when the engine chooses the kernel's threads (`kernel::tuner`).
    pub fn thread_trial(&self) -> Option<crate::kernel::ThreadTrial> {
        self.stepper.field.thread_trial()
    }

    /// The gel kernel's threads from now on (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) {
        self.stepper.field.set_threads(threads.max(1));
    }

    /// The contact gap below which two cylinders are one cluster.
    pub fn cluster_gap(&self) -> f64 {
        self.stepper.cluster_gap
    }

    /// Whether the cylinders' x has been released (`release_time`).
    pub fn released(&self) -> bool {
        self.state.released
    }

    /// Number of bodies.
    pub fn body_count(&self) -> usize {
        self.stepper.records.len()
    }
}

impl Simulation<Dim2> {
    /// The cylinders' static properties (radius, mass, weight, sigma, cutoff), in id order.
    pub fn cylinders(&self) -> &[Cylinder] {
        self.stepper.cylinders()
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.stepper.records.len()
    }

    /// Whether Rapier resolves the cylinders' contacts (`contact = "rapier"`).
    pub fn rapier_contacts(&self) -> bool {
        self.stepper.rigid.rapier_contacts()
    }

    /// Every cylinder's state in Rapier now.
    pub fn cylinder_states(&self) -> Vec<CylinderState> {
        self.state.bodies.states()
    }

    /// Each cylinder's radius.
    pub fn radii(&self) -> Vec<f64> {
        self.cylinders().iter().map(|c| c.radius).collect()
    }

    /// Cluster label of each cylinder now.
    pub fn clusters(&self) -> Vec<usize> {
        self.clusters_of(&self.state.bodies.states())
    }

    /// Cluster labels of the given cylinder states.
    pub(crate) fn clusters_of(&self, states: &[CylinderState]) -> Vec<usize> {
        let pos: Vec<Vector> = states.iter().map(|s| s.pos).collect();
        cluster_labels(&pos, &self.radii(), self.stepper.cluster_gap, self.state.gel.period)
    }

    /// Moves cylinder `i` by hand (set-up and tests; the next step starts from it).
    pub fn set_cylinder_state(&mut self, i: usize, state: CylinderState) {
        self.state.bodies.set_state(i, state);
        self.stepper.records[i].state = state;
    }

    /// The minimiser's force evaluation (`relax`): every force at the current positions in
    /// `Mode::Minimisation` (each weight a dead load); every bead's total force is then in
    /// `bead_forces`, each cylinder's in its record's `field_force`.
    pub(crate) fn minimisation_forces(&mut self) -> Result<(), RunError> {
        self.stepper.field_forces(&mut self.state, Mode::Minimisation)
    }

    /// Every bead's total force at the last minimisation evaluation.
    pub(crate) fn bead_forces(&self) -> &[Vector] {
        self.stepper.field.bead_forces()
    }

    /// Moves the beads and the cylinders by hand, all at rest (the minimiser); the field's
    /// spatial queries start afresh.
    pub(crate) fn place(&mut self, beads: &[f64], cylinders: &[Vector]) {
        self.stepper.field.beads_moved();
        let gel = &mut self.state.gel;
        gel.store.set_positions_from(beads);
        gel.store.zero_velocities();
        for (i, &pos) in cylinders.iter().enumerate() {
            let s = CylinderState { pos, angle: self.state.bodies.state(i).angle, ..Default::default() };
            self.state.bodies.set_state(i, s);
        }
    }
}
