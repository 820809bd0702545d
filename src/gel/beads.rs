//! `Gel`: the particle system. It owns the beads' arrays (`store::BeadStore`) with the lattice's
//! surface, mass, damping and geometry; `BeadView` is how force terms and friction models read
//! beads by id, from the gel or from plain arrays.

use rapier2d_f64::math::Vector;
use rapier3d_f64::math::Vector as Vector3;

use super::fcc::FccSlab;
use super::lattice::{self, LatticeInfo, LatticeKind};
use super::store;
use crate::geometry::SpaceVector;

/// Beads by id, as force terms and friction models read them: the gel's store, or plain
/// arrays (tests, the generic path).
pub trait BeadView<V = Vector> {
    /// Number of beads.
    fn bead_count(&self) -> usize;
    /// Position of bead `id`.
    fn bead_position(&self, id: usize) -> V;
    /// Velocity of bead `id` (zero where there is none).
    fn bead_velocity(&self, id: usize) -> V;
    /// Every position in id order (a copy).
    fn collect_positions(&self) -> Vec<V> {
        (0..self.bead_count()).map(|i| self.bead_position(i)).collect()
    }
}

impl BeadView for store::BeadStore {
    fn bead_count(&self) -> usize {
        self.len()
    }
    fn bead_position(&self, id: usize) -> Vector {
        self.position(id)
    }
    fn bead_velocity(&self, id: usize) -> Vector {
        self.velocity(id)
    }
    fn collect_positions(&self) -> Vec<Vector> {
        self.positions().collect()
    }
}

/// A 3D gel's beads (z = 0 in a 2D one).
impl BeadView<Vector3> for store::BeadStore {
    fn bead_count(&self) -> usize {
        self.len()
    }
    fn bead_position(&self, id: usize) -> Vector3 {
        Vector3::from_array(self.state_3d(id)[0])
    }
    fn bead_velocity(&self, id: usize) -> Vector3 {
        Vector3::from_array(self.state_3d(id)[1])
    }
}

/// Positions alone (velocities zero).
impl<V: SpaceVector> BeadView<V> for Vec<V> {
    fn bead_count(&self) -> usize {
        self.len()
    }
    fn bead_position(&self, id: usize) -> V {
        self[id]
    }
    fn bead_velocity(&self, _id: usize) -> V {
        V::ZERO
    }
    fn collect_positions(&self) -> Vec<V> {
        self.to_vec()
    }
}

/// Positions and velocities as two arrays.
impl BeadView for (&[Vector], &[Vector]) {
    fn bead_count(&self) -> usize {
        self.0.len()
    }
    fn bead_position(&self, id: usize) -> Vector {
        self.0[id]
    }
    fn bead_velocity(&self, id: usize) -> Vector {
        self.1[id]
    }
}

/// The gel's beads. Storage is the engine's own (`store::BeadStore`, padded structure of
/// arrays); read it through the accessors. Bead ids are the lattice's row-major order, bottom
/// row first. Part of the simulation's state: a checkpoint holds it whole.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Gel {
    pub(crate) store: store::BeadStore,
    /// Top-row bead ids, in order of x.
    pub(crate) surface: Vec<usize>,
    pub(crate) mass: f64,
    pub(crate) damping: f64,
    pub(crate) period: Option<f64>,
    /// The period in z of a 3D slab with periodic walls in z (None in 2D).
    pub(crate) period_z: Option<f64>,
    /// The lattice as built; for a 3D slab, that of its close-packed layers (triangular),
    /// with `rows` its rows over all layers.
    pub(crate) lattice: LatticeInfo,
}

impl Gel {
    /// The beads of a built lattice, at rest, with their mass and damping.
    pub fn from_lattice(l: &lattice::Lattice, mass: f64, damping: f64) -> Gel {
        Gel {
            store: store::BeadStore::from_lattice(l),
            surface: l.surface.clone(),
            mass,
            damping,
            period: l.info.period,
            period_z: None,
            lattice: l.info.clone(),
        }
    }

