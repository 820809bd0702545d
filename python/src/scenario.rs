//! `cheerios.Scenario`: a validated scenario (`cheerios::Scenario`), from a TOML file, TOML
//! text or a dict, with `--set`-style overrides.

use std::path::{Path, PathBuf};

use cheerios::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{py_to_table, table_to_py};
use crate::errors::{field_error, scenario_error};

/// A scenario: the gel, the cylinders, friction, the run and its output, validated.
///
/// Make one with ``Scenario.load(path, set=[...])`` (a TOML file, as ``cheerios run FILE
/// --set KEY=VALUE``), ``Scenario.from_dict(d)`` (nested dicts, the TOML tables) or
/// ``Scenario.from_toml(text)``. Bad input raises ``cheerios.ScenarioError`` naming the file
/// and each field at fault. A scenario is immutable: ``with_set([...])`` returns a new one.
#[pyclass(frozen, module = "cheerios._native", name = "Scenario")]
pub struct PyScenario {
    pub scenario: Scenario,
    /// The text it was parsed from, where it came from, the name it defaults to and the
    /// overrides on top (so that `with_set` parses the same input again).
    text: String,
    origin: PathBuf,
    default_name: Option<String>,
    overrides: Vec<String>,
}

impl PyScenario {
    fn parse(
        py: Python<'_>,
        text: String,
        origin: PathBuf,
        default_name: Option<String>,
        overrides: Vec<String>,
    ) -> PyResult<PyScenario> {
        let scenario = Scenario::from_toml_str(&text, &origin, default_name.as_deref(), &overrides)
            .map_err(|e| scenario_error(py, &e))?;
        Ok(PyScenario { scenario, text, origin, default_name, overrides })
    }
}

#[pymethods]
impl PyScenario {
    /// Reads, overrides and validates a scenario file, exactly as ``cheerios run FILE --set
    /// ...`` does; ``set`` holds ``"KEY=VALUE"`` strings (values are TOML, bare words strings).
    #[staticmethod]
    #[pyo3(signature = (path, set = None))]
    fn load(py: Python<'_>, path: PathBuf, set: Option<Vec<String>>) -> PyResult<PyScenario> {
        let overrides = set.unwrap_or_default();
        let scenario = Scenario::load(&path, &overrides).map_err(|e| scenario_error(py, &e))?;
        // Kept for `with_set`; the file was just read by `Scenario::load`.
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let default_name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        Ok(PyScenario { scenario, text, origin: path, default_name, overrides })
    }

    /// A scenario from nested dicts, one per TOML table: ``{"gel": {"stiffness": 500},
    /// "cylinders": {"count": 2, "gap": 8}}``; ``[[cylinders.list]]`` is a list of dicts. A
    /// key whose value is None is left out (it takes its default). ``name`` is the default
    /// name when the dict has none; messages name the file ``<dict>``.
    #[staticmethod]
    #[pyo3(signature = (data, name = None, set = None))]
    fn from_dict(
        py: Python<'_>,
        data: &Bound<'_, PyDict>,
        name: Option<String>,
        set: Option<Vec<String>>,
    ) -> PyResult<PyScenario> {
        const ORIGIN: &str = "<dict>";
        let table =
            py_to_table(data, "").map_err(|(field, message)| field_error(py, ORIGIN, &field, &message))?;
        let text = toml::to_string(&table).map_err(|e| field_error(py, ORIGIN, "", &e.to_string()))?;
        Self::parse(py, text, PathBuf::from(ORIGIN), name, set.unwrap_or_default())
    }

    /// A scenario from TOML text; ``origin`` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = None, set = None, origin = "<string>"))]
    fn from_toml(
        py: Python<'_>,
        text: String,
        name: Option<String>,
        set: Option<Vec<String>>,
        origin: &str,
    ) -> PyResult<PyScenario> {
        Self::parse(py, text, PathBuf::from(origin), name, set.unwrap_or_default())
    }

    /// The same input with more ``"KEY=VALUE"`` overrides on top (a new scenario).
    fn with_set(&self, py: Python<'_>, set: Vec<String>) -> PyResult<PyScenario> {
        let mut overrides = self.overrides.clone();
        overrides.extend(set);
        Self::parse(py, self.text.clone(), self.origin.clone(), self.default_name.clone(), overrides)
    }

