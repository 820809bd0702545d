//! The cylinders: rigid bodies in Rapier (`rigid`) and the friction the gel exerts on them
//! (`friction`, one model per file behind one trait).

pub mod friction;
mod rigid;

pub use rigid::{Cylinder, CylinderState, RigidSetup, RigidWorld};
