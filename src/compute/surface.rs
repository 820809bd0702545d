//! The surface profile xi(x): each top-row bead's height minus its height in the unloaded,
//! relaxed gel (the paper's "relative to the plateauing surface").

use serde::Serialize;

use crate::gel::Gel;

/// One top-row bead of the surface profile.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SurfacePoint {
    /// Bead x.
    pub x: f64,
    /// Bead y.
    pub y: f64,
    /// xi: the bead's height minus its height in the unloaded, relaxed gel (negative in a dent).
    pub xi: f64,
}

/// The surface profile xi(x) of the gel now: every top-row bead, in order of x.
pub fn surface_profile(gel: &Gel) -> Vec<SurfacePoint> {
    gel.surface
        .iter()
        .map(|&i| SurfacePoint { x: gel.pos[i].x, y: gel.pos[i].y, xi: gel.pos[i].y - gel.reference[i].y })
        .collect()
}
