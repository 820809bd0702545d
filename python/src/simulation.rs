//! `cheerios.Simulation`: the library's `Simulation` of either dimension (`dimension::Sim`)
//! behind a mutex, stepped with the GIL released, read through its accessors into fresh
//! NumPy arrays: bead arrays (N, 2) in 2D, (N, 3) in 3D; the 2D-only and 3D-only methods
//! refuse the other dimension naming themselves.
//!
//! Why copies: the beads' storage is the engine's own and is about to become a padded
//! structure-of-arrays (issue 9), and a simulation steps with the GIL released while other
//! Python threads may hold arrays; a view into its storage would change under them. Copies
//! cost one pass over the beads (4,724 for the paper's gel), far less than one step.
//!
//! Ctrl-C: stepping polls `Python::check_signals` every `POLL` of wall time (re-acquiring the
//! GIL for a moment), through `Observer::after_step` inside `Simulation::run`, so a
//! `KeyboardInterrupt` (or any signal handler's exception) stops a run within that time; the
//! build polls the same way and stops the library's builder through its cancel flag.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};
use std::time::{Duration, Instant};

use cheerios::compute::neighbour_gaps;
use cheerios::dynamics::CylinderState;
use cheerios::dynamics::Dim3;
use cheerios::force::Energies;
use cheerios::io::{RunFolder, StopFlag};
use cheerios::ops::relax_into;
use cheerios::pipeline::{SlabObservation, State, StopWhen};
use cheerios::relax::RelaxOptions;
use cheerios::scenario::default_run_dir;
use cheerios::{Observation, Observer, RunError, RunReport, Simulation};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyFileExistsError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{f64_array, rows_array, to_py, xy_array};
use crate::dimension::{bodies_dict, body_arrays, each, BeadField, Sim};
use crate::errors::{run_error, scenario_error};
use crate::scenario::PyScenario;

/// Wall time between two signal checks while stepping (and while building).
const POLL: Duration = Duration::from_millis(50);

/// Builds the simulation of `s` on a worker thread with the GIL released, checking signals
/// every `POLL` meanwhile: Ctrl-C raises the builder's cancel flag (the library knows no
/// Python), which stops the lattice build or the gel's relaxation at its next check, and the
/// `KeyboardInterrupt` is raised here. A 3D scenario builds with `Scenario::slab_simulation`,
/// which has no cancel flag: Ctrl-C is raised when its build ends.
fn build_interruptibly(py: Python<'_>, s: &cheerios::Scenario) -> PyResult<Sim> {
    let cancel = Arc::new(AtomicBool::new(false));
    let build = || {
        if s.is_3d() {
            s.slab_simulation().map(Sim::D3)
        } else {
            s.simulation_with(None, Some(cancel.clone())).map(Sim::D2)
        }
    };
    let (built, interrupt) = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(build);
            let mut interrupt = None;
            while !worker.is_finished() {
                std::thread::sleep(Duration::from_millis(10));
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupt = Some(e);
                    }
                }
            }
            (worker.join(), interrupt)
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    match built {
        Ok(result) => result.map_err(|e| scenario_error(py, &e)),
        Err(_) => Err(PyRuntimeError::new_err("the simulation's build panicked")),
    }
}

/// The run's hook into Python: calls the observer at every output time and checks signals
/// between steps. A Python exception is kept here and the run stopped with
/// `RunError::Stopped`; the caller raises the kept exception itself.
struct Hook<'a> {
    callback: Option<&'a Py<PyAny>>,
    error: Option<PyErr>,
    last_poll: Instant,
    /// A run into a folder: Ctrl-C raises this (the run stops as the CLI's does, with a
    /// checkpoint and an `interrupted` summary) instead of failing the run.
    interrupt: Option<StopFlag>,
}

impl<'a> Hook<'a> {
    fn new(callback: Option<&'a Py<PyAny>>, interrupt: Option<StopFlag>) -> Self {
        Self { callback, error: None, last_poll: Instant::now(), interrupt }
    }

    /// A KeyboardInterrupt with a stop flag raises the flag and is kept for later; anything
    /// else stops the run.
    fn fail(&mut self, e: PyErr) -> Result<(), RunError> {
        let interrupt = Python::attach(|py| e.is_instance_of::<PyKeyboardInterrupt>(py));
        match (&self.interrupt, interrupt) {
            (Some(flag), true) => {
                flag.request(2);
                self.error.get_or_insert(e);
                Ok(())
            }
            _ => Err(self.stop(e)),
        }
    }

    fn stop(&mut self, e: PyErr) -> RunError {
        let text = Python::attach(|py| {
            let name = e.get_type(py).name().map(|n| n.to_string()).unwrap_or_else(|_| "exception".into());
            let value = e.value(py).to_string();
            if value.is_empty() {
                name
            } else {
                format!("{name}: {value}")
            }
        });
        self.error = Some(e);
        RunError::Stopped(format!("{text} (raised in Python)"))
    }

