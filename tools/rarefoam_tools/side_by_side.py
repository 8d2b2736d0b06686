"""A rarefoam case beside a reference case of the same setup, in ParaView: one PNG and a state file.

    rarefoam-tools side-by-side CASE REFERENCE --field F [--reference-field G | --reference-expr E]
                   [--time T] [--png OUT.png] [--pvsm OUT.pvsm] [--cloud-field U] [--component mag]
    xvfb-run -a pvpython tools/side_by_side.py CASE REFERENCE --field F ...   (the same, directly)

CASE is rarefoam's output, REFERENCE any OpenFOAM case directory of the same mesh (dsmcFoam's,
MPPICFoam's, dsmcFoam+'s). Both are opened with ParaView's OpenFOAM reader (a `<case>.foam` file
is created in each case directory when missing). The PNG has, in a row: the field of CASE, the
field of REFERENCE (one colour map, one range: the union of both), and their difference CASE -
REFERENCE cell by cell (a diverging map, symmetric about 0); under it, when the cases hold
Lagrangian clouds at that time, each case's parcels coloured by --cloud-field with one range. A 3-D
mesh is cut through its centre normal to its shortest side; a 2-D one (one cell thick) is viewed
along its thin direction. The .pvsm (default: the PNG's name) opens the same view in ParaView.

The reference field is --reference-field (default: --field), or --reference-expr, a ParaView
Python Calculator expression of the reference's cell arrays (e.g. "1 - inputs[0].CellData['alpha.air']"
turns MPPICFoam's gas fraction into the cloud's volume fraction). A vector is drawn as its
magnitude, or one component with --component x|y|z; the difference is that of the drawn scalars.

Prints one line `side_by_side: {json}` with the data ranges of the drawn scalars over all cells
(before the cut) and the parcel counts, so a test compares them with the fields read
independently.

This file is both the pvpython script and, imported by Python, the launcher `run_pvpython` that
starts it (under xvfb-run when there is no display).
"""
import json
import os
import shutil
import subprocess
import sys

REPORT = "side_by_side: "


# ----------------------------------------------------------------------------------------------
# The launcher (any Python).

def pvpython_command():
    """The command that runs pvpython: under `xvfb-run -a` when no X display is set (from a
    random display number: several Xvfb on one machine race for the first free one)."""
    pv = shutil.which("pvpython")
    if pv is None:
        raise FileNotFoundError("pvpython not found: apt-get install paraview (Debian), or put "
                                "ParaView's bin/ on PATH")
    if os.environ.get("DISPLAY") or shutil.which("xvfb-run") is None:
        return [pv, "--force-offscreen-rendering"]
    import random

    return ["xvfb-run", "-a", "-n", str(random.randint(100, 4000)),
            "-s", "-screen 0 1920x1080x24", pv]


def run_pvpython(args, check=True, tries=3):
    """Run this script under pvpython with `args`; returns the report (a dict). A run that loses
    its X server before reporting is tried again (up to `tries` times)."""
    for k in range(tries):
        cmd = pvpython_command() + [os.path.abspath(__file__)] + [str(a) for a in args]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        report = None
        for line in r.stdout.splitlines():
            if line.startswith(REPORT):
                report = json.loads(line[len(REPORT):])
        lost_x = "bad X server connection" in r.stdout or "cannot open display" in r.stdout
        if report is not None or not lost_x:
            break
    if check and (r.returncode != 0 or report is None):
        sys.stderr.write(r.stdout[-4000:])
        raise RuntimeError(f"side_by_side under pvpython failed (exit {r.returncode})")
    if report is not None:
        print(f"side by side: {report['png']} and {report['pvsm']}")
    return report


def main(argv=None):
    """`rarefoam-tools side-by-side ...`: start pvpython on this file."""
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    report = run_pvpython(argv)
    print(REPORT + json.dumps(report))
    return 0


# ----------------------------------------------------------------------------------------------
# The pvpython script.

