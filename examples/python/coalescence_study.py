"""Coalescence time against the initial gap: pair.toml over a grid of gaps (`cheerios sweep`
from Python, one run folder per gap, two at a time). About a minute on 2 cores."""
from pathlib import Path
import matplotlib; matplotlib.use("Agg")  # noqa: E702  (files only)
import matplotlib.pyplot as plt
import cheerios

here = Path(__file__).resolve().parent
df = cheerios.sweep(here.parents[1] / "scenarios/pair.toml", {"cylinders.gap": "4:10:2"}, jobs=2, out=here / "out/gap-sweep")
done = df[df["outcome"] == "complete"]
print(done[["cylinders.gap", "outcome_time"]].to_string(index=False))
plt.plot(done["cylinders.gap"], done["outcome_time"], "o-")
plt.xlabel("initial gap"); plt.ylabel("coalescence time")  # noqa: E702
plt.savefig(here / "out/coalescence_vs_gap.png", dpi=120)
