"""Two cylinders coalescing (scenarios/pair.toml), from Python: the run folder written exactly
as `cheerios run scenarios/pair.toml` writes it, the gap recorded by an observer at every
output interval, and two figures (PNG, no display): the gap against time and the surface
profile at a few times.

    pip install "./python[plot]"        # once, from the repository root
    python examples/python/pair.py      # about 30 s; figures in examples/python/out/
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt

import cheerios

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).resolve().parent / "out"
OUT.mkdir(exist_ok=True)

times: list[float] = []
gaps: list[float] = []


def record(obs: cheerios.Observation) -> None:
    """Called at every output interval (output.interval = 1 in pair.toml)."""
    times.append(obs.time)
    gaps.append(obs.gaps[0])


run = cheerios.run(ROOT / "scenarios" / "pair.toml", OUT / "pair", force=True, observer=record)
s = run.summary or {}
print(f"{s['outcome']} at t = {s['outcome_time']:.1f} after {s['steps']} steps ({s['wall_seconds']:.1f} s)")
print(f"run folder: {run.dir} (the same bytes as `cheerios run scenarios/pair.toml`)")

fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(times, gaps)
ax.set_xlabel("time")
ax.set_ylabel("edge-to-edge gap")
ax.set_title("pair.toml: the gap closes")
fig.tight_layout()
fig.savefig(OUT / "pair_gap.png", dpi=120)

fig, ax = plt.subplots(figsize=(7, 4))
for t in (0, 500, 1000, 1500, run.times[-1]):
    rows = run.surface_at(t)
    ax.plot(rows["x"], rows["xi"], label=f"t = {rows['t'][0]:.0f}")
ax.set_xlabel("x")
ax.set_ylabel("surface displacement xi")
ax.set_title("pair.toml: surface profile")
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "pair_surface.png", dpi=120)
print(f"figures: {OUT / 'pair_gap.png'}, {OUT / 'pair_surface.png'}")
