//! Spatial queries over particles in 2D and 3D: the dimension as a type (`space`), a uniform
//! cell grid (`grid`, periodic in x and, in 3D, in z).

mod grid;
mod space;

pub(crate) use grid::CellGrid;
pub use space::{separation, Horizontal, SpaceVector};
