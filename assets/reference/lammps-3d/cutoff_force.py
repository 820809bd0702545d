#!/usr/bin/env python3
"""How much of a sphere's sideways force comes from the pair cutoff at 12.

The coupling (6/d)^12 is cut at d = 12 with its energy shifted, so its force steps from
2.44e-4 to 0 there. On a lattice the shell of beads near d = 12 is not smooth: as a sphere
slides, beads cross the cutoff and the summed sideways force jumps. This script sums the
coupling's force over the built (undeformed) lattice, once with the cutoff at 12 and once
out to 18.5 (where the sum has converged to ~1e-6), at

1. small offsets of a sphere from run 1's hollow (at run 1's settled height), and
2. sphere 1's recorded positions along run 2 (pair-traj.csv), beside the drag force 10 v
   that LAMMPS's trajectory implies.

The gel's deformation changes the bead positions by at most 5e-3 near the sphere and ~1e-5
at d ~ 12, so the rigid lattice is a fair estimate of the shell's share. Standard library;
writes cutoff-force.txt beside this script.
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import make_inputs as model  # noqa: E402

FAR = 18.5  # below half of the boxes' smaller side (19.86), so minimum images suffice


def sideways(slab, beads, x, y, z):
    """Horizontal force (x, z) on a sphere at (x, y, z): cut at 12, and summed out to FAR."""
    cut, far = [0.0, 0.0], [0.0, 0.0]
    for px, py, pz in beads:
        dx, dz = slab.min_image(x - px, z - pz)
        d = math.sqrt(dx * dx + (y - py) ** 2 + dz * dz)
        if d > FAR:
            continue
        f = model.pair_force(d) / d
        far[0] += f * dx
        far[1] += f * dz
        if d < model.CUT:
            cut[0] += f * dx
            cut[1] += f * dz
    return cut, far


def main():
    with open(os.path.join(HERE, "geometry.json")) as f:
        geometry = json.load(f)["scenarios"]
    out = []

    lone = geometry["lone"]
    slab = model.Slab(lone["nx"], lone["nz"], lone["H"])
    hx, _, hz = lone["sphere"]
    with open(os.path.join(HERE, "lone-traj.csv")) as f:
        y = float(f.read().split()[-1].split(",")[1])
    out.append("1. Offsets from run 1's hollow (x, z) = (%.6f, %.6f) at y = %.6f" % (hx, hz, y))
    out.append("   offset (dx, dz)    cut 12: (Fx, Fz)          out to %.1f: (Fx, Fz)" % FAR)
    for ox, oz in ((0.001, 0), (0.01, 0), (0.02, 0), (0.05, 0), (0.1, 0), (0, 0.001), (0, 0.01), (0, 0.05),
                   (0, -0.01), (0, -0.05)):
        cut, far = sideways(slab, slab.pos, hx + ox, y, hz + oz)
        out.append("   (%+.3f, %+.3f)   (%+.3e, %+.3e)   (%+.3e, %+.3e)" % (ox, oz, cut[0], cut[1], far[0], far[1]))

    pair = geometry["pair"]
    slab = model.Slab(pair["nx"], pair["nz"], pair["H"])
    with open(os.path.join(HERE, "pair-traj.csv")) as f:
        f.readline()
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    out.append("2. Sphere 1 along run 2")
    out.append("      t   x1 - x1(0)   Fx cut 12   Fx to %.1f   Fz cut 12   Fz to %.1f   10 vx1      10 vz1" % (FAR, FAR))
    for k in range(0, len(rows), 50):
        t, _, x1, y1, z1 = rows[k][:5]
        cut, far = sideways(slab, slab.pos, x1, y1, z1)
        lo, hi = max(k - 1, 0), min(k + 1, len(rows) - 1)
        vx = (rows[hi][2] - rows[lo][2]) / (rows[hi][0] - rows[lo][0])
        vz = (rows[hi][4] - rows[lo][4]) / (rows[hi][0] - rows[lo][0])
        out.append("   %6.0f   %9.5f  %+.3e  %+.3e  %+.3e  %+.3e  %+.3e  %+.3e"
                   % (t, x1 - rows[0][2], cut[0], far[0], cut[1], far[1], model.DAMPING * vx, model.DAMPING * vz))
    text = "\n".join(out) + "\n"
    print(text, end="")
    with open(os.path.join(HERE, "cutoff-force.txt"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
