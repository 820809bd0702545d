#!/usr/bin/env python3
"""Writes the LAMMPS inputs of the 3D reference: spheres on an FCC gel slab.

Everything LAMMPS reads is generated here from the model's parameters (standard library
only): the bond and pair tables, the data files (lattice, bonds, spheres) and the input
decks. The lattice is checked while it is built (every bead's neighbour count, the closest
non-bonded pair), and the geometry this script decides (r0, the layer heights, the hollow
the lone sphere sits above, the pair's start) is printed and written to geometry.json.

    python3 make_inputs.py --out DIR            # all scenarios of the README
    python3 make_inputs.py --out DIR --pair-sites 8   # the pair at another start gap

analyse.py imports this file to rebuild the lattice (built positions of the top layer).
"""

import argparse
import json
import math
import os

# ---- the model's parameters (README: "What was simulated") ----
K = 2000.0  # bond stiffness
L = 1.0  # bond length parameter
R = 3.0  # sphere radius (geometry only: it sets sigma, the weight and the start height)
SIGMA = 2.0 * R  # bead-sphere and sphere-sphere pair length
CUT = 2.0 * SIGMA  # pair cutoff, energy shifted to zero there
RHO, G = 0.35, 9.81
WEIGHT = RHO * G * R**3  # 92.7045, a constant downward force on every sphere
DAMPING = 10.0  # fix viscous gamma on every mobile bead and sphere
DT = 0.01
DROP = 2.0 * R + 0.5  # start height of a sphere centre above the top layer

# Table resolutions: fine enough that interpolation error is ~1e-9 of the forces
# (check.py measures it from LAMMPS's own bond_write / pair_write).
BOND_N, BOND_LO, BOND_HI = 100001, 0.6, 1.4
PAIR_N, PAIR_LO = 100001, 4.0


def stress_free_spacing():
    """Root r0 of U'(r) = K (r - L) + 6 L^6 / r^7 = 0 near L, by Newton's method."""
    r = L - 6.0 / (K * L)
    for _ in range(100):
        f = K * (r - L) + 6.0 * L**6 / r**7
        fp = K - 42.0 * L**6 / r**8
        step = f / fp
        r -= step
        if abs(step) < 1e-17:
            break
    return r


A = stress_free_spacing()
ROW = A * math.sqrt(3.0) / 2.0  # row spacing within a layer (z)
LAYER = A * math.sqrt(2.0 / 3.0)  # layer spacing (y)


def bond_energy(r):
    return 0.5 * K * (r - L) ** 2 - (L / r) ** 6


def bond_force(r):
    """-dU/dr."""
    return -K * (r - L) - 6.0 * L**6 / r**7


def pair_energy(r):
    return (SIGMA / r) ** 12 - (SIGMA / CUT) ** 12


def pair_force(r):
    return 12.0 * SIGMA**12 / r**13


