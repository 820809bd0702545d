//! The gel-body coupling (paper eqs. 5-6): U(r) = (sigma/r)^12 - (sigma/rc)^12 for r < rc,
//! r the distance from the bead to the body's axis: its centre for a cylinder (2D) or a sphere,
//! the closest point of its axis segment for a rod (3D). The force on each bead is exactly minus
//! its force on the body, applied at that closest point, so a rod feels a torque. Each body
//! keeps a Verlet list of the beads near it (within its cutoff plus a skin, ascending bead id),
//! and a step visits only those; the lists are rebuilt through a cell grid (O(N), itself rebuilt
//! only when its skin may be used up) once the beads' and the body's motion since the list's
//! build may have used up the skin. Never O(N M). One source for both dimensions: `V` is the
//! dimension's vector.

use rapier2d_f64::math::Vector;

use super::Body;
use crate::gel::BeadView;
use crate::geometry::{separation, CellGrid, SpaceVector};

/// Verlet skin of the bead grid and of the near lists (length units).
const SKIN: f64 = 1.0;

/// A near list is rebuilt once the motion since its build reaches this share of the skin:
/// below the whole skin, so that rounding in the motion bounds can never matter.
const LIST_USE: f64 = 0.9;

/// A bead within a body's cutoff this step, with the force it exerts on the body.
#[derive(Debug, Clone, Copy)]
pub struct Contact<V = Vector> {
    /// Body id.
    pub cylinder: u32,
    /// Bead id.
    pub bead: u32,
    /// The bead's force on the body (minus the body's on the bead).
    pub force_on_cylinder: V,
}

/// `contacts` (grouped by body in body order, as `Coupling::contacts`) cut into the slice of
/// each of `n` bodies, in order.
pub fn per_cylinder<V>(contacts: &[Contact<V>], n: usize) -> impl Iterator<Item = &[Contact<V>]> {
    let mut first = 0;
    (0..n).map(move |i| {
        let count = contacts[first..].iter().take_while(|c| c.cylinder as usize == i).count();
        let mine = &contacts[first..first + count];
        first += count;
        mine
    })
}

/// The coupling's state between steps: the bead grid, each body's near list and this step's
/// contacts and torques.
pub struct Coupling<V: SpaceVector = Vector> {
    grid: CellGrid,
    /// Whether the grid is built, the cell size it was built with, and how far any bead can
    /// have moved since (the sum of each step's largest displacement).
    built: bool,
    built_reach: f64,
    built_beads: usize,
    moved: f64,
    /// One per body, in body order.
    lists: Vec<NearList<V>>,
    /// This step's contacts, grouped by body in body order.
    pub contacts: Vec<Contact<V>>,
    /// This step's coupling torque on each body about its centre (zero but for rods).
    pub torques: Vec<V::Angular>,
}

impl<V: SpaceVector> Default for Coupling<V> {
    fn default() -> Self {
        Self {
            grid: CellGrid::default(),
            built: false,
            built_reach: 0.0,
            built_beads: 0,
            moved: 0.0,
            lists: Vec::new(),
            contacts: Vec::new(),
            torques: Vec::new(),
        }
    }
}

/// The beads that can come within a body's cutoff before the list is rebuilt: every bead within
/// `cutoff + SKIN` of its axis (centre or segment) when it was built. A bead outside it is still
/// beyond the cutoff while the beads' motion plus the axis's since then stays below `SKIN`.
#[derive(Debug, Clone, Default)]
struct NearList<V> {
    /// Bead ids, ascending: contacts come out in bead order with no sort, so each body's force
    /// is summed in a fixed order whatever the grid's layout.
    beads: Vec<u32>,
    centre: V,
    half_axis: V,
    cutoff: f64,
    /// A bound on any bead's motion since the build.
    moved: f64,
    valid: bool,
}

impl<V: SpaceVector> NearList<V> {
    fn holds(&self, site: &Body<V>, periods: V::Periods) -> bool {
        // No point of the axis segment has moved further than its centre's travel plus its
        // end's turn: |dc + t du| <= |dc| + |du| for |t| <= 1.
        let travel = separation(self.centre, site.pos, periods).length_squared().sqrt()
            + (site.half_axis - self.half_axis).length_squared().sqrt();
        // NaN (a blown-up state) fails the comparison and forces a rebuild.
        self.valid && self.cutoff == site.cutoff && self.moved + travel < LIST_USE * SKIN
    }
}

