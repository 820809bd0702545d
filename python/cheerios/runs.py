"""Run folders, analyses and sweeps: thin pure-Python helpers over the native module.

Everything that computes goes through the library (``cheerios._native``); this module only
reads files back with pandas and shapes arguments.
"""

from __future__ import annotations

import html
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import pandas as pd

from . import _native
from ._native import Observation, Scenario

PathLike = Union[str, "os.PathLike[str]"]
ScenarioLike = Union[Scenario, PathLike]

__all__ = ["Run", "Analysis", "GsdFrames", "run", "read_run", "read_gsd", "analyze", "sweep"]


def _scenario(scenario: ScenarioLike, set: Optional[Sequence[str]] = None) -> Scenario:
    """A Scenario from a Scenario or a path, with ``set`` overrides on top."""
    if isinstance(scenario, Scenario):
        return scenario.with_set(list(set)) if set else scenario
    return Scenario.load(os.fspath(scenario), set=list(set or []))


class Analysis(dict):
    """``cheerios analyze``'s result (analysis.json's content) as a dict, with shortcuts to
    the numbers most asked for. Keys: ``run``, ``cylinders``, ``final_time``, ``outcome``,
    ``outcome_time``, ``reference`` (the lone-cylinder profile: ``profile.fit`` with
    ``decay_length``, ``amplitude``, their ``*_se``, ``r_squared``; ``profile.window``,
    ``profile.window_sensitivity``), ``settling``, ``coalescence`` (two cylinders: the
    Fig. 2D law: ``fit``, ``predicted_slope``, ``slope_ratio``, ``slope_ratio_se``,
    ``slope_ratio_window_range``, ``series`` of (t, l, Y), ``contact_time``),
    ``depth_vs_gap``, ``clusters`` (the cluster history), ``notes``.

    A 3D run's analysis (docs/analysis-3d.md) has ``bodies``, ``shapes``, ``radial`` (a lone
    sphere: the rings, the ``exponential`` and ``bessel_k0`` fits, ``better``), ``pair`` (two
    spheres: depth against gap, the coalescence law), ``rods`` (two rods: the angle between
    their axes against time, the torques), ``clusters`` and ``notes``; ``headline()`` gives
    its own numbers."""

    @property
    def dimensions(self) -> int:
        """3 for a 3D run's analysis (it has ``shapes``), else 2."""
        return 3 if "shapes" in self else 2

    @property
    def fit(self) -> Dict[str, Any]:
        """The exponential fit of the lone-cylinder profile."""
        return self["reference"]["profile"]["fit"]

    @property
    def lc(self) -> float:
        """The decay length Lc of the surface profile."""
        return self.fit["decay_length"]

    @property
    def lc_se(self) -> float:
        """The standard error of Lc."""
        return self.fit["decay_length_se"]

    @property
    def amplitude(self) -> float:
        """The amplitude A of the surface profile's exponential."""
        return self.fit["amplitude"]

    @property
    def amplitude_se(self) -> float:
        """The standard error of A."""
        return self.fit["amplitude_se"]

    @property
    def lc_range(self) -> List[float]:
        """[smallest, largest] Lc over the other fit windows (the window spread)."""
        return self["reference"]["profile"]["window_sensitivity"]["decay_length_range"]

    @property
    def amplitude_range(self) -> List[float]:
        """[smallest, largest] A over the other fit windows."""
        return self["reference"]["profile"]["window_sensitivity"]["amplitude_range"]

    @property
    def coalescence(self) -> Optional[Dict[str, Any]]:
        """The Fig. 2D coalescence law of a two-cylinder run, or None."""
        return self.get("coalescence")

    def headline(self) -> Dict[str, Any]:
        """The numbers most asked for, flat: run, cylinders, outcome, final time, Lc and A
        with their standard errors, R^2, the fit window, the coalescence slope ratio (3D:
        ``_headline_3d``)."""
        if self.dimensions == 3:
            return self._headline_3d()
        fit = self.get("reference", {}).get("profile", {}).get("fit", {})
        window = self.get("reference", {}).get("profile", {}).get("window")
        law = self.get("coalescence") or {}
        return {
            "run": self.get("run"),
            "cylinders": self.get("cylinders"),
            "outcome": self.get("outcome"),
            "final_time": self.get("final_time"),
            "lc": fit.get("decay_length"),
            "lc_se": fit.get("decay_length_se"),
            "amplitude": fit.get("amplitude"),
            "amplitude_se": fit.get("amplitude_se"),
            "r_squared": fit.get("r_squared"),
            "window": window,
            "slope_ratio": law.get("slope_ratio"),
        }

    def _headline_3d(self) -> Dict[str, Any]:
        """run, bodies, outcome, final time; a lone sphere's better law and both lengths with
        their standard errors; two spheres' free-Lc law and whether it holds; two rods' angle
        range and mean rate."""
        radial = self.get("radial") or {}
        law = (self.get("pair") or {}).get("coalescence") or {}
        rods = self.get("rods") or {}
        fit = lambda name, key: (radial.get(name) or {}).get(key)  # noqa: E731
        return {
            "run": self.get("run"),
            "bodies": self.get("bodies"),
            "outcome": self.get("outcome"),
            "final_time": self.get("final_time"),
            "better": radial.get("better"),
            "exponential_length": fit("exponential", "length"),
            "exponential_length_se": fit("exponential", "length_se"),
            "bessel_k0_length": fit("bessel_k0", "length"),
            "bessel_k0_length_se": fit("bessel_k0", "length_se"),
            "pair_lc": (law.get("free") or {}).get("decay_length"),
            "pair_law_holds": law.get("holds"),
            "rod_angle_range": rods.get("angle_range"),
            "rod_mean_rate": rods.get("mean_rate"),
        }

    def to_pandas(self) -> pd.DataFrame:
        """``headline()`` as a one-row DataFrame (``pd.concat`` them across runs)."""
        return pd.DataFrame([self.headline()])

    def __repr__(self) -> str:
        # The whole dict runs to hundreds of thousands of characters (the profile, the series).
        h = self.headline()
        if self.dimensions == 3:
            shown = ", ".join(f"{k}={_num(v) if isinstance(v, float) else repr(v)}" for k, v in h.items() if v is not None)
            return f"Analysis({shown}; keys: {', '.join(self.keys())})"
        parts = [f"run={h['run']!r}", f"cylinders={h['cylinders']}", f"outcome={h['outcome']!r}"]
        if h["lc"] is not None:
            parts.append(f"Lc={_num(h['lc'])} ± {_num(h['lc_se'])}")
            parts.append(f"A={_num(h['amplitude'])} ± {_num(h['amplitude_se'])}")
        if h["slope_ratio"] is not None:
            parts.append(f"slope_ratio={_num(h['slope_ratio'])}")
        return f"Analysis({', '.join(parts)}; keys: {', '.join(self.keys())})"

    def _repr_html_(self) -> str:
        return _html_table("Analysis", self.headline())


