//! Stribeck friction along the surface tangent: a sliding force that falls from static to
//! kinetic with speed, plus a viscous part,
//!
//! ```text
//! F(v) = [mu_k + (mu_s - mu_k) exp(-(v / v_s)^2)] N + zeta v,
//! ```
//!
//! with the same true stick state as `coulomb` (`stick_slip`). The normal motion keeps
//! -zeta v_y, so the viscous part is -zeta v as a whole.

use rapier3d_f64::math::Vector as Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::SpaceVector;
use crate::plugin::PluginParams;

use super::stick_slip::{check_coefficients, stick_slip};
use super::{FrictionMemory, check, FrictionContext, FrictionInput, FrictionModel, FrictionOutput, FrictionParams, KeyProblem};
use super::model::normal_damping;

/// `model = "stribeck"`: Coulomb friction falling from static to kinetic with speed, plus zeta v.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Stribeck {
    /// Static coefficient (the curve at rest, and the stick threshold).
    pub mu_static: f64,
    /// Kinetic coefficient (the curve at high speed), <= mu_static.
    pub mu_kinetic: f64,
    /// Stribeck speed v_s.
    #[serde(rename = "stribeck_speed")]
    pub speed: f64,
    /// The viscous part, and the damping of the normal motion.
    pub zeta: f64,
}

impl Default for Stribeck {
    fn default() -> Self {
        Self { mu_static: 0.001, mu_kinetic: 0.0008, speed: 1e-3, zeta: 10.0 }
    }
}

impl PluginParams for Stribeck {}

impl FrictionParams for Stribeck {
    const NAME: &'static str = "stribeck";
    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
        check_coefficients(self.mu_static, self.mu_kinetic, out);
        check::non_negative("zeta", self.zeta, out);
        check::positive("stribeck_speed", self.speed, out);
        if selected {
            check::stable_rate("zeta", self.zeta, 1.0 / ctx.mass, ctx.dt, "zeta dt / m", out);
        }
    }

    fn build(&self) -> Box<dyn FrictionModel> {
        Box::new(self.clone())
    }

    fn build_3d(&self) -> Option<Box<dyn FrictionModel<Vector3>>> {
        Some(Box::new(self.clone()))
    }
}

/// The Stribeck curve: magnitude of the sliding force at `speed` under normal load `load`.
pub fn stribeck_force(mu_static: f64, mu_kinetic: f64, v_s: f64, zeta: f64, load: f64, speed: f64) -> f64 {
    let x = speed / v_s;
    (mu_kinetic + (mu_static - mu_kinetic) * (-x * x).exp()) * load + zeta * speed
}

impl<V: SpaceVector> FrictionModel<V> for Stribeck {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(&self, input: &FrictionInput<V>, _: &mut FrictionMemory, _: &mut Vec<(u32, V)>) -> FrictionOutput<V> {
        let load = input.normal_load();
        let curve = |v| stribeck_force(self.mu_static, self.mu_kinetic, self.speed, self.zeta, load, v);
        let t = stick_slip(input, self.mu_static, curve);
        FrictionOutput {
            force: V::from_parts(t.force, normal_damping(input, self.zeta)),
            torque: Default::default(),
            stick: t.stick,
            held: t.held,
            static_limit: t.limit,
        }
    }
}
