"""Type stubs of the native module ``cheerios._native`` (PyO3, python/src/). The classes are
re-exported by ``cheerios``; their docstrings (``help(cheerios.Simulation)``) are the
module's own."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "Scenario", "Simulation", "Observation", "analyze", "verify_run", "sweep_grid", "parse_grid", "units"]
__version__: str

_Path = Union[str, "os.PathLike[str]"]
_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

@final
class Scenario:
    """A scenario: the gel, the cylinders, friction, the run and its output, validated.

    ``Scenario.load(path, set=[...])``, ``Scenario.from_dict(d)``, ``Scenario.from_toml(text)``;
    bad input raises ``cheerios.ScenarioError``. Immutable: ``with_set`` returns a new one.
    """

    @staticmethod
    def load(path: _Path, set: Optional[Sequence[str]] = None) -> "Scenario":
        """Reads, overrides (``"KEY=VALUE"``, values TOML) and validates a scenario file, as
        ``cheerios run FILE --set ...`` does."""
    @staticmethod
    def from_dict(
        data: Mapping[str, Any], name: Optional[str] = None, set: Optional[Sequence[str]] = None
    ) -> "Scenario":
        """A scenario from nested dicts (the TOML tables); None values are left out."""
    @staticmethod
    def from_toml(
        text: str, name: Optional[str] = None, set: Optional[Sequence[str]] = None, origin: str = "<string>"
    ) -> "Scenario":
        """A scenario from TOML text; ``origin`` names it in messages."""
    def with_set(self, set: Sequence[str]) -> "Scenario":
        """The same input with more ``"KEY=VALUE"`` overrides on top."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def origin(self) -> str:
        """Its file, ``"<dict>"`` or ``"<string>"``."""
    @property
    def overrides(self) -> List[str]: ...
    @property
    def source(self) -> str:
        """The TOML text it was parsed from (before the overrides)."""
    @property
    def dimensions(self) -> int:
        """2, or 3 for ``dimensions = 3`` (spheres and rods on a slab)."""
    @property
    def cylinder_count(self) -> int: ...
    def resolved(self) -> str:
        """The scenario as run, TOML: every default filled in, cylinders one by one (what
        ``cheerios check`` prints; a run folder's scenario.toml)."""
    def resolved_dict(self) -> Dict[str, Any]:
        """``resolved()`` as nested dicts."""
    def to_toml(self) -> str:
        """The scenario as parsed (overrides applied), TOML."""
    def to_dict(self) -> Dict[str, Any]: ...
    def check(self) -> Dict[str, Any]:
        """Builds the lattice and checks the time step (``cheerios check``; 3D: the whole
        build): ``{"dimensions", "beads", "cylinders", "dt", "dt_bound"}``, in 3D ``"bodies"``
        for ``"cylinders"``."""
    def _repr_html_(self) -> str:
        """Name, description, origin and overrides as an HTML table (Jupyter)."""
    def simulation(self) -> "Simulation":
        """Builds the simulation (GIL released)."""

@final
class Observation:
    """The state at one output time (a row of cylinders.csv per cylinder). Arrays are copies."""

    @property
    def time(self) -> float: ...
    @property
    def step(self) -> int: ...
    @property
    def positions(self) -> _F64:
        """Cylinder centres, (M, 2); 3D: body centres, (M, 3)."""
    @property
    def velocities(self) -> _F64:
        """(M, 2)."""
    @property
    def angles(self) -> Optional[_F64]:
        """(M,); 3D: None (see orientations)."""
    @property
    def omegas(self) -> _F64:
        """(M,)."""
    @property
    def gel_forces(self) -> _F64:
        """The gel's force on each cylinder, (M, 2)."""
    @property
    def friction_forces(self) -> _F64:
        """(M, 2)."""
    @property
    def clusters(self) -> _I64:
        """Cluster label of each cylinder, (M,)."""
    @property
    def cluster_count(self) -> int: ...
    @property
    def gaps(self) -> _F64:
        """Edge-to-edge gaps between neighbours in x."""
    @property
    def outcome(self) -> str:
        """``"running"``, ``"complete"`` or ``"arrested"`` (``"not_applicable"``: 3D, one body)."""
    @property
    def orientations(self) -> Optional[_F64]:
        """3D: unit quaternions (w, x, y, z), (M, 4); 2D: None."""
    @property
    def surface_x(self) -> _F64: ...
    @property
    def surface_z(self) -> Optional[_F64]:
        """3D: the top layer's z; 2D: None."""
    @property
    def surface_xi(self) -> _F64:
        """The surface profile at this time (surface.csv's rows; 3D: the height field)."""
    @property
    def energies(self) -> Dict[str, float]: ...

