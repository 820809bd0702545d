//! `units`: a physical gel with rods on it (SI) in the model's units, and the scales back (the
//! library's `units::map`, as `cheerios units` prints it).

use cheerios::gel::LatticeKind;
use cheerios::units::{map, Anchor, ModelChoice, Physical};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::to_py;

/// The model's K, H (``depth``, and the ``rows`` of beads in it), R, rho and the cylinder's
/// mass for a gel of shear modulus ``shear_modulus`` (Pa) and ``thickness`` (m) under rods of
/// ``radius`` (m) whose ``density`` (kg/m^3) loads it, and the scales (``length_scale`` m,
/// ``time_scale`` s, ``force_scale`` N per m of rod, ``stress_scale`` Pa, ``mass_scale`` kg
/// per m) that map the model's outputs back; with the lattice's elastic constants
/// (``moduli``), the load number and ``warnings``. ``stiffness`` (default 2000) or ``rho`` is
/// kept fixed, the other derived. Bad input raises ``ValueError`` naming the argument.
#[pyfunction]
#[pyo3(signature = (
    shear_modulus, thickness, radius, density, *, gel_density = 1000.0, g = 9.81,
    stiffness = None, rho = None, model_radius = 3.0, lattice = "triangular"
))]
#[allow(clippy::too_many_arguments)]
pub fn units<'py>(
    py: Python<'py>,
    shear_modulus: f64,
    thickness: f64,
    radius: f64,
    density: f64,
    gel_density: f64,
    g: f64,
    stiffness: Option<f64>,
    rho: Option<f64>,
    model_radius: f64,
    lattice: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let lattice = match lattice {
        "triangular" => LatticeKind::Triangular,
        "square" => LatticeKind::Square,
        other => {
            return Err(PyValueError::new_err(format!(
                "lattice: expected \"triangular\" or \"square\", got {other:?}"
            )))
        }
    };
    let anchor = match (stiffness, rho) {
        (Some(_), Some(_)) => return Err(PyValueError::new_err("give stiffness or rho, not both")),
        (None, Some(rho)) => Anchor::Rho(rho),
        (k, None) => Anchor::Stiffness(k.unwrap_or(2000.0)),
    };
    let physical = Physical { shear_modulus, thickness, radius, density, gel_density, g };
    let model = ModelChoice { lattice, radius: model_radius, anchor, ..Default::default() };
    let m = map(&physical, &model).map_err(PyValueError::new_err)?;
    to_py(py, &m)
}
