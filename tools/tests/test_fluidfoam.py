"""fluidfoam (readmesh, readfield), the reader OpenFOAM users already have, on rarefoam's output.

Each test fails when fluidfoam cannot read a file rarefoam writes, or reads values other than
those an independent route gives (meshio on `rarefoam toVTK`'s VTK, dsmcFoam's output of the same
case).
"""
import glob
import os
import subprocess

import fluidfoam
import numpy as np

from rarefoam_tools import foam


def test_mesh_and_binary_gas_fields(flat_plate, rarefoam):
    """readmesh and readfield on the binary fields of tutorials/dsmc/flatPlate agree with the
    cell data of the legacy VTK that rarefoam toVTK writes, read by meshio."""
    x, y, z = fluidfoam.readmesh(flat_plate, verbose=False)
    n = foam.n_cells(flat_plate)
    assert len(x) == n == 1250
    assert 0.0 < x.min() < x.max() < 0.1 and 0.0 < y.min() < y.max() < 0.05
    t = foam.latest_time(flat_plate)
    u = fluidfoam.readfield(flat_plate, t, "UMean", verbose=False)
    rho = fluidfoam.readfield(flat_plate, t, "rhoNMean", verbose=False)
    assert u.shape == (3, n) and rho.shape == (n,)
    subprocess.run([rarefoam, "toVTK", "-case", flat_plate], check=True,
                   stdout=subprocess.DEVNULL)
    vtk = [f for f in glob.glob(os.path.join(flat_plate, "VTK", "*.vtk"))
           if f.endswith("_200.vtk")]
    assert vtk, "toVTK wrote no VTK of step 200"
    np.testing.assert_allclose(foam.read_vtk_cells(vtk[0], "rhoNMean"), rho, rtol=1e-12)
    np.testing.assert_allclose(foam.read_vtk_cells(vtk[0], "UMean"), u.T, rtol=1e-12)


def test_patch_values(flat_plate):
    """readfield with boundary= reads a patch of a field rarefoam wrote."""
    t = foam.latest_time(flat_plate)
    p = fluidfoam.readfield(flat_plate, t, "UMean", boundary="plate", verbose=False)
    assert np.asarray(p).size > 0


def test_ascii_fields_like_dsmcfoam(fsp_pair):
    """On the same case (freeSpacePeriodic, ascii) fluidfoam reads rarefoam's fields with the
    shapes it reads dsmcFoam's with, and the means agree within the noise (1 %)."""
    ours, theirs = fsp_pair
    for name in ("UMean", "rhoNMean", "translationalT", "p", "dsmcRhoN", "momentumMean"):
        a = fluidfoam.readfield(ours, "2e-05", name, verbose=False)
        b = fluidfoam.readfield(theirs, "2e-05", name, verbose=False)
        assert a.shape == b.shape, name
    a = fluidfoam.readfield(ours, "2e-05", "rhoNMean", verbose=False)
    b = fluidfoam.readfield(theirs, "2e-05", "rhoNMean", verbose=False)
    assert abs(a.mean() / b.mean() - 1) < 0.01


def test_cloud_volume_fraction(sedimentation):
    """The cloud's volume fraction field of the sedimentation column: 162,232 parcels of 749
    grains of 0.3 mm fill alpha0 = 0.30 of the box."""
    t = foam.find_time(sedimentation, 0.01)
    names = [f for f in os.listdir(os.path.join(sedimentation, t)) if f.startswith("alpha.")]
    assert names, "no alpha.<cloud> field"
    a = fluidfoam.readfield(sedimentation, t, names[0], verbose=False)
    assert a.shape == (15 * 15 * 40,)
    assert abs(a.mean() - 0.3007) < 0.005
