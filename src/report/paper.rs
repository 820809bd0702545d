//! The paper's numbers that REPORT.md compares the model with: the stated parameters of
//! its figures, its decay lengths and the experiment's. The lowest file of `report`.

use serde::Serialize;

/// The parameters a figure of the paper states (R, K, rho).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct PaperGel {
    /// Cylinder radius R.
    pub radius: f64,
    /// Bond stiffness K.
    pub stiffness: f64,
    /// Cylinder density rho.
    pub density: f64,
}

/// Lc of the Fig. 2B simulation.
pub const LC_FIG2B: f64 = 7.23;
/// The parameters of Fig. 2.
pub const FIG2_GEL: PaperGel = PaperGel { radius: 3.0, stiffness: 2000.0, density: 0.35 };
/// Lc the paper states for the five-cylinder simulation of Fig. 3.
pub const LC_FIG3: f64 = 10.03;
/// The parameters of Fig. 3.
pub const FIG3_GEL: PaperGel = PaperGel { radius: 3.0, stiffness: 500.0, density: 0.25 };
/// The tau of the Fig. 2C fit (not defined in the paper).
pub const TAU_FIG2C: f64 = 14.59;
/// The experiment's Lc, in mm.
pub const LC_EXPERIMENT_MM: f64 = 2.25;
/// The shear modulus of the experiment's gel, in Pa.
pub const MU_EXPERIMENT_PA: f64 = 18.0;
