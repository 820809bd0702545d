//! The run loop's 2D side (`RunDimension` for `Dim2`): the observation of cylinders on a 2D
//! gel that its writers read, the outcome's input, the sanity checks, the final layout, and
//! the contact predictions of an undecided run.

use rapier2d_f64::math::Vector;

use super::record::StepRecord;
use super::run::{cluster_count, observe_all, FinalLayout, ObservedAt, Observer, RunDimension};
use super::simulation::Simulation;
use super::state::State;
use crate::compute::prediction::{predict_contacts, ContactPrediction, LoneLaw, OpenPair};
use crate::compute::{neighbour_gaps, neighbour_pairs, surface_profile, Outcome, OutcomeInput, SurfacePoint};
use crate::dynamics::{Cylinder, Dim2};
use crate::error::RunError;
use crate::force::Energies;

/// The state at one output time, with forces evaluated at the same positions: everything a
/// writer needs, so that none reaches into the simulation.
pub struct Observation<'a> {
    /// Simulated time.
    pub time: f64,
    /// Steps taken since the simulation was built.
    pub step: u64,
    /// The whole state (the beads, Rapier's bodies).
    pub state: &'a State,
    /// The cylinders' static properties, in id order.
    pub cylinders: &'a [Cylinder],
    /// Each cylinder's record of this step: its state, the forces on it by term, friction.
    pub records: &'a [StepRecord],
    /// Each cylinder's contact radius (`Simulation::contact_radii`).
    pub contact_radii: &'a [Option<f64>],
    /// The surface profile xi(x) of the top row, in order of x.
    pub surface: &'a [SurfacePoint],
    /// The energy of each force term at this step's evaluation (`Simulation::energies`).
    pub energies: &'a Energies,
    /// Cluster label of each cylinder (0, 1, ... from the left).
    pub clusters: &'a [usize],
    /// Number of clusters.
    pub cluster_count: usize,
    /// Edge-to-edge gaps between neighbours in x.
    pub gaps: &'a [f64],
    /// The outcome so far (running, complete or arrested).
    pub outcome: Outcome,
    /// Whether this is an output-interval time (rows of the CSV files).
    pub is_output: bool,
    /// Whether this is a frame time (`frames.xyz`).
    pub is_frame: bool,
}

impl RunDimension for Dim2 {
    type Observation<'a> = Observation<'a>;

    fn outcome_input(sim: &Simulation) -> OutcomeInput {
        let records = sim.records();
        let states: Vec<_> = records.iter().map(|r| r.state).collect();
        OutcomeInput {
            clusters: cluster_count(&sim.clusters_of(&states)),
            all_held: records.iter().all(StepRecord::held),
            friction_loaded: records.iter().any(|r| r.held() && r.friction.force.x != 0.0),
            gel_speed: sim.state.gel_speed,
            cylinder_speed: states.iter().map(|s| s.vel.length()).fold(0.0, f64::max),
            released: sim.state.released,
            lone_body: false,
        }
    }

    fn notify(sim: &Simulation, at: ObservedAt, observers: &mut [&mut dyn Observer]) -> Result<(), RunError> {
        let records = sim.records();
        let states: Vec<_> = records.iter().map(|r| r.state).collect();
        let clusters = sim.clusters_of(&states);
        let pos: Vec<Vector> = states.iter().map(|s| s.pos).collect();
        let gaps = neighbour_gaps(&pos, &sim.radii(), sim.gel().period());
        let surface = surface_profile(sim.gel());
        let contact_radii = sim.contact_radii();
        let obs = Observation {
            time: sim.time(),
            step: sim.step_count(),
            state: &sim.state,
            cylinders: sim.cylinders(),
            records,
            contact_radii: &contact_radii,
            surface: &surface,
            energies: sim.energies(),
            cluster_count: cluster_count(&clusters),
            clusters: &clusters,
            gaps: &gaps,
            outcome: at.outcome,
            is_output: at.is_output,
            is_frame: at.is_frame,
        };
        observe_all(observers, &obs)
    }

    fn check_sanity(sim: &Simulation) -> Result<(), RunError> {
        let states: Vec<_> = sim.records().iter().map(|r| r.state).collect();
        crate::compute::sanity::check(sim.gel(), sim.cylinders(), &states, sim.step_count(), sim.time())
    }

    fn final_layout(sim: &Simulation) -> FinalLayout {
        let pos: Vec<Vector> = sim.cylinder_states().iter().map(|s| s.pos).collect();
        FinalLayout {
            clusters: sim.clusters(),
            gaps: neighbour_gaps(&pos, &sim.radii(), sim.gel().period()),
            x: pos.iter().map(|p| p.x).collect(),
            z: Vec::new(),
        }
    }
}

impl Simulation {
    /// When each neighbouring pair not in contact now would touch, by the two-body law of the
    /// lone profile `law` and each cylinder's drift law (`compute::prediction`); `Err` says why
    /// there is no lone profile, and each pair then carries that as its note.
    pub fn predict_contacts(&self, law: Result<&LoneLaw, &str>) -> Vec<ContactPrediction> {
        let pos: Vec<Vector> = self.cylinder_states().iter().map(|s| s.pos).collect();
        let cyl = self.cylinders();
        let cluster_gap = self.cluster_gap();
        let open: Vec<OpenPair> = neighbour_pairs(&pos, &self.radii(), self.gel().period())
            .into_iter()
            .filter(|&(_, gap)| gap >= cluster_gap)
            .map(|(pair, gap)| OpenPair {
                pair,
                gap,
                weights: pair.map(|i| cyl[i].weight),
                radii: cyl[pair[0]].radius + cyl[pair[1]].radius,
            })
            .collect();
        let drift = |p: &OpenPair, k: usize, force: f64| {
            let model = &self.stepper.friction[p.pair[k]];
            model.drift_speed(force, p.weights[k]).ok_or_else(|| {
                format!(
                    "the {} friction model has no drift law (a cylinder sticks or accelerates)",
                    model.name()
                )
            })
        };
        match law {
            Ok(law) => predict_contacts(&open, law, cluster_gap, self.time(), &drift),
            Err(why) => open
                .iter()
                .map(|p| ContactPrediction {
                    pair: p.pair,
                    gap: p.gap,
                    pull: None,
                    time: None,
                    note: Some(format!("no lone-cylinder profile: {why}")),
                })
                .collect(),
        }
    }
}
