"""The Python front in 3D (``dimensions = 3``: spheres and rods on an FCC slab): the same
``Simulation`` with (N, 3) bead arrays and the ``body_*`` accessors; the arrays are the
library's (the slab's surface, the bodies where the scenario puts them, the quaternion
convention), stepping keeps time and momentum, a lone sphere sinks and comes to rest on the
gel's push; the 2D-only methods refuse a 3D simulation and the 3D-only ones a 2D one, naming
themselves; ``run`` observes and reports in 3D, ``run_folder`` writes the CLI's 3D run folder
(ASE reads its frames back as the simulation held them).

Small slabs (3,362 and 8,540 beads) so that every test takes well under a second of stepping.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cheerios
from conftest import run_cli

# A 20 x 5 x 20 slab, pinned walls, one sphere of R = 3 in its middle (3,362 beads).
LONE = """
dimensions = 3
name = "lone-sphere"

[gel]
width = 20.0
depth = 5.0
length = 20.0
walls = "pinned"

[[bodies]]
shape = "sphere"
radius = 3.0
"""

# engine_3d.rs's slab: a sphere and a rod at 30 degrees under Coulomb friction (8,540 beads).
PAIR = """
dimensions = 3
name = "sphere-and-rod"

[gel]
width = 30.0
depth = 8.0
length = 24.0
walls = "pinned"

[cylinders]
radius = 2.0

[friction]
model = "coulomb"

[[bodies]]
x = 9.0
z = 12.0