def analyze(run_dir: PathLike, reference: Optional[PathLike] = None, write: bool = False) -> Analysis:
    """Measures a run folder as ``cheerios analyze RUN_DIR [--reference DIR]`` does.

    A many-cylinder run needs the lone-cylinder profile of its gel: from ``reference`` (a
    single-cylinder run folder) or, by default, a lone cylinder settled in-process. With
    ``write=True`` analysis.json and the figures are written into the folder as by the CLI
    (their paths under ``"figures"``). Raises ``AnalysisError`` naming the file at fault.
    """
    ref = None if reference is None else os.fspath(reference)
    return Analysis(_native.analyze(os.fspath(run_dir), ref, write))


def _num(v: Any) -> str:
    return "None" if v is None else f"{v:.4g}"


def _html_table(title: str, rows: Mapping[str, Any]) -> str:
    """A two-column HTML table for Jupyter."""
    body = "".join(
        f"<tr><th style='text-align:left'>{html.escape(str(k))}</th><td>{html.escape(_num(v) if isinstance(v, float) else str(v))}</td></tr>"
        for k, v in rows.items()
    )
    return f"<table><caption>{html.escape(title)}</caption>{body}</table>"


class _Progress:
    """Simulated time against the run's duration: a tqdm bar when tqdm is importable, else a
    line on stderr rewritten at most once a second; nothing when disabled."""

    def __init__(self, duration: float, desc: str, enabled: bool, unit: str = "t") -> None:
        self.duration, self.desc, self.bar, self.plain, self.unit = duration, desc, None, False, unit
        self.start = self.shown = time.monotonic()
        if not enabled or not duration > 0:
            return
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped]

            self.bar = tqdm(total=duration, desc=desc, unit=unit, unit_scale=unit == "t")
        except ImportError:
            self.plain = True

    def update(self, t: float) -> None:
        if self.bar is not None:
            self.bar.update(min(t, self.duration) - self.bar.n)
        elif self.plain and time.monotonic() - self.shown >= 1.0:
            self.shown = time.monotonic()
            self._line(t)

    def _line(self, t: float, end: str = "") -> None:
        elapsed = time.monotonic() - self.start
        frac = min(max(t / self.duration, 0.0), 1.0)
        eta = f", ETA {elapsed * (1 - frac) / frac:.0f} s" if 0 < frac < 1 else ""
        what = "t" if self.unit == "t" else f"{self.unit}s"
        sys.stderr.write(f"\r{self.desc}: {what} = {t:g} / {self.duration:g} ({100 * frac:.0f} %), {elapsed:.0f} s{eta}{end}")
        sys.stderr.flush()

    def close(self, t: Optional[float]) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.plain and t is not None:
            self._line(t, "\n")


