//! Power-law drag along the surface tangent, -c |v|^n v/|v| (n = 1 is `viscous`, n < 1
//! shear-thinning, n > 1 shear-thickening); the normal motion keeps -zeta v_y.
//!
//! Explicitly applied, the law is unbounded in stiffness near v = 0 for n < 1 (and at high
//! speed for n > 1), so its magnitude is capped at m |v| / dt, the force that stops the
//! cylinder in one step: it then never reverses the velocity by itself and stays stable.

use rapier2d_f64::math::Vector;

use super::{normal_damping, FrictionInput, FrictionModel, FrictionOutput};

pub struct Power {
    pub coefficient: f64,
    pub exponent: f64,
    pub zeta: f64,
}

impl FrictionModel for Power {
    fn name(&self) -> &'static str {
        "power"
    }

    fn apply(&mut self, input: &FrictionInput, _: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        let v = input.state.vel.x;
        let speed = v.abs();
        let law = if speed > 0.0 { self.coefficient * speed.powf(self.exponent) } else { 0.0 };
        let magnitude = law.min(input.mass * speed / input.dt);
        FrictionOutput {
            force: Vector::new(-v.signum() * magnitude, normal_damping(input, self.zeta)),
            ..Default::default()
        }
    }

    /// c v^n = F.
    fn drift_speed(&self, force: f64, _load: f64) -> Option<f64> {
        (self.coefficient > 0.0 && self.exponent > 0.0)
            .then(|| (force / self.coefficient).powf(1.0 / self.exponent))
    }
}
