//! The gel-cylinder coupling (paper eqs. 5-6): U(r) = (sigma/r)^12 - (sigma/rc)^12 for r < rc,
//! r the bead-to-centre distance. The force on each bead is exactly minus its force on the
//! cylinder. Beads are found through a cell grid rebuilt every step (O(N), never O(N M)).

use rapier2d_f64::math::Vector;

use super::Body;
use crate::geometry::{separation, CellGrid};

/// Verlet skin of the bead grid (length units).
const SKIN: f64 = 1.0;

/// A bead within a cylinder's cutoff this step, with the force it exerts on the cylinder.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// Cylinder id.
    pub cylinder: u32,
    /// Bead id.
    pub bead: u32,
    /// The bead's force on the cylinder (minus the cylinder's on the bead).
    pub force_on_cylinder: Vector,
}

/// The gel-cylinder coupling term, with its bead grid and this step's contacts.
#[derive(Default)]
pub struct Coupling {
    grid: CellGrid,
    /// Bead positions when the grid was built, and the cell size it was built with.
    built_at: Vec<Vector>,
    built_reach: f64,
    /// This step's contacts, grouped by cylinder in cylinder order.
    pub contacts: Vec<Contact>,
}

/// Energy and the magnitude -dU/dr of the shifted r^-12 wall at distance r.
#[inline(always)]
pub fn wall_energy(sigma: f64, cutoff: f64, r: f64) -> (f64, f64) {
    let s2 = (sigma * sigma) / (r * r);
    let s12 = s2 * s2 * s2 * s2 * s2 * s2;
    let c2 = (sigma * sigma) / (cutoff * cutoff);
    let c12 = c2 * c2 * c2 * c2 * c2 * c2;
    (s12 - c12, 12.0 * s12 / r)
}

impl Coupling {
    /// Beads barely move in this model (a few % of a spacing), so the grid is built with a skin
    /// and rebuilt only once some bead has moved by half of it: queries reach `reach + SKIN`.
    fn update_grid(&mut self, beads: &[Vector], reach: f64, period: Option<f64>) {
        let limit = (0.5 * SKIN) * (0.5 * SKIN);
        let stale = self.built_at.len() != beads.len()
            || reach > self.built_reach
            || beads.iter().zip(&self.built_at).any(|(p, q)| (*p - *q).length_squared() > limit);
        if stale {
            self.grid.build(beads, reach + SKIN, period);
            self.built_at.clear();
            self.built_at.extend_from_slice(beads);
            self.built_reach = reach;
        }
    }

    /// Adds the coupling forces to beads and cylinders; returns the coupling energy.
    pub fn accumulate(
        &mut self,
        beads: &[Vector],
        bead_force: &mut [Vector],
        sites: &[Body],
        site_force: &mut [Vector],
        period: Option<f64>,
    ) -> f64 {
        self.contacts.clear();
        let reach = sites.iter().map(|s| s.cutoff).fold(0.0, f64::max);
        if sites.is_empty() || reach <= 0.0 {
            return 0.0;
        }
        self.update_grid(beads, reach, period);
        let mut energy = 0.0;
        for (ci, site) in sites.iter().enumerate() {
            let first = self.contacts.len();
            let rc2 = site.cutoff * site.cutoff;
            let contacts = &mut self.contacts;
            self.grid.for_each_near(site.pos, site.cutoff + SKIN, |j| {
                let d = separation(site.pos, beads[j], period); // centre -> bead
                let r2 = d.length_squared();
                if r2 < rc2 {
                    let r = r2.sqrt();
                    let (e, push) = wall_energy(site.sigma, site.cutoff, r);
                    energy += e;
                    let f = d * (push / r); // on the bead, away from the centre
                    bead_force[j] += f;
                    contacts.push(Contact { cylinder: ci as u32, bead: j as u32, force_on_cylinder: -f });
                }
            });
            // Sum in a fixed order (bead index) so the result does not depend on the grid layout.
            self.contacts[first..].sort_unstable_by_key(|c| c.bead);
            site_force[ci] += self.contacts[first..].iter().map(|c| c.force_on_cylinder).sum::<Vector>();
        }
        energy
    }
}

impl Coupling {
    /// A bound on the wall's share of omega_max^2, for the loaded state: the wall is stiffest
    /// where it carries the most, and no bead can carry more than a whole cylinder's weight W.
    /// At the distance r where the wall pushes with W, U'' = 13 W / r (U = (sigma/r)^12); by
    /// Gershgorin a bead's row of M^-1 H is at most 2 U'' / m_bead, and a cylinder's, whose
    /// beads together carry W, at most 2 * 13 W / (r m_cylinder).
    pub(crate) fn max_mode_rate(bodies: &[Body], bead_mass: f64) -> f64 {
        bodies
            .iter()
            .filter(|b| b.weight > 0.0)
            .map(|b| {
                // 12 sigma^12 / r^13 = W (the cutoff's shift does not change the force).
                let r = (b.sigma * (12.0 / (b.weight * b.sigma)).powf(1.0 / 13.0)).min(b.cutoff);
                let curvature = 13.0 * b.weight / r;
                2.0 * curvature * (1.0 / bead_mass).max(1.0 / b.mass)
            })
            .fold(0.0, f64::max)
    }
}
