//! The gel: a bead network held as flat arrays (positions, velocities, forces, mobility mask).
//!
//! The gel owns its particles; force terms (`crate::force`) add into `force`, the integrator
//! (`crate::integrate`) moves them, and the coupling layer exchanges forces with the cylinders.

pub mod lattice;
pub mod store;

use rapier2d_f64::math::Vector;

pub use lattice::LatticeInfo;

pub struct Gel {
    pub pos: Vec<Vector>,
    /// Leap-frog velocities: after a step they are v(n + 1/2).
    pub vel: Vec<Vector>,
    pub force: Vec<Vector>,
    /// Per-component mobility: 1 where a bead may move, 0 where a wall or the dish holds it.
    pub mobility: Vec<Vector>,
    /// The unloaded, relaxed gel: the reference of the surface profile.
    pub reference: Vec<Vector>,
    /// Top-row bead indices, in order of x.
    pub surface: Vec<usize>,
    pub mass: f64,
    pub damping: f64,
    /// Uniform body force on every mobile bead (gravity, if any).
    pub body_force: Vector,
    pub period: Option<f64>,
    pub lattice: LatticeInfo,
}

impl Gel {
    pub fn from_lattice(l: lattice::Lattice, mass: f64, damping: f64, gravity: f64) -> Gel {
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
            body_force: Vector::new(0.0, -mass * gravity),
            period: l.info.period,
            lattice: l.info,
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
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
