"""Reading OpenFOAM case directories (rarefoam's, dsmcFoam's, MPPICFoam's) for the tools.

Fields and meshes are read with fluidfoam (the reader OpenFOAM users already have), the legacy
VTK of the cells that `rarefoam toVTK` writes with meshio; this module adds the case bookkeeping
around them (the time directories, a uniform field expanded to the cells) and one reader of the
clouds' files (<time>/lagrangian/<cloud>/<field>, `positions` included), because none of the
clients reads them: fluidfoam's readfield wants an internalField, meshio reads neither legacy
POLYDATA (toVTK's clouds) nor .vtp (foamToVTK's), and foamlib parses the per-parcel fields but
takes minutes on a `positions` file of a few hundred parcels (dsmcFoam's as ours).
"""
import contextlib
import gzip
import io
import os
import re

import numpy as np


def time_dirs(case):
    """[(time as float, directory name)] of the time directories of a case, sorted by time."""
    out = []
    for name in os.listdir(case):
        try:
            t = float(name)
        except ValueError:
            continue
        if os.path.isdir(os.path.join(case, name)):
            out.append((t, name))
    return sorted(out)


def latest_time(case, after_zero=True):
    """Name of the latest time directory (after 0 unless `after_zero` is False)."""
    ts = [n for t, n in time_dirs(case) if t > 0 or not after_zero]
    if not ts:
        raise FileNotFoundError(f"{case}: no time directory")
    return ts[-1]


def find_time(case, t, tol=1e-9):
    """Name of the time directory at time t (None when there is none)."""
    if isinstance(t, str) and not _is_number(t):
        return latest_time(case) if t == "latest" else None
    for v, name in time_dirs(case):
        if abs(v - float(t)) <= tol * max(1.0, abs(v)):
            return name
    return None


def _is_number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def has_field(case, time, name):
    p = os.path.join(case, time, name)
    return os.path.exists(p) or os.path.exists(p + ".gz")


def n_cells(case):
    """Number of cells of the case's polyMesh (from its owner file's note or the labels)."""
    import fluidfoam.readof as rof

    owner = rof.OpenFoamFile(os.path.join(case, "constant", "polyMesh"), name="owner",
                             verbose=False)
    return int(owner.nb_cell)


def read_cells(case, time, name, ncells=None):
    """internalField of a vol field as an array over the cells: shape (ncells,) for a scalar,
    (ncells, 3) for a vector; a uniform field is expanded to the cells."""
    import fluidfoam

    with contextlib.redirect_stdout(io.StringIO()):
        v = fluidfoam.readfield(case, time, name, verbose=False)
    v = np.asarray(v, dtype=float)
    if v.ndim == 2:
        v = v.T  # fluidfoam: (3, ncells)
    if ncells is None and v.shape[0] <= 3 and v.ndim == 1:
        ncells = n_cells(case)
    if ncells is not None and v.shape[0] != ncells:
        if v.size == 1:
            v = np.full(ncells, float(v.reshape(-1)[0]))
        elif v.ndim == 1 and v.size == 3:
            v = np.tile(v, (ncells, 1))
        elif v.ndim == 2 and v.shape[0] == 1:
            v = np.tile(v[0], (ncells, 1))
    return v


def cloud_names(case, time):
    """Names of the clouds written at a time (folders of <time>/lagrangian with positions)."""
    d = os.path.join(case, time, "lagrangian")
    if not os.path.isdir(d):
        return []
    return sorted(c for c in os.listdir(d)
                  if os.path.exists(os.path.join(d, c, "positions"))
                  or os.path.exists(os.path.join(d, c, "positions.gz")))


def cloud_field(case, time, cloud, name):
    """A per-parcel field of a cloud (<time>/lagrangian/<cloud>/<name>): an array (n,) of a
    scalar or label field, (n, 3) of a vector field, or, for `positions` (OpenFOAM's
    "(x y z) celli" form, as dsmcFoam and rarefoam write it), the points (n, 3)."""
    path = os.path.join(case, time, "lagrangian", cloud, name)
    if not os.path.exists(path) and os.path.exists(path + ".gz"):
        path += ".gz"
    with (gzip.open if path.endswith(".gz") else open)(path, "rb") as f:
        raw = f.read()
    head, body = _split_header(raw, path)
    fmt = _entry(head, "format") or b"ascii"
    cls = _entry(head, "class") or b""
    arch = (_entry(head, "arch") or b"label=32;scalar=64").decode()
    label = 8 if "label=64" in arch else 4
    scal = 4 if "scalar=32" in arch else 8
    m = re.match(rb"\s*(\d+)\s*\(", body)
    if m is None:  # uniform list: N{value}
        m2 = re.match(rb"\s*(\d+)\s*\{([^}]*)\}", body)
        if m2 is None:
            raise ValueError(f"{path}: no list")
        vals = [float(x) for x in m2.group(2).strip(b"() ").split()]
        return np.tile(np.array(vals), (int(m2.group(1)), 1)).squeeze()
    n, data = int(m.group(1)), body[m.end():]
    positions = name == "positions" or b"Cloud" in cls
    if fmt.strip() == b"binary":
        return _binary_list(data, n, cls, positions, label, scal, path)
    if positions:
        pts = re.findall(rb"\(([^()]*)\)", data[:data.rfind(b")")])
        return np.array([p.split() for p in pts[:n]], dtype=float).reshape(n, 3)
    text = data[:data.rfind(b")")].replace(b"(", b" ").replace(b")", b" ")
    v = np.array(text.split(), dtype=float)
    return v.reshape(n, -1).squeeze(axis=1) if v.size == n else v.reshape(n, -1)


def _split_header(raw, path):
    m = re.search(rb"FoamFile\s*\{(.*?)\}", raw, re.S)
    if m is None:
        raise ValueError(f"{path}: no FoamFile header")
    rest = raw[m.end():]
    rest = re.sub(rb"^(\s*//[^\n]*\n)*", b"", rest)  # the comment line after the header
    return m.group(1), rest


def _entry(head, key):
    m = re.search(rb"\b" + key.encode() + rb"\s+([^;]*);", head)
    return m.group(1).strip(b'" ') if m else None


def _binary_list(data, n, cls, positions, label, scal, path):
    if positions:  # n x "(" point label ")" + newline, as OpenFOAM's binary Cloud writes it
        dt = np.dtype([("o", "S1"), ("p", f"<f{scal}", 3), ("c", f"<i{label}"), ("e", "S2")])
        a = np.frombuffer(data[1:1 + n * dt.itemsize], dtype=dt, count=n)
        return a["p"].astype(float)
    if b"vector" in cls.lower():
        return np.frombuffer(data, dtype=f"<f{scal}", count=3 * n).reshape(n, 3).astype(float)
    if b"label" in cls.lower():
        return np.frombuffer(data, dtype=f"<i{label}", count=n).astype(float)
    return np.frombuffer(data, dtype=f"<f{scal}", count=n).astype(float)


def read_vtk_cells(path, name):
    """A cell array of a legacy VTK file (`rarefoam toVTK`, foamToVTK) through meshio, as one
    array over all cells."""
    import meshio

    m = meshio.read(path)
    return np.concatenate([np.asarray(b) for b in m.cell_data[name]])


def bounds(values):
    """(min, max) of a field: of the magnitude for a vector."""
    v = np.asarray(values, dtype=float)
    if v.ndim == 2:
        v = np.linalg.norm(v, axis=1)
    return float(v.min()), float(v.max())