    /// Checks signals if `POLL` has passed since the last check.
    fn poll(&mut self) -> Result<(), RunError> {
        if self.last_poll.elapsed() < POLL {
            return Ok(());
        }
        self.last_poll = Instant::now();
        Python::attach(|py| py.check_signals()).or_else(|e| self.fail(e))
    }

    /// The kept exception, or the library's error as `RunError`.
    fn into_error(self, py: Python<'_>, e: &RunError) -> PyErr {
        self.error.unwrap_or_else(|| run_error(py, e))
    }
}

impl Hook<'_> {
    /// Calls the observer (if any) at an output time with the observation `make` builds.
    fn call(
        &mut self,
        is_output: bool,
        make: impl FnOnce(Python<'_>) -> PyResult<PyObservation>,
    ) -> Result<(), RunError> {
        let Some(callback) = self.callback.filter(|_| is_output) else {
            return Ok(());
        };
        let called = Python::attach(|py| -> PyResult<()> {
            let o = Bound::new(py, make(py)?)?;
            callback.call1(py, (o,))?;
            py.check_signals()
        });
        self.last_poll = Instant::now();
        called.or_else(|e| self.fail(e))
    }
}

impl Observer for Hook<'_> {
    fn observe(&mut self, obs: &Observation) -> Result<(), RunError> {
        self.call(obs.is_output, |py| PyObservation::new(py, obs))
    }

    fn after_step(&mut self, _state: &State) -> Result<(), RunError> {
        self.poll()
    }
}

impl Observer<Dim3> for Hook<'_> {
    fn observe(&mut self, obs: &SlabObservation) -> Result<(), RunError> {
        self.call(obs.is_output, |py| PyObservation::new_3d(py, obs))
    }

    fn after_step(&mut self, _state: &State<Dim3>) -> Result<(), RunError> {
        self.poll()
    }
}

/// What a simulation holds behind its lock.
struct Inner {
    sim: Sim,
    /// The report of the last `run`.
    report: Option<RunReport>,
    /// Whether `relax` has moved it (FIRE takes no time steps).
    relaxed: bool,
}

/// A gel and its cylinders, stepping together: the library's ``Simulation``. A 3D scenario
/// (``dimensions = 3``) gives an FCC slab and its spheres and rods: the same class, bead
/// arrays (N, 3), the bodies through the ``body_*`` methods; the ``cylinder_*`` methods are
/// 2D only, and ``run``/``run_folder`` not yet 3D (``step`` is).
///
/// Build one with ``Simulation(scenario)`` or ``scenario.simulation()``; advance it with
/// ``step(n)`` or ``run(...)`` (both release the GIL; Ctrl-C raises ``KeyboardInterrupt``
/// within about 50 ms); write a run folder with ``run_folder(out)``, byte for byte as
/// ``cheerios run`` does.
///
/// Every array it returns is a fresh copy (NumPy owns it): it stays valid after the
/// simulation is gone, writing to it changes nothing in the simulation, and it does not
/// change when the simulation steps. The engine's bead storage is its own (about to become a
/// padded structure-of-arrays), so bead arrays are always copies; that is one pass over the
/// beads, far cheaper than a step.
///
/// While it steps, the simulation is busy: other threads (and the run's own observer, which
/// gets an ``Observation`` instead) get ``RuntimeError`` from its methods.
#[pyclass(frozen, weakref, module = "cheerios._native", name = "Simulation")]
pub struct PySimulation {
    inner: Mutex<Inner>,
    scenario: Py<PyScenario>,
}

impl PySimulation {
    /// Builds the simulation of a scenario with the GIL released.
    pub fn build(py: Python<'_>, scenario: &Bound<'_, PyScenario>) -> PyResult<PySimulation> {
        let s = &scenario.get().scenario;
        let sim = build_interruptibly(py, s)?;
        Ok(PySimulation {
            inner: Mutex::new(Inner { sim, report: None, relaxed: false }),
            scenario: scenario.clone().unbind(),
        })
    }

