//! Gravity on the gel's beads (off by default; the paper's eq. 4 has none): a uniform force
//! -m g in y on every bead, energy m g y. Its `[gel]` key is `gravity`; the kernel adds the
//! force in its sweep (`terms::GelTermSettings::uniform_force`).

use rapier2d_f64::math::Vector;
use serde::{Deserialize, Serialize};

use super::settings::{GelTermSettings, TermContext};
use crate::plugin::{KeyProblem, PluginParams};
use crate::util::number;

/// The `[gel]` key of gel gravity.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gravity {
    /// Gravity on beads (force -bead_mass * gravity in y); the paper has none.
    pub gravity: f64,
}

impl PluginParams for Gravity {}

impl GelTermSettings for Gravity {
    fn check(&self, _ctx: &TermContext, out: &mut Vec<KeyProblem>) {
        if !self.gravity.is_finite() {
            out.push(KeyProblem {
                key: "gravity".into(),
                message: format!("must be a finite number, got {}", number(self.gravity)),
            });
        } else if self.gravity > crate::util::MAX_MAGNITUDE {
            out.push(KeyProblem {
                key: "gravity".into(),
                message: format!(
                    "must be at most {:e} (the largest physical parameter), got {}",
                    crate::util::MAX_MAGNITUDE,
                    number(self.gravity)
                ),
            });
        } else if self.gravity < 0.0 {
            // Negative gravity pulls the gel up off its base: no physical state to relax to.
            out.push(KeyProblem {
                key: "gravity".into(),
                message: format!("must be >= 0 (it pulls the beads down), got {}", number(self.gravity)),
            });
        }
    }

    fn uniform_force(&self, bead_mass: f64) -> Option<(&'static str, Vector)> {
        (self.gravity != 0.0).then(|| ("gel gravity", Vector::new(0.0, -bead_mass * self.gravity)))
    }
}
