//! Coulomb friction along the surface tangent: static coefficient mu_s, kinetic mu_k, against
//! the gel's normal load N, with a true stick state (`stick_slip`). The normal (sinking)
//! motion keeps the viscous -zeta v_y, the gel's own dissipation in the paper's model.

use rapier3d_f64::math::Vector as Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::SpaceVector;
use crate::plugin::PluginParams;

use super::stick_slip::{check_coefficients, stick_slip};
use super::{FrictionMemory, check, FrictionContext, FrictionInput, FrictionModel, FrictionOutput, FrictionParams, KeyProblem};
use super::model::normal_damping;

/// `model = "coulomb"`: static and kinetic friction along the tangent, viscous normal damping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coulomb {
    /// Static coefficient: held while the force needed to hold the cylinder is <= mu_s N.
    pub mu_static: f64,
    /// Kinetic coefficient, <= mu_static.
    pub mu_kinetic: f64,
    /// Damping of the normal (sinking) motion.
    pub zeta: f64,
}

impl Default for Coulomb {
    fn default() -> Self {
        Self { mu_static: 0.001, mu_kinetic: 0.0008, zeta: 10.0 }
    }
}

impl PluginParams for Coulomb {}

impl FrictionParams for Coulomb {
    const NAME: &'static str = "coulomb";
    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
        check_coefficients(self.mu_static, self.mu_kinetic, out);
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

impl<V: SpaceVector> FrictionModel<V> for Coulomb {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(&self, input: &FrictionInput<V>, _: &mut FrictionMemory, _: &mut Vec<(u32, V)>) -> FrictionOutput<V> {
        let kinetic = self.mu_kinetic * input.normal_load();
        let t = stick_slip(input, self.mu_static, |_| kinetic);
        FrictionOutput {
            force: V::from_parts(t.force, normal_damping(input, self.zeta)),
            torque: Default::default(),
            stick: t.stick,
            held: t.held,
            static_limit: t.limit,
        }
    }
}