@dataclass(repr=False)
class Run:
    """A run folder read back: its row files as DataFrames, ``summary.json`` as a dict,
    ``scenario.toml`` as a ``Scenario`` (None for files that are missing, as in a run that
    failed before writing them).

    ``bodies`` is the bodies' rows in either dimension: ``cylinders.csv`` in 2D,
    ``bodies.csv`` in 3D (positions x, y, z, the quaternion qw, qx, qy, qz, forces by term;
    README, "Output reference"). ``cylinders`` is ``cylinders.csv`` (empty in 3D).
    ``surface`` is ``surface.csv``: the top row's profile (x, y, xi) in 2D, the top layer's
    height field (x, z, y, height per bead) in 3D."""

    dir: Path
    summary: Optional[Dict[str, Any]]
    cylinders: pd.DataFrame
    surface: pd.DataFrame
    scenario: Optional[Scenario] = field(repr=False)
    bodies: pd.DataFrame = field(default_factory=pd.DataFrame, repr=False)
    dimensions: int = 2

    @property
    def frames(self) -> Optional[Path]:
        """``frames.xyz``, if the run wrote frames (``output.frames = true``)."""
        p = self.dir / "frames.xyz"
        return p if p.exists() else None

    @property
    def gsd(self) -> Optional[Path]:
        """``frames.gsd``, if the run wrote GSD frames (``output.gsd = true``)."""
        p = self.dir / "frames.gsd"
        return p if p.exists() else None

    def gsd_frames(self) -> "GsdFrames":
        """``frames.gsd`` read as NumPy arrays (a small reader of its own: the ``gsd``
        package is not needed). Raises ``FileNotFoundError`` when the run wrote none and
        ``ValueError`` naming the file when it is not a GSD file cheerios wrote."""
        if self.gsd is None:
            raise FileNotFoundError(f"{self.dir / 'frames.gsd'}: missing; run with --set output.gsd=true")
        _native.verify_run(os.fspath(self.dir), ["frames.gsd"])
        return read_gsd(self.gsd)

    @property
    def times(self) -> List[float]:
        """The output times (the ``t`` values of the bodies' rows)."""
        return sorted(self.bodies["t"].unique().tolist()) if "t" in self.bodies else []

    def surface_at(self, t: Optional[float] = None) -> pd.DataFrame:
        """surface.csv's rows at the output time nearest ``t`` (the last one by default)."""
        times = self.surface["t"].unique()
        if len(times) == 0:
            return self.surface
        pick = times.max() if t is None else times[abs(times - t).argmin()]
        return self.surface[self.surface["t"] == pick].reset_index(drop=True)

    def height_field(self, t: Optional[float] = None) -> Dict[str, Any]:
        """A 3D run's height field at the output time nearest ``t`` (the last by default), as
        NumPy arrays ready for ``matplotlib``'s ``tripcolor``/``tricontourf`` (the top layer is
        a triangular lattice, not a rectangular grid): ``x``, ``z``, ``height`` (one entry per
        top-layer bead, in id order) and ``t``. Raises ``ValueError`` on a 2D run."""
        if self.dimensions != 3:
            raise ValueError(f"{self.dir}: a 2D run has a surface profile (surface_at), not a height field")
        rows = self.surface_at(t).sort_values("id")
        return {
            "t": float(rows["t"].iloc[0]) if len(rows) else None,
            "x": rows["x"].to_numpy(),
            "z": rows["z"].to_numpy(),
            "height": rows["height"].to_numpy(),
        }

    def bodies_at(self, t: Optional[float] = None) -> pd.DataFrame:
        """The bodies' rows at the output time nearest ``t`` (the last one by default)."""
        times = self.bodies["t"].unique() if "t" in self.bodies else []
        if len(times) == 0:
            return self.bodies
        pick = times.max() if t is None else times[abs(times - t).argmin()]
        return self.bodies[self.bodies["t"] == pick].reset_index(drop=True)

    def analyze(self, reference: Optional[PathLike] = None, write: bool = False) -> Analysis:
        """``analyze(self.dir, reference, write)``."""
        return analyze(self.dir, reference, write)

    def headline(self) -> Dict[str, Any]:
        """dir, scenario, status, outcome, simulated time, steps, cylinders (3D: dimensions and
        bodies), outputs and whether frames.xyz exists (from summary.json and the bodies' rows)."""
        summary = self.summary or {}
        return {
            "dir": str(self.dir),
            "scenario": summary.get("scenario"),
            "status": summary.get("status"),
            "outcome": summary.get("outcome"),
            "simulated_time": summary.get("simulated_time"),
            "steps": summary.get("steps"),
            # 2D keeps its key ("cylinders"); a 3D run says so and counts its bodies.
            **({"dimensions": 3} if self.dimensions == 3 else {}),
            "bodies" if self.dimensions == 3 else "cylinders": int(self.bodies["id"].nunique()) if "id" in self.bodies else None,
            "outputs": int(self.bodies["t"].nunique()) if "t" in self.bodies else 0,
            "frames": self.frames is not None,
        }

    def __repr__(self) -> str:
        # The dataclass default would print both DataFrames and the whole summary.
        h = self.headline()
        shown = ", ".join(f"{k}={v!r}" for k, v in h.items() if k != "dir" and v is not None)
        return f"Run({h['dir']!r}, {shown})"

    def _repr_html_(self) -> str:
        return _html_table("Run", self.headline())