[[bodies]]
shape = "rod"
length = 4.0
angle = 30.0
x = 19.0
z = 12.0
"""


def load(tmp_path, text: str) -> cheerios.Scenario:
    f = tmp_path / "slab.toml"
    f.write_text(text)
    return cheerios.Scenario.load(f)


@pytest.fixture
def lone(tmp_path) -> cheerios.Simulation:
    return load(tmp_path, LONE).simulation()


@pytest.fixture
def pair(tmp_path) -> cheerios.Simulation:
    return cheerios.Simulation(load(tmp_path, PAIR))


def test_a_3d_simulation_has_3d_arrays(lone):
    assert lone.dimensions == 3 and lone.scenario.dimensions == 3
    n = lone.bead_count
    assert n == len(lone) == lone.lattice["beads"] == 3362
    for a in (lone.positions(), lone.velocities(), lone.reference_positions(), lone.mobilities()):
        assert a.shape == (n, 3) and a.dtype == np.float64
    assert lone.body_count == 1
    st = lone.body_states()
    assert set(st) == {"positions", "velocities", "omegas", "orientations"}
    assert st["positions"].shape == st["velocities"].shape == st["omegas"].shape == (1, 3)
    assert st["orientations"].shape == (1, 4)
    # No force evaluation yet: no rows rather than zeros that read as forces.
    assert lone.gel_forces().shape == lone.friction_forces().shape == (0, 3)
    assert lone.held().shape == (1,)
    assert "(3D)" in repr(lone) and "1 bodies" in repr(lone)


def test_the_arrays_are_the_library_slab_and_bodies(lone, pair):
    p = lone.positions()
    top = lone.lattice["top_y"]
    # The slab is built stress-free: as built, it is its own reference, bit for bit.
    assert np.array_equal(p, lone.reference_positions())
    assert lone.relaxation["steps"] == 0
    # The surface ids are the top layer: all at the lattice's top_y (exactly: the same floats).
    ids = lone.surface_ids()
    assert len(ids) > 0 and np.all(p[ids, 1] == top)
    assert np.all(p[np.setdiff1d(np.arange(len(p)), ids), 1] < top)
    # The dish holds the bottom layer in every component; the rest are 0 or 1 per component.
    bottom = p[:, 1] == p[:, 1].min()
    assert np.all(lone.mobilities()[bottom] == 0.0)
    assert set(np.unique(lone.mobilities())) == {0.0, 1.0}
    # The x-z extent is the slab's: 0..width, 0..length (less a part of a spacing).
    a = lone.lattice["spacing"]
    assert p[:, 0].min() == 0.0 and 20.0 - a < p[:, 0].max() <= 20.0
    assert p[:, 2].min() == 0.0 and 20.0 - a < p[:, 2].max() <= 20.0
    # The sphere starts at the slab's middle in x and z, 2R + 0.5 above the top layer
    # (README: height's default), at rest, unrotated.
    np.testing.assert_allclose(lone.body_positions()[0], [10.0, top + 6.5, 10.0], rtol=0, atol=1e-12)
    assert np.all(lone.body_velocities() == 0.0) and np.all(lone.body_omegas() == 0.0)
    assert np.array_equal(lone.body_orientations()[0], [1.0, 0.0, 0.0, 0.0])
    # The static properties, as the scenario sets them: weight rho g R^3 (sphere), rho g R^2
    # length (rod), at the defaults rho = 0.35, g = 9.81.
    b = pair.bodies()
    assert b["shape"] == ["sphere", "rod"]
    np.testing.assert_array_equal(b["radius"], [2.0, 2.0])
    np.testing.assert_array_equal(b["length"], [0.0, 4.0])
    np.testing.assert_allclose(b["weight"], [0.35 * 9.81 * 8.0, 0.35 * 9.81 * 4.0 * 4.0], rtol=1e-12)
    assert set(b) == {"shape", "radius", "length", "mass", "weight", "sigma", "cutoff"}


def test_orientations_are_unit_quaternions_w_x_y_z(pair):
    # The rod lies at 30 degrees from x towards z: a turn of -30 degrees about y, whose
    # quaternion is (w, x, y, z) = (cos 15, 0, -sin 15, 0). In another column order (x, y, z,
    # w) or sign this fails.
    q = pair.body_orientations()[1]
    h = math.radians(15.0)
    np.testing.assert_allclose(q, [math.cos(h), 0.0, -math.sin(h), 0.0], rtol=0, atol=1e-15)
    # The same quaternion turns the body's x axis onto the rod's axis (cos 30, 0, sin 30).
    w, x, y, z = q
    axis = [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)]
    np.testing.assert_allclose(axis, [math.cos(2 * h), 0.0, math.sin(2 * h)], atol=1e-15)
    pair.step(200)
    q = pair.body_orientations()
    # Rapier keeps its rotations normalised; 1e-12 is far above f64 rounding over 200 steps
    # (observed: exact to the last bit) and far below any real drift.
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, rtol=0, atol=1e-12)
    # ...and the test is not one of the identity: the rod has turned.
    assert np.abs(pair.body_omegas()[1]).max() > 1e-6
    assert np.abs(q[1] - [math.cos(h), 0.0, -math.sin(h), 0.0]).max() > 1e-8
    # The dict is the arrays.
    st = pair.body_states()
    assert np.array_equal(st["orientations"], q) and np.array_equal(st["omegas"], pair.body_omegas())
    assert pair.gel_forces().shape == pair.friction_forces().shape == (2, 3)


def test_stepping_advances_time_and_the_bodies_obey_newton(lone):
    dt = lone.dt
    assert 0 < dt < lone.dt_bound
    lone.step(7)
    assert lone.step_count == 7 and lone.time == pytest.approx(7 * dt, rel=1e-12)
    lone.step()
    assert lone.step_count == 8
    b = lone.bodies()
    m, weight = b["mass"][0], b["weight"][0]
    for _ in range(40):
        v0 = lone.body_velocities()[0]
        lone.step(1)
        v1 = lone.body_velocities()[0]
        # A lone body's only forces are the gel's, friction and its weight (no other body,
        # Rapier's gravity off): Rapier's step is v1 = v0 + dt F / m. The records hold the
        # forces of that step; rounding is ~1e-15 of the weight, 1e-10 leaves room and
        # catches any force missing or counted twice.
        f = lone.gel_forces()[0] + lone.friction_forces()[0] - np.array([0.0, weight, 0.0])
        np.testing.assert_allclose(m * (v1 - v0) / dt, f, rtol=0, atol=1e-10 * weight)
    assert lone.time == pytest.approx(48 * dt, rel=1e-12)


def test_a_lone_sphere_sinks_and_rests_on_the_gel_push(lone):
    top = lone.lattice["top_y"]
    weight = lone.bodies()["weight"][0]
    y = [lone.body_positions()[0, 1]]
    for _ in range(25):
        lone.step()
        y.append(lone.body_positions()[0, 1])
    # Released at rest under its weight, it moves down every step until the gel's push
    # exceeds its weight (observed after about 30 steps).
    assert np.all(np.diff(y) < 0), y
    lone.step(1000)
    p = lone.body_positions()[0]
    # At rest (t = 10.25: many damping times 1/zeta = 0.1) the gel holds the whole weight:
    # |v| and friction are then ~1e-10, so the gel's vertical push equals the weight to 1e-6.
    assert abs(lone.body_velocities()[0, 1]) < 1e-6
    assert lone.gel_forces()[0, 1] == pytest.approx(weight, rel=1e-6)
    # It sank from where it started but stays above the slab (the gel's wall keeps it out),
    # and where it rests the top layer is dented, the beads pushed down.
    assert top < p[1] < y[0]
    surface_y = lone.positions()[lone.surface_ids(), 1]
    assert surface_y.min() < top - 1e-3
    # kinetic_energy counts every component of the bead velocities (z too).
    v = lone.velocities()
    bead_mass = lone.scenario.resolved_dict()["gel"]["bead_mass"]
    assert lone.kinetic_energy == pytest.approx(0.5 * bead_mass * np.sum(v * v), rel=1e-12)
    assert np.sum(v[:, 2] ** 2) > 0
    assert set(lone.energies()) >= {"bond", "coupling"}


TWO_D_ONLY = [
    ("cylinder_positions", ()),
    ("cylinder_velocities", ()),
    ("cylinder_angles", ()),
    ("cylinder_omegas", ()),
    ("cylinder_states", ()),
    ("cylinders", ()),
    ("surface_profile", ()),
    ("gaps", ()),
    ("relax", ()),
]


@pytest.mark.parametrize("method,args", TWO_D_ONLY, ids=[m for m, _ in TWO_D_ONLY])
def test_2d_only_methods_refuse_a_3d_simulation(lone, method, args):
    with pytest.raises(ValueError, match=rf"Simulation\.{method} is 2D only.*dimensions = 3"):
        getattr(lone, method)(*args)


@pytest.mark.parametrize("attr", ["cylinder_count"])
def test_2d_only_properties_refuse_a_3d_simulation(lone, attr):
    with pytest.raises(ValueError, match=rf"Simulation\.{attr} is 2D only"):
        getattr(lone, attr)


def test_run_reports_and_observes_in_3d(pair):
    seen = []

    def record(obs):
        seen.append((obs.time, obs.positions.copy(), obs.orientations.copy(), obs.surface_z.size))

    report = pair.run(duration=2.0, interval=1.0, observer=record)
    assert [t for t, *_ in seen] == pytest.approx([0.0, 1.0, 2.0])
    # The observation is the simulation at that time: the last one is the state now.
    assert np.array_equal(seen[-1][1], pair.body_positions())
    assert np.array_equal(seen[-1][2], pair.body_orientations())
    assert seen[-1][3] == len(pair.surface_ids())
    assert report["final_x"] == pytest.approx(pair.body_positions()[:, 0].tolist(), abs=0)
    assert report["final_z"] == pytest.approx(pair.body_positions()[:, 2].tolist(), abs=0)
    assert pair.cluster_count == 2 and list(pair.clusters()) == [0, 1]


def test_a_3d_run_folder_is_the_cli_s_and_ase_reads_its_frames(tmp_path):
    ase_io = pytest.importorskip("ase.io")
    text = LONE + "\n[run]\nduration = 2.0\n[output]\ninterval = 1.0\nframes = true\nframe_interval = 1.0\n"
    scenario = load(tmp_path, text)
    sim = cheerios.Simulation(scenario)
    out = tmp_path / "run"
    assert sim.run_folder(out) == str(out)
    names = {p.name for p in out.iterdir()}
    assert {"bodies.csv", "surface.csv", "frames.xyz", "summary.json", "scenario.toml"} <= names
    assert "cylinders.csv" not in names
    frames = ase_io.read(out / "frames.xyz", index=":")
    assert len(frames) == 3, "frames at t = 0, 1, 2"
    last = frames[-1]
    n = sim.bead_count
    assert len(last) == n + 1
    assert list(last.get_chemical_symbols()[-1:]) == ["S"]
    # ASE reads back what the simulation held (written with shortest round-trip digits).
    assert np.array_equal(last.positions[:n], sim.positions())
    assert np.array_equal(last.positions[n], sim.body_positions()[0])
    assert np.array_equal(last.arrays["orientation"][n], np.roll(sim.body_orientations()[0], -1))
    assert last.cell.lengths()[0] == pytest.approx(20.0, abs=1.0)
    assert list(last.pbc) == [False, False, False]
    # The height field loads in one call and holds every top-layer bead at each output time.
    pandas = pytest.importorskip("pandas")
    heights = pandas.read_csv(out / "surface.csv")
    assert list(heights.columns) == ["t", "id", "x", "z", "y", "height"]
    assert heights.groupby("t").size().tolist() == [len(sim.surface_ids())] * 3
    # The slab is built stress-free and unloaded at t = 0: there the height field is zero, and
    # later a bead's height is its y less its t = 0 y (to rounding of one subtraction).
    start = heights[heights["t"] == 0].set_index("id")
    assert (start["height"] == 0).all()
    later = heights[heights["t"] == 2].set_index("id")
    assert np.allclose(later["height"], later["y"] - start["y"], rtol=0, atol=1e-12)
    bodies = pandas.read_csv(out / "bodies.csv")
    assert bodies["y"].iloc[-1] == sim.body_positions()[0, 1]


def test_run_read_run_and_analyze_in_3d(tmp_path, scenarios):
    """``cheerios.run`` of a 3D scenario is its folder read back: ``bodies`` is bodies.csv,
    ``height_field`` the last output time's top layer, whose deepest point lies under the
    sphere (the dent's minimum is within a bead spacing, 1, of its centre: the sphere sits
    over a hollow of the triangular top layer, a/sqrt 3 = 0.58 from its nearest beads); and
    ``analyze`` is the CLI's 3D analysis: the law it calls better has the smaller residual
    sum, and ``write=True`` writes that same analysis to analysis.json."""
    import json

    # sphere.toml's 40 x 40 slab: the rings outside the contact zone need room to be fitted.
    sets = ["run.duration=30", "output.interval=10"]
    run = cheerios.run(scenarios / "sphere.toml", tmp_path / "run", set=sets, progress=False)
    assert run.dimensions == 3 and run.cylinders.empty
    assert run.bodies.equals(pd_read(tmp_path / "run" / "bodies.csv"))
    assert run.times == [0.0, 10.0, 20.0, 30.0]
    field = run.height_field()
    assert field["t"] == 30.0 and len(field["x"]) == len(field["z"]) == len(field["height"])
    deepest = int(np.argmin(field["height"]))
    body = run.bodies_at().iloc[0]
    assert math.hypot(field["x"][deepest] - body["x"], field["z"][deepest] - body["z"]) < 1.0
    assert field["height"][deepest] < 0
    a = cheerios.analyze(run.dir, write=True)
    assert a.dimensions == 3 and a["bodies"] == 1 and a["shapes"] == ["sphere"]
    fits = {f["law"]: f["residual_sum"] for f in (a["radial"]["exponential"], a["radial"]["bessel_k0"])}
    assert a["radial"]["better"] == min(fits, key=fits.get)
    assert a.headline()["better"] == a["radial"]["better"]
    written = json.loads((run.dir / "analysis.json").read_text())
    assert written["radial"] == {k: v for k, v in a["radial"].items()}
    with pytest.raises(ValueError, match="height field"):
        cheerios.run(cheerios.Scenario.from_toml("[cylinders]\ncount = 1\n[run]\nduration = 1.0\n"), tmp_path / "2d", progress=False).height_field()


def test_analyze_sets_two_rods_against_the_rod_alone(tmp_path, scenarios):
    """``analyze(reference=...)`` of two rods takes a lone rod's run, as the CLI's
    ``--reference``: the rod that starts at the lone rod's pose (rods-turn.toml's second, id 1)
    is compared with it, at every output time after t = 0, and the neighbour's dent, laid at
    the first rod's pose, pushes the nearer end in: a negative torque, turning the heading up
    (the sign of bodies.csv's ty_field)."""
    sets = ["run.duration=20", "output.interval=5"]
    pair = cheerios.run(scenarios / "rods-turn.toml", tmp_path / "pair", set=sets, progress=False)
    alone = cheerios.run(scenarios / "rod-alone.toml", tmp_path / "alone", set=sets, progress=False)
    a = cheerios.analyze(pair.dir, reference=alone.dir)
    r = a["rods"]["alone"]
    assert r["id"] == 1 and len(r["headings"]) == 5 and len(r["predicted_torque"]) == 4
    assert [t for t, _ in r["predicted_torque"]] == [5.0, 10.0, 15.0, 20.0]
    assert r["predicted_mean_torque"] < 0
    # The shift is the mean torque over the lone rod's stiffness (whose sign a run of 20 time
    # units, inside the first swing, does not settle: the bundled runs' is positive).
    assert r["predicted_shift"] == pytest.approx(-r["predicted_mean_torque"] / r["stiffness"][0], rel=1e-12)
    assert cheerios.analyze(pair.dir)["rods"]["alone"] is None


def pd_read(path):
    pandas = pytest.importorskip("pandas")
    return pandas.read_csv(path)


THREE_D_ONLY = ["body_positions", "body_velocities", "body_omegas", "body_orientations", "body_states", "bodies"]


@pytest.mark.parametrize("method", THREE_D_ONLY)
def test_3d_only_methods_refuse_a_2d_simulation(method):
    sim = cheerios.Scenario.from_toml("[cylinders]\ncount = 1\n").simulation()
    with pytest.raises(ValueError, match=rf"Simulation\.{method} is 3D only.*2D"):
        getattr(sim, method)()


def test_a_2d_simulation_keeps_its_2d_arrays_and_gains_dimensions():
    sim = cheerios.Scenario.from_toml("[cylinders]\ncount = 2\ngap = 10.0\n").simulation()
    assert sim.dimensions == 2 and sim.scenario.dimensions == 2
    assert sim.body_count == sim.cylinder_count == 2
    n = sim.bead_count
    assert sim.positions().shape == sim.velocities().shape == sim.mobilities().shape == (n, 2)
    assert sim.gel_forces().shape == (0, 2)
    sim.step(3)
    assert sim.gel_forces().shape == sim.friction_forces().shape == (2, 2)
    assert sim.cylinder_positions().shape == (2, 2)
    assert "cylinders" in repr(sim) and "(3D)" not in repr(sim)


def test_the_raft_example_plots_the_height_field_of_its_run(tmp_path):
    """examples/python/raft.py --quick: its figures are PNG files, and what it prints is its
    run folder's (the outcome of summary.json, the final cluster sizes of the analysis)."""
    import subprocess
    import sys
    from pathlib import Path

    pytest.importorskip("matplotlib")
    script = Path(__file__).resolve().parents[2] / "examples" / "python" / "raft.py"
    done = subprocess.run([sys.executable, script, "--quick", "--out", tmp_path], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    for name in ("raft_height_field.png", "raft_clusters.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    run = cheerios.read_run(tmp_path / "raft")
    assert run.times[-1] == 10.0 and run.bodies["id"].nunique() == 12
    sizes = cheerios.analyze(run.dir)["clusters"]["final_sizes"]
    assert f"sizes {sizes}" in done.stdout
    assert done.stdout.startswith(str(run.summary["outcome"]))


def test_check_of_a_3d_scenario_reports_its_slab_bodies_and_bound(cli, tmp_path):
    """``Scenario.check()`` of a 3D scenario builds what ``cheerios check`` builds (the slab and
    its bodies) and reports its facts: the CLI's bead count and bound, printed to 5 decimals
    (so the bound agrees to 5e-6), the bodies, no cylinders; a 3D scenario the build refuses
    raises ``ScenarioError`` naming the field; 2D keeps its keys and says ``dimensions`` 2."""
    import re

    f = tmp_path / "lone.toml"
    f.write_text(LONE)
    info = cheerios.Scenario.load(f).check()
    assert info["dimensions"] == 3 and info["bodies"] == 1 and "cylinders" not in info
    assert info["beads"] == 3362 and info["dt"] == 0.01 and info["dt_bound"] > info["dt"]
    done = run_cli(cli, "check", f, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    m = re.search(r"ok: 3D, (\d+) beads, (\d+) bodies, dt = \S+ \(stability bound ([0-9.]+)\)", done.stderr)
    assert m, done.stderr
    assert (int(m[1]), int(m[2])) == (info["beads"], info["bodies"])
    assert abs(float(m[3]) - info["dt_bound"]) <= 5e-6
    # A time step above the bound: refused by the build, as cheerios check refuses it.
    with pytest.raises(cheerios.ScenarioError) as e:
        cheerios.Scenario.load(f, set=[f"run.dt={2 * info['dt_bound']}"]).check()
    assert any(field == "run.dt" for field, _ in e.value.problems), e.value.problems
    two = cheerios.Scenario.from_toml("[cylinders]\ncount = 1\n").check()
    assert two["dimensions"] == 2 and two["cylinders"] == 1 and "bodies" not in two
