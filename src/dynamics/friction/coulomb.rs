//! Coulomb friction along the surface tangent: static coefficient mu_s, kinetic mu_k, against
//! the gel's normal load N, with a true stick state (`stick_slip`). The normal (sinking)
//! motion keeps the viscous -zeta v_y, the gel's own dissipation in the paper's model.

use rapier2d_f64::math::Vector;

use super::stick_slip::stick_slip;
use super::{normal_damping, FrictionInput, FrictionModel, FrictionOutput};

pub struct Coulomb {
    pub mu_static: f64,
    pub mu_kinetic: f64,
    pub zeta: f64,
}

impl FrictionModel for Coulomb {
    fn name(&self) -> &'static str {
        "coulomb"
    }

    fn apply(&mut self, input: &FrictionInput, _: &mut Vec<(u32, Vector)>) -> FrictionOutput {
        let kinetic = self.mu_kinetic * input.normal_load();
        let t = stick_slip(input, self.mu_static, |_| kinetic);
        FrictionOutput {
            force: Vector::new(t.force, normal_damping(input, self.zeta)),
            torque: 0.0,
            stick: t.stick,
            held: t.held,
            static_limit: t.limit,
        }
    }
}