    fn lock(&self) -> PyResult<MutexGuard<'_, Inner>> {
        self.inner.try_lock().map_err(|e| match e {
            TryLockError::WouldBlock => PyRuntimeError::new_err(
                "the simulation is busy stepping (in another thread, or this is its own observer: \
                 read the Observation it is given instead)",
            ),
            TryLockError::Poisoned(_) => PyRuntimeError::new_err(
                "the simulation is unusable: an earlier call panicked inside the engine",
            ),
        })
    }

    /// Refuses a simulation that has moved (stepped, run or relaxed): a run folder's
    /// scenario.toml must reproduce it.
    fn check_fresh(&self, what: &str) -> PyResult<()> {
        let inner = self.lock()?;
        let steps = each!(&inner.sim, s => s.step_count());
        if steps > 0 || inner.report.is_some() || inner.relaxed {
            return Err(PyRuntimeError::new_err(format!(
                "{what} needs a fresh simulation (this one is at step {steps}): its run folder's \
                 scenario.toml must reproduce the run"
            )));
        }
        Ok(())
    }

    /// Runs `f` on the simulation with the GIL released, with a hook calling `observer`;
    /// raises the hook's exception or the library's error.
    fn stepping<T: Send>(
        &self,
        py: Python<'_>,
        observer: Option<&Py<PyAny>>,
        interrupt: Option<StopFlag>,
        f: impl FnOnce(&mut Sim, &mut Hook) -> Result<T, RunError> + Send,
    ) -> PyResult<(T, MutexGuard<'_, Inner>)> {
        if let Some(o) = observer {
            if !o.bind(py).is_callable() {
                return Err(PyValueError::new_err("observer must be callable: observer(observation)"));
            }
        }
        let mut inner = self.lock()?;
        let sim = &mut inner.sim;
        let mut hook = Hook::new(observer, interrupt);
        let result = py.detach(|| f(sim, &mut hook));
        match (result, hook.error.take()) {
            // Ctrl-C on the last step: the run finished, the KeyboardInterrupt still stands.
            (Ok(_), Some(e)) => Err(e),
            (Ok(v), None) => Ok((v, inner)),
            (Err(e), kept) => Err(Hook { error: kept, ..hook }.into_error(py, &e)),
        }
    }
}

fn states_arrays<'py>(py: Python<'py>, states: &[CylinderState]) -> [Bound<'py, PyAny>; 4] {
    [
        xy_array(py, states.iter().map(|s| [s.pos.x, s.pos.y])).into_any(),
        xy_array(py, states.iter().map(|s| [s.vel.x, s.vel.y])).into_any(),
        f64_array(py, states.iter().map(|s| s.angle)).into_any(),
        f64_array(py, states.iter().map(|s| s.omega)).into_any(),
    ]
}

fn energies_dict<'py>(py: Python<'py>, energies: &Energies) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, e) in energies.iter() {
        d.set_item(name, e)?;
    }
    Ok(d)
}

/// The 2D simulation a 2D-only stepping call (`run`, `run_folder`, `relax`) was checked to
/// hold before it started (so the error here is never seen).
fn two_d(sim: &mut Sim) -> Result<&mut Simulation, RunError> {
    match sim {
        Sim::D2(s) => Ok(s),
        Sim::D3(_) => Err(RunError::Stopped("2D only".into())),
    }
}

fn gaps_of(sim: &Simulation, states: &[CylinderState]) -> Vec<f64> {
    let pos: Vec<_> = states.iter().map(|s| s.pos).collect();
    neighbour_gaps(&pos, &sim.radii(), sim.gel().period())
}

