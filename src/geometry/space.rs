//! The dimension as a type: `SpaceVector` is what the dimension-generic code (the cell grid,
//! the gel-body coupling, the rigid bodies' forces) needs of a position, implemented by Rapier's
//! 2D and 3D vectors (glam's `DVec2`, `DVec3`). y is up in both; x is horizontal, and so is z
//! in 3D. A periodic box is periodic in x and, in 3D, in z; never in y (the gel has a bottom and
//! a free surface).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use rapier2d_f64::math::Vector as Vector2;
use rapier3d_f64::math::Vector as Vector3;

/// The vector type of a dimension (see the module doc).
pub trait SpaceVector:
    Copy
    + Debug
    + PartialEq
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + SubAssign
{
    /// An angular velocity, a torque: a scalar in 2D, a vector in 3D.
    type Angular: Copy
        + Debug
        + PartialEq
        + Default
        + Send
        + Sync
        + 'static
        + Add<Output = Self::Angular>
        + AddAssign;
    /// The box's periods: x in 2D, x and z in 3D (`None`: walls).
    type Periods: Copy + Debug + PartialEq + Default + Send + Sync + 'static;
    /// 2 or 3.
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    fn dot(self, other: Self) -> f64;
    /// `self x other` (in 2D its only component, the perp-dot product).
    fn cross(self, other: Self) -> Self::Angular;
    fn length_squared(self) -> f64;
    /// The components along (x, y, z), z = 0 in 2D.
    fn xyz(self) -> [f64; 3];
    /// The periods along (x, y, z).
    fn axis_periods(periods: Self::Periods) -> [Option<f64>; 3];
    /// `d` folded to its nearest image.
    fn minimum_image(d: Self, periods: Self::Periods) -> Self;
}

/// Minimum-image separation `b - a` in a box with the given periods.
#[inline(always)]
pub fn separation<V: SpaceVector>(a: V, b: V, periods: V::Periods) -> V {
    V::minimum_image(b - a, periods)
}

/// Folds one component to its nearest image. Most pairs are already nearest images, and
/// `round` is a library call on baseline x86-64, so it is made only for the few that cross
/// the seam.
#[inline(always)]
fn fold(d: &mut f64, period: Option<f64>) {
    if let Some(p) = period {
        if d.abs() > 0.5 * p {
            *d -= p * (*d / p).round();
        }
    }
}

impl SpaceVector for Vector2 {
    type Angular = f64;
    type Periods = Option<f64>;
    const DIM: usize = 2;
    const ZERO: Self = Vector2::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        Vector2::dot(self, other)
    }
    #[inline(always)]
    fn cross(self, other: Self) -> f64 {
        self.perp_dot(other)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        Vector2::length_squared(self)
    }
    #[inline(always)]
    fn xyz(self) -> [f64; 3] {
        [self.x, self.y, 0.0]
    }
    fn axis_periods(periods: Option<f64>) -> [Option<f64>; 3] {
        [periods, None, None]
    }
    #[inline(always)]
    fn minimum_image(mut d: Self, periods: Option<f64>) -> Self {
        fold(&mut d.x, periods);
        d
    }
}

impl SpaceVector for Vector3 {
    type Angular = Vector3;
    type Periods = [Option<f64>; 2];
    const DIM: usize = 3;
    const ZERO: Self = Vector3::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        Vector3::dot(self, other)
    }
    #[inline(always)]
    fn cross(self, other: Self) -> Vector3 {
        Vector3::cross(self, other)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        Vector3::length_squared(self)
    }
    #[inline(always)]
    fn xyz(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    fn axis_periods([x, z]: [Option<f64>; 2]) -> [Option<f64>; 3] {
        [x, None, z]
    }
    #[inline(always)]
    fn minimum_image(mut d: Self, [px, pz]: [Option<f64>; 2]) -> Self {
        fold(&mut d.x, px);
        fold(&mut d.z, pz);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3D minimum image folds x and z independently, and agrees with the 2D one on x.
    #[test]
    fn minimum_image_folds_each_periodic_axis() {
        let d =
            separation(Vector3::new(0.5, 0.0, 9.5), Vector3::new(9.5, 2.0, 0.5), [Some(10.0), Some(10.0)]);
        assert_eq!(d, Vector3::new(-1.0, 2.0, 1.0));
        let walls = separation(Vector3::new(0.5, 0.0, 9.5), Vector3::new(9.5, 2.0, 0.5), [None, None]);
        assert_eq!(walls, Vector3::new(9.0, 2.0, -9.0));
        let d2 = separation(Vector2::new(0.5, 0.0), Vector2::new(9.5, 2.0), Some(10.0));
        assert_eq!(d2, Vector2::new(-1.0, 2.0));
        // The 2D cross product is the z component of the 3D one.
        let (a, b) = (Vector2::new(1.5, -2.0), Vector2::new(0.25, 3.0));
        let c = Vector3::new(a.x, a.y, 0.0).cross(Vector3::new(b.x, b.y, 0.0));
        assert_eq!(SpaceVector::cross(a, b), c.z);
    }
}
