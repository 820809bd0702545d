//! The paper's cylinder-cylinder pair energy (eq. 6), U(r) = ((Ri + Rj)/r)^12, cut at
//! `cutoff_factor (Ri + Rj)` and shifted; used instead of Rapier contacts with `contact = "soft"`.

use rapier2d_f64::math::Vector;

use super::coupling::wall_energy;
use crate::geometry::separation;

/// Adds the pair forces between cylinder centres into `force`; returns the energy.
pub fn accumulate(
    pos: &[Vector],
    radius: &[f64],
    cutoff_factor: f64,
    period: Option<f64>,
    force: &mut [Vector],
) -> f64 {
    let mut energy = 0.0;
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let sigma = radius[i] + radius[j];
            let cutoff = cutoff_factor * sigma;
            let d = separation(pos[i], pos[j], period);
            let r = d.length();
            if r < cutoff {
                let (e, push) = wall_energy(sigma, cutoff, r);
                energy += e;
                let f = d * (push / r);
                force[j] += f;
                force[i] -= f;
            }
        }
    }
    energy
}
