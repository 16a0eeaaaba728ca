#!/usr/bin/env python3
"""Tile a settled periodic 3D box (a dump of `bench_throughput --write-dump`, or of
in.box3d) T x T times in x and y into a LAMMPS `read_data` file, the copies in the order
`bench_throughput --tile T` makes them (ix outer, iy inner, the dump's order inside), so
that LAMMPS times the same boxes as the N sweep (benchmarks/n_sweep.sh with LAMMPS=1).
Standard library only.

Usage: tile_box3d.py IN.dump T OUT.data
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dump_to_data import read_dump  # noqa: E402 (beside this file)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    src, tile, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    if tile < 1:
        sys.exit(f"tile_box3d.py: T must be >= 1, not {tile}")
    box, rows = read_dump(src)
    need = {"radius", "x", "y", "z"}
    if rows and not need <= set(rows[0]):
        sys.exit(f"tile_box3d.py: {src}: the dump lacks columns {sorted(need - set(rows[0]))}")
    lx, ly = box[0][1] - box[0][0], box[1][1] - box[1][0]
    atoms, vels = [], []
    k = 0
    for ix in range(tile):
        for iy in range(tile):
            for r in rows:
                k += 1
                atoms.append(f"{k} {int(r['type'])} {2 * r['radius']:.17g} 2500 {r['x'] + ix * lx:.17g} "
                             f"{r['y'] + iy * ly:.17g} {r['z']:.17g}\n")
                vels.append(f"{k} {r.get('vx', 0):.17g} {r.get('vy', 0):.17g} {r.get('vz', 0):.17g} "
                            f"{r.get('omegax', 0):.17g} {r.get('omegay', 0):.17g} {r.get('omegaz', 0):.17g}\n")
    types = max((int(r["type"]) for r in rows), default=1)
    with open(dst, "w") as f:
        f.write(f"{src} tiled {tile} x {tile}\n\n{k} atoms\n{types} atom types\n\n")
        f.write(f"{box[0][0]:.17g} {box[0][0] + tile * lx:.17g} xlo xhi\n")
        f.write(f"{box[1][0]:.17g} {box[1][0] + tile * ly:.17g} ylo yhi\n")
        f.write(f"{box[2][0]:.17g} {box[2][1]:.17g} zlo zhi\n")
        f.write("\nAtoms\n\n")
        f.writelines(atoms)
        f.write("\nVelocities\n\n")
        f.writelines(vels)


if __name__ == "__main__":
    main()
