//! Running a simulation to its end: output intervals, observers, stop conditions, the report.

use rapier2d_f64::math::Vector;
use serde::{Deserialize, Serialize};
use std::time::Instant;

use super::params::{RunPlan, StopWhen};
use super::record::StepRecord;
use super::simulation::Simulation;
use super::state::State;
use crate::compute::prediction::{predict_contacts, ContactPrediction, LoneLaw, OpenPair};
use crate::compute::{neighbour_gaps, neighbour_pairs, surface_profile, Outcome, OutcomeInput, SurfacePoint};
use crate::dynamics::Cylinder;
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

/// A hook called at every output interval (and frame); the run's writers are observers too.
pub trait Observer {
    /// Called at each output interval and frame time, with the state at that time.
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError>;
    /// Called once after the last observation.
    fn finish(&mut self, _report: &RunReport) -> Result<(), RunError> {
        Ok(())
    }
    /// Called after every step, with the state between two steps (keep it cheap); an error
    /// stops the run there. For observers that must react between output times: the Python
    /// front checks Ctrl-C here, the checkpointer writes the state.
    fn after_step(&mut self, _state: &State) -> Result<(), RunError> {
        Ok(())
    }
}

/// Why a run stopped (`stopped_because` in summary.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// It ran for its whole duration.
    Duration,
    /// All cylinders formed one cluster (`stop_when = "coalesced"` or `"decided"`).
    Coalesced,
    /// The outcome was decided as an arrest (`stop_when = "decided"`).
    Arrested,
    /// The minimiser reached the static equilibrium (`cheerios relax`'s run folders).
    Relaxed,
}

/// What a finished run reports (summary.json holds it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The outcome at the end: complete, arrested or running.
    pub outcome: Outcome,
    /// Why the run stopped.
    pub stopped_because: StopReason,
    /// Time the outcome was reached (complete: when one cluster formed; arrested: when every
    /// cylinder was first held with the gel at rest), if it was.
    pub outcome_time: Option<f64>,
    /// Steps taken by this run.
    pub steps: u64,
    /// Simulated time at the end.
    pub simulated_time: f64,
    /// Wall-clock time of the run loop, in seconds.
    pub wall_seconds: f64,
    /// Steps per wall-clock second.
    pub steps_per_second: f64,
    /// Bead-steps per wall-clock second (steps per second times the number of beads).
    pub bead_steps_per_second: f64,
    /// Cluster label of each cylinder at the end (0, 1, ... from the left).
    pub clusters: Vec<usize>,
    /// Number of clusters at the end.
    pub cluster_count: usize,
    /// Edge-to-edge gaps between neighbours in x at the end (with periodic walls the last is
    /// across the seam).
    pub final_gaps: Vec<f64>,
    /// Each cylinder's centre x at the end, in id order.
    pub final_x: Vec<f64>,
    /// Arrested runs: the largest fraction of static friction any cylinder uses to stay put
    /// (how close the arrest is to breaking; 1 would be the point of slipping).
    pub static_friction_use: Option<f64>,
    /// The lone-cylinder law the predictions use (runs that end `running` with several
    /// cylinders; see `Simulation::predict_contacts`).
    pub lone_law: Option<LoneLaw>,
    /// When each neighbouring pair not in contact is predicted to touch.
    pub predicted_contacts: Vec<ContactPrediction>,
}

impl Simulation {
    /// Runs for `plan.duration` or to its stop condition, calling `observers` at each output
    /// interval (and frame) and `progress` about every 200 steps.
    pub fn run(
        &mut self,
        plan: &RunPlan,
        observers: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        // A simulation restored from a checkpoint taken inside a run continues that run.
        let clock = &mut self.state.clock;
        let first_step = *clock.run_origin.get_or_insert(clock.step);
        let result = self.run_from(first_step, plan, observers, progress);
        self.state.clock.run_origin = None;
        result
    }

