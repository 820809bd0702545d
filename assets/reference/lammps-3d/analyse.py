#!/usr/bin/env python3
"""Turns the LAMMPS outputs of the 3D reference into the committed CSVs and a summary.

    python3 analyse.py LONE_RUN_DIR PAIR_RUN_DIR [--out DIR]

LONE_RUN_DIR holds lone-traj.csv and lone-top.dump of `lmp -in in.lone` (and the
geometry.json of make_inputs.py); PAIR_RUN_DIR holds pair-traj.csv of `lmp -in in.pair`.
Writes, into --out (default: this script's directory): lone-traj.csv, lone-surface.csv,
lone-profile.csv, pair-traj.csv and summary.txt (the numbers the README quotes).
Standard library only: the fits are least squares by a one-dimensional search for the
decay length (the amplitude is linear), with standard errors from the Jacobian.
"""

import argparse
import json
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_inputs as model  # noqa: E402


def bessel_k(order, x):
    """K0 or K1 by K_n(x) = int_0^inf exp(-x cosh t) cosh(n t) dt (trapezoid: the integrand
    is smooth and decays doubly exponentially, so the rule converges to rounding)."""
    h, total, t = 0.01, 0.0, 0.0
    while True:
        w = 0.5 if t == 0.0 else 1.0
        term = math.exp(-x * math.cosh(t)) * math.cosh(order * t)
        total += w * term
        if x * math.cosh(t) > 50.0:
            return total * h
        t += h


def read_csv(path):
    with open(path) as f:
        head = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    return head, rows


