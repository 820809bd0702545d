"""cheerios: the elastic Cheerios effect, simulated, from Python.

Heavy rigid cylinders (Rapier bodies) sink into a bead-and-spring gel and the dents they make
pull their neighbours in. This package is the Python front of the ``cheerios`` Rust library:
the same engine as the ``cheerios`` command line, the same run folders, byte for byte.

- ``Scenario``: load a TOML file with ``--set``-style overrides, or build one from a dict;
  ``resolved()`` fills every default; bad input raises ``ScenarioError`` naming the fields.
- ``Simulation``: ``step(n)`` and ``run(...)`` with the GIL released (Ctrl-C raises
  ``KeyboardInterrupt``), the state as NumPy arrays (copies), an observer called at every
  output interval, ``run_folder(out)`` writing a run folder as ``cheerios run`` does.
- ``run(scenario, out)``: ``cheerios run`` in one call; ``read_run(dir)``: any run folder back
  as pandas DataFrames (cylinders.csv, surface.csv) and dicts (summary.json);
  ``read_run(dir).gsd_frames()`` (or ``read_gsd(path)``): frames.gsd as NumPy arrays.
- ``analyze(dir)``: ``cheerios analyze`` (Lc, A with standard errors, the window spread, the
  coalescence law, the cluster history) as a dict.
- ``sweep(scenario, grid)``: ``cheerios sweep`` (one run folder per point, in parallel),
  sweep.csv as a DataFrame.
- ``units(shear_modulus, thickness, radius, density)``: a physical gel and rods (SI) in the
  model's units (K, H, R, rho) and the scales that map its outputs back, as a dict.

See docs/python.md in the repository.
"""

from __future__ import annotations

from ._errors import AnalysisError, RunError, ScenarioError
from ._native import Observation, Scenario, Simulation, __version__, units
from .runs import Analysis, GsdFrames, Run, analyze, read_gsd, read_run, run, sweep

__all__ = [
    "Scenario",
    "Simulation",
    "Observation",
    "ScenarioError",
    "RunError",
    "AnalysisError",
    "Run",
    "Analysis",
    "run",
    "read_run",
    "read_gsd",
    "GsdFrames",
    "analyze",
    "sweep",
    "units",
    "__version__",
]
