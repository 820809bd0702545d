//! Power-law drag along the surface tangent, -c |v|^n v/|v| (n = 1 is `viscous`, n < 1
//! shear-thinning, n > 1 shear-thickening); the normal motion keeps -zeta v_y.
//!
//! Explicitly applied, the law is unbounded in stiffness near v = 0 for n < 1 (and at high
//! speed for n > 1), so its magnitude is capped at m |v| / dt, the force that stops the
//! cylinder in one step: it then never reverses the velocity by itself and stays stable.

use rapier3d_f64::math::Vector as Vector3;

use serde::{Deserialize, Serialize};

use crate::geometry::{Horizontal, SpaceVector};
use crate::plugin::PluginParams;

use super::{FrictionMemory, check, FrictionContext, FrictionInput, FrictionModel, FrictionOutput, FrictionParams, KeyProblem};
use super::model::normal_damping;

/// `model = "power"`: a power-law drag along the tangent, viscous normal damping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Power {
    /// c of -c |v|^n.
    #[serde(rename = "power_coefficient")]
    pub coefficient: f64,
    /// n (1 is viscous).
    pub exponent: f64,
    /// Damping of the normal motion.
    pub zeta: f64,
}

impl Default for Power {
    fn default() -> Self {
        Self { coefficient: 10.0, exponent: 1.0, zeta: 10.0 }
    }
}

impl PluginParams for Power {}

impl FrictionParams for Power {
    const NAME: &'static str = "power";
    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
        check::non_negative("power_coefficient", self.coefficient, out);
        check::non_negative("exponent", self.exponent, out);
        check::non_negative("zeta", self.zeta, out);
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

impl<V: SpaceVector> FrictionModel<V> for Power {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(&self, input: &FrictionInput<V>, _: &mut FrictionMemory, _: &mut Vec<(u32, V)>) -> FrictionOutput<V> {
        let v = input.tangential_velocity();
        let speed = v.norm();
        let law = if speed > 0.0 { self.coefficient * speed.powf(self.exponent) } else { 0.0 };
        let magnitude = law.min(input.mass * speed / input.dt);
        // At rest the direction is never used: the magnitude is zero (and 2D's signum(0) = 1
        // keeps the scalar law's bits).
        let along = if speed > 0.0 || V::DIM == 2 { -v.direction() } else { Horizontal::ZERO };
        FrictionOutput {
            force: V::from_parts(along * magnitude, normal_damping(input, self.zeta)),
            ..Default::default()
        }
    }

    /// c v^n = F.
    fn drift_speed(&self, force: f64, _load: f64) -> Option<f64> {
        (self.coefficient > 0.0 && self.exponent > 0.0)
            .then(|| (force / self.coefficient).powf(1.0 / self.exponent))
    }
}
