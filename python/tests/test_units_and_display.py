"""The unit map from Python against `cheerios units --json`, the progress display of
`cheerios.run`, and the short reprs of `Analysis` and `Run`."""

from __future__ import annotations

import json

import pytest

import cheerios
from conftest import PAIR_SHORT, run_cli

# The paper's gel (mu = 18 Pa) under 3/16-inch aluminium rods, on a 1 cm layer.
PAPER = dict(shear_modulus=18.0, thickness=0.01, radius=3 / 16 * 0.0254 / 2, density=2800.0)


def test_units_returns_the_cli_map(cli, tmp_path):
    got = cheerios.units(**PAPER)
    out = run_cli(
        cli, "units", "--shear-modulus", "18", "--thickness", "0.01", "--radius", repr(PAPER["radius"]),
        "--density", "2800", "--json", cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    assert got == json.loads(out.stdout)
    # K fixed at 2000: the lattice's shear modulus sqrt3/4 phi''(r0), and the load number
    # (weight per length / mu R) the same on both sides of the map.
    assert got["stiffness"] == 2000.0 and 847.0 < got["moduli"]["shear"] < 848.0
    model_load = got["rho"] * 9.81 * 3.0**2 / (got["moduli"]["shear"] * 3.0)
    assert model_load == pytest.approx(got["load_number"], rel=1e-12)
    assert got["length_scale"] * got["depth"] == pytest.approx(0.01, rel=1e-12)
    assert any("own weight" in w for w in got["warnings"])
    soft = cheerios.units(**PAPER, rho=0.35)
    assert 100 < soft["stiffness"] < 150 and soft["rho"] == pytest.approx(0.35, rel=1e-9)


def test_units_names_bad_arguments(cli, tmp_path):
    with pytest.raises(ValueError, match="thickness"):
        cheerios.units(**{**PAPER, "thickness": -1.0})
    with pytest.raises(ValueError, match="lattice"):
        cheerios.units(**PAPER, lattice="hexagonal")
    with pytest.raises(ValueError, match="not both"):
        cheerios.units(**PAPER, stiffness=500.0, rho=0.35)
    out = run_cli(cli, "units", "--shear-modulus", "0", "--thickness", "0.01", "--radius", "0.002",
                  "--density", "2800", cwd=tmp_path)
    assert out.returncode == 2 and "shear-modulus" in out.stderr


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    s = cheerios.Scenario.from_dict({**PAIR_SHORT, "run": {"duration": 5.0}})
    return cheerios.run(s, tmp_path_factory.mktemp("short") / "run", progress=False)


def test_progress_shows_the_simulated_time_and_is_silent_when_off(tmp_path, capsys, monkeypatch):
    # Without tqdm: the plain line, written at least once at the end (the run is shorter than
    # the line's one-second throttle).
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    s = cheerios.Scenario.from_dict({**PAIR_SHORT, "run": {"duration": 2.0}})
    cheerios.run(s, tmp_path / "a")
    err = capsys.readouterr().err
    assert "pair-short: t = 2 / 2 (100 %)" in err, err
    cheerios.run(s, tmp_path / "b", progress=False)
    assert capsys.readouterr().err == ""


def test_run_and_analysis_have_short_reprs(short_run):
    r = repr(short_run)
    assert len(r) < 400 and "status='finished'" in r and "cylinders=2" in r, r
    assert "<table>" in short_run._repr_html_()
    a = short_run.analyze()
    text = repr(a)
    assert len(text) < 600 and "Lc=" in text and "cylinders=2" in text, text
    assert len(str(dict(a))) > 10 * len(text)  # what it replaces
    assert "<table>" in a._repr_html_() and "lc" in a._repr_html_()
    df = a.to_pandas()
    assert df.shape[0] == 1 and df.loc[0, "lc"] == a.lc


def test_scenario_displays_as_a_small_table():
    s = cheerios.Scenario.from_dict({**PAIR_SHORT, "description": "a <b> & c"}).with_set(["run.duration=3"])
    page = s._repr_html_()
    assert "<td>pair-short</td>" in page and "a &lt;b&gt; &amp; c" in page and "run.duration=3" in page
    assert len(repr(s)) < 200