@dataclass(repr=False)
class GsdFrames:
    """The frames of a ``frames.gsd``: ``step`` and ``time`` (F,), ``positions`` (F, N, 2) in
    the model's coordinates (the file's float32, box-centred values plus ``origin``, so to
    about 1e-7 relative), ``types`` (the names), ``typeid`` and ``diameter`` (N,), ``box``
    (the box's width and height)."""

    step: Any
    time: Any
    positions: Any
    types: List[str]
    typeid: Any
    diameter: Any
    box: Any
    origin: Any

    def __len__(self) -> int:
        return len(self.step)

    def __repr__(self) -> str:
        f, n = self.positions.shape[:2]
        return f"GsdFrames({f} frames of {n} particles, types {self.types})"


_GSD_TYPES = {1: "u1", 2: "u2", 3: "u4", 4: "u8", 5: "i1", 6: "i2", 7: "i4", 8: "i8", 9: "f4", 10: "f8", 11: "S1"}


def _gsd_chunks(path: Path) -> tuple:
    """The raw bytes, the name list and the index (frame, N, location, M, id, type) of a GSD
    2.0 file (the layout of ``gsd/gsd.c``)."""
    import numpy as np

    data = path.read_bytes()
    bad = lambda why: ValueError(f"{path}: {why}")  # noqa: E731
    if len(data) < 256 or int.from_bytes(data[0:8], "little") != 0x65DF65DF65DF65DF:
        raise bad("not a GSD file (no GSD magic number)")
    index_at, index_n, names_at, names_n = (int.from_bytes(data[8 * i : 8 * i + 8], "little") for i in range(1, 5))
    if (int.from_bytes(data[44:48], "little") >> 16) != 2:
        raise bad("not a GSD 2.x file")
    if index_at + 32 * index_n > len(data) or names_at + 64 * names_n > len(data):
        raise bad("its index or name list lies outside the file (cut short?)")
    names = data[names_at : names_at + 64 * names_n].split(b"\0")
    listed = [n.decode() for n in names[: names.index(b"")]] if b"" in names else []
    dtype = np.dtype([("frame", "<u8"), ("N", "<u8"), ("location", "<i8"), ("M", "<u4"), ("id", "<u2"), ("type", "u1"), ("flags", "u1")])
    index = np.frombuffer(data, dtype=dtype, count=index_n, offset=index_at)
    return data, listed, index[index["location"] != 0]