def parse(argv):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", help="rarefoam's case directory")
    ap.add_argument("reference", help="the reference case directory (dsmcFoam, MPPICFoam, ...)")
    ap.add_argument("--field", required=True)
    ap.add_argument("--reference-field")
    ap.add_argument("--reference-expr")
    ap.add_argument("--time", default="latest", help="a time both cases have (default: the "
                    "latest time of CASE)")
    ap.add_argument("--component", default="mag", choices=["mag", "x", "y", "z"])
    ap.add_argument("--cloud-field", default="U")
    ap.add_argument("--no-clouds", action="store_true")
    ap.add_argument("--label", default="rarefoam")
    ap.add_argument("--reference-label", default="reference")
    ap.add_argument("--png")
    ap.add_argument("--pvsm")
    ap.add_argument("--size", type=int, nargs=2, default=[1800, 0],
                    help="width and height in pixels (height 0: from the views' aspect)")
    return ap.parse_args(argv)


def foam_file(case):
    """The `.foam` file ParaView's reader opens, created empty when missing."""
    case = os.path.abspath(case)
    name = os.path.join(case, os.path.basename(case.rstrip("/")) + ".foam")
    if not os.path.exists(name):
        open(name, "w").close()
    return name


def time_names(case):
    out = []
    for n in os.listdir(case):
        try:
            out.append((float(n), n))
        except ValueError:
            pass
    return sorted(x for x in out if os.path.isdir(os.path.join(case, x[1])))


def pick_time(case, reference, want):
    """(time value, directory in CASE, directory in REFERENCE)."""
    ours, theirs = time_names(case), time_names(reference)
    if want == "latest":
        t = ours[-1][0]
    else:
        t = float(want)
    match = lambda ts: next((n for v, n in ts if abs(v - t) <= 1e-9 * max(1.0, abs(t))), None)
    a, b = match(ours), match(theirs)
    if a is None or b is None:
        raise SystemExit(f"time {t:g}: {'not in ' + case if a is None else ''} "
                         f"{'not in ' + reference if b is None else ''}".strip())
    return t, a, b


def clouds_at(case, tdir):
    d = os.path.join(case, tdir, "lagrangian")
    if not os.path.isdir(d):
        return []
    return sorted(c for c in os.listdir(d) if os.path.isfile(os.path.join(d, c, "positions")))


def scalar_expr(array, component):
    """Python Calculator expression of the drawn scalar of `array` (an expression itself)."""
    array = f"({array})"
    if component == "mag":
        return f"mag({array}) if len({array}.shape) > 1 else {array}"
    k = "xyz".index(component)
    return f"{array}[:, {k}] if len({array}.shape) > 1 else {array}"


