"""The observer: called at every output interval with the state of that time; an exception
raised in it stops the run and propagates."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cheerios


@pytest.fixture(scope="module")
def pair(scenarios):
    return cheerios.Scenario.load(scenarios / "pair.toml", set=["run.duration=8", "output.interval=0.5"])


def test_the_observer_sees_every_output_interval(pair, tmp_path):
    seen = []
    r = cheerios.run(pair, tmp_path / "run", observer=seen.append)
    assert [o.time for o in seen] == r.times == [0.5 * k for k in range(17)]
    assert [o.step for o in seen] == [50 * k for k in range(17)]
    for o in seen:
        rows = r.cylinders[r.cylinders["t"] == o.time].sort_values("id")
        np.testing.assert_array_equal(o.positions, rows[["x", "y"]].to_numpy())
        np.testing.assert_array_equal(o.gel_forces, rows[["fx_gel", "fy_gel"]].to_numpy())
        np.testing.assert_array_equal(o.clusters, rows["cluster"].to_numpy())
        surface = r.surface_at(o.time)
        np.testing.assert_array_equal(o.surface_xi, surface["xi"].to_numpy())
        assert o.gaps.shape == (1,) and o.cluster_count == 2 and o.outcome == "running"
        assert o.positions.shape == o.velocities.shape == (2, 2) and set(o.energies) >= {"bond"}
    # In memory, at another interval.
    times = []
    pair.simulation().run(duration=2.0, interval=0.25, observer=lambda o: times.append(o.time))
    assert times == [0.25 * k for k in range(9)]


class Boom(Exception):
    pass


def test_an_exception_in_the_observer_stops_the_run_and_propagates(pair, tmp_path):
    def observer(o):
        if o.time >= 3.0:
            raise Boom(f"stop at {o.time}")

    sim = pair.simulation()
    with pytest.raises(Boom, match="stop at 3.0"):
        sim.run(observer=observer)
    assert sim.time == 3.0 and sim.step_count == 300
    sim.step(1)  # still usable
    # Into a run folder: it stops there too, and summary.json says why.
    with pytest.raises(Boom):
        cheerios.run(pair, tmp_path / "run", observer=observer)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "failed" and "Boom: stop at 3.0" in summary["error"]
    assert cheerios.read_run(tmp_path / "run").times[-1] == 3.0


def test_the_simulation_is_busy_inside_its_own_observer(pair):
    sim = pair.simulation()

    def observer(o):
        sim.positions()

    with pytest.raises(RuntimeError, match="busy"):
        sim.run(observer=observer)
    with pytest.raises(ValueError, match="callable"):
        sim.run(observer=42)