    /// The beads of a built 3D slab, at rest, with their mass and damping; its surface is the
    /// top layer, in id order (rows in z, beads in x).
    pub fn from_fcc(slab: &FccSlab, spacing: f64, mass: f64, damping: f64) -> Gel {
        let top = slab.rows.iter().filter(|r| r.layer + 1 == slab.layers);
        Gel {
            store: store::BeadStore::from_fcc(slab, spacing),
            surface: top.flat_map(|r| r.first..r.first + r.len).collect(),
            mass,
            damping,
            period: slab.period_x,
            period_z: slab.period_z,
            lattice: LatticeInfo {
                kind: LatticeKind::Triangular,
                spacing,
                rows: slab.rows.len(),
                beads: slab.pos.len(),
                bonds: slab.bonds.len(),
                top_y: slab.top_y,
                period: slab.period_x,
            },
        }
    }

    /// The highest surface bead's height now (the relaxed surface the bodies' heights are
    /// measured from, when called before loading).
    pub fn surface_top(&self) -> f64 {
        self.surface.iter().map(|&i| self.store.state_3d(i)[0][1]).fold(f64::NEG_INFINITY, f64::max)
    }

    /// The periods in x and z of a 3D slab.
    pub fn periods_3d(&self) -> [Option<f64>; 2] {
        [self.period, self.period_z]
    }

    /// Number of beads.
    pub fn len(&self) -> usize {
        self.store.len()
    }

    /// Whether the gel has no beads.
    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    /// Position of bead `i`.
    pub fn position(&self, i: usize) -> Vector {
        self.store.position(i)
    }

    /// Velocity of bead `i` (the leap-frog's half-step velocity v(n - 1/2)).
    pub fn velocity(&self, i: usize) -> Vector {
        self.store.velocity(i)
    }

    /// Position of bead `i` as x, y, z (z = 0 in 2D).
    pub fn position_3d(&self, i: usize) -> [f64; 3] {
        self.store.state_3d(i)[0]
    }

    /// Velocity of bead `i` as x, y, z (z = 0 in 2D): the leap-frog's half-step velocity.
    pub fn velocity_3d(&self, i: usize) -> [f64; 3] {
        self.store.state_3d(i)[1]
    }

    /// Mobility of bead `i` per component as x, y, z (1 free, 0 held; z = 0 in 2D).
    pub fn mobility_3d(&self, i: usize) -> [f64; 3] {
        self.store.mobility_3d(i)
    }

    /// Position of bead `i` in the unloaded, relaxed gel, as x, y, z (z = 0 in 2D).
    pub fn reference_position_3d(&self, i: usize) -> [f64; 3] {
        self.store.reference_3d(i)
    }

    /// Position of bead `i` in the unloaded, relaxed gel.
    pub fn reference_position(&self, i: usize) -> Vector {
        self.store.reference(i)
    }