class Scene:
    """The pipeline: readers, the drawn scalars, the difference, the cut, the clouds."""

    def __init__(self, a):
        import paraview.simple as pv

        self.pv, self.a = pv, a
        self.t, self.tdir, self.ref_tdir = pick_time(a.case, a.reference, a.time)
        self.cells = [self.reader(a.case), self.reader(a.reference)]
        ref_field = a.reference_field or a.field
        ref_array = a.reference_expr or f"inputs[0].CellData['{ref_field}']"
        self.values = [
            self.calc(self.cells[0], scalar_expr(f"inputs[0].CellData['{a.field}']", a.component),
                      "value"),
            self.calc(self.cells[1], scalar_expr(ref_array, a.component), "value"),
        ]
        n = [self.n_cells(v) for v in self.values]
        if n[0] != n[1]:
            raise SystemExit(f"the meshes differ: {n[0]} cells in {a.case}, {n[1]} in "
                             f"{a.reference} (a side by side needs the same setup)")
        self.diff = pv.PythonCalculator(Input=self.values,
                                        Expression="inputs[0].CellData['value'] - "
                                                   "inputs[1].CellData['value']",
                                        ArrayName="difference", ArrayAssociation="Cell Data")
        self.diff.UpdatePipeline(self.t)
        self.normal, self.origin, self.cut = self.geometry()
        self.shown = [self.cut_of(s) for s in self.values + [self.diff]]
        self.clouds = [] if a.no_clouds else self.cloud_sources()

    def reader(self, case, regions=("internalMesh",)):
        r = self.pv.OpenFOAMReader(FileName=foam_file(case))
        r.MeshRegions = list(regions)
        r.CaseType = "Reconstructed Case"
        r.Createcelltopointfiltereddata = 0
        r.UpdatePipelineInformation()
        m = self.pv.MergeBlocks(Input=r)
        m.UpdatePipeline(self.t)
        return m

    def calc(self, src, expr, name, assoc="Cell Data"):
        c = self.pv.PythonCalculator(Input=src, Expression=expr, ArrayName=name,
                                     ArrayAssociation=assoc)
        c.UpdatePipeline(self.t)
        return c

    def n_cells(self, src):
        return src.GetDataInformation().GetNumberOfCells()

    def geometry(self):
        """(view normal axis, centre, cut?): the thin axis of a 2-D mesh, else the shortest
        side of a 3-D one, cut through the centre."""
        b = self.values[0].GetDataInformation().GetBounds()
        ext = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
        centre = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
        k = min(range(3), key=lambda i: ext[i])
        three_d = ext[k] > 0.2 * max(ext)
        self.extent = ext
        return k, centre, three_d

    def cut_of(self, src):
        if not self.cut:
            return src
        s = self.pv.Slice(Input=src)
        s.SliceType = "Plane"
        # a little off the centre: a cut along cell faces draws them twice
        s.SliceType.Origin = [c + 1e-3 * (1.0 if i == self.normal else 0.0) * e
                              for i, (c, e) in enumerate(zip(self.origin, self.extent))]
        s.SliceType.Normal = [1.0 if i == self.normal else 0.0 for i in range(3)]
        s.Triangulatetheslice = 0
        s.UpdatePipeline(self.t)
        return s

    def cloud_sources(self):
        """Per case with a cloud at the time: its parcels with the drawn scalar `cloudvalue`."""
        out = []
        for case, tdir in ((self.a.case, self.tdir), (self.a.reference, self.ref_tdir)):
            names = clouds_at(case, tdir)
            if not names:
                continue
            r = self.pv.OpenFOAMReader(FileName=foam_file(case))
            r.CaseType = "Reconstructed Case"
            r.UpdatePipelineInformation()
            r.MeshRegions = ["lagrangian/" + names[0]]
            m = self.pv.MergeBlocks(Input=r)
            m.UpdatePipeline(self.t)
            f = self.a.cloud_field
            c = self.calc(m, f"mag(inputs[0].PointData['{f}']) if len(inputs[0].PointData['{f}']"
                             f".shape) > 1 else inputs[0].PointData['{f}']", "cloudvalue",
                          "Point Data")
            out.append((case, names[0], c))
        return out

    def cell_range(self, src, name):
        a = src.GetCellDataInformation().GetArray(name)
        return list(a.GetRange(0))

    def report(self, png, pvsm):
        rep = dict(field=self.a.field, time=self.t, component=self.a.component,
                   cells=self.n_cells(self.values[0]),
                   case=self.cell_range(self.values[0], "value"),
                   reference=self.cell_range(self.values[1], "value"),
                   difference=self.cell_range(self.diff, "difference"),
                   cut=self.cut, normal="xyz"[self.normal], png=png, pvsm=pvsm, clouds=[])
        for case, name, c in self.clouds:
            info = c.GetDataInformation()
            arr = c.GetPointDataInformation().GetArray("cloudvalue")
            rep["clouds"].append(dict(case=os.path.abspath(case), cloud=name,
                                      parcels=info.GetNumberOfPoints(),
                                      range=list(arr.GetRange(0)) if arr else None))
        return rep