fn int_array(py: Python<'_>, values: impl IntoIterator<Item = usize>) -> Bound<'_, PyArray1<i64>> {
    PyArray1::from_vec(py, values.into_iter().map(|v| v as i64).collect())
}

/// `RunFolder::create`, an existing folder refused (`FileExistsError`) unless `force`.
fn create_folder(dir: &std::path::Path, force: bool) -> PyResult<RunFolder> {
    let existed = dir.exists();
    RunFolder::create(dir, force).map_err(|m| {
        if existed && !force {
            PyFileExistsError::new_err(m)
        } else {
            PyOSError::new_err(m)
        }
    })
}

fn parse_stop_when(s: &str) -> PyResult<StopWhen> {
    serde_json::from_value(serde_json::Value::String(s.into()))
        .map_err(|e| PyValueError::new_err(format!("stop_when: {e}")))
}

#[pymethods]
impl PySimulation {
    /// Builds the simulation of ``scenario`` (lattice, time-step check, gel relaxation,
    /// cylinders placed) with the GIL released; a build error raises ``ScenarioError`` naming
    /// the field (``run.dt``, ``gel.stiffness``).
    #[new]
    fn new(py: Python<'_>, scenario: &Bound<'_, PyScenario>) -> PyResult<PySimulation> {
        Self::build(py, scenario)
    }

    /// Advances ``n`` steps (each: forces, friction, Rapier, leap-frog) with the GIL
    /// released. No observer is called and the outcome is not tracked (``run`` does both).
    /// Raises ``RunError`` if the state goes unstable, ``KeyboardInterrupt`` on Ctrl-C (the
    /// simulation stays consistent, at the last whole step).
    #[pyo3(signature = (n = 1))]
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<()> {
        self.stepping(py, None, None, |sim, hook| {
            each!(sim, s => {
                for _ in 0..n {
                    s.step()?;
                    hook.poll()?;
                }
            });
            Ok(())
        })
        .map(|_| ())
    }

    /// Runs the scenario's run loop (``Simulation::run``) with the GIL released: for the
    /// scenario's ``run.duration`` (or ``duration``, or ``until`` an absolute time), stopping
    /// early by ``stop_when`` (``"never"``, ``"coalesced"``, ``"decided"``; default the
    /// scenario's ``run.stop_when``). ``observer(observation)`` is called at every output
    /// interval (``interval``, default the scenario's ``output.interval``) with an
    /// ``Observation``; an exception raised in it stops the run and propagates, as does
    /// Ctrl-C (``KeyboardInterrupt``). Returns the run report (summary.json's fields) as a
    /// dict; ``outcome`` and ``report`` keep it.
    #[pyo3(signature = (duration = None, *, until = None, stop_when = None, interval = None, observer = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        duration: Option<f64>,
        until: Option<f64>,
        stop_when: Option<String>,
        interval: Option<f64>,
        observer: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (time, dt) = {
            let inner = self.lock()?;
            each!(&inner.sim, s => (s.time(), s.dt()))
        };
        let mut plan = self.scenario.get().scenario.run_plan();
        plan.frame_interval = None;
        match (duration, until) {
            (Some(_), Some(_)) => return Err(PyValueError::new_err("give duration or until, not both")),
            (Some(d), None) => plan.duration = d,
            (None, Some(t)) => plan.duration = t - time,
            (None, None) => {}
        }
        if plan.duration.is_nan() || plan.duration < 0.0 {
            return Err(PyValueError::new_err(format!(
                "nothing to run: duration {} (the simulation is at t = {time})",
                plan.duration
            )));
        }
        if let Some(s) = stop_when {
            plan.stop_when = parse_stop_when(&s)?;
        }
        if let Some(i) = interval {
            if i.is_nan() || i < dt {
                return Err(PyValueError::new_err(format!("interval must be >= dt = {dt}, got {i}")));
            }
            plan.output_interval = i;
        }
        let (report, mut inner) = self.stepping(py, observer.as_ref(), None, |sim, hook| match sim {
            Sim::D2(s) => s.run(&plan, &mut [hook as &mut dyn Observer], &mut |_| {}),
            Sim::D3(s) => s.run(&plan, &mut [hook as &mut dyn Observer<Dim3>], &mut |_| {}),
        })?;
        let out = to_py(py, &report)?;
        inner.report = Some(report);
        Ok(out)
    }

    /// Runs a fresh simulation into a run folder exactly as ``cheerios run`` does (the same
    /// library call, ``RunFolder::execute``, so the same bytes): ``scenario.toml``,
    /// ``cylinders.csv``, ``surface.csv`` (and ``frames.xyz``), ``summary.json``. ``out``
    /// defaults to ``runs/<name>/`` (``runs/<name>-2/``, ... when taken); an existing ``out``
    /// is refused (``FileExistsError``) unless ``force``. ``observer`` as in ``run``.
    /// Ctrl-C leaves the folder ``cheerios run`` leaves (``checkpoint.bin`` and an
    /// ``interrupted`` summary: ``cheerios resume`` continues it) and raises
    /// ``KeyboardInterrupt``. Returns the folder's path.
    #[pyo3(signature = (out = None, *, force = false, observer = None))]
    fn run_folder(
        &self,
        py: Python<'_>,
        out: Option<std::path::PathBuf>,
        force: bool,
        observer: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        let scenario = &self.scenario.get().scenario;
        self.check_fresh("run_folder")?;
        let dir = out.unwrap_or_else(|| default_run_dir(&scenario.name));
        let folder = create_folder(&dir, force)?;
        // Ctrl-C stops the run as it stops `cheerios run`: a checkpoint and an `interrupted`
        // summary (`cheerios resume` continues it), then KeyboardInterrupt.
        let stop = StopFlag::new();
        let control = cheerios::ops::RunControl { stop: Some(stop.clone()), ..Default::default() };
        let (report, mut inner) =
            self.stepping(py, observer.as_ref(), Some(stop), |sim, hook| match sim {
                Sim::D2(s) => cheerios::ops::execute(
                    &folder,
                    scenario,
                    s,
                    &control,
                    &mut [hook as &mut dyn Observer],
                    &mut |_| {},
                ),
                Sim::D3(s) => cheerios::ops::execute(
                    &folder,
                    scenario,
                    s,
                    &control,
                    &mut [hook as &mut dyn Observer<Dim3>],
                    &mut |_| {},
                ),
            })?;
        inner.report = Some(report);
        Ok(dir.display().to_string())
    }

    /// The loaded static equilibrium by FIRE energy minimisation of beads and cylinders
    /// (``cheerios relax``), with the GIL released: converged when every free force component
    /// is below ``tolerance``, or after ``max_steps`` (``None``: the library's defaults). Returns the FIRE report (``converged``,
    /// ``steps``, ``residual_force``, ``energy``, ...); not converging is no error, read
    /// ``converged``. With ``write=True`` (a fresh simulation only) also writes the one-frame
    /// run folder ``cheerios relax`` writes, into ``out`` (default ``runs/<name>-relaxed/``);
    /// its path is the report's ``"dir"``. Ctrl-C is seen when the minimisation ends.
    #[pyo3(signature = (tolerance = None, max_steps = None, *, write = false, out = None, force = false))]
    fn relax<'py>(
        &self,
        py: Python<'py>,
        tolerance: Option<f64>,
        max_steps: Option<u64>,
        write: bool,
        out: Option<std::path::PathBuf>,
        force: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let options = RelaxOptions::given(tolerance, max_steps).map_err(PyValueError::new_err)?;
        self.lock()?.sim.d2("relax")?;
        let scenario = &self.scenario.get().scenario;
        let folder = if write {
            self.check_fresh("relax(write=True)")?;
            let dir = out.unwrap_or_else(|| default_run_dir(&format!("{}-relaxed", scenario.name)));
            Some(create_folder(&dir, force)?)
        } else {
            None
        };
        let (report, mut inner) = self
            .stepping(py, None, None, |sim, _| relax_into(scenario, two_d(sim)?, options, folder.as_ref()))?;
        inner.relaxed = true;
        let out = to_py(py, &report)?;
        if let Some(f) = &folder {
            out.set_item("dir", f.dir.display().to_string())?;
        }
        Ok(out)
    }

    /// The scenario it was built from.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> Py<PyScenario> {
        self.scenario.clone_ref(py)
    }

    /// Simulated time.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(each!(&self.lock()?.sim, s => s.time()))
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        Ok(each!(&self.lock()?.sim, s => s.step_count()))
    }

    /// The time step.
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(each!(&self.lock()?.sim, s => s.dt()))
    }

    /// The stability bound the time step was checked against.
    #[getter]
    fn dt_bound(&self) -> PyResult<f64> {
        Ok(each!(&self.lock()?.sim, s => s.dt_bound()))
    }

    /// 2 (cylinders on a 2D gel) or 3 (spheres and rods on a 3D slab: ``dimensions = 3``).
    #[getter]
    fn dimensions(&self) -> PyResult<u8> {
        Ok(self.lock()?.sim.dimensions())
    }

    /// Number of beads.
    #[getter]
    fn bead_count(&self) -> PyResult<usize> {
        Ok(each!(&self.lock()?.sim, s => s.gel().len()))
    }

    fn __len__(&self) -> PyResult<usize> {
        self.bead_count()
    }

    /// Number of cylinders (2D only; ``body_count`` in both dimensions).
    #[getter]
    fn cylinder_count(&self) -> PyResult<usize> {
        Ok(self.lock()?.sim.d2("cylinder_count")?.cylinder_count())
    }

    /// Number of bodies: the cylinders in 2D, the spheres and rods in 3D.
    #[getter]
    fn body_count(&self) -> PyResult<usize> {
        Ok(each!(&self.lock()?.sim, s => s.body_count()))
    }

    /// Whether the bodies' horizontal motion has been released (``cylinders.release_time``).
    #[getter]
    fn released(&self) -> PyResult<bool> {
        Ok(each!(&self.lock()?.sim, s => s.released()))
    }

    /// The period in x with periodic walls (in x, in 3D), else None.
    #[getter]
    fn period(&self) -> PyResult<Option<f64>> {
        Ok(each!(&self.lock()?.sim, s => s.gel().period()))
    }

    /// The outcome of the last ``run`` (``"complete"``, ``"arrested"``, ``"running"``; 3D with
    /// one body ``"not_applicable"``), or None before any run (``step`` alone does not track it).
    #[getter]
    fn outcome(&self) -> PyResult<Option<String>> {
        Ok(self.lock()?.report.as_ref().map(|r| r.outcome.to_string()))
    }

    /// The report of the last ``run`` (as returned by it), or None.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let inner = self.lock()?;
        inner.report.as_ref().map(|r| to_py(py, r)).transpose()
    }

    /// The lattice as built (summary.json's ``lattice``): kind, spacing, rows, beads, bonds,
    /// top_y, period. In 3D, that of the slab's close-packed layers (``rows`` over all layers).
    #[getter]
    fn lattice<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, each!(&self.lock()?.sim, s => s.gel().lattice()))
    }

    /// What the gel-only relaxation before loading did: steps, residual_force, converged.
    #[getter]
    fn relaxation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &each!(&self.lock()?.sim, s => s.relaxation()))
    }

    /// Bead positions, (N, 2) float64 in 2D, (N, 3) in 3D; bead ids in the lattice's
    /// row-major order (bottom row, or layer, first). A copy.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.lock()?.sim.beads(py, BeadField::Position))
    }

    /// Bead velocities, (N, 2) float64 ((N, 3) in 3D): the leap-frog's half-step velocities.
    /// A copy.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.lock()?.sim.beads(py, BeadField::Velocity))
    }

    /// Bead positions in the unloaded, relaxed gel (the surface profile's reference), (N, 2)
    /// ((N, 3) in 3D). A copy.
    fn reference_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.lock()?.sim.beads(py, BeadField::Reference))
    }

    /// Per-component mobility of each bead, (N, 2) ((N, 3) in 3D): 1 free, 0 held by a wall
    /// or the dish.
    fn mobilities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.lock()?.sim.beads(py, BeadField::Mobility))
    }

    /// The top-row (free-surface) bead ids, int64: in 2D in order of x; in 3D the top layer,
    /// in id order (rows in z, beads in x along each row).
    fn surface_ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        Ok(int_array(py, each!(&self.lock()?.sim, s => s.gel().surface().to_vec())))
    }

    /// The surface profile ``(x, xi)``: each top-row bead's x and its height minus its height
    /// in the unloaded gel (surface.csv's columns), float64 arrays in order of x. 2D only.
    fn surface_profile<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let profile = cheerios::compute::surface_profile(self.lock()?.sim.d2("surface_profile")?.gel());
        let x = f64_array(py, profile.iter().map(|p| p.x));
        let xi = f64_array(py, profile.iter().map(|p| p.xi));
        PyTuple::new(py, [x, xi])
    }

    /// Cylinder centres now, (M, 2), in id order. 2D only.
    fn cylinder_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let [pos, ..] = states_arrays(py, &self.lock()?.sim.d2("cylinder_positions")?.cylinder_states());
        Ok(pos)
    }

    /// Cylinder centre velocities now, (M, 2). 2D only.
    fn cylinder_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let [_, vel, ..] = states_arrays(py, &self.lock()?.sim.d2("cylinder_velocities")?.cylinder_states());
        Ok(vel)
    }

    /// Cylinder rotation angles now, (M,). 2D only.
    fn cylinder_angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let [_, _, angle, _] = states_arrays(py, &self.lock()?.sim.d2("cylinder_angles")?.cylinder_states());
        Ok(angle)
    }

    /// Cylinder angular velocities now, (M,). 2D only.
    fn cylinder_omegas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let [.., omega] = states_arrays(py, &self.lock()?.sim.d2("cylinder_omegas")?.cylinder_states());
        Ok(omega)
    }

    /// Every cylinder's state now: ``{"positions", "velocities", "angles", "omegas"}``. 2D
    /// only.
    fn cylinder_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let [pos, vel, angle, omega] =
            states_arrays(py, &self.lock()?.sim.d2("cylinder_states")?.cylinder_states());
        let d = PyDict::new(py);
        d.set_item("positions", pos)?;
        d.set_item("velocities", vel)?;
        d.set_item("angles", angle)?;
        d.set_item("omegas", omega)?;
        Ok(d)
    }

    /// The cylinders' static properties, arrays in id order: ``{"radius", "mass", "weight",
    /// "sigma", "cutoff"}``. 2D only.
    fn cylinders<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let inner = self.lock()?;
        let c = inner.sim.d2("cylinders")?.cylinders();
        let d = PyDict::new(py);
        d.set_item("radius", f64_array(py, c.iter().map(|c| c.radius)))?;
        d.set_item("mass", f64_array(py, c.iter().map(|c| c.mass)))?;
        d.set_item("weight", f64_array(py, c.iter().map(|c| c.weight)))?;
        d.set_item("sigma", f64_array(py, c.iter().map(|c| c.sigma)))?;
        d.set_item("cutoff", f64_array(py, c.iter().map(|c| c.cutoff)))?;
        Ok(d)
    }

    /// Body centres now, (M, 3), in id order. 3D only.
    fn body_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [pos, ..] = body_arrays(py, &self.lock()?.sim.d3("body_positions")?.body_states());
        Ok(pos)
    }

    /// Body centre velocities now, (M, 3). 3D only.
    fn body_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [_, vel, ..] = body_arrays(py, &self.lock()?.sim.d3("body_velocities")?.body_states());
        Ok(vel)
    }

    /// Body angular velocities now, (M, 3) (in the world frame, as Rapier holds them). 3D
    /// only.
    fn body_omegas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [_, _, omega, _] = body_arrays(py, &self.lock()?.sim.d3("body_omegas")?.body_states());
        Ok(omega)
    }

    /// Body orientations now, (M, 4): unit quaternions with columns **w, x, y, z** (scalar
    /// first; Rapier's rotation from the body's frame to the world's; a rod's axis is its
    /// body-frame x axis). 3D only.
    fn body_orientations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [.., rotation] = body_arrays(py, &self.lock()?.sim.d3("body_orientations")?.body_states());
        Ok(rotation)
    }

    /// Every body's state now: ``{"positions", "velocities", "omegas", "orientations"}``
    /// ((M, 3), (M, 3), (M, 3), (M, 4) quaternions w, x, y, z). 3D only.
    fn body_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let [pos, vel, omega, rotation] = body_arrays(py, &self.lock()?.sim.d3("body_states")?.body_states());
        let d = PyDict::new(py);
        d.set_item("positions", pos)?;
        d.set_item("velocities", vel)?;
        d.set_item("omegas", omega)?;
        d.set_item("orientations", rotation)?;
        Ok(d)
    }

    /// The bodies' static properties in id order: ``{"shape"`` (a list of ``"sphere"`` or
    /// ``"rod"``), ``"radius", "length"`` (a rod's axis; 0 for a sphere), ``"mass", "weight",
    /// "sigma", "cutoff"}`` (float64 arrays). 3D only.
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        bodies_dict(py, self.lock()?.sim.d3("bodies")?)
    }

    /// The gel's force on each body, (M, 2) ((M, 3) in 3D), at the last force evaluation:
    /// after ``run`` at the final positions (cylinders.csv's fx_gel, fy_gel), after ``step``
    /// at the positions one step back; (0, 2) ((0, 3)) before the first step.
    fn gel_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [gel, _] = self.lock()?.sim.record_forces(py);
        Ok(gel)
    }

    /// The friction force on each body at the last force evaluation, (M, 2) ((M, 3) in 3D).
    fn friction_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let [_, friction] = self.lock()?.sim.record_forces(py);
        Ok(friction)
    }

    /// Whether static friction holds each body, (M,) bool.
    fn held<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let held = each!(&self.lock()?.sim, s => s.records().iter().map(|r| r.held()).collect());
        Ok(PyArray1::from_vec(py, held))
    }

    /// Cluster label of each cylinder (3D: body) now (0, 1, ... from the left), int64.
    fn clusters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        Ok(int_array(py, self.lock()?.sim.clusters()))
    }

    /// Number of clusters now.
    #[getter]
    fn cluster_count(&self) -> PyResult<usize> {
        Ok(self.lock()?.sim.clusters().iter().max().map_or(0, |m| m + 1))
    }

    /// Edge-to-edge gaps between neighbours in x now (M - 1, or M with periodic walls: the
    /// last across the seam). 2D only.
    fn gaps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let inner = self.lock()?;
        let sim = inner.sim.d2("gaps")?;
        Ok(f64_array(py, gaps_of(sim, &sim.cylinder_states())))
    }

    /// The energy of each force term at the last evaluation, by name (``bond``, ``coupling``,
    /// ...).
    fn energies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        energies_dict(py, each!(&self.lock()?.sim, s => s.energies()))
    }

    /// The beads' kinetic energy (with the stored half-step velocities; every component).
    #[getter]
    fn kinetic_energy(&self) -> PyResult<f64> {
        Ok(self.lock()?.sim.kinetic_energy())
    }

    fn __repr__(&self) -> String {
        let name = self.scenario.get().scenario.name.clone();
        match self.lock() {
            Ok(i) => match &i.sim {
                Sim::D2(s) => format!(
                    "<cheerios.Simulation {name:?}: {} beads, {} cylinders, t = {}, step {}>",
                    s.gel().len(),
                    s.cylinder_count(),
                    s.time(),
                    s.step_count()
                ),
                Sim::D3(s) => format!(
                    "<cheerios.Simulation {name:?} (3D): {} beads, {} bodies, t = {}, step {}>",
                    s.gel().len(),
                    s.body_count(),
                    s.time(),
                    s.step_count()
                ),
            },
            Err(_) => format!("<cheerios.Simulation {name:?} (busy)>"),
        }
    }
}