def read_last_dump(path):
    """The last snapshot of a LAMMPS custom dump: {column: [values]}."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    step = int(lines[max(i for i, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")) + 1])
    cols = lines[start].split()[2:]
    data = {c: [] for c in cols}
    for line in lines[start + 1:]:
        if line.startswith("ITEM:"):
            break
        for c, v in zip(cols, line.split()):
            data[c].append(float(v))
    return step, data


def fit(rs, xis, shape):
    """Least squares xi = -A shape(r / Lc): returns A, Lc, their standard errors and R^2."""

    def best_amplitude(lc):
        f = [shape(r / lc) for r in rs]
        a = -sum(x * g for x, g in zip(xis, f)) / sum(g * g for g in f)
        ssr = sum((x + a * g) ** 2 for x, g in zip(xis, f))
        return a, ssr

    lo, hi = math.log(0.2), math.log(200.0)
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = hi - golden * (hi - lo), lo + golden * (hi - lo)
    fc, fd = best_amplitude(math.exp(c))[1], best_amplitude(math.exp(d))[1]
    while hi - lo > 1e-12:
        if fc < fd:
            hi, d, fd = d, c, fc
            c = hi - golden * (hi - lo)
            fc = best_amplitude(math.exp(c))[1]
        else:
            lo, c, fc = c, d, fd
            d = lo + golden * (hi - lo)
            fd = best_amplitude(math.exp(d))[1]
    lc = math.exp(0.5 * (lo + hi))
    a, ssr = best_amplitude(lc)
    # Jacobian of the model -A shape(r/Lc) in (A, Lc), by central differences in Lc.
    eps = 1e-6 * lc
    j_a = [-shape(r / lc) for r in rs]
    j_l = [(-a * shape(r / (lc + eps)) + a * shape(r / (lc - eps))) / (2 * eps) for r in rs]
    saa = sum(v * v for v in j_a)
    sll = sum(v * v for v in j_l)
    sal = sum(u * v for u, v in zip(j_a, j_l))
    det = saa * sll - sal * sal
    s2 = ssr / (len(rs) - 2)
    mean = sum(xis) / len(xis)
    sst = sum((x - mean) ** 2 for x in xis)
    return {"A": a, "Lc": lc, "A_err": math.sqrt(s2 * sll / det), "Lc_err": math.sqrt(s2 * saa / det),
            "R2": 1.0 - ssr / sst, "rms": math.sqrt(ssr / len(rs))}


def surface(lone_dir, geometry, out, say):
    """lone-surface.csv, lone-profile.csv and the dent's numbers."""
    slab = model.Slab(geometry["nx"], geometry["nz"], geometry["H"])
    step, dump = read_last_dump(os.path.join(lone_dir, "lone-top.dump"))
    hx, y0, hz = geometry["sphere"]
    _, traj = read_csv(os.path.join(lone_dir, "lone-traj.csv"))
    ys = traj[-1][1]
    rows, forces = [], []
    for n, ident in enumerate(dump["id"]):
        x, y, z = slab.pos[int(ident) - 1]
        dx, dy, dz = dump["c_disp[1]"][n], dump["c_disp[2]"][n], dump["c_disp[3]"][n]
        ox, oz = slab.min_image(x - hx, z - hz)
        r = math.hypot(ox, oz)
        d = math.sqrt((ox + dx) ** 2 + (y + dy - ys) ** 2 + (oz + dz) ** 2)
        forces.append(model.pair_force(d) if d < model.CUT else 0.0)
        rows.append((int(ident), x, z, dx, dy, dz, r))
    with open(os.path.join(out, "lone-surface.csv"), "w") as f:
        f.write("id,x,z,dx,dy,dz\n")
        for ident, x, z, dx, dy, dz, _ in rows:
            f.write("%d,%.12f,%.12f,%.6e,%.6e,%.6e\n" % (ident, x, z, dx, dy, dz))
    fmax = max(forces)
    r_contact = max(row[6] for row, fo in zip(rows, forces) if fo > 0.01 * fmax)
    bins = {}
    for row in rows:
        bins.setdefault(int(row[6] / model.A), []).append(row)
    profile = []
    with open(os.path.join(out, "lone-profile.csv"), "w") as f:
        f.write("bin,r_lo,r_hi,n,r_mean,xi_mean,xi_min,xi_max\n")
        for k in sorted(bins):
            members = bins[k]
            r_mean = sum(m[6] for m in members) / len(members)
            xi = [m[4] for m in members]
            line = (k, k * model.A, (k + 1) * model.A, len(members), r_mean, sum(xi) / len(xi), min(xi), max(xi))
            profile.append(line)
            f.write("%d,%.6f,%.6f,%d,%.6f,%.6e,%.6e,%.6e\n" % line)
    hollow = [rows[int(i) - 1 - (slab.count - slab.per_layer)][4] for i in geometry["hollow_beads"]]
    say("lone sphere: top layer at step %d; %d beads" % (step, len(rows)))
    say("dent at the sphere: the three hollow beads dy = %s; deepest bead dy = %.6f"
        % (", ".join("%.6f" % v for v in hollow), min(row[4] for row in rows)))
    say("largest per-bead sphere force (top layer) %.4f; beads above 1%% of it reach r = %.4f" % (fmax, r_contact))
    half = 0.5 * min(slab.width, slab.depth)
    window = [p for p in profile if p[1] > r_contact and p[2] <= half + 1e-9]
    say("profile bins (r_mean: xi_mean): " + "; ".join("%.2f: %.3e" % (p[4], p[5]) for p in profile if p[2] <= half + 1e-9))
    first_positive = min(p[1] for p in profile if p[5] > 0.0)
    say("profile: xi changes sign at r = %.3f; far field (bins beyond half box) xi = %.2e .. %.2e"
        % (first_positive, min(p[5] for p in profile if p[1] > half), max(p[5] for p in profile if p[1] > half)))
    n = len(rows)
    say("top layer mean displacement (dx, dy, dz) = (%.3e, %.3e, %.3e)"
        % tuple(sum(row[c] for row in rows) / n for c in (3, 4, 5)))
    fits = {}
    for name, shape in (("exp", lambda u: math.exp(-u)), ("K0", lambda u: bessel_k(0, u))):
        negative = [p for p in window if p[2] <= first_positive + 1e-9]
        for label, win in (("contact edge to half box", window), ("contact edge to last negative bin", negative)):
            res = fit([p[4] for p in win], [p[5] for p in win], shape)
            res["window"] = [win[0][1], win[-1][2]]
            res["bins"] = len(win)
            fits["%s, %s" % (name, label)] = res
            say("fit -A %s(r/Lc) over bins r in [%.3f, %.3f] (%d bins, %s): A = %.5f +- %.5f, Lc = %.4f +- %.4f, "
                "R^2 = %.6f, rms residual %.2e" % ("exp(-)" if name == "exp" else "K0", res["window"][0],
                                                  res["window"][1], res["bins"], label, res["A"], res["A_err"],
                                                  res["Lc"], res["Lc_err"], res["R2"], res["rms"]))
    return fits