def read_gsd(path: PathLike) -> GsdFrames:
    """Reads a ``frames.gsd`` cheerios wrote into NumPy arrays (see ``GsdFrames``)."""
    import numpy as np

    p = Path(path)
    data, names, index = _gsd_chunks(p)
    frames = int(index["frame"].max()) + 1 if len(index) else 0

    def chunk(name: str, frame: int) -> Any:
        if name not in names:
            raise ValueError(f"{p}: no chunk {name!r}")
        i = names.index(name)
        for f in (frame, 0):  # a chunk missing from a frame is frame 0's (HOOMD schema)
            hit = index[(index["frame"] == f) & (index["id"] == i)]
            if len(hit):
                e = hit[0]
                dt = np.dtype("<" + _GSD_TYPES[int(e["type"])])
                a = np.frombuffer(data, dtype=dt, count=int(e["N"]) * int(e["M"]), offset=int(e["location"]))
                return a.reshape(int(e["N"]), int(e["M"])) if e["M"] > 1 else a
        raise ValueError(f"{p}: no chunk {name!r} in frame {frame} or frame 0")

    origin = chunk("log/cheerios/origin", 0).astype(float)
    types_raw = chunk("particles/types", 0)
    return GsdFrames(
        step=np.array([int(chunk("configuration/step", f)[0]) for f in range(frames)], dtype=np.uint64),
        time=np.array([float(chunk("log/cheerios/time", f)[0]) for f in range(frames)]),
        positions=np.stack([chunk("particles/position", f)[:, :2].astype(float) + origin for f in range(frames)])
        if frames
        else np.zeros((0, 0, 2)),
        types=[bytes(r).rstrip(b"\0").decode() for r in types_raw.astype(np.uint8)],
        typeid=chunk("particles/typeid", 0).copy(),
        diameter=chunk("particles/diameter", 0).astype(float),
        box=chunk("configuration/box", 0)[:2].astype(float),
        origin=origin,
    )


def read_run(path: PathLike, verify: bool = True) -> Run:
    """Reads any run folder (from ``cheerios run``, ``sweep``, ``relax`` or ``run``).

    A run that has ended is sealed (``checksums.json``: each file's size and digest); with
    ``verify`` (the default) the files read are checked against it first, and a file changed
    since raises ``AnalysisError`` naming it. ``verify=False`` reads edited files as they are."""
    d = Path(path)
    if not d.is_dir():
        raise FileNotFoundError(f"{d}: no such run folder")
    scenario_path = d / "scenario.toml"
    scenario = Scenario.load(os.fspath(scenario_path)) if scenario_path.exists() else None
    dimensions = scenario.dimensions if scenario is not None else 2
    rows = "bodies.csv" if dimensions == 3 else "cylinders.csv"
    if verify:
        _native.verify_run(os.fspath(d), [rows, "surface.csv", "summary.json", "scenario.toml"])

    def csv(name: str) -> pd.DataFrame:
        p = d / name
        return pd.read_csv(p) if p.exists() and p.stat().st_size > 0 else pd.DataFrame()

    summary_path = d / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else None
    bodies = csv(rows)
    cylinders = bodies if dimensions == 2 else pd.DataFrame()
    return Run(d, summary, cylinders, csv("surface.csv"), scenario, bodies, dimensions)


