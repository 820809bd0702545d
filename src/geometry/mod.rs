//! Spatial queries over particles: a uniform cell grid (optionally periodic in x).

mod grid;

pub use grid::CellGrid;

use rapier2d_f64::math::Vector;

/// Minimum-image separation `b - a` for an optional period in x.
#[inline(always)]
pub fn separation(a: Vector, b: Vector, period: Option<f64>) -> Vector {
    let mut d = b - a;
    if let Some(p) = period {
        d.x -= p * (d.x / p).round();
    }
    d
}
