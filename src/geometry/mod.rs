//! Spatial queries over particles: a uniform cell grid (optionally periodic in x).

mod grid;

pub(crate) use grid::CellGrid;

use rapier2d_f64::math::Vector;

/// Minimum-image separation `b - a` for an optional period in x.
#[inline(always)]
pub(crate) fn separation(a: Vector, b: Vector, period: Option<f64>) -> Vector {
    let mut d = b - a;
    if let Some(p) = period {
        // Most pairs are already nearest images; `round` is a library call on baseline x86-64,
        // so it is made only for the few that cross the seam.
        if d.x.abs() > 0.5 * p {
            d.x -= p * (d.x / p).round();
        }
    }
    d
}
