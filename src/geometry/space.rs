//! The dimension as a type: `SpaceVector` is what the dimension-generic code (the cell grid,
//! the gel-body coupling, the rigid bodies' forces) needs of a position, implemented by Rapier's
//! 2D and 3D vectors (glam's `DVec2`, `DVec3`). y is up in both; x is horizontal, and so is z
//! in 3D. A periodic box is periodic in x and, in 3D, in z; never in y (the gel has a bottom and
//! a free surface).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use rapier2d_f64::math::Vector as Vector2;
use rapier3d_f64::math::Vector as Vector3;
/// The horizontal plane of 3D, (x, z).
type DVec2 = Vector2;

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
    + Mul<Self, Output = Self>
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
        + Sub<Output = Self::Angular>
        + Mul<f64, Output = Self::Angular>
        + AddAssign
        + SubAssign;
    /// A horizontal vector, the plane friction acts in: x in 2D (a scalar), (x, z) in 3D.
    type Horizontal: Horizontal;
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
    /// The vector with components (x, y, z); z is dropped in 2D.
    fn from_xyz(c: [f64; 3]) -> Self;
    /// The vertical component.
    fn y(self) -> f64;
    /// The horizontal part: x in 2D, (x, z) in 3D.
    fn horizontal(self) -> Self::Horizontal;
    /// The vector with horizontal part `h` and vertical component `y`.
    fn from_parts(h: Self::Horizontal, y: f64) -> Self;
    /// `a . b` of two angular quantities (a torque and an angular velocity: their power).
    fn angular_dot(a: Self::Angular, b: Self::Angular) -> f64;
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

/// A horizontal vector (`SpaceVector::Horizontal`): a scalar in 2D, so 2D friction keeps the
/// arithmetic of a scalar law (|v| is `abs`, its direction `signum`), and (x, z) in 3D.
pub trait Horizontal:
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
    + Div<f64, Output = Self>
{
    /// The zero vector.
    const ZERO: Self;
    /// Its length.
    fn norm(self) -> f64;
    /// The unit vector along it (of a non-zero vector).
    fn direction(self) -> Self;
    fn dot(self, other: Self) -> f64;
}

impl Horizontal for f64 {
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn norm(self) -> f64 {
        self.abs()
    }
    #[inline(always)]
    fn direction(self) -> f64 {
        self.signum()
    }
    #[inline(always)]
    fn dot(self, other: f64) -> f64 {
        self * other
    }
}

impl Horizontal for DVec2 {
    const ZERO: Self = DVec2::ZERO;
    #[inline(always)]
    fn norm(self) -> f64 {
        self.length()
    }
    #[inline(always)]
    fn direction(self) -> DVec2 {
        self / self.length()
    }
    #[inline(always)]
    fn dot(self, other: DVec2) -> f64 {
        DVec2::dot(self, other)
    }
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
    type Horizontal = f64;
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
    #[inline(always)]
    fn from_xyz([x, y, _]: [f64; 3]) -> Self {
        Vector2::new(x, y)
    }
    #[inline(always)]
    fn y(self) -> f64 {
        self.y
    }
    #[inline(always)]
    fn horizontal(self) -> f64 {
        self.x
    }
    #[inline(always)]
    fn from_parts(h: f64, y: f64) -> Self {
        Vector2::new(h, y)
    }
    #[inline(always)]
    fn angular_dot(a: f64, b: f64) -> f64 {
        a * b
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
    type Horizontal = DVec2;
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
    #[inline(always)]
    fn from_xyz(c: [f64; 3]) -> Self {
        Vector3::from_array(c)
    }
    #[inline(always)]
    fn y(self) -> f64 {
        self.y
    }
    #[inline(always)]
    fn horizontal(self) -> DVec2 {
        DVec2::new(self.x, self.z)
    }
    #[inline(always)]
    fn from_parts(h: DVec2, y: f64) -> Self {
        Vector3::new(h.x, y, h.y)
    }
    #[inline(always)]
    fn angular_dot(a: Vector3, b: Vector3) -> f64 {
        a.dot(b)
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
