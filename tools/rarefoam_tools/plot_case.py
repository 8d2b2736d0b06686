"""A picture of one field of a case (and of its clouds), for the tutorials' READMEs.

    rarefoam-tools plot-case CASE FIELD [--time T] [--component mag|x|y|z] [--out PNG]
                             [--cloud auto|none|NAME] [--cloud-field U] [--log] [--title TEXT]

The cell values come from fluidfoam (readfield, readmesh: the cell centres), the parcels from
the cloud's own files (rarefoam_tools.foam.cloud_field: no client reads them). A 2-D case (one thin direction) is drawn
in its plane; a 3-D one as the cells of the middle layer across its shortest side, its parcels
projected onto that plane. The cells are drawn by a triangulation of their centres, triangles
longer than the cells around them left out (so a wedge or a nozzle stays a hole). Prints the
field's range and the parcel count.
"""
import argparse
import contextlib
import io
import os

import numpy as np

from . import foam

AXES = "xyz"


def parse(argv):
    ap = argparse.ArgumentParser(prog="rarefoam-tools plot-case", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("field")
    ap.add_argument("--time", default="latest")
    ap.add_argument("--component", default="mag", choices=["mag", "x", "y", "z"])
    ap.add_argument("--out", help="the PNG (default CASE/FIELD.png)")
    ap.add_argument("--cloud", default="auto", help="auto (the first cloud), none, or a name")
    ap.add_argument("--cloud-field", default="U", help="parcel field to colour by (magnitude)")
    ap.add_argument("--log", action="store_true", help="logarithmic colour scale")
    ap.add_argument("--title")
    return ap.parse_args(argv)


def scalar(v, component):
    v = np.asarray(v, dtype=float)
    if v.ndim == 1:
        return v
    return np.linalg.norm(v, axis=1) if component == "mag" else v[:, AXES.index(component)]


def cell_geometry(case):
    """Cell centres (n, 3) and a size of each cell (the cube root of its volume, or the square
    root of its area in the plane of a 2-D mesh)."""
    import fluidfoam

    with contextlib.redirect_stdout(io.StringIO()):
        x, y, z = fluidfoam.readmesh(case, verbose=False)
        vol = fluidfoam.getVolumes(case, verbose=False)[-1]
    c = np.column_stack([x, y, z])
    return c, np.asarray(vol, dtype=float)


def plane(centres, vol):
    """(axis across, [two in-plane axes], cells to draw, cell sizes in the plane)."""
    ext = centres.max(axis=0) - centres.min(axis=0)
    k = int(np.argmin(ext))
    inplane = [i for i in range(3) if i != k]
    if k == 1:
        inplane = [0, 2]
    layers = np.unique(np.round(centres[:, k], 12))
    if len(layers) <= 2:  # 2-D: one cell thick (two centre values at most after round-off)
        keep = np.ones(len(centres), dtype=bool)
        thick = vol.sum() / max(_area(centres, inplane), 1e-300)
        size = np.sqrt(vol / thick)
    else:
        mid = layers[np.argmin(np.abs(layers - 0.5 * (layers[0] + layers[-1])))]
        keep = np.abs(centres[:, k] - mid) < 1e-9 * max(1.0, abs(mid)) + 1e-12
        size = np.cbrt(vol)
    return k, inplane, keep, size


def _area(c, inplane):
    lo, hi = c[:, inplane].min(axis=0), c[:, inplane].max(axis=0)
    return float(np.prod(hi - lo))


def triangulation(p, size):
    """Delaunay triangles of the centres p (n, 2), without those longer than 3.5 times the larger
    cell at their corners (holes and concave boundaries stay open)."""
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(p[:, 0], p[:, 1])
    t = tri.triangles
    edge = np.max([np.linalg.norm(p[t[:, i]] - p[t[:, (i + 1) % 3]], axis=1) for i in range(3)],
                  axis=0)
    tri.set_mask(edge > 3.5 * size[t].max(axis=1))
    return tri


def plot(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    case = os.path.abspath(a.case)
    time = foam.latest_time(case) if a.time == "latest" else foam.find_time(case, a.time)
    if time is None:
        raise SystemExit(f"{case}: no time {a.time}")
    centres, vol = cell_geometry(case)
    v = scalar(foam.read_cells(case, time, a.field, len(centres)), a.component)
    k, inplane, keep, size = plane(centres, vol)
    p = centres[keep][:, inplane]
    clouds = foam.cloud_names(case, time) if a.cloud != "none" else []
    if a.cloud not in ("auto", "none"):
        clouds = [a.cloud] if a.cloud in clouds else []
    cloud = clouds[0] if clouds else None
    span = p.max(axis=0) - p.min(axis=0)
    aspect = span[1] / span[0] if span[0] > 0 else 1.0
    ncol = 2 if cloud is not None else 1
    w = 6.0 if aspect < 1.5 else 4.2
    fig, axs = plt.subplots(1, ncol, figsize=(w * ncol + 0.6, min(8.5, w * aspect + 1.3)),
                            squeeze=False)
    ax = axs[0][0]
    what = a.field if a.component == "mag" else f"{a.field}.{a.component}"
    vv = v[keep]
    norm = LogNorm(vmin=max(vv[vv > 0].min(), vv.max() * 1e-6), vmax=vv.max()) \
        if a.log and (vv > 0).any() else None
    if norm is not None:
        vv = np.maximum(vv, norm.vmin)
    tc = ax.tripcolor(triangulation(p, size[keep]), vv, shading="gouraud", cmap="viridis",
                      norm=norm)
    fig.colorbar(tc, ax=ax, label=what, shrink=0.85)
    layer = "" if keep.all() else f"\nmiddle layer of cells across {AXES[k]}"
    ax.set_title(f"{what} at t = {float(time):g} s{layer}", fontsize=9)
    report = dict(field=what, time=float(time), cells=int(len(v)), min=float(v.min()),
                  max=float(v.max()))
    if cloud is not None:
        ax2 = axs[0][1]
        pts = foam.cloud_field(case, time, cloud, "positions")[:, inplane]
        col = None
        if os.path.exists(os.path.join(case, time, "lagrangian", cloud, a.cloud_field)):
            col = scalar(foam.cloud_field(case, time, cloud, a.cloud_field), "mag")
        sc = ax2.scatter(pts[:, 0], pts[:, 1], s=0.3 if len(pts) < 50000 else 0.08, c=col,
                         cmap="inferno", lw=0, rasterized=True)
        if col is not None:
            fig.colorbar(sc, ax=ax2, label=f"|{a.cloud_field}| of the parcels", shrink=0.85)
        proj = "" if keep.all() else f"\nall parcels, projected along {AXES[k]}"
        ax2.set_title(f"cloud {clouds[0]}: {len(pts)} parcels{proj}", fontsize=9)
        ax2.set_xlim(ax.get_xlim())
        ax2.set_ylim(ax.get_ylim())
        report["parcels"] = int(len(pts))
    for x in axs[0]:
        x.set_aspect("equal")
        x.locator_params(nbins=5)
        x.tick_params(labelsize=8)
        x.set_xlabel(f"{AXES[inplane[0]]} (m)")
        x.set_ylabel(f"{AXES[inplane[1]]} (m)")
    if a.title:
        fig.suptitle(a.title, fontsize=11)
    fig.tight_layout()
    out = a.out or os.path.join(case, f"{a.field}.png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    report["png"] = out
    return report


def main(argv=None):
    a = parse(argv)
    r = plot(a)
    extra = f", {r['parcels']} parcels" if "parcels" in r else ""
    print(f"plot-case: {r['png']}: {r['field']} at t = {r['time']:g} s, {r['cells']} cells, "
          f"{r['min']:.6g} .. {r['max']:.6g}{extra}")
    return 0
