"""The cost of the Python front: the whole of scenarios/pair.toml through `cheerios run` and
through Python (`cheerios.run`, the same library call writing the same run folder, and
`Simulation.run` in memory, with and without an observer), alternated on the same machine.

    python examples/python/overhead.py [REPEATS] [CLI]   # CLI: default $CARGO_TARGET_DIR/release/cheerios

Prints each run's wall time (the whole process for the CLI, the whole call for Python, both
including the build of the gel and the lone-cylinder prediction where the folder has one) and
the ratio of medians.
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cheerios

ROOT = Path(__file__).resolve().parents[2]
PAIR = ROOT / "scenarios" / "pair.toml"
repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
# Where cargo put the binary: CARGO_TARGET_DIR if set (relative to the checkout, as cargo reads it).
target = ROOT / os.environ.get("CARGO_TARGET_DIR", "target")
cli = sys.argv[2] if len(sys.argv) > 2 else str(target / "release" / "cheerios")

walls: dict[str, list[float]] = {"cli": [], "python run folder": [], "python in memory": [], "python in memory + observer": []}
with tempfile.TemporaryDirectory() as tmp:
    for k in range(repeats):
        t = time.perf_counter()
        subprocess.run([cli, "run", str(PAIR), "--out", f"{tmp}/cli{k}", "--quiet"], check=True)
        walls["cli"].append(time.perf_counter() - t)

        t = time.perf_counter()
        cheerios.run(PAIR, f"{tmp}/py{k}")
        walls["python run folder"].append(time.perf_counter() - t)

        t = time.perf_counter()
        cheerios.Scenario.load(PAIR).simulation().run()
        walls["python in memory"].append(time.perf_counter() - t)

        seen: list[float] = []
        t = time.perf_counter()
        cheerios.Scenario.load(PAIR).simulation().run(observer=lambda o: seen.append(o.gaps[0]))
        walls["python in memory + observer"].append(time.perf_counter() - t)
        print(f"round {k + 1}: " + ", ".join(f"{n} {w[-1]:.2f} s" for n, w in walls.items()), flush=True)

cli_median = statistics.median(walls["cli"])
for name, w in walls.items():
    m = statistics.median(w)
    print(f"{name:30s} median {m:6.2f} s   ratio to the CLI {m / cli_median:.3f}")
