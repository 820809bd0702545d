//! Running a simulation to its end: output intervals, observers, stop conditions, the report.

use serde::{Deserialize, Serialize};
use std::time::Instant;

use super::params::{RunPlan, StopWhen};
use super::record::StepRecord;
use super::simulation::Simulation;
use super::state::State;
use crate::compute::prediction::{ContactPrediction, LoneLaw};
use crate::compute::{Outcome, OutcomeInput};
use crate::dynamics::{Dim2, Dimension};
use crate::error::RunError;

/// What the run loop needs of a dimension beyond stepping: its observation at an output time,
/// what its outcome reads, its sanity checks, and where its bodies end (`run_2d`, `run_3d`).
pub trait RunDimension: Dimension {
    /// The state at one output time, as this dimension's writers read it.
    type Observation<'a>;
    /// What the outcome tracker reads at this step.
    fn outcome_input(sim: &Simulation<Self>) -> OutcomeInput;
    /// This step's observation, given to each observer in turn.
    fn notify(
        sim: &Simulation<Self>,
        at: ObservedAt,
        observers: &mut [&mut dyn Observer<Self>],
    ) -> Result<(), RunError>;
    /// `Err(RunError::Unphysical)` when the state no longer describes a gel (`compute::sanity`).
    fn check_sanity(sim: &Simulation<Self>) -> Result<(), RunError>;
    /// Where the bodies are at the end: clusters, gaps, centres.
    fn final_layout(sim: &Simulation<Self>) -> FinalLayout;
}

/// Why an observation is made: the outcome so far, and which intervals fall on this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservedAt {
    /// The outcome so far (running, complete or arrested).
    pub outcome: Outcome,
    /// Whether this is an output-interval time (rows of the CSV files).
    pub is_output: bool,
    /// Whether this is a frame time (`frames.xyz`).
    pub is_frame: bool,
}

/// Where a run's bodies end (`RunReport`'s clusters, gaps and centres).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FinalLayout {
    /// Cluster label of each body.
    pub clusters: Vec<usize>,
    /// Edge-to-edge gaps between neighbours in x (2D).
    pub gaps: Vec<f64>,
    /// Each body's centre x.
    pub x: Vec<f64>,
    /// Each body's centre z (3D; empty in 2D).
    pub z: Vec<f64>,
}

/// A hook called at every output interval (and frame); the run's writers are observers too
/// (`D` the dimension, 2D by default).
pub trait Observer<D: RunDimension = Dim2> {
    /// Called at each output interval and frame time, with the state at that time.
    fn observe(&mut self, obs: &D::Observation<'_>) -> Result<(), RunError>;
    /// Called once after the last observation.
    fn finish(&mut self, _report: &RunReport) -> Result<(), RunError> {
        Ok(())
    }
    /// Called after every step, with the state between two steps (keep it cheap); an error
    /// stops the run there. For observers that must react between output times: the Python
    /// front checks Ctrl-C here, the checkpointer writes the state.
    fn after_step(&mut self, _state: &State<D>) -> Result<(), RunError> {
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
    /// Each body's centre z at the end, in id order (3D runs; absent in 2D).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub final_z: Vec<f64>,
    /// Arrested runs: the largest fraction of static friction any cylinder uses to stay put
    /// (how close the arrest is to breaking; 1 would be the point of slipping).
    pub static_friction_use: Option<f64>,
    /// The lone-cylinder law the predictions use (runs that end `running` with several
    /// cylinders; see `Simulation::predict_contacts`).
    pub lone_law: Option<LoneLaw>,
    /// When each neighbouring pair not in contact is predicted to touch.
    pub predicted_contacts: Vec<ContactPrediction>,
}

impl<D: RunDimension> Simulation<D> {
    /// Runs for `plan.duration` or to its stop condition, calling `observers` at each output
    /// interval (and frame) and `progress` about every 200 steps.
    pub fn run(
        &mut self,
        plan: &RunPlan,
        observers: &mut [&mut dyn Observer<D>],
        progress: &mut dyn FnMut(&Simulation<D>),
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
        observers: &mut [&mut dyn Observer<D>],
        progress: &mut dyn FnMut(&Simulation<D>),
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
                D::notify(self, ObservedAt { outcome, is_output, is_frame }, observers)?;
            }
            if is_output {
                D::check_sanity(self)?;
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
            (StopWhen::Coalesced | StopWhen::Decided, Outcome::Complete) if self.body_count() > 1 => {
                Some(StopReason::Coalesced)
            }
            (StopWhen::Decided, Outcome::Arrested) => Some(StopReason::Arrested),
            _ if self.step_count() >= last_step => Some(StopReason::Duration),
            _ => None,
        }
    }

    /// The report of a run that took `steps` steps in `wall` seconds and stopped now.
    fn report(&self, outcome: Outcome, stop: StopReason, steps: u64, wall: f64) -> RunReport {
        let layout = D::final_layout(self);
        RunReport {
            outcome,
            stopped_because: stop,
            outcome_time: self.state.outcome.decided_at,
            steps,
            simulated_time: self.time(),
            wall_seconds: wall,
            steps_per_second: steps as f64 / wall.max(1e-9),
            bead_steps_per_second: steps as f64 * self.gel().len() as f64 / wall.max(1e-9),
            cluster_count: cluster_count(&layout.clusters),
            clusters: layout.clusters,
            final_gaps: layout.gaps,
            final_x: layout.x,
            final_z: layout.z,
            static_friction_use: (outcome == Outcome::Arrested)
                .then(|| self.records().iter().filter_map(StepRecord::static_use).fold(0.0, f64::max)),
            lone_law: None,
            predicted_contacts: Vec::new(),
        }
    }

    /// Updates the outcome tracker with the state at the current step.
    fn update_outcome(&mut self) -> Outcome {
        let input = D::outcome_input(self);
        let time = self.time();
        self.state.outcome.update(time, &input)
    }
}

/// Gives `obs` to each observer in turn (a `RunDimension::notify`'s last step).
pub(crate) fn observe_all<D: RunDimension>(
    observers: &mut [&mut dyn Observer<D>],
    obs: &D::Observation<'_>,
) -> Result<(), RunError> {
    for o in observers.iter_mut() {
        o.observe(obs)?;
    }
    Ok(())
}

/// The number of clusters of these labels (0, 1, ...).
pub(crate) fn cluster_count(labels: &[usize]) -> usize {
    labels.iter().max().map_or(0, |m| m + 1)
}