class Slab:
    """FCC slab, close-packed layers horizontal, periodic in x and z.

    Layer j at y = j LAYER; row k at z = k ROW + sz(j); bead i at x = i a + (a/2 if k odd)
    + sx(j), (sx, sz) = (j mod 3) (a/2, a/(2 sqrt 3)); wrapped into [0, W) x [0, D).
    Positions are computed from integer counts of a/2 (x) and a/(2 sqrt 3) (z), so the wrap
    is exact. Bead id = 1 + i + nx (k + nz j).
    """

    def __init__(self, nx, nz, height):
        if nz % 2:
            raise ValueError(f"nz = {nz}: must be even for a z-periodic slab")
        self.nx, self.nz = nx, nz
        self.width = nx * A
        self.depth = nz * ROW
        self.layers = 1 + int(math.floor((height + 1e-9) / LAYER))  # every j with j LAYER <= H
        self.per_layer = nx * nz
        self.count = self.layers * self.per_layer
        self.y_top = (self.layers - 1) * LAYER
        self.pos = []
        for j in range(self.layers):
            for k in range(nz):
                for i in range(nx):
                    xh = (2 * i + (k % 2) + (j % 3)) % (2 * nx)  # units of a/2
                    zt = (3 * k + (j % 3)) % (3 * nz)  # units of a/(2 sqrt 3)
                    self.pos.append((xh * A / 2.0, j * LAYER, zt * A / (2.0 * math.sqrt(3.0))))

    def layer_of(self, idx):
        return idx // self.per_layer

    def min_image(self, dx, dz):
        dx -= self.width * round(dx / self.width)
        dz -= self.depth * round(dz / self.depth)
        return dx, dz

    def bonds(self):
        """Nearest-neighbour pairs (distance a to 1e-9), with the lattice checks.

        Returns (bonds, neighbour counts, closest non-bonded distance)."""
        cell = 1.5 * A
        ncx = max(3, int(self.width // cell))
        ncz = max(3, int(self.depth // cell))
        ncy = int(self.y_top // cell) + 1
        cells = {}
        for idx, (x, y, z) in enumerate(self.pos):
            key = (int(x / self.width * ncx) % ncx, min(int(y / cell), ncy - 1), int(z / self.depth * ncz) % ncz)
            cells.setdefault(key, []).append(idx)
        bonds, counts, closest_other = [], [0] * self.count, float("inf")
        for (cx, cy, cz), members in cells.items():
            near = []
            for ox in (-1, 0, 1):
                for oy in (-1, 0, 1):
                    for oz in (-1, 0, 1):
                        near.extend(cells.get(((cx + ox) % ncx, cy + oy, (cz + oz) % ncz), []))
            near = sorted(set(near))
            for p in members:
                xp, yp, zp = self.pos[p]
                for q in near:
                    if q <= p:
                        continue
                    dx, dz = self.min_image(self.pos[q][0] - xp, self.pos[q][2] - zp)
                    d = math.sqrt(dx * dx + (self.pos[q][1] - yp) ** 2 + dz * dz)
                    if abs(d - A) < 1e-9:
                        bonds.append((p, q))
                        counts[p] += 1
                        counts[q] += 1
                    elif d < closest_other:
                        closest_other = d
        bonds.sort()
        return bonds, counts, closest_other

    def check_counts(self, counts):
        """12 neighbours in the bulk, 9 in the bottom and top layers; raises otherwise."""
        for idx, c in enumerate(counts):
            j = self.layer_of(idx)
            want = 9 if j in (0, self.layers - 1) else 12
            if c != want:
                raise RuntimeError(f"bead {idx + 1} (layer {j}) has {c} neighbours, expected {want}")

    def top_hollows(self, bonds):
        """Centroids (x, z) of top-layer triangles of three mutually bonded beads."""
        top = self.layers - 1
        adj = {}
        for p, q in bonds:
            if self.layer_of(p) == top and self.layer_of(q) == top:
                adj.setdefault(p, set()).add(q)
                adj.setdefault(q, set()).add(p)
        out = []
        for p in adj:
            for q in adj[p]:
                if q <= p:
                    continue
                for s in adj[p] & adj[q]:
                    if s <= q:
                        continue
                    x0, _, z0 = self.pos[p]
                    cx, cz = 0.0, 0.0
                    for o in (q, s):
                        dx, dz = self.min_image(self.pos[o][0] - x0, self.pos[o][2] - z0)
                        cx += dx
                        cz += dz
                    cx = (x0 + cx / 3.0) % self.width
                    cz = (z0 + cz / 3.0) % self.depth
                    out.append((cx, cz, (p, q, s)))
        return out

    def central_hollow(self, bonds):
        """The hollow nearest (W/2, D/2); a tie (to 1e-9) goes to the larger z, then larger x."""
        best = None
        for cx, cz, tri in self.top_hollows(bonds):
            d = round(math.hypot(cx - self.width / 2.0, cz - self.depth / 2.0), 9)
            key = (d, -round(cz, 9), -round(cx, 9))
            if best is None or key < best[0]:
                best = (key, cx, cz, tri)
        return best[1], best[2], best[3]


def write_bond_table(path):
    with open(path, "w") as f:
        f.write("# U(r) = K/2 (r - L)^2 - (L/r)^6, K = %r, L = %r; columns: index r U -dU/dr\n\n" % (K, L))
        f.write("GEL_BOND\n")
        f.write("N %d FP %.17g %.17g EQ %.17g\n\n" % (BOND_N, -K + 42.0 * BOND_LO**-8, -K + 42.0 * BOND_HI**-8, A))
        for n in range(BOND_N):
            r = BOND_LO + (BOND_HI - BOND_LO) * n / (BOND_N - 1)
            f.write("%d %.17g %.17g %.17g\n" % (n + 1, r, bond_energy(r), bond_force(r)))


def write_pair_table(path):
    """(sigma/r)^12 - (sigma/cut)^12 on [PAIR_LO, CUT], points evenly spaced in r^2 (RSQ)."""
    with open(path, "w") as f:
        f.write("# U(r) = (%r/r)^12 shifted to 0 at r = %r; columns: index r U -dU/dr\n\n" % (SIGMA, CUT))
        f.write("SOFT12\n")
        f.write("N %d RSQ %.17g %.17g\n\n" % (PAIR_N, PAIR_LO, CUT))
        lo2, hi2 = PAIR_LO**2, CUT**2
        for n in range(PAIR_N):
            r = math.sqrt(lo2 + (hi2 - lo2) * n / (PAIR_N - 1))
            f.write("%d %.17g %.17g %.17g\n" % (n + 1, r, pair_energy(r), pair_force(r)))


def write_data(path, slab, bonds, spheres, title):
    """atom_style bond: id mol type x y z. Beads type 1 (mol 1), spheres type 2 (mol 2, 3, ...)."""
    y_hi = slab.y_top + DROP + 20.0
    with open(path, "w") as f:
        f.write("%s\n\n" % title)
        f.write("%d atoms\n%d bonds\n2 atom types\n1 bond types\n\n" % (slab.count + len(spheres), len(bonds)))
        f.write("0 %.17g xlo xhi\n-1 %.17g ylo yhi\n0 %.17g zlo zhi\n\n" % (slab.width, y_hi, slab.depth))
        f.write("Masses\n\n1 1\n2 1\n\nAtoms # bond\n\n")
        for idx, (x, y, z) in enumerate(slab.pos):
            f.write("%d 1 1 %.17g %.17g %.17g\n" % (idx + 1, x, y, z))
        for s, (x, y, z) in enumerate(spheres):
            f.write("%d %d 2 %.17g %.17g %.17g\n" % (slab.count + s + 1, s + 2, x, y, z))
        f.write("\nBonds\n\n")
        for b, (p, q) in enumerate(bonds):
            f.write("%d 1 %d %d\n" % (b + 1, p + 1, q + 1))


COMMON = """units           lj
dimension       3
boundary        p f p
atom_style      bond
atom_modify     map array
# Only 1-2 special neighbours are needed (bead-bead pairs have no pair force at all).
special_bonds   lj/coul 0.0 1.0 1.0
read_data       {data}

bond_style      table linear {bond_n}
bond_coeff      1 bond.table GEL_BOND
# Beads interact only through bonds: no bead-bead pair, and none in the neighbour list.
pair_style      hybrid table linear {pair_n}
pair_coeff      1 1 none
pair_coeff      1 2 table pair.table SOFT12 {cut}
pair_coeff      2 2 table pair.table SOFT12 {cut}
neighbor        2.0 bin
neigh_modify    delay 0 every 1 check yes exclude type 1 1

group           beads type 1
group           spheres type 2
group           pinned id 1:{per_layer}
group           top id {top_first}:{top_last}
group           mobile subtract beads pinned
group           moving union mobile spheres
compute         disp beads displace/atom
"""


def deck_lone(slab, sphere_id, steps):
    """Run 1: one sphere, x and z held (setforce first, so f_hold is the gel's force)."""
    return ("# Lone sphere on the FCC slab, x and z held. Generated by make_inputs.py.\n"
            + COMMON.format(data="lone.data", bond_n=BOND_N, pair_n=PAIR_N, cut=CUT, per_layer=slab.per_layer,
                            top_first=slab.count - slab.per_layer + 1, top_last=slab.count)
            + """
# setforce is the first post_force fix: its vector is the gel's force on the sphere.
fix             hold spheres setforce 0.0 NULL 0.0
fix             weight spheres addforce 0.0 {minus_w} 0.0
fix             drag moving viscous {damping}
fix             move moving nve
timestep        {dt}

compute         fpin pinned reduce sum fx fy fz
compute         fmob mobile reduce sum fx fy fz
variable        t equal step*dt
variable        ys equal y[{sid}]
variable        vys equal vy[{sid}]
fix             out all print 100 "$(v_t:%.2f),$(v_ys:%.12f),$(v_vys:%.6e),$(f_hold[2]:%.10f)" file lone-traj.csv screen no title "t,y,vy,fy_gel"
# The top layer at t = 0 and at the end (displacements from the built positions).
dump            top top custom {steps} lone-top.dump id x y z c_disp[1] c_disp[2] c_disp[3]
dump_modify     top sort id format float %.12e
thermo          1000
thermo_style    custom step v_t v_ys v_vys f_hold[1] f_hold[2] f_hold[3] c_fpin[2] c_fmob[1] c_fmob[2] c_fmob[3]
thermo_modify   norm no format float %.10g
run             {steps}

print           "FINAL y = $(v_ys:%.12f) vy = $(v_vys:%.6e) gel force = $(f_hold[1]:%.10g) $(f_hold[2]:%.12f) $(f_hold[3]:%.10g)"
print           "FINAL pinned layer force = $(c_fpin[1]:%.10g) $(c_fpin[2]:%.12f) $(c_fpin[3]:%.10g)"
""".format(minus_w=repr(-WEIGHT), damping=DAMPING, dt=DT, sid=sphere_id, steps=steps))


def deck_pair(slab, ids, steps, name):
    """Run 2: two free spheres; the soft (2R/d)^12 pair acts between them."""
    a, b = ids
    return ("# Two free spheres on the FCC slab. Generated by make_inputs.py.\n"
            + COMMON.format(data=name + ".data", bond_n=BOND_N, pair_n=PAIR_N, cut=CUT, per_layer=slab.per_layer,
                            top_first=slab.count - slab.per_layer + 1, top_last=slab.count)
            + """
fix             weight spheres addforce 0.0 {minus_w} 0.0
fix             drag moving viscous {damping}
fix             move moving nve
timestep        {dt}

compute         fpin pinned reduce sum fx fy fz
compute         pmom moving reduce sum vx vy vz
variable        t equal step*dt
variable        gap equal sqrt((x[{b}]-x[{a}])^2+(y[{b}]-y[{a}])^2+(z[{b}]-z[{a}])^2)-{two_r}
variable        x1 equal x[{a}]
variable        y1 equal y[{a}]
variable        z1 equal z[{a}]
variable        x2 equal x[{b}]
variable        y2 equal y[{b}]
variable        z2 equal z[{b}]
fix             out all print 100 "$(v_t:%.2f),$(v_gap:%.12f),$(v_x1:%.12f),$(v_y1:%.12f),$(v_z1:%.12f),$(v_x2:%.12f),$(v_y2:%.12f),$(v_z2:%.12f)" file {name}-traj.csv screen no title "t,gap,x1,y1,z1,x2,y2,z2"
dump            top top custom {steps} {name}-top.dump id x y z c_disp[1] c_disp[2] c_disp[3]
dump_modify     top sort id format float %.12e
thermo          1000
thermo_style    custom step v_t v_gap v_x1 v_x2 v_y1 v_z1 v_z2 c_fpin[2] c_pmom[1] c_pmom[3]
thermo_modify   norm no format float %.10g
run             {steps}

print           "FINAL gap = $(v_gap:%.12f)"
""".format(minus_w=repr(-WEIGHT), damping=DAMPING, dt=DT, a=a, b=b, two_r=repr(2 * R), steps=steps, name=name))


def deck_check(slab):
    """The gel alone at its built positions: forces must vanish; tables written back for check.py."""
    return ("# Checks of the built gel and of the tables. Generated by make_inputs.py.\n"
            + COMMON.format(data="lone.data", bond_n=BOND_N, pair_n=PAIR_N, cut=CUT, per_layer=slab.per_layer,
                            top_first=slab.count - slab.per_layer + 1, top_last=slab.count)
            + """
delete_atoms    group spheres
compute         fmax beads reduce max fx fy fz
compute         fmin beads reduce min fx fy fz
compute         fsum beads reduce sum fx fy fz
compute         fpin pinned reduce sum fx fy fz
thermo_style    custom step pe ebond c_fmax[1] c_fmax[2] c_fmax[3] c_fmin[1] c_fmin[2] c_fmin[3] c_fsum[1] c_fsum[2] c_fsum[3] c_fpin[2]
thermo_modify   norm no format float %.10e
run             0
bond_write      1 4001 0.9 1.1 check-bond.txt GEL_BOND
pair_write      1 2 4001 r 4.5 12.0 check-pair.txt SOFT12
""")


def build(args):
    os.makedirs(args.out, exist_ok=True)
    geometry = {"r0": A, "row_spacing": ROW, "layer_spacing": LAYER, "weight": WEIGHT, "scenarios": {}}
    write_bond_table(os.path.join(args.out, "bond.table"))
    write_pair_table(os.path.join(args.out, "pair.table"))

    slab = Slab(40, 46, 10.0)
    bonds, counts, closest = slab.bonds()
    slab.check_counts(counts)
    hx, hz, tri = slab.central_hollow(bonds)
    y0 = slab.y_top + DROP
    write_data(os.path.join(args.out, "lone.data"), slab, bonds, [(hx, y0, hz)], "lone sphere on FCC slab 40x46x13")
    with open(os.path.join(args.out, "in.lone"), "w") as f:
        f.write(deck_lone(slab, slab.count + 1, args.lone_steps))
    with open(os.path.join(args.out, "in.check"), "w") as f:
        f.write(deck_check(slab))
    geometry["scenarios"]["lone"] = {
        "nx": 40, "nz": 46, "H": 10.0, "layers": slab.layers, "beads": slab.count, "mobile": slab.count - slab.per_layer,
        "bonds": len(bonds), "W": slab.width, "D": slab.depth, "y_top": slab.y_top, "closest_non_bonded": closest,
        "sphere": [hx, y0, hz], "hollow_beads": [t + 1 for t in tri], "steps": args.lone_steps}

    pslab = Slab(args.pair_nx, 46, 10.0)
    pbonds, pcounts, pclosest = pslab.bonds()
    pslab.check_counts(pcounts)
    px, pz, _ = pslab.central_hollow(pbonds)
    half = args.pair_sites * A / 2.0
    spheres = [(px - half, pslab.y_top + DROP, pz), (px + half, pslab.y_top + DROP, pz)]
    name = "pair"
    write_data(os.path.join(args.out, name + ".data"), pslab, pbonds, spheres,
               "sphere pair on FCC slab %dx46x%d" % (args.pair_nx, pslab.layers))
    with open(os.path.join(args.out, "in." + name), "w") as f:
        f.write(deck_pair(pslab, (pslab.count + 1, pslab.count + 2), args.pair_steps, name))
    geometry["scenarios"][name] = {
        "nx": args.pair_nx, "nz": 46, "H": 10.0, "layers": pslab.layers, "beads": pslab.count,
        "mobile": pslab.count - pslab.per_layer, "bonds": len(pbonds), "W": pslab.width, "D": pslab.depth,
        "y_top": pslab.y_top, "closest_non_bonded": pclosest, "spheres": spheres,
        "centre_distance": args.pair_sites * A, "gap0": args.pair_sites * A - 2 * R, "steps": args.pair_steps}
    with open(os.path.join(args.out, "geometry.json"), "w") as f:
        json.dump(geometry, f, indent=1)
    print(json.dumps(geometry, indent=1))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=".", help="directory for the tables, data files and decks")
    p.add_argument("--lone-steps", type=int, default=10000, help="steps of run 1 (dt = 0.01)")
    p.add_argument("--pair-nx", type=int, default=60, help="beads per row of the pair's slab")
    p.add_argument("--pair-sites", type=int, default=10,
                   help="even: the pair's centre distance in spacings a (gap = n a - 2R)")
    p.add_argument("--pair-steps", type=int, default=100000, help="steps of run 2")
    args = p.parse_args()
    if args.pair_sites % 2:
        p.error("--pair-sites must be even, so both spheres sit above hollows")
    build(args)


if __name__ == "__main__":
    main()
