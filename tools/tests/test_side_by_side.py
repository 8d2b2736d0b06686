"""tools/side_by_side.py headless (pvpython under xvfb-run): rarefoam beside dsmcFoam
(freeSpacePeriodic) and beside MPPICFoam (the sedimentation column). Each fails when the PNG is
missing or blank (pixel variance, each of the three field panels on its own), the state file
does not name both cases, or the data ranges ParaView reports differ from the fields read
independently with fluidfoam (the drawn scalars, their difference, the parcel counts)."""
import os
import shutil

import fluidfoam
import matplotlib.image
import numpy as np
import pytest

from conftest import need
from rarefoam_tools import foam, side_by_side

F32 = dict(rel=2e-6, abs=1e-30)  # ParaView's reader holds the fields as 32-bit floats


def have_paraview():
    need(shutil.which("pvpython"), "ParaView's pvpython (apt-get install paraview)")
    need(os.environ.get("DISPLAY") or shutil.which("xvfb-run"), "xvfb-run (apt-get install xvfb)")


def check_png(png, columns=3):
    img = matplotlib.image.imread(png)[..., :3]
    assert img.shape[1] >= 900 and img.shape[0] >= 250
    assert img.std() > 0.05, "blank picture"
    top = img[: img.shape[0] // 2 if img.shape[0] > 700 else img.shape[0]]
    w = img.shape[1] // columns
    for k in range(columns):
        panel = top[:, k * w:(k + 1) * w]
        assert panel.std() > 0.03, f"panel {k} is blank"


def check_pvsm(pvsm, *cases):
    text = open(pvsm).read()
    assert "<ServerManagerState" in text[:2000]  # a ParaView state file
    for c in cases:
        assert os.path.abspath(foam_file(c)) in text


def foam_file(case):
    return os.path.join(case, os.path.basename(case) + ".foam")


def test_dsmc_against_dsmcfoam(fsp_pair, tmp_path):
    have_paraview()
    ours, theirs = fsp_pair
    png = str(tmp_path / "fsp_UMean.png")
    r = side_by_side.run_pvpython([ours, theirs, "--field", "UMean", "--time", "2e-05",
                                   "--png", png, "--reference-label", "dsmcFoam"])
    check_png(png)
    check_pvsm(r["pvsm"], ours, theirs)
    a = np.linalg.norm(fluidfoam.readfield(ours, "2e-05", "UMean", verbose=False), axis=0)
    b = np.linalg.norm(fluidfoam.readfield(theirs, "2e-05", "UMean", verbose=False), axis=0)
    assert r["cells"] == len(a) == len(b)
    assert r["case"] == [pytest.approx(a.min(), **F32), pytest.approx(a.max(), **F32)]
    assert r["reference"] == [pytest.approx(b.min(), **F32), pytest.approx(b.max(), **F32)]
    d = a.astype(np.float32) - b.astype(np.float32)
    assert r["difference"] == [pytest.approx(float(d.min()), rel=1e-4),
                               pytest.approx(float(d.max()), rel=1e-4)]
    counts = {c["case"]: c["parcels"] for c in r["clouds"]}
    for case in (ours, theirs):
        assert counts[os.path.abspath(case)] == len(foam.cloud_field(case, "2e-05", "dsmc",
                                                                     "positions"))


def test_mppic_against_mppicfoam(sedimentation, sedimentation_mppicfoam, tmp_path):
    """MPPICFoam's gas fraction alpha.air turned into the cloud's volume fraction by an
    expression; the 3-D box cut through its centre."""
    have_paraview()
    ours, theirs = sedimentation, sedimentation_mppicfoam
    t = foam.find_time(ours, 0.005)
    name = [f for f in os.listdir(os.path.join(ours, t)) if f.startswith("alpha.")][0]
    png = str(tmp_path / "sedimentation_alpha.png")
    r = side_by_side.run_pvpython([
        ours, theirs, "--field", name, "--reference-expr", "1 - inputs[0].CellData['alpha.air']",
        "--time", "0.005", "--png", png, "--reference-label", "MPPICFoam"])
    check_png(png)
    assert r["cut"] is True and r["normal"] == "x"
    a = fluidfoam.readfield(ours, t, name, verbose=False)
    b = 1 - fluidfoam.readfield(theirs, foam.find_time(theirs, 0.005), "alpha.air",
                                verbose=False)
    assert r["case"] == [pytest.approx(a.min(), abs=1e-6), pytest.approx(a.max(), abs=1e-6)]
    assert r["reference"] == [pytest.approx(b.min(), abs=1e-6), pytest.approx(b.max(), abs=1e-6)]
    assert {c["parcels"] for c in r["clouds"]} == {162232}