def run(
    scenario: ScenarioLike,
    out: Optional[PathLike] = None,
    *,
    force: bool = False,
    observer: Optional[Callable[[Observation], Any]] = None,
    set: Optional[Sequence[str]] = None,
    progress: bool = True,
) -> Run:
    """``cheerios run FILE [--out DIR] [--force] [--set ...]`` in one call: builds the
    simulation, writes its run folder (the same bytes as the CLI) and reads it back.

    ``scenario`` is a ``Scenario`` or a path; ``out`` defaults to ``runs/<name>/`` (or
    ``runs/<name>-2/``, ...). ``observer(observation)`` is called at every output interval.
    ``progress`` shows the simulated time at each output (a tqdm bar when tqdm is installed,
    a line on stderr otherwise); ``progress=False`` is silent.
    """
    s = _scenario(scenario, set)
    sim = s.simulation()
    duration = float(s.resolved_dict().get("run", {}).get("duration", 0.0))
    bar = _Progress(duration, s.name, progress)
    seen: List[float] = []

    def watch(obs: Observation) -> Any:
        seen[:] = [obs.time]
        bar.update(obs.time)
        return None if observer is None else observer(obs)

    try:
        folder = sim.run_folder(None if out is None else os.fspath(out), force=force, observer=watch)
    finally:
        bar.close(seen[0] if seen else None)
    return read_run(folder)


def _axis(key: str, values: Union[str, Sequence[Any]]) -> str:
    if isinstance(values, str):
        return f"{key}={values}"

    def literal(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        return repr(v) if isinstance(v, float) else str(v)

    return f"{key}=" + ",".join(literal(v) for v in values)


def sweep(
    scenario: ScenarioLike,
    grid: Union[Mapping[str, Union[str, Sequence[Any]]], Sequence[str]],
    *,
    set: Optional[Sequence[str]] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    progress: bool = True,
) -> pd.DataFrame:
    """``cheerios sweep FILE --grid ... [--jobs N] [--out DIR]``: one run folder per grid
    point (``jobs`` at a time, by default one per core; the results do not depend on
    it), resumed if stopped, then sweep.csv and its figure in the sweep folder (default
    ``sweeps/<name>/``).

    ``grid`` maps each key to ``"START:STOP:STEP"`` (inclusive), ``"V1,V2,..."`` or a list of
    values, e.g. ``{"cylinders.gap": "4:12:2", "friction.model": ["viscous", "coulomb"]}``;
    or is a list of ``"KEY=VALUES"`` strings, as ``--grid`` takes them. The first axis varies
    slowest. Returns sweep.csv as a DataFrame; ``df.attrs`` holds ``dir``, ``csv``,
    ``figure`` and how many points ran, were kept from before, and failed. ``progress``
    shows the points done (a tqdm bar when tqdm is installed, a line on stderr otherwise,
    updated after each batch of ``jobs`` runs); ``progress=False`` is silent.
    """
    specs = [_axis(k, v) for k, v in grid.items()] if isinstance(grid, Mapping) else list(grid)
    bars: List[_Progress] = []
    done: List[int] = []

    def tick(n: int, total: int) -> None:
        if not bars:
            bars.append(_Progress(float(total), "sweep", progress, unit="point"))
        done[:] = [n]
        bars[0].update(float(n))

    out_path = None if out is None else os.fspath(out)
    try:
        res = _native.sweep_grid(_scenario(scenario, set), specs, jobs, out_path, tick)
    finally:
        if bars:
            bars[0].close(float(done[0]) if done else None)
    df = pd.read_csv(res["csv"], keep_default_na=False, na_values=[""])
    df.attrs.update(res)
    return df
