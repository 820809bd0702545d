//! The run loop's 3D side (`RunDimension` for `Dim3`): the observation of spheres and rods on
//! a slab that its writers read, the outcome's input, the sanity checks and the final layout.
//! The loop itself, its stop conditions and its report are `run`'s, shared with 2D.

use rapier3d_f64::math::Vector;

use super::record::StepRecord;
use super::run::{cluster_count, observe_all, FinalLayout, ObservedAt, Observer, RunDimension};
use super::simulation::Simulation;
use super::state::State;
use crate::compute::sanity::{check_slab, Sinking};
use crate::compute::{body_cluster_labels, Outcome, OutcomeInput};
use crate::dynamics::rigid3::StaticBody;
use crate::dynamics::Dim3;
use crate::error::RunError;
use crate::force::{Body, Energies};

/// The state of a 3D run at one output time, with forces evaluated at the same positions.
pub struct SlabObservation<'a> {
    /// Simulated time.
    pub time: f64,
    /// Steps taken since the simulation was built.
    pub step: u64,
    /// The whole state (the beads, Rapier's bodies).
    pub state: &'a State<Dim3>,
    /// The bodies' static properties, in id order.
    pub bodies: &'a [StaticBody],
    /// Each body's record of this step: its state, the forces on it by term, friction.
    pub records: &'a [StepRecord<Dim3>],
    /// The energy of each force term at this step's evaluation.
    pub energies: &'a Energies,
    /// Cluster label of each body (0, 1, ... by least x).
    pub clusters: &'a [usize],
    /// Number of clusters.
    pub cluster_count: usize,
    /// The outcome so far (running, complete or arrested).
    pub outcome: Outcome,
    /// Whether this is an output-interval time (rows of the CSV files).
    pub is_output: bool,
    /// Whether this is a frame time (`frames.xyz`).
    pub is_frame: bool,
}

impl Simulation<Dim3> {
    /// Each body as the force terms see it at the start of this step (centre, axis, radius).
    fn placed_bodies(&self) -> Vec<Body<Vector>> {
        self.bodies().iter().zip(self.records()).map(|(b, r)| b.body(&r.state)).collect()
    }

    /// Cluster label of each body now (in the plane: gaps between the closest points of the
    /// axes, by nearest image).
    pub fn body_clusters(&self) -> Vec<usize> {
        body_cluster_labels(&self.placed_bodies(), self.cluster_gap(), self.gel().periods_3d())
    }
}

impl RunDimension for Dim3 {
    type Observation<'a> = SlabObservation<'a>;

    fn outcome_input(sim: &Simulation<Dim3>) -> OutcomeInput {
        let records = sim.records();
        OutcomeInput {
            clusters: cluster_count(&sim.body_clusters()),
            all_held: records.iter().all(StepRecord::held),
            friction_loaded: records.iter().any(|r| r.held() && r.friction.force != Vector::ZERO),
            gel_speed: sim.state.gel_speed,
            cylinder_speed: records.iter().map(|r| r.state.vel.length()).fold(0.0, f64::max),
            released: sim.state.released,
            lone_body: sim.body_count() == 1,
        }
    }

    fn notify(
        sim: &Simulation<Dim3>,
        at: ObservedAt,
        observers: &mut [&mut dyn Observer<Dim3>],
    ) -> Result<(), RunError> {
        let clusters = sim.body_clusters();
        let obs = SlabObservation {
            time: sim.time(),
            step: sim.step_count(),
            state: &sim.state,
            bodies: sim.bodies(),
            records: sim.records(),
            energies: sim.energies(),
            cluster_count: cluster_count(&clusters),
            clusters: &clusters,
            outcome: at.outcome,
            is_output: at.is_output,
            is_frame: at.is_frame,
        };
        observe_all(observers, &obs)
    }

    fn check_sanity(sim: &Simulation<Dim3>) -> Result<(), RunError> {
        let sinking = sim.bodies().iter().zip(sim.records()).map(|(b, r)| Sinking {
            radius: b.radius,
            weight: b.weight,
            y: r.state.pos.y,
        });
        check_slab(sim.gel(), sinking, sim.step_count(), sim.time())
    }

    fn final_layout(sim: &Simulation<Dim3>) -> FinalLayout {
        let states = sim.body_states();
        FinalLayout {
            clusters: sim.body_clusters(),
            gaps: Vec::new(),
            x: states.iter().map(|s| s.pos.x).collect(),
            z: states.iter().map(|s| s.pos.z).collect(),
        }
    }
}
