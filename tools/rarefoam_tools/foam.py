"""Reading OpenFOAM case directories (rarefoam's, dsmcFoam's, MPPICFoam's) for the tools.

Fields and meshes are read with fluidfoam (the reader OpenFOAM users already have), the legacy
VTK that `rarefoam toVTK` writes with meshio; this module only adds the case bookkeeping around
them: the time directories, a uniform field expanded to the cells, the clouds of a time.
"""
import contextlib
import io
import os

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
    """A per-parcel field of a cloud (<time>/lagrangian/<cloud>/<name>) through fluidfoam."""
    import fluidfoam

    with contextlib.redirect_stdout(io.StringIO()):
        v = fluidfoam.readfield(case, time, os.path.join("lagrangian", cloud, name),
                                verbose=False)
    v = np.asarray(v, dtype=float)
    return v.T if v.ndim == 2 else v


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
