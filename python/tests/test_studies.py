"""Scenarios resolved as `cheerios check` prints them, `analyze` as `cheerios analyze`
computes it, and sweeps as `cheerios sweep` writes them."""

from __future__ import annotations

import json

import pytest

import cheerios
from conftest import PAIR_SHORT, run_cli


def test_resolved_is_what_cheerios_check_prints(cli, scenarios, tmp_path):
    o = run_cli(cli, "check", scenarios / "pair.toml", "--set", "gel.stiffness=1500", cwd=tmp_path)
    assert o.returncode == 0, o.stderr
    s = cheerios.Scenario.load(scenarios / "pair.toml", set=["gel.stiffness=1500"])
    assert s.resolved() == o.stdout
    d = s.resolved_dict()
    assert d["gel"]["stiffness"] == 1500.0 and len(d["cylinders"]["list"]) == 2
    assert d["gel"]["lattice"] == "triangular" and d["run"]["cluster_gap"] == 0.05
    # A resolved dict is a scenario again, the same one.
    again = cheerios.Scenario.from_dict(d)
    assert again.resolved() == s.resolved()
    assert s.with_set(["gel.stiffness=2000"]).resolved() == cheerios.Scenario.load(scenarios / "pair.toml").resolved()
    assert s.overrides == ["gel.stiffness=1500"] and s.name == "pair" and s.cylinder_count == 2
    assert s.to_dict()["cylinders"]["count"] == 2
    info = s.check()
    assert info["beads"] == 4724 and info["cylinders"] == 2 and info["dt_bound"] > info["dt"]


def test_analyze_gives_the_cli_analysis(cli, scenarios, tmp_path):
    run = cheerios.run(scenarios / "single.toml", tmp_path / "single", set=["run.duration=60"])
    a = run.analyze()
    assert isinstance(a, cheerios.Analysis) and isinstance(a, dict)
    assert a["cylinders"] == 1 and a["final_time"] == 60.0
    assert 1.0 < a.lc < 30.0 and 0 < a.lc_se < a.lc
    assert a.amplitude > 0 and 0 < a.amplitude_se < a.amplitude
    assert a.lc_range[0] <= a.lc <= a.lc_range[1]
    assert a.amplitude_range[0] <= a.amplitude <= a.amplitude_range[1]
    assert a.coalescence is None
    o = run_cli(cli, "analyze", run.dir, "--quiet", cwd=tmp_path)
    assert o.returncode == 0, o.stderr
    assert json.loads((run.dir / "analysis.json").read_text()) == dict(a)
    written = cheerios.analyze(run.dir, write=True)
    assert written.pop("figures") and dict(written) == dict(a)
    with pytest.raises(cheerios.AnalysisError) as info:
        cheerios.analyze(tmp_path / "nothing-here")
    assert "nothing-here" in str(info.value) and info.value.file


def test_analyze_a_pair_with_its_reference(scenarios, tmp_path):
    single = cheerios.run(scenarios / "single.toml", tmp_path / "single", set=["run.duration=60"])
    pair = cheerios.run(scenarios / "pair.toml", tmp_path / "pair", set=["run.duration=60", "cylinders.gap=4"])
    a = cheerios.analyze(pair.dir, reference=single.dir)
    assert a["cylinders"] == 2 and a["reference"]["source"] == str(single.dir)
    law = a.coalescence
    assert law is not None and {"slope_ratio", "slope_ratio_se", "predicted_slope", "series"} <= set(law)
    assert a["clusters"] is not None


def test_a_sweep_writes_the_cli_sweep_csv(cli, tmp_path):
    s = cheerios.Scenario.from_dict({**PAIR_SHORT, "output": {"interval": 5.0}}, set=["run.duration=10"])
    df = cheerios.sweep(s, {"cylinders.gap": [8.0, 10.0], "cylinders.density": "0.3,0.35"}, jobs=2, out=tmp_path / "py")
    assert len(df) == 4 and list(df.columns[:3]) == ["point", "cylinders.gap", "cylinders.density"]
    assert (df["status"] == "finished").all() and (df["outcome"] == "running").all()
    assert df.attrs["ran"] == 4 and df.attrs["failed"] == 0 and df.attrs["figure"].endswith("sweep.png")
    assert df["cylinders.gap"].tolist() == [8.0, 8.0, 10.0, 10.0]
    # Resumed: nothing runs again.
    again = cheerios.sweep(s, {"cylinders.gap": [8.0, 10.0], "cylinders.density": "0.3,0.35"}, out=tmp_path / "py")
    assert again.attrs["skipped"] == 4 and again.attrs["ran"] == 0
    assert again.astype(str).values.tolist() == df.astype(str).values.tolist()
    # The CLI on the same file and grid writes the same sweep.csv.
    base = tmp_path / "py" / "pair-short.toml"
    o = run_cli(
        cli, "sweep", base, "--set", "name=\"pair-short\"", "--set", "run.duration=10",
        "--grid", "cylinders.gap=8.0,10.0", "--grid", "cylinders.density=0.3,0.35",
        "--jobs", "2", "--out", tmp_path / "cli", "--quiet", cwd=tmp_path,
    )
    assert o.returncode == 0, o.stderr
    assert (tmp_path / "cli" / "sweep.csv").read_bytes() == (tmp_path / "py" / "sweep.csv").read_bytes()
    with pytest.raises(cheerios.ScenarioError):
        cheerios.sweep(s, ["cylinders.gap=1:0:1"], out=tmp_path / "bad")


def test_a_sweep_shows_its_progress_unless_told_not_to(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError("no tqdm here")
        return real_import(name, *args, **kwargs)

    # Without tqdm: the plain line on stderr, ending at every point done.
    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    s = cheerios.Scenario.from_dict({**PAIR_SHORT, "output": {"interval": 5.0}}, set=["run.duration=2"])
    cheerios.sweep(s, {"cylinders.gap": [8.0, 10.0]}, out=tmp_path / "shown")
    err = capsys.readouterr().err
    assert "sweep: points = 2 / 2 (100 %)" in err, err
    cheerios.sweep(s, {"cylinders.gap": [8.0, 10.0]}, out=tmp_path / "quiet", progress=False)
    assert capsys.readouterr().err == ""
