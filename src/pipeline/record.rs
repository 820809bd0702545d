//! What one step records: a `StepRecord` per cylinder (its state, the forces on it by term,
//! its friction), which the run loop's outcome, the observers and the fronts read; and the
//! wall time of each stage (`StageTimes`), when a step is timed.

use std::time::{Duration, Instant};

use crate::dynamics::friction::FrictionOutput;
use crate::dynamics::{BodyStateOf, Dim2, Dimension};
use crate::geometry::SpaceVector;

/// One body in one step: everything the step computed for it (`D` the dimension, 2D by
/// default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepRecord<D: Dimension = Dim2> {
    /// Its state at the start of the step (the positions every force of the step comes from).
    pub state: BodyStateOf<D>,
    /// The gel's push on it (the coupling).
    pub gel_force: D::V,
    /// The body-side terms (soft contact).
    pub term_force: D::V,
    /// Everything the force field applies to it (`gel_force + term_force`; minus the weight
    /// in a minimisation).
    pub field_force: D::V,
    /// The torque of the field's forces about its centre (a rod's; zero for cylinders and
    /// spheres).
    pub field_torque: <D::V as SpaceVector>::Angular,
    /// Friction: force, torque, stick state and the static limit.
    pub friction: FrictionOutput<D::V>,
    /// The power of friction on it, bead reactions included (<= 0).
    pub friction_power: f64,
}

impl<D: Dimension> StepRecord<D> {
    /// Whether static friction holds it (`FrictionOutput::held`).
    pub fn held(&self) -> bool {
        self.friction.held
    }

    /// The fraction of static friction it uses, when held.
    pub fn static_use(&self) -> Option<f64> {
        self.friction.static_use()
    }
}

impl StepRecord<Dim2> {
    /// Slip ratio: (v_x + omega r_c) / v_x, r_c its contact radius
    /// (`Simulation::contact_radii`); 0 when it rolls without slipping, 1 when it slides
    /// without turning. None at rest or off the gel.
    pub fn slip_ratio(&self, contact_radius: Option<f64>) -> Option<f64> {
        let s = self.state;
        let r = contact_radius?;
        (s.vel.x.abs() > 1e-12).then(|| (s.vel.x + s.omega * r) / s.vel.x)
    }
}

/// The stages of a step, in order (docs/architecture.md, "One step").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Every force term but the bonds (coupling, cohesion, cylinder terms).
    Field,
    /// The friction models.
    Friction,
    /// Rapier's step.
    Rigid,
    /// The bonds and the beads' leap-frog (the gel kernel).
    Gel,
    /// The finiteness checks after the step.
    Checks,
}

/// Wall time spent in each stage of the step, summed over `steps` steps (the benchmark's
/// breakdown: `Simulation::step_with`).
#[derive(Debug, Clone, Copy, Default)]
pub struct StageTimes {
    /// `Stage::Field`.
    pub field: Duration,
    /// `Stage::Friction`.
    pub friction: Duration,
    /// `Stage::Rigid`.
    pub rigid: Duration,
    /// `Stage::Gel`.
    pub gel: Duration,
    /// `Stage::Checks`.
    pub checks: Duration,
    /// Steps timed.
    pub steps: u64,
}

impl StageTimes {
    /// Every stage's time.
    pub fn total(&self) -> Duration {
        self.field + self.friction + self.rigid + self.gel + self.checks
    }

    fn add(&mut self, stage: Stage, d: Duration) {
        *match stage {
            Stage::Field => &mut self.field,
            Stage::Friction => &mut self.friction,
            Stage::Rigid => &mut self.rigid,
            Stage::Gel => &mut self.gel,
            Stage::Checks => &mut self.checks,
        } += d;
    }
}

/// Times the stages of a step into a `StageTimes` if there is one, and costs nothing (no clock
/// read) if there is none.
pub(crate) struct Stopwatch<'a> {
    times: Option<(&'a mut StageTimes, Instant)>,
}

impl<'a> Stopwatch<'a> {
    pub(crate) fn new(times: Option<&'a mut StageTimes>) -> Self {
        Self { times: times.map(|t| (t, Instant::now())) }
    }

    /// The stage that just ended.
    pub(crate) fn lap(&mut self, stage: Stage) {
        if let Some((times, since)) = &mut self.times {
            let now = Instant::now();
            times.add(stage, now - *since);
            *since = now;
        }
    }

    /// One more step timed.
    pub(crate) fn count_step(&mut self) {
        if let Some((times, _)) = &mut self.times {
            times.steps += 1;
        }
    }
}