/// The state at one output time, as an observer sees it (forces evaluated at the same
/// positions: a row of cylinders.csv). Arrays are copies, in cylinder id order. In 3D the
/// bodies' arrays are (M, 3), ``angles`` is None and ``orientations`` the (M, 4) unit
/// quaternions (w, x, y, z); ``gaps`` is empty; the surface is the top layer's height field
/// (``surface_x``, ``surface_z``, ``surface_xi``: surface.csv's rows at this time).
#[pyclass(frozen, get_all, module = "cheerios._native", name = "Observation")]
pub struct PyObservation {
    /// Simulated time.
    time: f64,
    /// Step number.
    step: u64,
    /// Cylinder centres, (M, 2); 3D: (M, 3).
    positions: Py<PyAny>,
    /// Cylinder centre velocities, (M, 2); 3D: (M, 3).
    velocities: Py<PyAny>,
    /// Rotation angles, (M,); 3D: None.
    angles: Py<PyAny>,
    /// 3D: unit quaternions (w, x, y, z), (M, 4); 2D: None.
    orientations: Py<PyAny>,
    /// Angular velocities, (M,); 3D: (M, 3).
    omegas: Py<PyAny>,
    /// The gel's force on each cylinder, (M, 2).
    gel_forces: Py<PyAny>,
    /// The friction force on each cylinder, (M, 2).
    friction_forces: Py<PyAny>,
    /// Cluster label of each cylinder (0, 1, ... from the left), int64 (M,).
    clusters: Py<PyAny>,
    /// Number of clusters.
    cluster_count: usize,
    /// Edge-to-edge gaps between neighbours in x.
    gaps: Py<PyAny>,
    /// The outcome so far: "running", "complete" or "arrested" ("not_applicable": 3D, one body).
    outcome: String,
    /// The surface profile: top-row x and xi (surface.csv's rows at this time); 3D: the
    /// top layer's x, z and height.
    surface_x: Py<PyAny>,
    /// 3D: the top layer's z; 2D: None.
    surface_z: Py<PyAny>,
    surface_xi: Py<PyAny>,
    /// The energy of each force term, by name.
    energies: Py<PyAny>,
}

