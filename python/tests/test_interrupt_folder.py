"""Ctrl-C in `cheerios.run` leaves the folder `cheerios run` leaves: a checkpoint and an
`interrupted` summary, which `cheerios resume` finishes into the files of an uninterrupted run."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest

from conftest import run_cli

SETS = ["run.duration=300", "run.stop_when=never"]
CHILD = r"""
import sys, cheerios
s = cheerios.Scenario.load(sys.argv[1], set=sys.argv[3:])
seen = []
def started(o):
    if not seen:
        seen.append(o.time)
        print("started", flush=True)
try:
    cheerios.run(s, sys.argv[2], observer=started, progress=False)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT")
def test_ctrl_c_in_run_leaves_a_resumable_folder(tmp_path, cli, scenarios):
    out = tmp_path / "py"
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(scenarios / "pair.toml"), str(out), *SETS],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert child.stdout.readline().strip() == "started"
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)
    assert "KeyboardInterrupt" in stdout, (stdout, stderr)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted", summary
    assert (out / "checkpoint.bin").exists()
    resumed = run_cli(cli, "resume", out, "--quiet", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    sets = [a for s in SETS for a in ("--set", s)]
    fresh = run_cli(cli, "run", scenarios / "pair.toml", "--out", tmp_path / "cli", "--quiet", *sets, cwd=tmp_path)
    assert fresh.returncode == 0, fresh.stderr
    for name in ["cylinders.csv", "surface.csv"]:
        assert (out / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert json.loads((out / "summary.json").read_text())["status"] == "finished"
