#!/usr/bin/env python3
"""Checks of the LAMMPS set-up, run after `lmp -in in.check` in the same directory.

Compares the energies and forces LAMMPS interpolates from its tables (written back by
bond_write / pair_write) with the analytic bond and pair laws, and reads the built gel's
forces from the log: all must vanish, since the lattice is built at the stress-free spacing.
Standard library only.

    python3 check.py [DIR]
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_inputs as model  # noqa: E402


def table_errors(path, energy, force, below):
    """Largest |LAMMPS - analytic| of the energy and of the force over a written table,
    absolute and relative to the force's own size, for r < below (LAMMPS writes zero at the
    cutoff itself, where the shifted-energy law still has a force)."""
    de = df = rel = 0.0
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) != 4 or not parts[0].isdigit():
                continue
            r, e, fr = (float(v) for v in parts[1:])
            if r >= below:
                continue
            de = max(de, abs(e - energy(r)))
            df = max(df, abs(fr - force(r)))
            rel = max(rel, abs(fr - force(r)) / max(abs(force(r)), 1e-300))
    return de, df, rel


def main():
    run = sys.argv[1] if len(sys.argv) > 1 else "."
    de, df, _ = table_errors(os.path.join(run, "check-bond.txt"), model.bond_energy, model.bond_force, 2.0)
    print("bond table on [0.9, 1.1]: max |dU| = %.2e, max |dF| = %.2e" % (de, df))
    de, df, rel = table_errors(os.path.join(run, "check-pair.txt"), model.pair_energy, model.pair_force,
                               model.CUT)
    print("pair table on [4.5, 12): max |dU| = %.2e, max |dF| = %.2e, max |dF|/|F| = %.2e" % (de, df, rel))
    with open(os.path.join(run, "check.log")) as f:
        lines = f.read().splitlines()
    head = next(i for i, l in enumerate(lines) if l.split()[:2] == ["Step", "PotEng"])
    values = [float(v) for v in lines[head + 1].split()]
    names = lines[head].split()
    row = dict(zip(names, values))
    with open(os.path.join(run, "geometry.json")) as f:
        lone = json.load(f)["scenarios"]["lone"]
    bonds = lone["bonds"]
    print("built gel: bond energy %.12g (analytic %.12g = %d bonds x U(r0))"
          % (row["E_bond"], bonds * model.bond_energy(model.A), bonds))
    print("built gel: largest |f| on a bead (x, y, z) = %.2e %.2e %.2e" % tuple(
        max(abs(row["c_fmax[%d]" % c]), abs(row["c_fmin[%d]" % c])) for c in (1, 2, 3)))
    print("built gel: total fy on the pinned layer = %.3e (the tabulated force at r0 per bond: %.2e)"
          % (row["c_fpin[2]"], row["c_fpin[2]"] / (3 * lone["nx"] * lone["nz"] * math.sqrt(2.0 / 3.0))))
    print("built gel: total force on all %d beads = %.2e %.2e %.2e"
          % (lone["beads"], row["c_fsum[1]"], row["c_fsum[2]"], row["c_fsum[3]"]))


if __name__ == "__main__":
    main()
