//! The surface profile xi(x): each top-row bead's height minus its height in the unloaded,
//! relaxed gel (the paper's "relative to the plateauing surface").

use serde::Serialize;

use crate::gel::Gel;

#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SurfacePoint {
    pub x: f64,
    pub y: f64,
    pub xi: f64,
}

pub fn surface_profile(gel: &Gel) -> Vec<SurfacePoint> {
    gel.surface
        .iter()
        .map(|&i| SurfacePoint { x: gel.pos[i].x, y: gel.pos[i].y, xi: gel.pos[i].y - gel.reference[i].y })
        .collect()
}
