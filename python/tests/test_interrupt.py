"""Ctrl-C during a long run raises KeyboardInterrupt within a second: a child process runs a
simulation for a million time units, is sent SIGINT, and the time to its exit is measured."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

CHILD = r"""
import sys, time, cheerios
s = cheerios.Scenario.load(sys.argv[1], set=["run.duration=1000000", "run.stop_when=never"])
sim = s.simulation()
how = sys.argv[2]
print("started", flush=True)
try:
    if how == "run":
        sim.run()
    elif how == "observer":
        sim.run(interval=1000.0, observer=lambda o: None)
    elif how == "step":
        sim.step(10**9)
    elif how == "run_folder":
        sim.run_folder(sys.argv[3])
    print("not interrupted", flush=True)
except KeyboardInterrupt:
    t = time.monotonic()
    print(f"KeyboardInterrupt at step {sim.step_count}", flush=True)
    sim.step(1)  # still usable
    print("usable", flush=True)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT")
@pytest.mark.parametrize("how", ["run", "observer", "step", "run_folder"])
def test_ctrl_c_raises_keyboard_interrupt_within_a_second(how, scenarios, tmp_path):
    p = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(scenarios / "pair.toml"), how, str(tmp_path / "run")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(1.5)  # well into the run
        assert p.poll() is None
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline()
        elapsed = time.monotonic() - sent
        # Read through the same buffered pipe (communicate() would skip what it buffered).
        out = p.stdout.read()
        err = p.stderr.read()
        p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert line.startswith("KeyboardInterrupt at step"), (line, out, err)
    assert int(line.split()[-1]) > 100
    assert "usable" in out, err
    print(f"{how}: KeyboardInterrupt {elapsed * 1000:.0f} ms after SIGINT")
    assert elapsed < 1.0, f"{how}: {elapsed:.2f} s from SIGINT to KeyboardInterrupt"
    if how == "run_folder":
        import json

        # As `cheerios run` leaves it (test_interrupt_folder.py resumes one).
        summary = json.loads((tmp_path / "run" / "summary.json").read_text())
        assert summary["status"] == "interrupted", summary
        assert (tmp_path / "run" / "checkpoint.bin").exists()


def test_stepping_releases_the_gil_and_locks_the_simulation(scenarios):
    import threading

    import cheerios

    sim = cheerios.Scenario.load(scenarios / "pair.toml").simulation()
    other = cheerios.Scenario.load(scenarios / "pair.toml").simulation()
    worker = threading.Thread(target=sim.step, args=(3000,))
    ticks, busy = 0, 0
    started = time.monotonic()
    worker.start()
    while worker.is_alive():
        ticks += 1  # Python runs here while the worker steps: the GIL is free
        try:
            sim.time
        except RuntimeError as e:
            assert "busy" in str(e)
            busy += 1
        if ticks == 1:
            other.step(300)  # and two simulations step at once
        time.sleep(0.001)
    worker.join()
    elapsed = time.monotonic() - started
    assert sim.step_count == 3000 and other.step_count == 300
    assert ticks > 20 and busy > 20, (ticks, busy, elapsed)


BUILD_CHILD = r"""
import sys, time, cheerios
# A pre-stressed gel of ~350k beads relaxed to a tolerance it reaches only after a long time:
# the build is in the relaxation when the signal comes.
s = cheerios.Scenario.load(sys.argv[1], set=[
    "gel.width=1000", "gel.depth=300", "gel.prestressed=true",
    "gel.relax_tolerance=1e-12", "gel.relax_max_steps=10000000",
])
print("building", flush=True)
try:
    s.simulation()
    print("built", flush=True)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT")
def test_ctrl_c_stops_a_long_build_within_a_second(scenarios):
    p = subprocess.Popen(
        [sys.executable, "-c", BUILD_CHILD, str(scenarios / "single.toml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline().strip() == "building"
        time.sleep(3.0)  # past the lattice, into the relaxation
        assert p.poll() is None, p.stderr.read()
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().strip()
        elapsed = time.monotonic() - sent
        err = p.stderr.read()
        p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert line == "KeyboardInterrupt", (line, err)
    print(f"build: KeyboardInterrupt {elapsed * 1000:.0f} ms after SIGINT")
    # The relaxation looks at its flag every 16 steps (~0.1 s each here); 1 s is the bound
    # test_ctrl_c_raises_keyboard_interrupt_within_a_second holds runs to.
    assert elapsed < 1.0, f"{elapsed:.2f} s from SIGINT to KeyboardInterrupt"
