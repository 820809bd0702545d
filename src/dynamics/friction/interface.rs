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

use super::{FrictionInput, FrictionModel, FrictionOutput};

pub struct Interface {
    pub gamma: f64,
}

impl FrictionModel for Interface {
    fn name(&self) -> &'static str {
        "interface"
    }

    fn apply(&mut self, input: &FrictionInput, bead_reactions: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        let load: f64 = input.contacts.iter().map(|c| c.force_on_cylinder.length()).sum();
        let mut out = FrictionOutput::default();
        if load <= 0.0 || self.gamma == 0.0 {
            return out;
        }
        let s = input.state;
        for c in input.contacts {
            let arm = input.arm(c.bead);
            let tangent = arm.normalize().perp();
            let surface = s.vel + s.omega * arm.perp();
            let slip = (surface - input.bead_vel[c.bead as usize]).dot(tangent);
            let f = -self.gamma * (c.force_on_cylinder.length() / load) * slip * tangent;
            out.force += f;
            out.torque += arm.perp_dot(f);
            bead_reactions.push((c.bead, -f));
        }
        out
    }

    fn exerts_torque(&self) -> bool {
        true
    }
}
