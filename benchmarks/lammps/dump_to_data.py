#!/usr/bin/env python3
"""Convert a LAMMPS `write_dump ... custom id [type] radius x y [z] vx vy [vz] [omega*]`
(the 2D pile or the 3D box of ../shared/lammps) into a `read_data` file (atom_style sphere,
density 2500), so LAMMPS and grainline can start a timing run from the same state.
Missing columns are zero (type: 1). Standard library only.

Usage: dump_to_data.py IN.dump OUT.data
"""
import sys


def read_dump(src):
    """(box [(lo, hi)] x 3, atoms as dicts of the dump's columns, type 1 where the dump has
    no type column) of a one-frame dump."""
    with open(src) as f:
        lines = f.read().splitlines()
    n = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
    b = lines.index(next(l for l in lines if l.startswith("ITEM: BOX BOUNDS")))
    box = [tuple(map(float, lines[b + 1 + k].split()[:2])) for k in range(3)]
    h = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    cols = lines[h].split()[2:]
    rows = [dict(zip(cols, map(float, l.split()))) for l in lines[h + 1:h + 1 + n]]
    if len(rows) != n:
        sys.exit(f"{src}: {len(rows)} atom lines, the header says {n}")
    for r in rows:
        r.setdefault("type", 1)
    return box, rows


def main():
    src, dst = sys.argv[1], sys.argv[2]
    box, rows = read_dump(src)
    n = len(rows)
    types = max(int(r["type"]) for r in rows)
    with open(dst, "w") as f:
        f.write(f"state from {src}\n\n{n} atoms\n{types} atom types\n\n")
        for k, ax in enumerate("xyz"):
            f.write(f"{box[k][0]:.17g} {box[k][1]:.17g} {ax}lo {ax}hi\n")
        f.write("\nAtoms\n\n")
        for r in rows:
            f.write(f"{int(r['id'])} {int(r['type'])} {2 * r['radius']:.17g} 2500 "
                    f"{r['x']:.17g} {r['y']:.17g} {r.get('z', 0):.17g}\n")
        f.write("\nVelocities\n\n")
        for r in rows:
            f.write(f"{int(r['id'])} {r.get('vx', 0):.17g} {r.get('vy', 0):.17g} {r.get('vz', 0):.17g} "
                    f"{r.get('omegax', 0):.17g} {r.get('omegay', 0):.17g} {r.get('omegaz', 0):.17g}\n")


if __name__ == "__main__":
    main()
