#!/usr/bin/python3
"""Contact lines over the packing, coloured by layering order (paper Figs 2-3).

Reads the CSVs that grainline's io/csv.hpp writes (e.g. examples/contact_lines):
  DIR/particles.csv       index,id,role,radius,weight,layering,x,y,...
  DIR/contact_lines.csv   line,point,x,y,s,reason        (black)
  DIR/force_lines.csv     same columns, optional          (blue, with --force-lines)
  DIR/layering_field.csv  a scalar field, optional        (background, with --background field)

usage: plot_contact_lines.py DIR [--out FILE.png] [--force-lines] [--background particles|field|none]
                             [--dp 0.01] [--xlim LO HI] [--ylim LO HI] [--title TEXT]
Axes are in units of d_p. Runs with Debian's python3 (python3-matplotlib).
"""
import argparse
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection
    from mpl_toolkits.axes_grid1 import make_axes_locatable
except ModuleNotFoundError as e:  # another python3 may come first on PATH
    sys.exit(
        f"plot_contact_lines.py: the Python module '{e.name}' is missing from "
        f"{sys.executable}.\nRun the script with Debian's /usr/bin/python3 "
        f"(apt-get install python3-matplotlib): /usr/bin/python3 {' '.join(sys.argv)}"
    )


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_lines(path, dp):
    lines = {}
    for row in read_csv(path):
        lines.setdefault(int(row["line"]), []).append(
            (float(row["x"]) / dp, float(row["y"]) / dp)
        )
    return [lines[k] for k in sorted(lines)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="directory with particles.csv and contact_lines.csv")
    ap.add_argument("--out", help="PNG to write (default DIR/contact_lines.png)")
    ap.add_argument("--force-lines", action="store_true", help="also draw DIR/force_lines.csv in blue")
    ap.add_argument("--background", choices=["particles", "field", "none"], default="particles",
                    help="particles coloured by layering (default), the binned layering field, or nothing")
    ap.add_argument("--dp", type=float, default=0.01, help="d_p in m, the unit of the axes (0.01)")
    ap.add_argument("--xlim", type=float, nargs=2, metavar=("LO", "HI"), help="x range, in d_p")
    ap.add_argument("--ylim", type=float, nargs=2, metavar=("LO", "HI"), help="y range, in d_p")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    out = a.out or os.path.join(a.dir, "contact_lines.png")
    dp = a.dp

    fig, ax = plt.subplots(figsize=(10, 4), dpi=150)
    mappable = None
    if a.background == "particles":
        parts = read_csv(os.path.join(a.dir, "particles.csv"))
        bulk = [p for p in parts if p["role"] == "bulk"]
        fixed = [p for p in parts if p["role"] != "bulk"]
        for group, colour in ((fixed, "0.6"), (bulk, None)):
            if not group:
                continue
            d = [2 * float(p["radius"]) / dp for p in group]
            xy = [(float(p["x"]) / dp, float(p["y"]) / dp) for p in group]
            coll = EllipseCollection(d, d, [0] * len(d), units="xy", offsets=xy,
                                     offset_transform=ax.transData, linewidths=0)
            if colour is None:
                coll.set_array([float(p["layering"]) for p in group])
                coll.set_cmap("viridis")
                coll.set_clim(0, 1)
                mappable = coll
            else:
                coll.set_facecolor(colour)
            ax.add_collection(coll)
        ax.autoscale_view()
    elif a.background == "field":
        cells = read_csv(os.path.join(a.dir, "layering_field.csv"))
        names = list(cells[0].keys())
        xk, yk = names[2], names[3]  # the two cell-centre columns after i, j
        xs = sorted({float(c[xk]) for c in cells})
        ys = sorted({float(c[yk]) for c in cells})
        grid = [[float("nan")] * len(xs) for _ in ys]
        for c in cells:
            if int(c["count"]) > 0:
                grid[ys.index(float(c[yk]))][xs.index(float(c[xk]))] = float(c["mean"])
        hx = (xs[1] - xs[0]) if len(xs) > 1 else dp
        hy = (ys[1] - ys[0]) if len(ys) > 1 else dp
        ex = [(x - hx / 2) / dp for x in xs] + [(xs[-1] + hx / 2) / dp]
        ey = [(y - hy / 2) / dp for y in ys] + [(ys[-1] + hy / 2) / dp]
        mappable = ax.pcolormesh(ex, ey, grid, cmap="viridis", vmin=0, vmax=1, shading="flat")

    for line in read_lines(os.path.join(a.dir, "contact_lines.csv"), dp):
        ax.plot([p[0] for p in line], [p[1] for p in line], color="black", lw=0.9)
    if a.force_lines:
        for line in read_lines(os.path.join(a.dir, "force_lines.csv"), dp):
            ax.plot([p[0] for p in line], [p[1] for p in line], color="tab:blue", lw=0.9)
    ax.set_aspect("equal")
    if a.xlim:
        ax.set_xlim(*a.xlim)
    if a.ylim:
        ax.set_ylim(*a.ylim)
    # A figure as tall as the data's aspect needs, and a colour bar as tall as the axes.
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    fig.set_size_inches(10, min(12, max(2.5, 8.5 * (y1 - y0) / (x1 - x0) + 1.3)))
    if mappable is not None:
        cax = make_axes_locatable(ax).append_axes("right", size="1.5%", pad=0.1)
        fig.colorbar(mappable, cax=cax, label="layering\n(id / max id)")
    ax.set_xlabel("x / $d_p$")
    ax.set_ylabel("y / $d_p$")
    legend = "contact lines (black)" + (", force lines (blue)" if a.force_lines else "")
    ax.set_title(a.title or legend)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
