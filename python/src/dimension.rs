//! A simulation of either dimension behind one type (`Sim`: cylinders on a 2D gel, or spheres
//! and rods on a 3D slab), `each!` to write a method once for both, and the arrays that differ
//! by dimension: beads as (N, 2) or (N, 3), the 3D bodies' states, the records' forces.
//!
//! Why an enum and not a generic class: a `#[pyclass]` cannot be generic, and one
//! `cheerios.Simulation` for both dimensions is the API ("the same API with (N, 3) arrays").

use cheerios::dynamics::rigid3::BodyState;
use cheerios::dynamics::{Dim3, Dimension, Shape};
use cheerios::gel::Gel;
use cheerios::pipeline::StepRecord;
use cheerios::Simulation;
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{f64_array, rows_array, xy_array};

/// The library's simulation of either dimension. Both variants are about 9 kB (the 3D one
/// 5% more): one per `cheerios.Simulation`, so boxing either would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Sim {
    D2(Simulation),
    D3(Simulation<Dim3>),
}

/// `$body` with `$s` bound to the simulation of whichever dimension `$sim` holds (the
/// library's generic methods: `step`, `time`, `gel`, `records`, `energies`, ...).
macro_rules! each {
    ($sim:expr, $s:ident => $body:expr) => {
        match $sim {
            $crate::dimension::Sim::D2($s) => $body,
            $crate::dimension::Sim::D3($s) => $body,
        }
    };
}
pub(crate) use each;

/// A bead quantity, as `Simulation.positions()` etc. return it.
#[derive(Clone, Copy)]
pub enum BeadField {
    Position,
    Velocity,
    Reference,
    Mobility,
}

impl Sim {
    /// 2 or 3.
    pub fn dimensions(&self) -> u8 {
        match self {
            Sim::D2(_) => 2,
            Sim::D3(_) => 3,
        }
    }

    /// The 2D simulation, or the error naming `Simulation.<method>` as 2D only.
    pub fn d2(&self, method: &str) -> PyResult<&Simulation> {
        match self {
            Sim::D2(s) => Ok(s),
            Sim::D3(_) => Err(two_d_only(method)),
        }
    }

    /// The 3D simulation, or the error naming `Simulation.<method>` as 3D only.
    pub fn d3(&self, method: &str) -> PyResult<&Simulation<Dim3>> {
        match self {
            Sim::D3(s) => Ok(s),
            Sim::D2(_) => Err(PyValueError::new_err(format!(
                "Simulation.{method} is 3D only (bodies on a slab, dimensions = 3); this simulation is \
                 2D: its cylinders are read with the cylinder_* methods"
            ))),
        }
    }

    /// Cluster label of each body now (in 3D by the closest points of the axes, in the plane).
    pub fn clusters(&self) -> Vec<usize> {
        match self {
            Sim::D2(s) => s.clusters(),
            Sim::D3(s) => s.body_clusters(),
        }
    }

    /// The beads' kinetic energy with the stored half-step velocities, every component.
    pub fn kinetic_energy(&self) -> f64 {
        match self {
            Sim::D2(s) => s.gel().kinetic_energy(),
            Sim::D3(s) => s.gel().kinetic_energy(),
        }
    }