def trajectory(lone_dir, geometry, out, say):
    head, traj = read_csv(os.path.join(lone_dir, "lone-traj.csv"))
    shutil.copyfile(os.path.join(lone_dir, "lone-traj.csv"), os.path.join(out, "lone-traj.csv"))
    y0 = geometry["sphere"][1]
    t_end, y_end, vy_end, f_end = traj[-1]
    settled = next(t for k, (t, _, vy, _) in enumerate(traj) if all(abs(r[2]) < 1e-7 for r in traj[k:]))
    say("lone sphere: start y = %.12f (y_top %.12f + 2R + 0.5)" % (y0, geometry["y_top"]))
    say("lone sphere: |vy| < 1e-7 from t = %g on; at t = %g y = %.12f, vy = %.2e" % (settled, t_end, y_end, vy_end))
    say("lone sphere: settled %.9f below its start; centre %.9f above the built top layer"
        % (y0 - y_end, y_end - geometry["y_top"]))
    # The force at placement summed directly over the built lattice: checks LAMMPS's pair
    # table, cutoff and neighbour list against the model.
    slab = model.Slab(geometry["nx"], geometry["nz"], geometry["H"])
    hx, _, hz = geometry["sphere"]
    direct = 0.0
    for x, y, z in slab.pos:
        ox, oz = slab.min_image(x - hx, z - hz)
        d = math.sqrt(ox * ox + (y - y0) ** 2 + oz * oz)
        if d < model.CUT:
            direct += model.pair_force(d) * (y0 - y) / d
    say("lone sphere: gel force at placement fy = %.10f (LAMMPS), %.10f (direct sum over the built lattice)"
        % (traj[0][3], direct))
    say("lone sphere: gel force on it at the end fy = %.12f, weight %.12f, difference %.2e"
        % (f_end, model.WEIGHT, f_end - model.WEIGHT))


def pair(pair_dir, geometry, out, say):
    head, traj = read_csv(os.path.join(pair_dir, "pair-traj.csv"))
    shutil.copyfile(os.path.join(pair_dir, "pair-traj.csv"), os.path.join(out, "pair-traj.csv"))
    col = {h: i for i, h in enumerate(head)}
    w = geometry["W"]
    sym_x = max(abs(r[col["x1"]] + r[col["x2"]] - 2 * geometry["spheres"][0][0] - (geometry["spheres"][1][0]
                - geometry["spheres"][0][0])) for r in traj)
    sym_y = max(abs(r[col["y1"]] - r[col["y2"]]) for r in traj)
    say("pair: box W = %.6f, D = %.6f; start gap %.6f at x = %.6f, %.6f, z = %.6f"
        % (w, geometry["D"], traj[0][col["gap"]], traj[0][col["x1"]], traj[0][col["x2"]], traj[0][col["z1"]]))
    say("pair: mirror symmetry x -> W - x: max |x1 + x2 - (x1 + x2)(0)| = %.2e, max |y1 - y2| = %.2e" % (sym_x, sym_y))
    marks = [0, 1, 2, 5, 10, 20, 50, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000]
    for r in traj:
        if int(round(r[0])) in marks or r is traj[-1]:
            say("pair: t = %7.1f gap = %.6f y1 = %.6f z1 - z1(0) = %+.3e z2 - z2(0) = %+.3e"
                % (r[0], r[col["gap"]], r[col["y1"]], r[col["z1"]] - traj[0][col["z1"]],
                   r[col["z2"]] - traj[0][col["z2"]]))
    rates = [(traj[k + 1][col["gap"]] - traj[k][col["gap"]]) / (traj[k + 1][0] - traj[k][0]) for k in range(len(traj) - 1)]
    say("pair: gap rate at the end %.3e per time unit; fastest closing %.3e at t = %g"
        % (rates[-1], min(rates), traj[rates.index(min(rates))][0]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("lone_dir")
    p.add_argument("pair_dir", nargs="?")
    p.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    args = p.parse_args()
    with open(os.path.join(args.lone_dir, "geometry.json")) as f:
        geometry = json.load(f)
    lines = []

    def say(text):
        print(text)
        lines.append(text)

    say("r0 = %.16f, weight = %.12g" % (geometry["r0"], geometry["weight"]))
    trajectory(args.lone_dir, geometry["scenarios"]["lone"], args.out, say)
    surface(args.lone_dir, geometry["scenarios"]["lone"], args.out, say)
    if args.pair_dir:
        with open(os.path.join(args.pair_dir, "geometry.json")) as f:
            pair_geometry = json.load(f)["scenarios"]["pair"]
        pair(args.pair_dir, pair_geometry, args.out, say)
    with open(os.path.join(args.out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
