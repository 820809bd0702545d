"""A raft of spheres on a gel slab (scenarios/raft-complete.toml, 3D), from Python, in the
style of a notebook: run it into a run folder (the same bytes as `cheerios run`), read the
folder back, plot the top layer's height field with the spheres drawn at a few times, and
the number of clusters against time; then the 3D analysis (`cheerios analyze`'s).

    pip install "./python[plot]"           # once, from the repository root
    python examples/python/raft.py         # about 20-40 s; figures in examples/python/out/
    python examples/python/raft.py --quick # the first 10 time units only
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
from matplotlib.patches import Circle

import cheerios

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else Path(__file__).resolve().parent / "out"
OUT.mkdir(parents=True, exist_ok=True)
QUICK = ["run.duration=10", "output.interval=2.5"] if "--quick" in sys.argv else []

# %% Run the scenario into a folder and read it back.
run = cheerios.run(ROOT / "scenarios" / "raft-complete.toml", OUT / "raft", force=True, set=QUICK)
s = run.summary or {}
print(f"{s.get('outcome')} after {s.get('steps')} steps ({s.get('wall_seconds', 0):.1f} s); folder {run.dir}")

# %% The height field at four times, the spheres drawn at their radius.
radius = {b["id"]: b["radius"] for b in s.get("bodies", [])}
times = run.times
picks = [times[round(i * (len(times) - 1) / 3)] for i in range(4)]
deepest = min(run.height_field(t)["height"].min() for t in picks)
fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), sharey=True)
for ax, t in zip(axes, picks):
    f = run.height_field(t)
    shade = ax.tripcolor(f["x"], f["z"], f["height"], shading="gouraud", cmap="viridis", vmin=deepest, vmax=0)
    for _, b in run.bodies_at(t).iterrows():
        ax.add_patch(Circle((b["x"], b["z"]), radius.get(int(b["id"]), 1.0), fill=False, color="white", lw=1))
    ax.set_aspect("equal")
    ax.set_title(f"t = {f['t']:g}")
    ax.set_xlabel("x")
axes[0].set_ylabel("z")
fig.colorbar(shade, ax=axes, label="height of the top layer (y - y unloaded)")
fig.savefig(OUT / "raft_height_field.png", dpi=110)

# %% Clusters against time (the run's own `cluster` column of bodies.csv).
count = run.bodies.groupby("t")["cluster"].nunique()
fig, ax = plt.subplots(figsize=(6, 4))
ax.step(count.index, count.values, where="post")
ax.set_xlabel("time")
ax.set_ylabel("clusters")
ax.set_title("raft-complete.toml: the spheres gather")
fig.tight_layout()
fig.savefig(OUT / "raft_clusters.png", dpi=120)

# %% The 3D analysis, as `cheerios analyze` computes it.
a = cheerios.analyze(run.dir)
clusters = a.get("clusters") or {}
print(f"clusters at the end: sizes {clusters.get('final_sizes')}")
print(f"figures: {OUT / 'raft_height_field.png'}, {OUT / 'raft_clusters.png'}")
