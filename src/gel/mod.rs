//! The gel: a bead network held as flat arrays (positions, velocities, forces, mobility mask).
//!
//! The gel owns its particles; force terms (`crate::force`) add into `force`, the integrator
//! (`crate::integrate`) moves them, and the coupling layer exchanges forces with the cylinders.

pub mod lattice;

use rapier2d_f64::math::Vector;

pub use lattice::LatticeInfo;

/// The lattice the beads sit on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKind {
    /// Six nearest neighbours.
    Triangular,
    /// Four nearest neighbours and the two diagonals of each cell.
    Square,
}

/// The side walls (the bottom row is always pinned).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Walls {
    /// The first and last bead of every row are fixed.
    Pinned,
    /// They keep their x; y is free.
    Roller,
    /// Nothing holds them.
    Free,
    /// Periodic in x (the period is a whole number of spacings).
    Periodic,
}

/// The gel's beads. Storage is private to the engine; read it through the accessors (bead
/// ids are the lattice's row-major order, bottom row first).
pub struct Gel {
    pub(crate) pos: Vec<Vector>,
    /// Leap-frog velocities: after a step they are v(n + 1/2).
    pub(crate) vel: Vec<Vector>,
    pub(crate) force: Vec<Vector>,
    /// Per-component mobility: 1 where a bead may move, 0 where a wall or the dish holds it.
    pub(crate) mobility: Vec<Vector>,
    /// The unloaded, relaxed gel: the reference of the surface profile.
    pub(crate) reference: Vec<Vector>,
    /// Top-row bead indices, in order of x.
    pub(crate) surface: Vec<usize>,
    pub(crate) mass: f64,
    pub(crate) damping: f64,
    pub(crate) period: Option<f64>,
    pub(crate) lattice: LatticeInfo,
}

impl Gel {
    /// The beads of a built lattice, at rest, with their mass and damping.
    pub fn from_lattice(l: lattice::Lattice, mass: f64, damping: f64) -> Gel {
        let n = l.pos.len();
        Gel {
            reference: l.pos.clone(),
            pos: l.pos,
            vel: vec![Vector::ZERO; n],
            force: vec![Vector::ZERO; n],
            mobility: l.mobility,
            surface: l.surface,
            mass,
            damping,
            period: l.info.period,
            lattice: l.info,
        }
    }

    /// Number of beads.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the gel has no beads.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Position of bead `i`.
    pub fn position(&self, i: usize) -> Vector {
        self.pos[i]
    }

    /// Velocity of bead `i` (the leap-frog's half-step velocity v(n - 1/2)).
    pub fn velocity(&self, i: usize) -> Vector {
        self.vel[i]
    }

    /// Position of bead `i` in the unloaded, relaxed gel.
    pub fn reference_position(&self, i: usize) -> Vector {
        self.reference[i]
    }

    /// Every bead's position, in id order.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = Vector> + '_ {
        self.pos.iter().copied()
    }

    /// Every bead's velocity, in id order.
    pub fn velocities(&self) -> impl ExactSizeIterator<Item = Vector> + '_ {
        self.vel.iter().copied()
    }

    /// Every bead's unloaded position, in id order.
    pub fn reference_positions(&self) -> impl ExactSizeIterator<Item = Vector> + '_ {
        self.reference.iter().copied()
    }

    /// Every bead's mobility per component (1 free, 0 held by a wall or the dish), in id order.
    pub fn mobilities(&self) -> impl ExactSizeIterator<Item = Vector> + '_ {
        self.mobility.iter().copied()
    }

    /// The top-row (free-surface) bead ids, in order of x.
    pub fn surface(&self) -> &[usize] {
        &self.surface
    }

    /// Mass of a bead.
    pub fn bead_mass(&self) -> f64 {
        self.mass
    }

    /// The period in x, with periodic walls.
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// The lattice as built.
    pub fn lattice(&self) -> &LatticeInfo {
        &self.lattice
    }

    /// x range of the beads (a cylinder centre outside it has left a non-periodic gel).
    pub fn span(&self) -> (f64, f64) {
        self.pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.x), hi.max(p.x)))
    }

    /// The surface profile xi(x) of the top row (`compute::surface_profile`).
    pub fn surface_profile(&self) -> Vec<crate::compute::SurfacePoint> {
        crate::compute::surface_profile(self)
    }

    /// Kinetic energy with the stored (half-step) velocities.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.vel.iter().map(|v| v.length_squared()).sum::<f64>()
    }

    /// Largest force on a bead that is free to move (the residual of a relaxation).
    pub fn max_free_force(&self) -> f64 {
        self.force.iter().zip(&self.mobility).map(|(f, m)| (*f * *m).length()).fold(0.0, f64::max)
    }
}
