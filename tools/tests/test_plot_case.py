"""rarefoam-tools plot-case: the pictures of the tutorials' READMEs. Fails when the PNG is
missing or blank, or the range it reports is not the field's (read by fluidfoam)."""
import os
import subprocess
import sys

import fluidfoam
import matplotlib.image
import numpy as np
import pytest

from rarefoam_tools import foam, plot_case


def not_blank(png):
    img = matplotlib.image.imread(png)
    assert img.shape[0] > 200 and img.shape[1] > 200
    assert img[..., :3].std() > 0.05, f"{png} is blank"


def test_flat_plate(flat_plate, tmp_path):
    out = str(tmp_path / "flatPlate.png")
    r = plot_case.plot(plot_case.parse([flat_plate, "UMean", "--out", out]))
    not_blank(out)
    u = fluidfoam.readfield(flat_plate, foam.latest_time(flat_plate), "UMean", verbose=False)
    mag = np.linalg.norm(u, axis=0)
    assert r["min"] == pytest.approx(mag.min(), rel=1e-12)
    assert r["max"] == pytest.approx(mag.max(), rel=1e-12)
    assert r["parcels"] == len(foam.cloud_field(flat_plate, foam.latest_time(flat_plate), "dsmc",
                                                "positions"))


def test_sedimentation_3d(sedimentation, tmp_path):
    """A 3-D case: the middle layer of cells, the parcels projected."""
    out = str(tmp_path / "sedimentation.png")
    t = foam.find_time(sedimentation, 0.01)
    name = [f for f in os.listdir(os.path.join(sedimentation, t)) if f.startswith("alpha.")][0]
    r = plot_case.plot(plot_case.parse([sedimentation, name, "--time", "0.01", "--out", out]))
    not_blank(out)
    assert r["parcels"] == 162232


def test_command_from_any_directory(flat_plate, tmp_path):
    """The console entry point runs outside the checkout."""
    out = str(tmp_path / "cli.png")
    r = subprocess.run([sys.executable, "-m", "rarefoam_tools.cli", "plot-case", flat_plate,
                        "rhoNMean", "--out", out], cwd=str(tmp_path), capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert "plot-case:" in r.stdout and os.path.exists(out)