    /// The run name (the default run folder is ``runs/<name>/``).
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.scenario.description
    }

    /// Where the scenario came from: its file, ``<dict>`` or ``<string>``.
    #[getter]
    fn origin(&self) -> String {
        self.origin.display().to_string()
    }

    /// The ``--set`` overrides applied, in order.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// The TOML text the scenario was parsed from (before the overrides).
    #[getter]
    fn source(&self) -> &str {
        &self.text
    }

    /// 2 (cylinders on a 2D gel) or 3 (``dimensions = 3``: spheres and rods on a slab).
    #[getter]
    fn dimensions(&self) -> u8 {
        self.scenario.dimensions
    }

    /// Number of cylinders.
    #[getter]
    fn cylinder_count(&self) -> usize {
        self.scenario.cylinder_specs().len()
    }

    /// The scenario as run, as TOML text: every default filled in, the cylinders listed one
    /// by one, the version stamped (a run folder's ``scenario.toml`` is this under a comment
    /// header; ``cheerios check`` prints it).
    fn resolved(&self) -> String {
        self.scenario.resolved().to_toml()
    }

    /// ``resolved()`` as nested dicts.
    fn resolved_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        toml_dict(py, &self.resolved())
    }

    /// The scenario as parsed (overrides applied, plug-in tables filled), as TOML text.
    fn to_toml(&self) -> String {
        self.scenario.to_toml()
    }

    /// ``to_toml()`` as nested dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        toml_dict(py, &self.to_toml())
    }

    /// What ``cheerios check`` checks beyond the schema: builds the lattice and checks the
    /// time step against its stability bound (a 3D scenario: the whole build, the slab and its
    /// bodies, with the GIL released). Returns ``{"dimensions", "beads", "cylinders", "dt",
    /// "dt_bound"}``, in 3D ``"bodies"`` for ``"cylinders"``; raises ``ScenarioError`` (field
    /// ``run.dt``, ``gel.stiffness`` or, in 3D, ``bodies``).
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.scenario;
        let d = PyDict::new(py);
        d.set_item("dimensions", s.dimensions)?;
        if s.is_3d() {
            // The 2D builder would check a 2D gel of the 3D scenario's sizes, without its bodies.
            let sim = py.detach(|| s.slab_simulation()).map_err(|e| scenario_error(py, &e))?;
            d.set_item("beads", sim.gel().len())?;
            d.set_item("bodies", sim.body_count())?;
            d.set_item("dt", s.run.dt)?;
            d.set_item("dt_bound", sim.dt_bound())?;
            return Ok(d);
        }
        let b = s
            .builder()
            .and_then(|b| b.check_time_step().map_err(|e| s.build_error(e)))
            .map_err(|e| scenario_error(py, &e))?;
        d.set_item("beads", b.gel().map_or(0, |g| g.len()))?;
        d.set_item("cylinders", b.params().cylinders.len())?;
        d.set_item("dt", s.run.dt)?;
        d.set_item("dt_bound", b.dt_bound())?;
        Ok(d)
    }

    /// Builds the simulation (lattice, time-step check, gel relaxation, cylinders placed),
    /// with the GIL released. Same as ``Simulation(scenario)``, which it calls (so that the
    /// scenario module needs nothing of the simulation module).
    fn simulation<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let class = slf.py().import("cheerios._native")?.getattr("Simulation")?;
        class.call1((slf,))
    }

    fn __repr__(&self) -> String {
        let set =
            if self.overrides.is_empty() { String::new() } else { format!(", set={:?}", self.overrides) };
        format!("Scenario({:?}, origin={:?}{set})", self.scenario.name, self.origin.display().to_string())
    }

    /// Jupyter's display: name, description, origin and overrides as a small table.
    fn _repr_html_(&self) -> String {
        let escape = |t: &str| t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        let rows = [
            ("name", self.scenario.name.clone()),
            ("description", self.scenario.description.clone()),
            ("origin", self.origin.display().to_string()),
            ("overrides", self.overrides.join(" ")),
        ];
        let body: String = rows
            .iter()
            .map(|(k, v)| format!("<tr><th style='text-align:left'>{k}</th><td>{}</td></tr>", escape(v)))
            .collect();
        format!("<table><caption>Scenario</caption>{body}</table>")
    }
}

impl PyScenario {
    /// The file a sweep reads: the scenario's own, or (for a dict or text) its source written
    /// to `dir/<name>.toml`; with the overrides to pass.
    pub fn sweep_source(&self, dir: &Path) -> std::io::Result<(PathBuf, Vec<String>)> {
        if self.origin.is_file() {
            return Ok((self.origin.clone(), self.overrides.clone()));
        }
        std::fs::create_dir_all(dir)?;
        let mut overrides = self.overrides.clone();
        if !overrides.iter().any(|o| o.trim_start().starts_with("name")) {
            overrides.insert(0, format!("name={:?}", self.scenario.name));
        }
        let file = dir.join(format!("{}.toml", self.scenario.name.replace('/', "_")));
        std::fs::write(&file, &self.text)?;
        Ok((file, overrides))
    }
}

fn toml_dict<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let table: toml::Table = toml::from_str(text)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("resolved scenario: {e}")))?;
    table_to_py(py, &table)
}