    /// Every bead's position, in id order.
    pub fn positions(&self) -> impl Iterator<Item = Vector> + '_ {
        self.store.positions()
    }

    /// Every bead's velocity, in id order.
    pub fn velocities(&self) -> impl Iterator<Item = Vector> + '_ {
        self.store.velocities()
    }

    /// Every bead's unloaded position, in id order.
    pub fn reference_positions(&self) -> impl Iterator<Item = Vector> + '_ {
        self.store.references()
    }

    /// Every bead's mobility per component (1 free, 0 held by a wall or the dish), in id order.
    pub fn mobilities(&self) -> impl Iterator<Item = Vector> + '_ {
        self.store.mobilities()
    }

    /// The top-row (free-surface) bead ids, in order of x.
    pub fn surface(&self) -> &[usize] {
        &self.surface
    }

    /// Mass of a bead.
    pub fn bead_mass(&self) -> f64 {
        self.mass
    }

    /// Viscous damping b of every bead.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The period in x, with periodic walls.
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// The lattice as built.
    pub fn lattice(&self) -> &LatticeInfo {
        &self.lattice
    }

    /// x range of the unloaded gel's beads (a cylinder centre outside it has left a
    /// non-periodic gel).
    pub fn span(&self) -> (f64, f64) {
        let fold = |(lo, hi): (f64, f64), p: Vector| (lo.min(p.x), hi.max(p.x));
        self.reference_positions().fold((f64::INFINITY, f64::NEG_INFINITY), fold)
    }

    /// x and z ranges of the unloaded gel's beads (z: (0, 0) in 2D).
    pub fn spans(&self) -> [(f64, f64); 2] {
        let z = if self.store.dims() == 3 {
            let fold = |(lo, hi): (f64, f64), i: usize| {
                let z = self.store.reference_3d(i)[2];
                (lo.min(z), hi.max(z))
            };
            (0..self.len()).fold((f64::INFINITY, f64::NEG_INFINITY), fold)
        } else {
            (0.0, 0.0)
        };
        [self.span(), z]
    }

    /// Whether `other` (from a checkpoint) is a gel of the same lattice, beads and walls.
    pub fn check_layout(&self, other: &Gel) -> Result<(), String> {
        self.store.check_layout(&other.store)?;
        if self.surface != other.surface
            || self.period_z != other.period_z
            || self.mass.to_bits() != other.mass.to_bits()
            || self.damping.to_bits() != other.damping.to_bits()
        {
            return Err(
                "the checkpoint's gel has other surface beads, bead mass or damping than the scenario's"
                    .into(),
            );
        }
        Ok(())
    }

    /// Kinetic energy with the stored (half-step) velocities, every component (vz on an FCC
    /// slab). 2D keeps its own sum so that its bits do not move.
    pub fn kinetic_energy(&self) -> f64 {
        if self.store.dims() == 2 {
            return 0.5 * self.mass * self.velocities().map(|v| v.length_squared()).sum::<f64>();
        }
        let v2 = (0..self.len()).map(|i| self.velocity_3d(i).iter().map(|c| c * c).sum::<f64>());
        0.5 * self.mass * v2.sum::<f64>()
    }

    /// Memory the beads take, per bead (the store with its padding).
    pub fn bytes_per_bead(&self) -> f64 {
        self.store.bytes_per_bead()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gel::fcc::build_fcc;
    use crate::gel::Walls;

    /// A uniform velocity (vx, vy, vz) on every bead of an FCC slab: KE = m N |v|^2 / 2. The
    /// sum runs over N ~ 10^3 terms, so 1e-12 relative is rounding's bound with room; a
    /// dropped vz (the bug: vz^2 is 16/29 of |v|^2 here) is off by half.
    #[test]
    fn kinetic_energy_counts_vz_on_an_fcc_slab() {
        let slab = build_fcc(1.0, 8.0, 3.0, 7.0, Walls::Periodic, Walls::Periodic).unwrap();
        let mass = 1.5;
        let mut gel = Gel::from_fcc(&slab, 1.0, mass, 0.0);
        let v = [0.3, -0.2, 0.4];
        for i in 0..gel.len() {
            gel.store.set_velocity_3d(i, v);
        }
        let expected = 0.5 * mass * gel.len() as f64 * (0.09 + 0.04 + 0.16);
        let ke = gel.kinetic_energy();
        assert!(gel.len() > 100, "a slab of {} beads", gel.len());
        assert!((ke - expected).abs() <= 1e-12 * expected, "KE {ke}, expected {expected}");
    }

    /// The 2D path (kept as it was) on a known uniform velocity: KE = m N |v|^2 / 2 to
    /// rounding, as above.
    #[test]
    fn kinetic_energy_in_2d_is_half_m_n_v2() {
        let l = lattice::build(LatticeKind::Triangular, 1.0, 9.0, 3.0, Walls::Periodic);
        let mut gel = Gel::from_lattice(&l, 2.0, 0.0);
        for i in 0..gel.len() {
            gel.store.set_velocity(i, Vector::new(0.3, -0.4));
        }
        let expected = 0.5 * 2.0 * gel.len() as f64 * 0.25;
        let ke = gel.kinetic_energy();
        assert!((ke - expected).abs() <= 1e-12 * expected, "KE {ke}, expected {expected}");
    }
}
