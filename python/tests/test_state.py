"""The state as NumPy arrays: shapes, values against the run folder, and copies that outlive
the simulation and cannot change it."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest

import cheerios


@pytest.fixture(scope="module")
def pair(scenarios):
    return cheerios.Scenario.load(scenarios / "pair.toml", set=["run.duration=10"])


def test_the_papers_gel_has_4724_beads_and_every_array_its_shape(pair):
    sim = pair.simulation()
    n, m = 4724, 2
    assert sim.bead_count == len(sim) == n and sim.cylinder_count == m
    assert sim.lattice["beads"] == n and sim.lattice["kind"] == "triangular"
    for a in (sim.positions(), sim.velocities(), sim.reference_positions(), sim.mobilities()):
        assert a.shape == (n, 2) and a.dtype == np.float64
    x, xi = sim.surface_profile()
    ids = sim.surface_ids()
    assert x.shape == xi.shape == ids.shape and 90 < len(x) < 110
    assert np.all(np.diff(x) > 0)
    np.testing.assert_array_equal(sim.positions()[ids, 0], x)
    np.testing.assert_array_equal(xi, sim.positions()[ids, 1] - sim.reference_positions()[ids, 1])
    assert sim.cylinder_positions().shape == sim.cylinder_velocities().shape == (m, 2)
    assert sim.cylinder_angles().shape == sim.cylinder_omegas().shape == (m,)
    assert sim.gel_forces().shape == (0, 2)  # no force evaluated yet
    sim.step(1)
    assert sim.gel_forces().shape == sim.friction_forces().shape == (m, 2)
    assert sim.held().dtype == np.bool_ and sim.clusters().dtype == np.int64
    assert sim.gaps().shape == (1,) and sim.gaps()[0] == pytest.approx(10.0)
    c = sim.cylinders()
    assert set(c) == {"radius", "mass", "weight", "sigma", "cutoff"}
    np.testing.assert_allclose(c["weight"], 0.35 * 9.81 * 9.0)
    assert sim.time == 0.01 and sim.step_count == 1 and sim.dt == 0.01 and sim.dt_bound > sim.dt
    assert sim.outcome is None and sim.report is None
    assert sim.relaxation["converged"] in (True, False)


def test_cylinder_positions_equal_cylinders_csv_at_the_same_time(pair, tmp_path):
    r = cheerios.run(pair, tmp_path / "run")
    csv = r.cylinders
    sim = pair.simulation()
    for t in (3, 7, 10):
        sim.step(t * 100 - sim.step_count)
        assert sim.time == pytest.approx(t)
        rows = csv[csv["t"] == t].sort_values("id")
        np.testing.assert_array_equal(sim.cylinder_positions(), rows[["x", "y"]].to_numpy())
        np.testing.assert_array_equal(sim.cylinder_velocities(), rows[["vx", "vy"]].to_numpy())
        np.testing.assert_array_equal(sim.cylinder_angles(), rows["angle"].to_numpy())
    # After run() the forces are those of the final positions, as in the csv's last rows.
    sim = pair.simulation()
    report = sim.run()
    assert report["steps"] == 1000 and sim.outcome == report["outcome"] == "running"
    last = csv[csv["t"] == 10].sort_values("id")
    np.testing.assert_array_equal(sim.gel_forces(), last[["fx_gel", "fy_gel"]].to_numpy())
    np.testing.assert_array_equal(sim.clusters(), last["cluster"].to_numpy())
    surface = r.surface_at(10)
    x, xi = sim.surface_profile()
    np.testing.assert_array_equal(x, surface["x"].to_numpy())
    np.testing.assert_array_equal(xi, surface["xi"].to_numpy())


def test_arrays_outlive_the_simulation_and_writing_them_changes_nothing(pair):
    sim = pair.simulation()
    sim.step(20)
    pos, vel, cyl, (x, xi) = sim.positions(), sim.velocities(), sim.cylinder_positions(), sim.surface_profile()
    kept = [a.copy() for a in (pos, vel, cyl, x, xi)]
    for a in (pos, vel, cyl, x, xi):
        assert a.flags.owndata or a.base is not None
        assert a.flags.writeable  # a copy: the caller's to change
        a[...] = np.nan
    assert np.all(np.isfinite(sim.positions())) and np.all(np.isfinite(sim.cylinder_positions()))
    np.testing.assert_array_equal(sim.positions(), kept[0])
    # Stepping does not move arrays taken before.
    before = sim.positions()
    sim.step(10)
    assert not np.array_equal(before, sim.positions())
    np.testing.assert_array_equal(before, kept[0])
    # The simulation goes; the arrays stay.
    ref = weakref.ref(sim)
    fresh = sim.positions()
    del sim
    gc.collect()
    assert ref() is None
    assert fresh.shape == (4724, 2) and np.all(np.isfinite(fresh))
    assert float(fresh.sum()) == pytest.approx(float(fresh.sum()))


def test_energies_and_the_report(pair):
    sim = pair.simulation()
    sim.step(1)
    e = sim.energies()
    assert {"bond", "coupling"} <= set(e) and all(isinstance(v, float) for v in e.values())
    assert sim.kinetic_energy >= 0.0
    report = sim.run(duration=2.0, stop_when="never", interval=0.5)
    assert report["stopped_because"] == "duration" and report["steps"] == 200
    assert sim.time == pytest.approx(2.01)
    assert sim.report == report
    sim.run(until=3.0)
    assert sim.time == pytest.approx(3.0)
    with pytest.raises(ValueError, match="stop_when"):
        sim.run(duration=1.0, stop_when="sometimes")
    with pytest.raises(ValueError, match="not both"):
        sim.run(duration=1.0, until=5.0)
