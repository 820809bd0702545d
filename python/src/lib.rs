//! `cheerios._native`: the Python front of cheerios, on the library's public API only (a
//! scenario, a simulation and its accessors, run folders, the analysis, sweeps, the unit map). The
//! package `cheerios` (python/cheerios/) re-exports it with thin pure-Python helpers.

mod convert;
mod dimension;
mod errors;
mod scenario;
mod simulation;
mod study;
mod units;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", cheerios::VERSION)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<simulation::PyObservation>()?;
    m.add_function(wrap_pyfunction!(study::analyze, m)?)?;
    m.add_function(wrap_pyfunction!(study::verify_run, m)?)?;
    m.add_function(wrap_pyfunction!(study::sweep_grid, m)?)?;
    m.add_function(wrap_pyfunction!(study::parse_grid, m)?)?;
    m.add_function(wrap_pyfunction!(units::units, m)?)?;
    Ok(())
}