impl PyObservation {
    fn new(py: Python<'_>, obs: &Observation) -> PyResult<PyObservation> {
        let states: Vec<CylinderState> = obs.records.iter().map(|r| r.state).collect();
        let [positions, velocities, angles, omegas] = states_arrays(py, &states);
        let profile = obs.surface;
        Ok(PyObservation {
            time: obs.time,
            step: obs.step,
            positions: positions.unbind(),
            velocities: velocities.unbind(),
            angles: angles.unbind(),
            orientations: py.None(),
            omegas: omegas.unbind(),
            gel_forces: xy_array(py, obs.records.iter().map(|r| [r.gel_force.x, r.gel_force.y]))
                .into_any()
                .unbind(),
            friction_forces: xy_array(
                py,
                obs.records.iter().map(|r| [r.friction.force.x, r.friction.force.y]),
            )
            .into_any()
            .unbind(),
            clusters: int_array(py, obs.clusters.iter().copied()).into_any().unbind(),
            cluster_count: obs.cluster_count,
            gaps: f64_array(py, obs.gaps.iter().copied()).into_any().unbind(),
            outcome: obs.outcome.to_string(),
            surface_x: f64_array(py, profile.iter().map(|p| p.x)).into_any().unbind(),
            surface_z: py.None(),
            surface_xi: f64_array(py, profile.iter().map(|p| p.xi)).into_any().unbind(),
            energies: energies_dict(py, obs.energies)?.into_any().unbind(),
        })
    }