def draw(scene, png, pvsm, size):
    """The layout (fields in a row, clouds under them), the shared colour maps, the files."""
    pv, a = scene.pv, scene.a
    rows = 2 if scene.clouds else 1
    layout = pv.CreateLayout("side by side")
    cells = split(layout, rows, 3)
    lo = min(scene.cell_range(scene.values[0], "value")[0],
             scene.cell_range(scene.values[1], "value")[0])
    hi = max(scene.cell_range(scene.values[0], "value")[1],
             scene.cell_range(scene.values[1], "value")[1])
    d = scene.cell_range(scene.diff, "difference")
    dmax = max(abs(d[0]), abs(d[1])) or 1.0
    what = a.field if a.component == "mag" else f"{a.field}.{a.component}"
    ref_what = a.reference_expr or (a.reference_field or a.field)
    titles = [f"{a.label}: {what}", f"{a.reference_label}: {ref_what}",
              f"difference {a.label} - {a.reference_label}"]
    lut = pv.GetColorTransferFunction("value")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(lo, hi if hi > lo else lo + 1.0)
    dlut = pv.GetColorTransferFunction("difference")
    dlut.ApplyPreset("Cool to Warm", True)
    dlut.AutomaticRescaleRangeMode = "Never"
    dlut.RescaleTransferFunction(-dmax, dmax)
    views = []
    fix_ranges = [(lut, lo, hi if hi > lo else lo + 1.0), (dlut, -dmax, dmax)]
    for k, (src, array) in enumerate(zip(scene.shown, ["value", "value", "difference"])):
        v = new_view(pv, layout, cells[0][k], scene)
        disp = pv.Show(src, v)
        pv.ColorBy(disp, ("CELLS", array))
        disp.SetScalarBarVisibility(v, True)
        bar_style(pv.GetScalarBar(lut if array == "value" else dlut, v),
                  what if array == "value" else "difference")
        title(pv, v, titles[k] + f"   t = {scene.t:g} s")
        views.append(v)
    if scene.clouds:
        clut = pv.GetColorTransferFunction("cloudvalue")
        clut.ApplyPreset("Inferno (matplotlib)", True)
        clut.AutomaticRescaleRangeMode = "Never"
        r = [c.GetPointDataInformation().GetArray("cloudvalue") for _, _, c in scene.clouds]
        r = [x.GetRange(0) for x in r if x]
        if r:
            fix_ranges.append((clut, min(x[0] for x in r), max(x[1] or 1.0 for x in r)))
        for k, (case, name, c) in enumerate(scene.clouds):
            v = new_view(pv, layout, cells[1][k], scene)
            outline = pv.Show(scene.values[0], v)
            outline.SetRepresentationType("Outline")
            outline.AmbientColor = outline.DiffuseColor = [0.3, 0.3, 0.3]
            disp = pv.Show(c, v)
            disp.SetRepresentationType("Points")
            disp.PointSize = 1.5
            pv.ColorBy(disp, ("POINTS", "cloudvalue"))
            disp.SetScalarBarVisibility(v, True)
            bar_style(pv.GetScalarBar(clut, v), f"|{a.cloud_field}| of the parcels")
            label = a.label if os.path.abspath(case) == os.path.abspath(a.case) else a.reference_label
            n = c.GetDataInformation().GetNumberOfPoints()
            title(pv, v, f"{label}: cloud {name}, {n} parcels")
            views.append(v)
    if scene.clouds:
        v = new_view(pv, layout, cells[1][2], scene)
        title(pv, v, summary(scene), location="Upper Left Corner")
    for f, lo_, hi_ in fix_ranges:  # after ColorBy, which rescales to the data shown
        f.RescaleTransferFunction(lo_, hi_)
    w = size[0]
    h = size[1] or int(w / 3 * (aspect(scene) * 1.15 + 0.12)) * rows
    for v in views:
        camera(v, scene, (h / rows) / (w / 3))
    layout.SetSize(w, h)
    pv.SaveScreenshot(png, layout, SaveAllViews=1, ImageResolution=[w, h])
    pv.SaveState(pvsm)


def split(layout, rows, cols):
    """Cells of a rows x cols grid of a layout (layout cell k splits into 2k+1, 2k+2)."""
    row_cells = [0] if rows == 1 else [1, 2]
    if rows == 2:
        layout.SplitVertical(0, 0.5)
    grid = []
    for rc in row_cells:
        layout.SplitHorizontal(rc, 1.0 / cols)
        right = 2 * rc + 2
        layout.SplitHorizontal(right, 0.5)
        grid.append([2 * rc + 1, 2 * right + 1, 2 * right + 2])
    return grid


