//! The paper's friction: linear drag -zeta v on the cylinder as a whole.
//!
//! Applied as a force (not Rapier's `linear_damping`, which acts after the position update
//! and makes a body drift 6-10 % too fast), so a cylinder under a constant force F drifts at
//! exactly F / zeta. The drag uses Rapier's stored velocity, one step old: explicit in the
//! damping, stable for zeta dt / m < 2 (checked when a scenario is read).

use rapier2d_f64::math::Vector;

use super::{FrictionInput, FrictionModel, FrictionOutput};

pub struct Viscous {
    pub zeta: f64,
}

impl FrictionModel for Viscous {
    fn name(&self) -> &'static str {
        "viscous"
    }

    fn apply(&mut self, input: &FrictionInput, _: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        FrictionOutput { force: -self.zeta * input.state.vel, ..Default::default() }
    }

    fn drift_speed(&self, force: f64, _load: f64) -> Option<f64> {
        (self.zeta > 0.0).then(|| force / self.zeta)
    }
}
