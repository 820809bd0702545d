//! Stribeck friction along the surface tangent: a sliding force that falls from static to
//! kinetic with speed, plus a viscous part,
//!
//! ```text
//! F(v) = [mu_k + (mu_s - mu_k) exp(-(v / v_s)^2)] N + zeta v,
//! ```
//!
//! with the same true stick state as `coulomb` (`stick_slip`). The normal motion keeps
//! -zeta v_y, so the viscous part is -zeta v as a whole.

use rapier2d_f64::math::Vector;

use super::stick_slip::stick_slip;
use super::{normal_damping, FrictionInput, FrictionModel, FrictionOutput};

pub struct Stribeck {
    pub mu_static: f64,
    pub mu_kinetic: f64,
    /// Stribeck speed v_s.
    pub speed: f64,
    pub zeta: f64,
}

/// The Stribeck curve: magnitude of the sliding force at `speed` under normal load `load`.
pub fn stribeck_force(mu_static: f64, mu_kinetic: f64, v_s: f64, zeta: f64, load: f64, speed: f64) -> f64 {
    let x = speed / v_s;
    (mu_kinetic + (mu_static - mu_kinetic) * (-x * x).exp()) * load + zeta * speed
}

impl FrictionModel for Stribeck {
    fn name(&self) -> &'static str {
        "stribeck"
    }

    fn apply(&mut self, input: &FrictionInput, _: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        let load = input.normal_load();
        let curve = |v| stribeck_force(self.mu_static, self.mu_kinetic, self.speed, self.zeta, load, v);
        let t = stick_slip(input, self.mu_static, curve);
        FrictionOutput {
            force: Vector::new(t.force, normal_damping(input, self.zeta)),
            torque: 0.0,
            stick: t.stick,
            held: t.held,
            static_limit: t.limit,
        }
    }
}