    fn new_3d(py: Python<'_>, obs: &SlabObservation) -> PyResult<PyObservation> {
        let states: Vec<_> = obs.records.iter().map(|r| r.state).collect();
        let [positions, velocities, omegas, orientations] = body_arrays(py, &states);
        let gel = obs.state.gel();
        let top = gel.surface();
        let at = |c: usize| f64_array(py, top.iter().map(|&i| gel.position_3d(i)[c])).into_any().unbind();
        let height = top.iter().map(|&i| gel.position_3d(i)[1] - gel.reference_position_3d(i)[1]);
        let forces = |f: fn(&cheerios::pipeline::StepRecord<Dim3>) -> [f64; 3]| {
            rows_array(py, obs.records.iter().map(f)).into_any().unbind()
        };
        Ok(PyObservation {
            time: obs.time,
            step: obs.step,
            positions: positions.into_any().unbind(),
            velocities: velocities.into_any().unbind(),
            angles: py.None(),
            orientations: orientations.into_any().unbind(),
            omegas: omegas.into_any().unbind(),
            gel_forces: forces(|r| r.gel_force.to_array()),
            friction_forces: forces(|r| r.friction.force.to_array()),
            clusters: int_array(py, obs.clusters.iter().copied()).into_any().unbind(),
            cluster_count: obs.cluster_count,
            gaps: f64_array(py, []).into_any().unbind(),
            outcome: obs.outcome.to_string(),
            surface_x: at(0),
            surface_z: at(2),
            surface_xi: f64_array(py, height).into_any().unbind(),
            energies: energies_dict(py, obs.energies)?.into_any().unbind(),
        })
    }
}

#[pymethods]
impl PyObservation {
    fn __repr__(&self) -> String {
        format!(
            "<cheerios.Observation t = {}, step {}, {} cluster(s), {}>",
            self.time, self.step, self.cluster_count, self.outcome
        )
    }
}
