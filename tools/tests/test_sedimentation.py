"""The sedimentation comparison's pieces that need no solver: the seeded parcel positions (the
tutorial's Allrun and the MPPICFoam case use the same file), the MPPICFoam case builder, the
kinematic solution, the bed-top measure, the table and plot."""
import os
import subprocess
import sys

import numpy as np
import pytest

from rarefoam_tools import foam, sedimentation as s

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_positions_seeded_inside_the_box(tmp_path):
    a = s.positions()
    assert a.shape == (s.N_PARCELS, 3)
    assert np.array_equal(a, s.positions())
    assert (np.abs(a[:, :2]) < s.L / 2).all() and (a[:, 2] > 0).all() and (a[:, 2] < s.H).all()
    assert s.ALPHA0 == pytest.approx(0.3007, abs=1e-4)


def test_old_script_path_from_another_directory(tmp_path):
    """tools/sedimentation_mppicfoam.py keeps working from anywhere (the regression recorder
    and benches/mppic.rs call it)."""
    out = tmp_path / "kinematicCloudPositions"
    subprocess.run([sys.executable, os.path.join(TOOLS, "sedimentation_mppicfoam.py"),
                    "positions", str(out)], cwd=str(tmp_path), check=True)
    lines = out.read_text().splitlines()
    assert lines[lines.index("(") - 1] == str(s.N_PARCELS)


def test_case_builder(tmp_path):
    d = str(tmp_path / "case")
    s.build_case(d, s.VARIANTS["tutorial"], 0.01)
    for f in ("system/controlDict", "system/blockMeshDict", "constant/kinematicCloudProperties",
              "constant/kinematicCloudPositions", "0/U.air", "0/p"):
        assert os.path.exists(os.path.join(d, f)), f
    props = open(os.path.join(d, "constant/kinematicCloudProperties")).read()
    assert "isotropyModel stochastic" in props and "e 0.85" in props


def test_kinematic_profile_and_bed_top():
    zc = (np.arange(s.NZ) + 0.5) * s.H / s.NZ
    settled = s.kinematic_profile(0.6, zc)
    assert s.bed_top(settled) == pytest.approx(s.SETTLED, abs=s.H / s.NZ)
    top, bed = s.kinematic(0.1)
    assert top == pytest.approx(0.3 - 0.049) and 0 < bed < top


def test_table_and_plot_labels(tmp_path):
    """Readers' labels only: the variants' descriptions, the kinematic solution, the 0.150 m
    line."""
    zc = (np.arange(s.NZ) + 0.5) * s.H / s.NZ
    prof = {t: s.kinematic_profile(t, zc) for t in s.TIMES}
    results = {"rarefoam, tutorials/sedimentation": prof, s.LABELS["tutorial"]: prof}
    text, summary = s.table(results)
    assert "| rarefoam, tutorials/sedimentation | 0.6 | 0.15" in text
    png = str(tmp_path / "p.png")
    s.plot(results, png)
    assert os.path.getsize(png) > 10000


def test_profiles_from_a_run(sedimentation):
    """rarefoam_profiles reads the run's alpha field at 0.01 s (through fluidfoam)."""
    prof = s.rarefoam_profiles(sedimentation, [0.01])
    assert prof[0.01].shape == (s.NZ,)
    assert prof[0.01].mean() == pytest.approx(s.ALPHA0, abs=0.005)
    assert foam.find_time(sedimentation, 0.01) is not None