/// The vector from the closest point of `site`'s axis to a bead at `d` from its centre, and that
/// point's offset from the centre (the lever of the bead's force). A point body (zero half
/// axis) takes no projection, so its arithmetic is the centre distance's, bit for bit.
#[inline(always)]
fn from_axis<V: SpaceVector>(site: &Body<V>, d: V) -> (V, V) {
    let u = site.half_axis;
    if u == V::ZERO {
        return (d, V::ZERO);
    }
    let t = (d.dot(u) / u.length_squared()).clamp(-1.0, 1.0);
    let lever = u * t;
    (d - lever, lever)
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

impl<V: SpaceVector> Coupling<V> {
    /// Beads barely move in this model (a few % of a spacing), so the grid is built with a skin
    /// and rebuilt only once some bead may have moved by half of it (queries reach `reach +
    /// SKIN`). Each step's largest displacement bounds every bead's, so their running sum is a
    /// bound on any bead's motion since the build, and no step needs a pass over the beads.
    fn update_grid<B: BeadView<V> + ?Sized>(&mut self, beads: &B, reach: f64, periods: V::Periods) {
        let stale = !self.built
            || self.built_beads != beads.bead_count()
            || reach > self.built_reach
            // A NaN displacement (a blown-up gel) also forces a rebuild.
            || self.moved.partial_cmp(&(0.5 * SKIN)) != Some(std::cmp::Ordering::Less);
        if stale {
            // Cells of half the query radius: a query then scans 3 to 5 cells a side, about a
            // third of the beads that cells of the whole radius (2 to 3 a side) would give.
            self.grid.build(&beads.collect_positions(), 0.5 * (reach + SKIN), periods);
            self.built = true;
            self.built_reach = reach;
            self.built_beads = beads.bead_count();
            self.moved = 0.0;
        }
    }

    /// A step moved no bead by more than `displacement`.
    pub fn note_displacement(&mut self, displacement: f64) {
        self.moved += displacement;
        for list in &mut self.lists {
            list.moved += displacement;
        }
    }

    /// The beads were moved by hand (set-up, the minimiser): rebuild the grid and the lists
    /// before next use.
    pub fn invalidate(&mut self) {
        self.built = false;
        self.lists.clear();
    }

    /// Rebuilds body `ci`'s near list around `site` from the grid. The grid's cells hold the
    /// beads where they were at its build, at most `self.moved` from where they are, so a query
    /// that much wider (and as wide again as half the axis, around the centre) finds every bead
    /// now within `cutoff + SKIN` of the axis.
    fn rebuild_list<B: BeadView<V> + ?Sized>(
        &mut self,
        ci: usize,
        beads: &B,
        site: &Body<V>,
        periods: V::Periods,
    ) {
        let reach = site.cutoff + SKIN;
        let list = &mut self.lists[ci];
        list.beads.clear();
        let half = site.half_axis.length_squared().sqrt();
        self.grid.for_each_near(site.pos, reach + half + self.moved, |j| {
            let (d, _) = from_axis(site, separation(site.pos, beads.bead_position(j), periods));
            if d.length_squared() < reach * reach {
                list.beads.push(j as u32);
            }
        });
        list.beads.sort_unstable();
        list.centre = site.pos;
        list.half_axis = site.half_axis;
        list.cutoff = site.cutoff;
        list.moved = 0.0;
        list.valid = true;
    }

    /// The coupling forces at the beads' positions: each bead's force is minus its contact's
    /// `force_on_cylinder` (in `contacts`, for the caller to apply), each body's is added into
    /// `site_force` and its torque about its centre set in `torques`; returns the coupling
    /// energy.
    pub fn accumulate<B: BeadView<V> + ?Sized>(
        &mut self,
        beads: &B,
        sites: &[Body<V>],
        site_force: &mut [V],
        periods: V::Periods,
    ) -> f64 {
        self.contacts.clear();
        self.torques.clear();
        self.torques.resize(sites.len(), V::Angular::default());
        let reach = sites.iter().map(|s| s.cutoff).fold(0.0, f64::max);
        if sites.is_empty() || reach <= 0.0 {
            return 0.0;
        }
        if self.built_beads != beads.bead_count() || self.lists.len() != sites.len() {
            self.invalidate();
            self.lists.resize(sites.len(), NearList::default());
        }
        let mut energy = 0.0;
        for (ci, site) in sites.iter().enumerate() {
            if !self.lists[ci].holds(site, periods) {
                self.update_grid(beads, reach, periods);
                self.rebuild_list(ci, beads, site, periods);
            }
            let rc2 = site.cutoff * site.cutoff;
            let (mut total, mut torque) = (V::ZERO, V::Angular::default());
            for &j in &self.lists[ci].beads {
                let centre_to_bead = separation(site.pos, beads.bead_position(j as usize), periods);
                let (d, lever) = from_axis(site, centre_to_bead); // axis -> bead
                let r2 = d.length_squared();
                if r2 < rc2 {
                    let r = r2.sqrt();
                    let (e, push) = wall_energy(site.sigma, site.cutoff, r);
                    energy += e;
                    let f = d * (push / r); // on the bead, away from the axis
                    self.contacts.push(Contact { cylinder: ci as u32, bead: j, force_on_cylinder: -f });
                    total += -f;
                    if lever != V::ZERO {
                        torque += lever.cross(-f);
                    }
                }
            }
            site_force[ci] += total;
            self.torques[ci] = torque;
        }
        energy
    }
}

impl<V: SpaceVector> Coupling<V> {
    /// A bound on the wall's share of omega_max^2, for the loaded state: the wall is stiffest
    /// where it carries the most, and no bead can carry more than a whole body's weight W.
    /// At the distance r where the wall pushes with W, U'' = 13 W / r (U = (sigma/r)^12); by
    /// Gershgorin a bead's row of M^-1 H is at most 2 U'' / m_bead, and a body's, whose
    /// beads together carry W, at most 2 * 13 W / (r m_body). A rod's turn adds the lever: its
    /// row is at most 2 U'' l^2 / I with l <= L/2 and I >= m L^2 / 12 (a thin rod's; a
    /// capsule's is larger), 3 times the translation's.
    pub(crate) fn max_mode_rate(bodies: &[Body<V>], bead_mass: f64) -> f64 {
        bodies
            .iter()
            .filter(|b| b.weight > 0.0)
            .map(|b| {
                // 12 sigma^12 / r^13 = W (the cutoff's shift does not change the force).
                let r = (b.sigma * (12.0 / (b.weight * b.sigma)).powf(1.0 / 13.0)).min(b.cutoff);
                let curvature = 13.0 * b.weight / r;
                let turn = if b.half_axis == V::ZERO { 1.0 } else { 3.0 };
                2.0 * curvature * (1.0 / bead_mass).max(turn / b.mass)
            })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::SplitMix64;

    /// What the lists must give: every bead within each cutoff, in bead order, by brute force.
    fn brute_force(beads: &[Vector], sites: &[Body], period: Option<f64>) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for (ci, s) in sites.iter().enumerate() {
            for (j, &p) in beads.iter().enumerate() {
                if separation(s.pos, p, period).length_squared() < s.cutoff * s.cutoff {
                    out.push((ci as u32, j as u32));
                }
            }
        }
        out
    }

    /// Beads jiggle and drift, cylinders travel several skins (and across a periodic seam),
    /// and at every step the near lists must give exactly the brute-force contacts: a list kept
    /// one step too long, or a rebuild that misses a bead, shows up as a missing contact.
    #[test]
    fn near_lists_match_brute_force_as_everything_moves() {
        let mut rng = SplitMix64::new(11);
        for period in [None, Some(40.0)] {
            let mut beads: Vec<Vector> =
                (0..1500).map(|_| Vector::new(rng.next_f64() * 40.0, rng.next_f64() * 15.0)).collect();
            let body = |x: f64, cutoff: f64| Body {
                pos: Vector::new(x, 14.0),
                half_axis: Vector::ZERO,
                radius: 1.0,
                mass: 1.0,
                weight: 1.0,
                sigma: 0.5 * cutoff,
                cutoff,
            };
            let mut sites = vec![body(5.0, 6.0), body(30.0, 4.0)];
            let mut coupling = Coupling::default();
            let mut force = vec![Vector::ZERO; 2];
            for step in 0..400 {
                coupling.accumulate(&beads, &sites, &mut force, period);
                let got: Vec<(u32, u32)> = coupling.contacts.iter().map(|c| (c.cylinder, c.bead)).collect();
                assert_eq!(got, brute_force(&beads, &sites, period), "step {step}, period {period:?}");
                // Each bead moves by at most `largest` (the bound the engine reports).
                let largest = 0.02;
                for p in &mut beads {
                    let (a, r) = (rng.next_f64() * std::f64::consts::TAU, largest * rng.next_f64());
                    *p += Vector::new(a.cos(), a.sin()) * r;
                }
                coupling.note_displacement(largest);
                sites[0].pos.x += 0.05; // 20 units over the run: many rebuilds
                sites[1].pos.x -= 0.03;
                if let Some(p) = period {
                    sites[1].pos.x = sites[1].pos.x.rem_euclid(p);
                }
            }
        }
    }
}