    fn run_from(
        &mut self,
        first_step: u64,
        plan: &RunPlan,
        observers: &mut [&mut dyn Observer],
        progress: &mut dyn FnMut(&Simulation),
    ) -> Result<RunReport, RunError> {
        let started = Instant::now();
        let dt = self.dt();
        let every = |interval: f64| ((interval / dt).round() as u64).max(1);
        let output_every = every(plan.output_interval);
        let frame_every = plan.frame_interval.map(every);
        let last_step = first_step + (plan.duration / dt).round() as u64;
        let (stop, outcome) = loop {
            self.compute_forces()?;
            let outcome = self.update_outcome();
            let stop = self.stop_reason(plan.stop_when, outcome, last_step);
            let step = self.step_count();
            let is_output = step % output_every == 0 || stop.is_some();
            let is_frame = frame_every.is_some_and(|f| step % f == 0 || stop.is_some());
            if is_output || is_frame {
                self.notify(observers, outcome, is_output, is_frame)?;
            }
            if is_output {
                let states: Vec<_> = self.records().iter().map(|r| r.state).collect();
                crate::compute::sanity::check(self.gel(), self.cylinders(), &states, step, self.time())?;
            }
            if let Some(reason) = stop {
                break (reason, outcome);
            }
            self.advance()?;
            for o in observers.iter_mut() {
                o.after_step(&self.state)?;
            }
            if self.step_count() % 200 == 0 {
                progress(self);
            }
        };
        progress(self);
        let report =
            self.report(outcome, stop, self.step_count() - first_step, started.elapsed().as_secs_f64());
        for o in observers.iter_mut() {
            o.finish(&report)?;
        }
        Ok(report)
    }

    /// Why the run stops at this step, if it does.
    fn stop_reason(&self, stop_when: StopWhen, outcome: Outcome, last_step: u64) -> Option<StopReason> {
        match (stop_when, outcome) {
            (StopWhen::Coalesced | StopWhen::Decided, Outcome::Complete) if self.cylinder_count() > 1 => {
                Some(StopReason::Coalesced)
            }
            (StopWhen::Decided, Outcome::Arrested) => Some(StopReason::Arrested),
            _ if self.step_count() >= last_step => Some(StopReason::Duration),
            _ => None,
        }
    }

    /// The report of a run that took `steps` steps in `wall` seconds and stopped now.
    fn report(&self, outcome: Outcome, stop: StopReason, steps: u64, wall: f64) -> RunReport {
        let pos: Vec<Vector> = self.cylinder_states().iter().map(|s| s.pos).collect();
        let clusters = self.clusters();
        RunReport {
            outcome,
            stopped_because: stop,
            outcome_time: self.state.outcome.decided_at,
            steps,
            simulated_time: self.time(),
            wall_seconds: wall,
            steps_per_second: steps as f64 / wall.max(1e-9),
            bead_steps_per_second: steps as f64 * self.gel().len() as f64 / wall.max(1e-9),
            cluster_count: clusters.iter().max().map_or(0, |m| m + 1),
            clusters,
            final_gaps: neighbour_gaps(&pos, &self.radii(), self.gel().period()),
            final_x: pos.iter().map(|p| p.x).collect(),
            static_friction_use: (outcome == Outcome::Arrested)
                .then(|| self.records().iter().filter_map(StepRecord::static_use).fold(0.0, f64::max)),
            lone_law: None,
            predicted_contacts: Vec::new(),
        }
    }

    fn notify(
        &self,
        observers: &mut [&mut dyn Observer],
        outcome: Outcome,
        is_output: bool,
        is_frame: bool,
    ) -> Result<(), RunError> {
        let records = self.records();
        let states: Vec<_> = records.iter().map(|r| r.state).collect();
        let clusters = self.clusters_of(&states);
        let pos: Vec<Vector> = states.iter().map(|s| s.pos).collect();
        let gaps = neighbour_gaps(&pos, &self.radii(), self.gel().period());
        let surface = surface_profile(self.gel());
        let contact_radii = self.contact_radii();
        let obs = Observation {
            time: self.time(),
            step: self.step_count(),
            state: &self.state,
            cylinders: self.cylinders(),
            records,
            contact_radii: &contact_radii,
            surface: &surface,
            energies: self.energies(),
            cluster_count: clusters.iter().max().map_or(0, |m| m + 1),
            clusters: &clusters,
            gaps: &gaps,
            outcome,
            is_output,
            is_frame,
        };
        for o in observers.iter_mut() {
            o.observe(&obs)?;
        }
        Ok(())
    }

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

    /// Updates the outcome tracker with the state at the current step.
    fn update_outcome(&mut self) -> Outcome {
        let records = &self.stepper.records;
        let states: Vec<_> = records.iter().map(|r| r.state).collect();
        let input = OutcomeInput {
            clusters: self.clusters_of(&states).iter().max().map_or(0, |m| m + 1),
            all_held: records.iter().all(StepRecord::held),
            friction_loaded: records.iter().any(|r| r.held() && r.friction.force.x != 0.0),
            gel_speed: self.state.gel_speed,
            cylinder_speed: states.iter().map(|s| s.vel.length()).fold(0.0, f64::max),
            released: self.state.released,
        };
        let time = self.time();
        self.state.outcome.update(time, &input)
    }
}
