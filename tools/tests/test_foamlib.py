"""foamlib (FoamCase, its time directories and fields, FoamFile) on rarefoam's output, gas fields
and clouds; each test fails when foamlib cannot read what rarefoam writes or reads other values
than fluidfoam / the tools' cloud reader."""
import os

import fluidfoam
import foamlib
import numpy as np

from rarefoam_tools import foam


def test_case_times_and_fields(flat_plate):
    case = foamlib.FoamCase(flat_plate)
    times = [t.time for t in case]
    assert times == [0.0, 5e-5, 1e-4]
    last = case[-1]
    assert "UMean" in last and "rhoNMean" in last
    u = np.asarray(last["UMean"].internal_field)
    assert u.shape == (1250, 3)
    np.testing.assert_allclose(u, fluidfoam.readfield(flat_plate, last.name, "UMean",
                                                      verbose=False).T, rtol=1e-12)
    patches = set(last["UMean"].boundary_field)
    assert {"freestream", "plate"} <= patches
    dim = last["UMean"].dimensions
    assert (dim.length, dim.time, dim.mass) == (1, -1, 0)


def test_dsmc_cloud_fields(flat_plate):
    """The DSMC cloud's per-parcel fields (binary): U, typeId; one count with `positions`."""
    t = foam.latest_time(flat_plate)
    d = os.path.join(flat_plate, t, "lagrangian", "dsmc")
    u = np.asarray(foamlib.FoamFile(os.path.join(d, "U"))[None])
    ty = np.asarray(foamlib.FoamFile(os.path.join(d, "typeId"))[None])
    n = len(foam.cloud_field(flat_plate, t, "dsmc", "positions"))
    assert u.shape == (n, 3) and ty.shape == (n,)
    np.testing.assert_allclose(u, foam.cloud_field(flat_plate, t, "dsmc", "U"), rtol=1e-12)


def test_kinematic_cloud_fields(sedimentation):
    """The kinematicCloud's d, nParticle, U (ascii): 162,232 parcels of 749 grains of 0.3 mm."""
    t = foam.find_time(sedimentation, 0.01)
    clouds = foam.cloud_names(sedimentation, t)
    assert clouds
    d = os.path.join(sedimentation, t, "lagrangian", clouds[0])
    diam = np.asarray(foamlib.FoamFile(os.path.join(d, "d"))[None])
    npart = np.asarray(foamlib.FoamFile(os.path.join(d, "nParticle"))[None])
    u = np.asarray(foamlib.FoamFile(os.path.join(d, "U"))[None])
    assert diam.shape == (162232,) and np.allclose(diam, 3e-4)
    assert np.allclose(npart, 749)
    assert u.shape == (162232, 3) and u[:, 2].mean() < 0  # falling


def test_cloud_headers_like_dsmcfoam(fsp_pair):
    """The cloud files carry the classes dsmcFoam gives them (vectorField, labelField, ...)."""
    ours, theirs = fsp_pair
    for name in ("U", "typeId", "Ei"):
        a = foamlib.FoamFile(os.path.join(ours, "2e-05", "lagrangian", "dsmc", name))
        b = foamlib.FoamFile(os.path.join(theirs, "2e-05", "lagrangian", "dsmc", name))
        assert a.class_ == b.class_, name
        assert np.shape(a[None])[1:] == np.shape(b[None])[1:], name
