"""Bad input raises ScenarioError naming the file and the field, never a crash: the CLI's
bad-input corpus (tests/cli.rs, broken_scenarios_exit_2_naming_the_field), and dicts."""

from __future__ import annotations

import pytest

import cheerios

# (what is broken, file text, --set overrides, words the message must contain, the field)
CORPUS = [
    ("syntax error", "[gel\nstiffness = 1", [], ["not valid TOML", "line 1"], None),
    ("unknown key", "[gel]\nstifness = 500.0", [], ["stifness", "unknown field"], "gel.stifness"),
    ("unknown table", "[gle]\nstiffness = 500.0", [], ["gle"], "gle"),
    ("wrong type", '[gel]\nstiffness = "soft"', [], ["gel.stiffness", "invalid type"], "gel.stiffness"),
    ("negative stiffness", "[gel]\nstiffness = -5.0\n[cylinders]\ncount = 1", [], ["gel.stiffness", "> 0"], "gel.stiffness"),
    ("too soft to hold", "[gel]\nstiffness = 50.0\n[cylinders]\ncount = 1", [], ["gel.stiffness", "collapse"], "gel.stiffness"),
    ("zero radius", "[cylinders]\ncount = 1\nradius = 0.0", [], ["cylinders.radius", "> 0"], "cylinders.radius"),
    ("nan", "[cylinders]\ncount = 1\nradius = nan", [], ["cylinders.radius", "finite"], "cylinders.radius"),
    ("overlapping", "[[cylinders.list]]\nx = 40.0\n[[cylinders.list]]\nx = 44.0", [], ["cylinders.list[1].x", "overlap"], "cylinders.list[1].x"),
    ("negative gap overlaps", "[cylinders]\ncount = 2\ngap = -1.0", [], ["cylinders.gap", "overlap"], "cylinders.gap"),
    ("outside the gel", "[[cylinders.list]]\nx = 99.0", [], ["cylinders.list[0].x", "outside the gel"], "cylinders.list[0].x"),
    ("row wider than the gel", "[cylinders]\ncount = 9\ngap = 10.0", [], ["cylinders.gap", "outside"], "cylinders.gap"),
    ("unstable dt", "[cylinders]\ncount = 1\n[run]\ndt = 0.05", [], ["run.dt", "stability bound", "{bound}"], "run.dt"),
    ("unstable drag", "[cylinders]\ncount = 1\n[friction]\nzeta = 300.0", [], ["run.dt", "zeta"], "friction.zeta"),
    ("too heavy for dt", "[cylinders]\ncount = 1\nweight = 1e7", [], ["run.dt", "stability bound"], "run.dt"),
    ("empty cylinder list", "[gel]\nstiffness = 500.0", [], ["cylinders.count", "no cylinders"], "cylinders.count"),
    ("bad model name", '[cylinders]\ncount = 1\ncontact = "sticky"', [], ["cylinders.contact", "sticky"], "cylinders.contact"),
    ("bad --set key", "[cylinders]\ncount = 1", ["gel.stifness=3"], ["stifness", "unknown field"], "gel.stifness"),
    ("bad --set value", "[cylinders]\ncount = 1", ["run.dt=fast"], ["run.dt", "invalid type"], "run.dt"),
    ("--set without =", "[cylinders]\ncount = 1", ["run.dt"], ["KEY=VALUE"], None),
]


@pytest.mark.parametrize("what,body,sets,words,field", CORPUS, ids=[c[0] for c in CORPUS])
def test_the_cli_bad_input_corpus_raises_scenario_error(tmp_path, what, body, sets, words, field):
    file = tmp_path / "case.toml"
    file.write_text(body)
    # Refused at load (schema, ranges, geometry), at check (lattice, time step) or at the
    # build (the same checks as `cheerios run`); never with another exception.
    with pytest.raises(cheerios.ScenarioError) as info:
        s = cheerios.Scenario.load(file, set=sets)
        s.check()
        s.simulation()
    e = info.value
    assert isinstance(e, ValueError)
    msg = str(e)
    assert "case.toml" in msg and e.file == str(file), msg
    for w in words:
        if w == "{bound}":
            # The bound the message must quote, computed by the engine at a stable dt.
            stable = cheerios.Scenario.from_toml("[cylinders]\ncount = 1").simulation()
            w = f"{stable.dt_bound:.4f}"
        assert w in msg, f"{what}: the message lacks {w!r}\n{msg}"
    if field is not None:
        assert field in e.fields, f"{what}: {e.problems}"
    assert all(isinstance(m, str) and m for _, m in e.problems)
    # The same text given in Python is refused the same way, naming its origin.
    with pytest.raises(cheerios.ScenarioError) as again:
        s = cheerios.Scenario.from_toml(body, set=sets, origin="inline.toml")
        s.check()
        s.simulation()
    assert "inline.toml" in str(again.value) and again.value.file == "inline.toml"
    assert again.value.kind == e.kind and again.value.fields == e.fields


def test_dicts_are_checked_field_by_field():
    with pytest.raises(cheerios.ScenarioError) as info:
        cheerios.Scenario.from_dict({"gel": {"stiffness": -5.0, "damping": -1}, "cylinders": {"count": 1}})
    e = info.value
    assert e.file == "<dict>" and e.kind == "invalid"
    assert set(e.fields) == {"gel.stiffness", "gel.damping"}
    with pytest.raises(cheerios.ScenarioError) as info:
        cheerios.Scenario.from_dict({"cylinders": {"count": 1, "radius": object()}})
    assert info.value.fields == ["cylinders.radius"]
    with pytest.raises(cheerios.ScenarioError) as info:
        cheerios.Scenario.from_dict({"cylinders": {"list": [{"x": 40.0}, {"x": 44.0}]}})
    assert info.value.fields == ["cylinders.list[1].x"]
    with pytest.raises(cheerios.ScenarioError, match="keys must be strings"):
        cheerios.Scenario.from_dict({"gel": {1: 2}})
    # None leaves a key at its default; numpy numbers are numbers.
    import numpy as np

    s = cheerios.Scenario.from_dict({"cylinders": {"count": np.int64(1), "radius": np.float64(2.5), "weight": None}})
    assert s.resolved_dict()["cylinders"]["list"][0]["radius"] == 2.5


def test_missing_file_and_bad_overrides(tmp_path):
    with pytest.raises(cheerios.ScenarioError) as info:
        cheerios.Scenario.load(tmp_path / "no-such.toml")
    assert info.value.kind == "io" and "no-such.toml" in str(info.value)
    with pytest.raises(cheerios.ScenarioError) as info:
        cheerios.Scenario.from_dict({"cylinders": {"count": 1}}, set=["cylinders.count.x=1"])
    assert info.value.kind == "override" and info.value.fields == ["cylinders.count.x"]


def test_the_exception_classes():
    assert issubclass(cheerios.ScenarioError, ValueError)
    assert issubclass(cheerios.AnalysisError, ValueError)
    assert issubclass(cheerios.RunError, RuntimeError)
    e = cheerios.RunError("unstable at step 3", step=3, time=0.03)
    assert e.step == 3 and e.time == 0.03
    import pickle

    p = pickle.loads(pickle.dumps(cheerios.ScenarioError("x: bad", "x", [("gel.width", "bad")], "invalid")))
    assert p.problems == [("gel.width", "bad")] and p.file == "x"