_Observer = Callable[[Observation], Any]

@final
class Simulation:
    """A gel and its cylinders stepping together (the library's ``Simulation``); in 3D
    (``dimensions = 3``) an FCC slab and its spheres and rods, the same API with (N, 3) bead
    arrays and the ``body_*`` accessors (docs/python.md, "Three dimensions").

    Every array returned is a fresh copy: valid after the simulation is gone, never changed
    by it, and writing to it changes nothing in it. Stepping releases the GIL; Ctrl-C raises
    ``KeyboardInterrupt`` within about 50 ms. While it steps its methods raise
    ``RuntimeError`` (busy) in other threads and in its own observer.
    """

    def __new__(cls, scenario: Scenario) -> "Simulation": ...
    def step(self, n: int = 1) -> None:
        """Advances ``n`` steps (no observer, no outcome tracking)."""
    def run(
        self,
        duration: Optional[float] = None,
        *,
        until: Optional[float] = None,
        stop_when: Optional[str] = None,
        interval: Optional[float] = None,
        observer: Optional[_Observer] = None,
    ) -> Dict[str, Any]:
        """The run loop: for ``duration`` (default the scenario's), or ``until`` a time,
        stopping early by ``stop_when`` (``"never"``, ``"coalesced"``, ``"decided"``), calling
        ``observer`` at every output ``interval``. Returns the run report (a dict). 2D only
        for now (3D raises ``NotImplementedError``: use ``step``)."""
    def run_folder(
        self, out: Optional[_Path] = None, *, force: bool = False, observer: Optional[_Observer] = None
    ) -> str:
        """Runs a fresh simulation into a run folder exactly as ``cheerios run`` does;
        returns its path. 2D only for now (3D raises ``NotImplementedError``)."""
    def relax(
        self,
        tolerance: Optional[float] = None,
        max_steps: Optional[int] = None,
        *,
        write: bool = False,
        out: Optional[_Path] = None,
        force: bool = False,
    ) -> Dict[str, Any]:
        """The loaded static equilibrium by FIRE (``cheerios relax``); returns the FIRE report;
        ``write=True`` also writes ``cheerios relax``'s one-frame run folder (``"dir"``). 2D
        only."""
    @property
    def scenario(self) -> Scenario: ...
    @property
    def time(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def dt_bound(self) -> float: ...
    @property
    def dimensions(self) -> int:
        """2 or 3."""
    @property
    def bead_count(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def cylinder_count(self) -> int:
        """2D only."""
    @property
    def body_count(self) -> int:
        """The cylinders in 2D, the spheres and rods in 3D."""
    @property
    def released(self) -> bool: ...
    @property
    def period(self) -> Optional[float]: ...
    @property
    def outcome(self) -> Optional[str]:
        """The outcome of the last ``run``, or None."""
    @property
    def report(self) -> Optional[Dict[str, Any]]:
        """The report of the last ``run``, or None."""
    @property
    def lattice(self) -> Dict[str, Any]: ...
    @property
    def relaxation(self) -> Dict[str, Any]: ...
    @property
    def cluster_count(self) -> int:
        """2D only."""
    @property
    def kinetic_energy(self) -> float: ...
    def positions(self) -> _F64:
        """Bead positions, (N, 2) ((N, 3) in 3D), a copy."""
    def velocities(self) -> _F64:
        """Bead (half-step) velocities, (N, 2) ((N, 3) in 3D), a copy."""
    def reference_positions(self) -> _F64:
        """Bead positions in the unloaded gel, (N, 2) ((N, 3) in 3D), a copy."""
    def mobilities(self) -> _F64:
        """Per-component mobility (1 free, 0 held), (N, 2) ((N, 3) in 3D)."""
    def surface_ids(self) -> _I64:
        """Top-row bead ids in order of x (3D: the top layer, in id order)."""
    def surface_profile(self) -> Tuple[_F64, _F64]:
        """``(x, xi)`` of the top row. 2D only."""
    def cylinder_positions(self) -> _F64: ...
    def cylinder_velocities(self) -> _F64: ...
    def cylinder_angles(self) -> _F64: ...
    def cylinder_omegas(self) -> _F64: ...
    def cylinder_states(self) -> Dict[str, _F64]:
        """``{"positions", "velocities", "angles", "omegas"}``."""
    def cylinders(self) -> Dict[str, _F64]:
        """``{"radius", "mass", "weight", "sigma", "cutoff"}``. The ``cylinder_*`` methods
        are 2D only (``ValueError`` in 3D)."""
    def body_positions(self) -> _F64:
        """Body centres, (M, 3). The ``body_*`` methods and ``bodies`` are 3D only
        (``ValueError`` in 2D)."""
    def body_velocities(self) -> _F64:
        """(M, 3)."""
    def body_omegas(self) -> _F64:
        """Angular velocities, (M, 3)."""
    def body_orientations(self) -> _F64:
        """Unit quaternions, (M, 4), columns w, x, y, z (scalar first)."""
    def body_states(self) -> Dict[str, _F64]:
        """``{"positions", "velocities", "omegas", "orientations"}``."""
    def bodies(self) -> Dict[str, Any]:
        """``{"shape"`` (list of ``"sphere"``/``"rod"``), ``"radius", "length", "mass",
        "weight", "sigma", "cutoff"}``."""
    def gel_forces(self) -> _F64:
        """The gel's force on each body at the last force evaluation, (M, 2) ((M, 3) in
        3D; no rows before the first step)."""
    def friction_forces(self) -> _F64:
        """(M, 2) ((M, 3) in 3D)."""
    def held(self) -> npt.NDArray[np.bool_]: ...
    def clusters(self) -> _I64:
        """2D only."""
    def gaps(self) -> _F64:
        """2D only."""
    def energies(self) -> Dict[str, float]: ...

def analyze(run_dir: _Path, reference: Optional[_Path] = None, write: bool = False) -> Dict[str, Any]:
    """``cheerios analyze`` as a dict (``cheerios.analyze`` wraps it in ``Analysis``)."""

def verify_run(run_dir: _Path, names: Sequence[str]) -> None:
    """Checks files of a run folder against its seal (``checksums.json``); raises
    ``AnalysisError`` naming the first file changed since the run ended."""

def sweep_grid(
    scenario: Scenario,
    grid: Sequence[str],
    jobs: Optional[int] = None,
    out: Optional[_Path] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]:
    """The native half of ``cheerios.sweep``."""

def parse_grid(grid: Sequence[str]) -> List[Tuple[str, List[str]]]:
    """``["KEY=START:STOP:STEP", "KEY=V1,V2"]`` into ``[(key, [values])]``."""

def units(
    shear_modulus: float,
    thickness: float,
    radius: float,
    density: float,
    *,
    gel_density: float = 1000.0,
    g: float = 9.81,
    stiffness: Optional[float] = None,
    rho: Optional[float] = None,
    model_radius: float = 3.0,
    lattice: str = "triangular",
) -> Dict[str, Any]:
    """A physical gel and rods (SI) in the model's units, and the scales back, as a dict."""