    /// A bead array: (N, 2) in 2D (as before 3D existed), (N, 3) in 3D, bead ids in order.
    pub fn beads<'py>(&self, py: Python<'py>, field: BeadField) -> Bound<'py, PyArray2<f64>> {
        match self {
            Sim::D2(s) => beads_2d(py, s.gel(), field),
            Sim::D3(s) => {
                let g = s.gel();
                let row = |i: usize| match field {
                    BeadField::Position => g.position_3d(i),
                    BeadField::Velocity => g.velocity_3d(i),
                    BeadField::Reference => g.reference_position_3d(i),
                    BeadField::Mobility => g.mobility_3d(i),
                };
                rows_array(py, (0..g.len()).map(row))
            }
        }
    }

    /// The gel's force and the friction force on each body at the last force evaluation,
    /// (M, 2) or (M, 3): none before the first (then (0, 2) or (0, 3)), rather than zeros
    /// that read as forces.
    pub fn record_forces<'py>(&self, py: Python<'py>) -> [Bound<'py, PyArray2<f64>>; 2] {
        match self {
            Sim::D2(s) => {
                let r = evaluated(s);
                [
                    xy_array(py, r.iter().map(|r| [r.gel_force.x, r.gel_force.y])),
                    xy_array(py, r.iter().map(|r| [r.friction.force.x, r.friction.force.y])),
                ]
            }
            Sim::D3(s) => {
                let r = evaluated(s);
                [
                    rows_array(py, r.iter().map(|r| r.gel_force.to_array())),
                    rows_array(py, r.iter().map(|r| r.friction.force.to_array())),
                ]
            }
        }
    }
}

/// The error of a 2D-only method called on a 3D simulation.
pub fn two_d_only(method: &str) -> PyErr {
    PyValueError::new_err(format!(
        "Simulation.{method} is 2D only (cylinders on a 2D gel); this simulation is 3D \
         (dimensions = 3): read its bodies with the body_* methods"
    ))
}

fn beads_2d<'py>(py: Python<'py>, g: &Gel, field: BeadField) -> Bound<'py, PyArray2<f64>> {
    match field {
        BeadField::Position => xy_array(py, g.positions().map(|v| [v.x, v.y])),
        BeadField::Velocity => xy_array(py, g.velocities().map(|v| [v.x, v.y])),
        BeadField::Reference => xy_array(py, g.reference_positions().map(|v| [v.x, v.y])),
        BeadField::Mobility => xy_array(py, g.mobilities().map(|v| [v.x, v.y])),
    }
}

/// The records of the last force evaluation, or none before the first.
pub fn evaluated<D: Dimension>(sim: &Simulation<D>) -> &[StepRecord<D>] {
    if sim.forces_evaluated() {
        sim.records()
    } else {
        &[]
    }
}

/// The 3D bodies' states as arrays: positions, velocities, angular velocities (M, 3), and
/// orientations (M, 4), unit quaternions as w, x, y, z.
pub fn body_arrays<'py>(py: Python<'py>, states: &[BodyState]) -> [Bound<'py, PyArray2<f64>>; 4] {
    [
        rows_array(py, states.iter().map(|s| s.pos.to_array())),
        rows_array(py, states.iter().map(|s| s.vel.to_array())),
        rows_array(py, states.iter().map(|s| s.omega.to_array())),
        rows_array(py, states.iter().map(|s| [s.rotation.w, s.rotation.x, s.rotation.y, s.rotation.z])),
    ]
}

/// The 3D bodies' static properties: shape ("sphere" or "rod", a list of str), radius,
/// length (0 for spheres), mass, weight, sigma, cutoff, arrays in id order.
pub fn bodies_dict<'py>(py: Python<'py>, sim: &Simulation<Dim3>) -> PyResult<Bound<'py, PyDict>> {
    let b = sim.bodies();
    let d = PyDict::new(py);
    let shape: Vec<&str> = b
        .iter()
        .map(|b| match b.shape {
            Shape::Sphere => "sphere",
            Shape::Rod { .. } => "rod",
        })
        .collect();
    let length = |b: &cheerios::dynamics::rigid3::StaticBody| match b.shape {
        Shape::Sphere => 0.0,
        Shape::Rod { length } => length,
    };
    d.set_item("shape", shape)?;
    d.set_item("radius", f64_array(py, b.iter().map(|b| b.radius)))?;
    d.set_item("length", f64_array(py, b.iter().map(length)))?;
    d.set_item("mass", f64_array(py, b.iter().map(|b| b.mass)))?;
    d.set_item("weight", f64_array(py, b.iter().map(|b| b.weight)))?;
    d.set_item("sigma", f64_array(py, b.iter().map(|b| b.sigma)))?;
    d.set_item("cutoff", f64_array(py, b.iter().map(|b| b.cutoff)))?;
    Ok(d)
}
