//! The paper's friction: linear drag -zeta v on the cylinder as a whole.
//!
//! Applied as a force (not Rapier's `linear_damping`, which acts after the position update
//! and makes a body drift 6-10 % too fast), so a cylinder under a constant force F drifts at
//! exactly F / zeta. The drag uses Rapier's stored velocity, one step old: explicit in the
//! damping, stable for zeta dt / m < 2 (checked when a scenario is read).

use rapier3d_f64::math::Vector as Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::SpaceVector;
use crate::plugin::PluginParams;

use super::{FrictionMemory, 
    check, FrictionContext, FrictionInput, FrictionModel, FrictionOutput, FrictionParams, KeyProblem,
};

/// `model = "viscous"`: the paper's drag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Viscous {
    /// Drag coefficient zeta (the paper's b = 10 for a cylinder of mass 1).
    pub zeta: f64,
}

impl Default for Viscous {
    fn default() -> Self {
        Self { zeta: 10.0 }
    }
}

impl PluginParams for Viscous {}

impl FrictionParams for Viscous {
    const NAME: &'static str = "viscous";
    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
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

impl<V: SpaceVector> FrictionModel<V> for Viscous {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(&self, input: &FrictionInput<V>, _: &mut FrictionMemory, _: &mut Vec<(u32, V)>) -> FrictionOutput<V> {
        FrictionOutput { force: input.vel * -self.zeta, ..Default::default() }
    }

    fn drift_speed(&self, force: f64, _load: f64) -> Option<f64> {
        (self.zeta > 0.0).then(|| force / self.zeta)
    }
}
