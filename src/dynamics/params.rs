//! The cylinders' parameters, as the rigid-body world consumes them: each cylinder's
//! geometry, weight and friction, and how cylinders touch each other.

use super::friction::Friction;

/// One cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderParams {
    /// Centre x at the start.
    pub x: f64,
    /// Centre height above the relaxed surface at the start.
    pub height: f64,
    /// Radius R.
    pub radius: f64,
    /// Weight (force, applied as gravity in Rapier).
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Gel-cylinder length scale sigma of the (sigma/r)^12 wall (length units).
    pub sigma: f64,
    /// Cutoff of that wall (length units; the energy is shifted to 0 there).
    pub cutoff: f64,
    /// Friction between this cylinder and the gel.
    pub friction: Friction,
}

/// Cylinder-cylinder contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Rapier's contacts or the soft pair.
    pub model: ContactModel,
    /// Coulomb coefficient of Rapier's contacts.
    pub friction: f64,
    /// Cutoff of the soft pair, in units of the summed radii.
    pub soft_cutoff_factor: f64,
    /// Rapier's substeps per step.
    pub solver_iterations: usize,
}

impl ContactParams {
    /// The soft pair's cutoff factor when cylinders touch by it (the force field's term).
    pub fn soft_cutoff(&self) -> Option<f64> {
        (self.model == ContactModel::Soft).then_some(self.soft_cutoff_factor)
    }
}

/// How cylinders touch each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// Rapier's contact pipeline (no overlap, restitution 0, Coulomb friction).
    Rapier,
    /// The paper's pair energy (2R/r)^12 between cylinder centres.
    Soft,
}

/// A body's shape on a 3D slab.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A ball of the body's radius.
    Sphere,
    /// A capsule: the body's radius around a horizontal axis segment of this length.
    Rod {
        /// Length of the axis segment (the capsule is this plus 2R long).
        length: f64,
    },
}

/// One body on a 3D slab (docs/model.md, "Three dimensions").
#[derive(Debug, Clone, PartialEq)]
pub struct BodyParams {
    /// Sphere or rod.
    pub shape: Shape,
    /// Centre x at the start.
    pub x: f64,
    /// Centre z at the start.
    pub z: f64,
    /// Centre height above the relaxed surface at the start.
    pub height: f64,
    /// A rod's axis at the start: radians from x towards z, in the horizontal plane.
    pub angle: f64,
    /// Radius R.
    pub radius: f64,
    /// Weight (force, applied as gravity in Rapier).
    pub weight: f64,
    /// Inertial mass.
    pub mass: f64,
    /// Gel-body length scale sigma of the (sigma/d)^12 wall (length units).
    pub sigma: f64,
    /// Cutoff of that wall (length units; the energy is shifted to 0 there).
    pub cutoff: f64,
    /// Friction between the body and the gel, on its horizontal velocity.
    pub friction: Friction,
}