def new_view(pv, layout, cell, scene):
    v = pv.CreateView("RenderView")
    layout.AssignView(cell, v)
    v.OrientationAxesVisibility = 0
    v.Background = [1.0, 1.0, 1.0]
    try:
        v.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    v.ViewTime = scene.t
    return v


def title(pv, view, text, location="Upper Center"):
    t = pv.Text(Text=text)
    d = pv.Show(t, view)
    d.WindowLocation = location
    d.Justification = "Left" if "Left" in location else "Center"
    d.FontSize = 14
    d.Color = [0.0, 0.0, 0.0]


def bar_style(bar, text):
    bar.Title = text
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    bar.TitleFontSize = bar.LabelFontSize = 13
    bar.RangeLabelFormat = "%-#.4g"
    bar.WindowLocation = "Any Location"
    bar.Position = [0.87, 0.1]
    bar.ScalarBarLength = 0.75


def summary(scene):
    """The data ranges, as text for the panel beside the clouds."""
    a = scene.a
    r = scene.report("", "")
    lines = [f"{a.field} ({a.component}) at t = {scene.t:g} s, {r['cells']} cells",
             f"{a.label}: {r['case'][0]:.5g} .. {r['case'][1]:.5g}",
             f"{a.reference_label}: {r['reference'][0]:.5g} .. {r['reference'][1]:.5g}",
             f"difference: {r['difference'][0]:.4g} .. {r['difference'][1]:.4g}"]
    for c in r["clouds"]:
        who = a.label if c["case"] == os.path.abspath(a.case) else a.reference_label
        rng = c["range"] or [float("nan")] * 2
        lines.append(f"{who} cloud {c['cloud']}: {c['parcels']} parcels, |{a.cloud_field}| "
                     f"{rng[0]:.4g} .. {rng[1]:.4g}")
    return "\n".join(lines)


def aspect(scene):
    """Height over width of the drawn plane, bounded so a long domain still gets a readable
    view."""
    b = scene.values[0].GetDataInformation().GetBounds()
    k = scene.normal
    axes = [0, 2] if k == 1 else [i for i in range(3) if i != k]
    w, h = (b[2 * axes[0] + 1] - b[2 * axes[0]]), (b[2 * axes[1] + 1] - b[2 * axes[1]])
    return max(0.35, min(2.0, (h / w) if w > 0 else 1.0))


def camera(view, scene, view_aspect):
    """Look along the normal with a parallel projection, the next axis up (z when looking along
    x or y), the drawn plane filling the view (of height/width `view_aspect`)."""
    k = scene.normal
    b = scene.values[0].GetDataInformation().GetBounds()
    axes = [i for i in range(3) if i != k]
    if k == 1:
        axes = [0, 2]
    w = b[2 * axes[0] + 1] - b[2 * axes[0]]
    h = b[2 * axes[1] + 1] - b[2 * axes[1]]
    c = [0.5 * (b[2 * i] + b[2 * i + 1]) for i in range(3)]
    pos = list(c)
    pos[k] += 10.0 * max(w, h, 1e-12)
    # the drawn plane left of centre: the colour bar stands at the right
    shift = 0.5 * max(h / view_aspect, w) * 1.25 * 0.1
    c[axes[0]] += shift
    pos[axes[0]] += shift
    view.CameraFocalPoint = c
    view.CameraPosition = pos
    view.CameraViewUp = [0.0, 1.0, 0.0] if k == 2 else [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    # half the visible height; room for the title above and the colour bar beside
    view.CameraParallelScale = 0.5 * max(h, w * view_aspect) * 1.3


def script(argv):
    a = parse(argv)
    png = os.path.abspath(a.png or f"side_by_side_{a.field}.png")
    pvsm = os.path.abspath(a.pvsm or os.path.splitext(png)[0] + ".pvsm")
    scene = Scene(a)
    draw(scene, png, pvsm, a.size)
    print(REPORT + json.dumps(scene.report(png, pvsm)), flush=True)


if __name__ == "__main__":
    try:
        import paraview.simple  # noqa: F401  (under pvpython)
        in_paraview = True
    except ImportError:
        in_paraview = False
    if in_paraview:
        script(sys.argv[1:])
    else:
        sys.exit(main())
