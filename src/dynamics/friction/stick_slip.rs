//! Static and kinetic friction along the surface (x in 2D, the (x, z) plane in 3D), shared by
//! `coulomb` and `stribeck`: a true stick state, so an arrest is exact (the velocity is
//! exactly zero).
//!
//! Each step, with v the tangential velocity, F the tangential driving force (every other
//! force on the cylinder: the gel's, contact forces, weight) and m/dt the force that removes
//! momentum m v in one step:
//! - stick when the force that would stop the cylinder within this step, |F + m v / dt|, is
//!   at most mu_s N: the velocity is zeroed and the friction cancels F exactly;
//! - else slide: kinetic friction opposes v (along -v/|v|); if friction would reverse v within the step,
//!   the cylinder stops in that step instead, and from rest either sticks (|F| <= mu_s N) or
//!   breaks away with the kinetic force at zero speed opposing F.
//!
//! The force therefore either opposes v or acts on a cylinder at rest: it never does work.
//! In 2D the tangential vectors are scalars (`Horizontal` for f64), so the law is the scalar
//! one: |v| is `abs` and v/|v| is `signum`.

use super::{check, FrictionInput, KeyProblem};
use crate::geometry::{Horizontal, SpaceVector};

/// The tangential friction force, whether the tangential velocity is zeroed first, and
/// whether static friction holds the cylinder (a break-away from rest is zeroed but not held).
pub(super) struct Tangential<H> {
    pub force: H,
    pub stick: bool,
    pub held: bool,
    /// mu_s N.
    pub limit: f64,
}

/// `kinetic(speed)` is the magnitude of the sliding friction at that speed.
pub(super) fn stick_slip<V: SpaceVector>(
    input: &FrictionInput<V>,
    mu_static: f64,
    kinetic: impl Fn(f64) -> f64,
) -> Tangential<V::Horizontal> {
    let limit = mu_static * input.normal_load();
    let (v, drive) = (input.tangential_velocity(), input.driving_force.horizontal());
    let rate = input.mass / input.dt;
    if (drive + v * rate).norm() <= limit {
        return Tangential { force: -drive, stick: true, held: true, limit };
    }
    if v != Horizontal::ZERO {
        let force = -v.direction() * kinetic(v.norm());
        // Friction stops the cylinder within this step only if v keeps its direction without
        // it and loses it with it; a drive that reverses v by itself just carries it through
        // zero (with zero friction the cylinder then moves exactly as if there were none).
        let stopped_by_friction =
            (v + drive / rate).dot(v) > 0.0 && (v + (drive + force) / rate).dot(v) <= 0.0;
        if !stopped_by_friction {
            return Tangential { force, stick: false, held: false, limit };
        }
    }
    // At rest, or stopping within this step: hold, or break away along the drive.
    if drive.norm() <= limit {
        Tangential { force: -drive, stick: true, held: true, limit }
    } else {
        Tangential { force: -drive.direction() * kinetic(0.0), stick: true, held: false, limit }
    }
}

/// The two coefficients of a stick-slip model: both >= 0, kinetic at most static.
pub(super) fn check_coefficients(mu_static: f64, mu_kinetic: f64, out: &mut Vec<KeyProblem>) {
    check::non_negative("mu_static", mu_static, out);
    check::non_negative("mu_kinetic", mu_kinetic, out);
    if mu_kinetic.is_finite() && mu_static.is_finite() && mu_kinetic > mu_static {
        out.push(KeyProblem {
            key: "mu_kinetic".into(),
            message: format!(
                "must not exceed mu_static = {} (kinetic friction is at most static), got {}",
                crate::util::number(mu_static),
                crate::util::number(mu_kinetic)
            ),
        });
    }
}
