"""A scenario built in Python and the same scenario run by the CLI write the same run folder,
byte for byte (summary.json's wall-clock fields aside); run folders read back as DataFrames."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import cheerios
from conftest import PAIR_SHORT, PAIR_SHORT_TOML, run_cli

WALL_CLOCK = ("wall_seconds", "steps_per_second", "bead_steps_per_second")


def without_wall_clock(text: str) -> str:
    return "".join(
        line for line in text.splitlines(keepends=True) if not any(f'"{k}":' in line for k in WALL_CLOCK)
    )


def assert_same_folder(a: Path, b: Path, frames: bool = False) -> None:
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    expected = {"scenario.toml", "cylinders.csv", "surface.csv", "summary.json", "checksums.json"}
    assert set(names) == expected | ({"frames.xyz"} if frames else set())
    for name in names:
        x, y = (a / name).read_bytes(), (b / name).read_bytes()
        if name == "summary.json":
            x, y = without_wall_clock(x.decode()).encode(), without_wall_clock(y.decode()).encode()
        if name == "checksums.json":
            # The seal digests summary.json as written, wall-clock fields included.
            x, y = (without_seal_of_summary(v) for v in (x, y))
        assert x == y, f"{name} differs between {a} and {b}"


def without_seal_of_summary(seal: bytes) -> bytes:
    v = json.loads(seal)
    v["files"] = [f for f in v["files"] if f["name"] != "summary.json"]
    return json.dumps(v).encode()


def test_an_edited_file_of_an_ended_run_is_refused_by_read_run(tmp_path):
    run = cheerios.run(cheerios.Scenario.from_dict(PAIR_SHORT), tmp_path / "run", progress=False)
    surface = run.dir / "surface.csv"
    text = surface.read_text()
    surface.write_text(text[:-2] + ("1" if text[-2] != "1" else "2") + "\n")
    with pytest.raises(cheerios.AnalysisError, match="surface.csv.*changed after the run ended"):
        cheerios.read_run(run.dir)
    assert len(cheerios.read_run(run.dir, verify=False).surface) == len(run.surface)


def test_dict_scenario_writes_the_cli_run_folder_byte_for_byte(tmp_path, cli):
    file = tmp_path / "pair-short.toml"
    file.write_text(PAIR_SHORT_TOML)
    o = run_cli(cli, "run", file, "--out", tmp_path / "cli", "--quiet", cwd=tmp_path)
    assert o.returncode == 0, o.stderr
    s = cheerios.Scenario.from_dict(PAIR_SHORT)
    r = cheerios.run(s, tmp_path / "py")
    assert r.dir == tmp_path / "py"
    assert_same_folder(tmp_path / "cli", tmp_path / "py", frames=True)


def test_load_with_overrides_matches_cli_set(tmp_path, cli, scenarios):
    sets = ["run.duration=12", "output.interval=3", "cylinders.gap=6"]
    args = [a for s in sets for a in ("--set", s)]
    o = run_cli(cli, "run", scenarios / "pair.toml", "--out", tmp_path / "cli", "--quiet", *args, cwd=tmp_path)
    assert o.returncode == 0, o.stderr
    sim = cheerios.Scenario.load(scenarios / "pair.toml", set=sets).simulation()
    assert sim.run_folder(tmp_path / "py") == str(tmp_path / "py")
    assert_same_folder(tmp_path / "cli", tmp_path / "py")


def test_run_folder_refuses_an_existing_folder_and_a_used_simulation(tmp_path, scenarios):
    s = cheerios.Scenario.load(scenarios / "pair.toml", set=["run.duration=1"])
    cheerios.run(s, tmp_path / "a")
    with pytest.raises(FileExistsError, match="--force"):
        cheerios.run(s, tmp_path / "a")
    cheerios.run(s, tmp_path / "a", force=True)
    sim = s.simulation()
    sim.step(3)
    with pytest.raises(RuntimeError, match="fresh simulation"):
        sim.run_folder(tmp_path / "b")


def test_read_run_gives_dataframes_and_the_summary(tmp_path, scenarios):
    r = cheerios.run(scenarios / "pair.toml", tmp_path / "run", set=["run.duration=5"])
    assert list(r.cylinders.columns[:8]) == ["t", "id", "x", "y", "angle", "vx", "vy", "omega"]
    assert list(r.surface.columns) == ["t", "x", "y", "xi"]
    assert r.times == [float(t) for t in range(6)]
    assert len(r.cylinders) == 2 * 6
    assert r.summary["status"] == "finished" and r.summary["steps"] == 500
    assert r.summary["lattice"]["beads"] == 4724
    assert isinstance(r.scenario, cheerios.Scenario) and r.scenario.name == "pair"
    assert len(r.surface_at()) == len(r.surface_at(0.0)) > 50
    assert r.frames is None
    again = cheerios.read_run(str(tmp_path / "run"))
    pd.testing.assert_frame_equal(again.cylinders, r.cylinders)
    with pytest.raises(FileNotFoundError):
        cheerios.read_run(tmp_path / "nothing")


def test_relax_writes_the_cli_relax_folder(tmp_path, cli, scenarios):
    sets = ["gel.width=40", "gel.depth=12", "cylinders.radius=2"]
    args = [a for s in sets for a in ("--set", s)]
    o = run_cli(
        cli, "relax", scenarios / "single.toml", "--out", tmp_path / "cli", "--tolerance", "1e-5", "--quiet", *args,
        cwd=tmp_path,
    )
    assert o.returncode == 0, o.stderr
    sim = cheerios.Scenario.load(scenarios / "single.toml", set=sets).simulation()
    report = sim.relax(1e-5, write=True, out=tmp_path / "py")
    assert report["converged"] and report["residual_force"] < 1e-5 and report["dir"] == str(tmp_path / "py")
    assert_same_folder(tmp_path / "cli", tmp_path / "py")
    # In memory: the equilibrium's state, read as arrays.
    other = cheerios.Scenario.load(scenarios / "single.toml", set=sets).simulation()
    assert other.relax(1e-5)["steps"] == report["steps"]
    np.testing.assert_array_equal(other.cylinder_positions(), sim.cylinder_positions())
    with pytest.raises(RuntimeError, match="fresh"):
        other.relax(write=True, out=tmp_path / "again")


def test_python_writes_the_cli_frames_gsd_byte_for_byte(tmp_path, cli, scenarios):
    sets = ["run.duration=6", "output.gsd=true", "output.gsd_interval=2", "output.gsd_particles=\"surface\""]
    args = [a for s in sets for a in ("--set", s)]
    o = run_cli(cli, "run", scenarios / "pair.toml", "--out", tmp_path / "cli", "--quiet", *args, cwd=tmp_path)
    assert o.returncode == 0, o.stderr
    r = cheerios.run(scenarios / "pair.toml", tmp_path / "py", set=sets, progress=False)
    assert (tmp_path / "cli" / "frames.gsd").read_bytes() == (tmp_path / "py" / "frames.gsd").read_bytes()
    f = r.gsd_frames()
    # The surface only: the top row's beads (one per column) and the two cylinders.
    assert len(f) == 4 and f.positions.shape[1] == len(r.surface_at(0.0)) + 2
