#!/usr/bin/env python3
"""Convert a granflow state.csv into a LAMMPS data file for atom_style sphere (2d).

state.csv: header "id,x,y,vx,vy,w,r,m", SI units, one grain a line (w is the spin about z,
counter-clockwise positive, as in LAMMPS). The data file holds every grain as atom type 1 with
its own diameter 2 r and the density that gives its mass m for a sphere, m = rho (4/3) pi r^3,
which is how LAMMPS's read_data turns density into mass for atom_style sphere, also in 2d (the
deck sets the masses once more with `set`, so this is belt and braces). LAMMPS then uses the
moment of inertia of a solid sphere, (2/5) m r^2, as granflow does for beads.

Usage: state_to_data.py STATE.csv OUT.data [--xlo X --xhi X --ylo Y --yhi Y]
The box defaults to the 24 d channel with room for the sink below the floor:
x in [-0.001, 0.049], y in [-0.010, 0.310] m, z in [-0.001, 0.001] m.
Python 3 standard library only.
"""
import argparse
import csv
import math
import sys

HEADER = ["id", "x", "y", "vx", "vy", "w", "r", "m"]


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("state")
    p.add_argument("out")
    p.add_argument("--xlo", type=float, default=-0.001)
    p.add_argument("--xhi", type=float, default=0.049)
    p.add_argument("--ylo", type=float, default=-0.010)
    p.add_argument("--yhi", type=float, default=0.310)
    a = p.parse_args(argv)

    with open(a.state, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or [c.strip() for c in rows[0]] != HEADER:
        sys.exit(f"{a.state}: line 1 must be the header {','.join(HEADER)}")
    grains = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != 8:
            sys.exit(f"{a.state}:{lineno}: expected 8 fields, got {len(row)}")
        gid = int(row[0])
        x, y, vx, vy, w, r, m = (float(v) for v in row[1:])
        if not (r > 0 and m > 0) or not all(math.isfinite(v) for v in (x, y, vx, vy, w)):
            sys.exit(f"{a.state}:{lineno}: r and m must be > 0 and all values finite")
        if not (a.xlo < x < a.xhi and a.ylo < y < a.yhi):
            sys.exit(f"{a.state}:{lineno}: grain {gid} at ({x}, {y}) is outside the box")
        grains.append((gid, x, y, vx, vy, w, r, m))
    if not grains:
        sys.exit(f"{a.state}: no grains")

    # LAMMPS atom IDs must be positive; granflow's start at 0.
    ids = [g[0] for g in grains]
    if len(set(ids)) != len(ids):
        sys.exit(f"{a.state}: repeated grain ids")
    shift = 1 if min(ids) <= 0 else 0

    with open(a.out, "w") as o:
        o.write(f"LAMMPS data file from granflow {a.state} ({len(grains)} grains, SI units)\n\n")
        o.write(f"{len(grains)} atoms\n1 atom types\n\n")
        o.write(f"{a.xlo!r} {a.xhi!r} xlo xhi\n{a.ylo!r} {a.yhi!r} ylo yhi\n-0.001 0.001 zlo zhi\n\n")
        o.write("Atoms # sphere\n\n")
        for gid, x, y, vx, vy, w, r, m in grains:
            rho = m / (4.0 / 3.0 * math.pi * r ** 3)
            # atom-ID atom-type diameter density x y z
            o.write(f"{gid + shift} 1 {2 * r!r} {rho!r} {x!r} {y!r} 0.0\n")
        o.write("\nVelocities\n\n")
        for gid, x, y, vx, vy, w, r, m in grains:
            # atom-ID vx vy vz wx wy wz
            o.write(f"{gid + shift} {vx!r} {vy!r} 0.0 0.0 0.0 {w!r}\n")
    print(f"{a.out}: {len(grains)} atoms", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
