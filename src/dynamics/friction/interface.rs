//! Interface friction: no drag on the cylinder as a whole, but a tangential drag between its
//! surface and each bead it touches, on their relative sliding velocity
//!
//! ```text
//! s_j = (v + omega x r_j - u_j) . t_j,    f_j = -gamma w_j s_j t_j  (on the cylinder),
//! ```
//!
//! r_j the arm from the centre to bead j, t_j the tangent there, u_j the bead's velocity and
//! w_j = |F_j| / sum |F_k| the bead's share of the contact load, so a cylinder sliding over a
//! still gel feels about -gamma v in all. Each f_j also exerts the torque r_j x f_j, so
//! cylinders can roll, and the bead gets -f_j (momentum is conserved). The pair's power is
//! -gamma w_j s_j^2 <= 0.

use rapier2d_f64::math::Vector;
use rapier3d_f64::math::Vector as Vector3;

use serde::{Deserialize, Serialize};

use crate::plugin::PluginParams;

use super::{FrictionMemory, 
    check, FrictionContext, FrictionInput, FrictionModel, FrictionOutput, FrictionParams, KeyProblem,
};

/// `model = "interface"`: a tangential drag between the cylinder's surface and each bead it
/// touches; no drag on the body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Interface {
    /// Total drag of a cylinder sliding over a still gel, shared over the touching beads by load.
    pub gamma: f64,
}

impl Default for Interface {
    fn default() -> Self {
        Self { gamma: 10.0 }
    }
}

impl PluginParams for Interface {}

impl FrictionParams for Interface {
    const NAME: &'static str = "interface";
    const EXERTS_TORQUE: bool = true;

    fn check(&self, ctx: &FrictionContext, selected: bool, out: &mut Vec<KeyProblem>) {
        check::non_negative("gamma", self.gamma, out);
        if selected {
            // The load-weighted contact sits near r = sigma (5.96 for sigma = 6); the drag acts
            // on the slip v + omega r, whose inertia is 1/m + r^2/I, so sigma stands in for r.
            let per_inertia = 1.0 / ctx.mass + ctx.sigma * ctx.sigma / ctx.inertia;
            check::stable_rate("gamma", self.gamma, per_inertia, ctx.dt, "gamma dt (1/m + sigma^2/I)", out);
        }
    }

    fn build(&self) -> Box<dyn FrictionModel> {
        Box::new(self.clone())
    }

    fn build_3d(&self) -> Option<Box<dyn FrictionModel<Vector3>>> {
        Some(Box::new(self.clone()))
    }
}

impl FrictionModel for Interface {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(&self, input: &FrictionInput, _: &mut FrictionMemory, bead_reactions: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        let load: f64 = input.contacts.iter().map(|c| c.force_on_cylinder.length()).sum();
        let mut out = FrictionOutput::default();
        if load <= 0.0 || self.gamma == 0.0 {
            return out;
        }
        for c in input.contacts {
            let arm = input.arm(c.bead);
            let tangent = arm.normalize().perp();
            let surface = input.vel + input.omega * arm.perp();
            let slip = (surface - input.bead_velocity(c.bead)).dot(tangent);
            let f = -self.gamma * (c.force_on_cylinder.length() / load) * slip * tangent;
            out.force += f;
            out.torque += arm.perp_dot(f);
            bead_reactions.push((c.bead, -f));
        }
        out
    }
}

/// In 3D the slip is the part of v + omega x r_j - u_j across the arm (the surface's tangent
/// plane at the bead): the 2D law's (.t) t with t the one tangent, for a tangent plane.
impl FrictionModel<Vector3> for Interface {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn apply(
        &self,
        input: &FrictionInput<Vector3>,
        _: &mut FrictionMemory,
        bead_reactions: &mut Vec<(u32, Vector3)>,
    ) -> FrictionOutput<Vector3> {
        let load: f64 = input.contacts.iter().map(|c| c.force_on_cylinder.length()).sum();
        let mut out = FrictionOutput::default();
        if load <= 0.0 || self.gamma == 0.0 {
            return out;
        }
        for c in input.contacts {
            let arm = input.arm(c.bead);
            let normal = arm.normalize();
            let slip = input.vel + input.omega.cross(arm) - input.bead_velocity(c.bead);
            let across = slip - normal * slip.dot(normal);
            let f = across * (-self.gamma * (c.force_on_cylinder.length() / load));
            out.force += f;
            out.torque += arm.cross(f);
            bead_reactions.push((c.bead, -f));
        }
        out
    }
}
