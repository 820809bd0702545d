//! Force terms, LAMMPS-style: each term adds its forces into a force array and returns its
//! energy, so every term can be checked against a finite-difference gradient of that energy,
//! and each reports its stiffness, so the time-step bound covers every term.
//!
//! - `law`: the bond law of eq. 5, U(r) = K/2 (r - l)^2 - (L/r)^6, as plain functions;
//! - `bond`: the network's springs with that law (the generic path's bond list);
//! - `terms`: the optional gel terms as plug-ins, one file each: `cohesion` (-(L/r)^6 between
//!   non-bonded beads) and `gravity` (gravity on the beads);
//! - `coupling`: the (sigma/r)^12 gel-cylinder repulsion (eqs. 5-6), equal and opposite;
//! - `soft_contact`: the paper's (2R/r)^12 cylinder-cylinder pair, for `contact = "soft"`;
//! - `stability`: the time-step bound (the lattice's band edge, power iteration);
//! - `field`: `ForceField`, every term of a simulation built from its parameters in one place
//!   and evaluated in one call, by the dynamics and by the minimiser alike.
//!
//! Adding a gel term: one file in `src/force/terms/` (its `[gel]` keys with their defaults,
//! checks and memory estimate: `terms::GelTermSettings`; its `GelForce`, or a uniform force)
//! and one line in `gel_terms!` (`src/force/terms.rs`).

pub mod bond;
pub mod coupling;
pub mod field;
mod law;
pub mod soft_contact;
pub mod stability;
pub mod terms;

pub use terms::{cohesion, gravity};

pub(crate) use law::{bond_curvature, bond_energy};

pub use field::{BondPath, CylinderForces, Energies, FieldParams, ForceField, Mode};

use rapier2d_f64::math::Vector;

use crate::gel::Gel;
use crate::geometry::SpaceVector;

/// A force term acting among the gel's beads only.
pub trait GelForce: Send {
    /// The name used in energies and error messages (`... after the bond stage`).
    fn name(&self) -> &'static str;
    /// Adds this term's forces on `pos` into `force` and returns its energy.
    fn accumulate(&mut self, pos: &[Vector], force: &mut [Vector]) -> f64;
    /// An upper bound of this term's share of omega_max^2, the largest eigenvalue of the
    /// mass-weighted Hessian (M^-1 H), on this gel: the time-step bound sums them.
    fn max_mode_rate(&self, gel: &Gel) -> f64;
}

/// A body as the force terms see it: a cylinder in 2D, a sphere or a rod in 3D (`V` the
/// dimension's vector).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body<V = Vector> {
    /// Centre.
    pub pos: V,
    /// A rod's axis from its centre to one end (the coupling acts from the closest point of the
    /// segment `pos +- half_axis`); zero for a cylinder or a sphere.
    pub half_axis: V,
    /// Radius R.
    pub radius: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Weight (force).
    pub weight: f64,
    /// Length scale sigma of the gel-cylinder wall.
    pub sigma: f64,
    /// Cutoff of that wall.
    pub cutoff: f64,
}

/// A force term acting on the bodies: among them (soft contact) or from outside (`V` the
/// dimension's vector; 2D by default).
pub trait CylinderForce<V: SpaceVector = Vector>: Send {
    /// The name used in energies and error messages.
    fn name(&self) -> &'static str;
    /// Adds this term's forces on the `bodies` into `force`, and their torques about the
    /// bodies' centres into `torque`, and returns its energy.
    fn accumulate(&mut self, bodies: &[Body<V>], force: &mut [V], torque: &mut [V::Angular]) -> f64;
    /// An upper bound of this term's share of omega_max^2 for these bodies.
    fn max_mode_rate(&self, bodies: &[Body<V>]) -> f64;
}
