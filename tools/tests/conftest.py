"""Cases the tests read: short runs of rarefoam (and, where installed, of Debian's dsmcFoam and
MPPICFoam on the same setup), made once per test session.

The rarefoam binary: $RAREFOAM, else `rarefoam` on PATH, else the checkout's
target/release/rarefoam. Debian's solvers are needed where a test compares with them; without
them those tests are skipped, unless RAREFOAM_TOOLS_REQUIRE_ALL=1 (set by .ci/python), which
turns every such skip into a failure.
"""
import os
import re
import shutil
import subprocess

import pytest

from rarefoam_tools import locate

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOP = os.path.dirname(TOOLS)
DEBIAN = "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam"
REQUIRE_ALL = os.environ.get("RAREFOAM_TOOLS_REQUIRE_ALL") == "1"


def need(condition, why):
    """Skip (or, under RAREFOAM_TOOLS_REQUIRE_ALL=1, fail) when a reference tool is missing."""
    if not condition:
        if REQUIRE_ALL:
            pytest.fail(f"required by RAREFOAM_TOOLS_REQUIRE_ALL: {why}")
        pytest.skip(why)


def foam_env():
    return dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))


def set_entry(path, key, value):
    text = open(path).read()
    new, n = re.subn(rf"(?m)^{key}\s+[^;]*;", f"{key} {value};", text)
    assert n == 1, f"{path}: no {key}"
    open(path, "w").write(new)


def copy_case(src, dst, end, write):
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("log.*", "polyMesh", "VTK"))
    subprocess.run(["find", dst, "-name", "*.gz", "-exec", "gunzip", "-f", "{}", "+"], check=True)
    set_entry(os.path.join(dst, "system", "controlDict"), "endTime", end)
    set_entry(os.path.join(dst, "system", "controlDict"), "writeInterval", write)
    return dst


def sh(cmd, cwd, log, env=None):
    with open(os.path.join(cwd, log), "w") as f:
        r = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {cwd}: see {log}\n"
                           + open(os.path.join(cwd, log)).read()[-2000:])


@pytest.fixture(scope="session")
def rarefoam():
    try:
        return locate.rarefoam_binary()
    except FileNotFoundError as e:
        pytest.fail(str(e))


def run_rarefoam(binary, case, init=True):
    sh([binary, "blockMesh", "-case", case], case, "log.blockMesh")
    if init and os.path.exists(os.path.join(case, "system", "dsmcInitialiseDict")):
        sh([binary, "dsmcInitialise", "-case", case], case, "log.dsmcInitialise")
    sh([binary, "run", "-case", case, "--threads", "2"], case, "log.run")
    return case


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cases"))


@pytest.fixture(scope="session")
def flat_plate(rarefoam, work):
    """tutorials/dsmc/flatPlate, 200 steps (binary fields and cloud, as the tutorial writes)."""
    d = copy_case(os.path.join(TOP, "tutorials", "dsmc", "flatPlate"),
                  os.path.join(work, "flatPlate"), "1e-4", "5e-5")
    return run_rarefoam(rarefoam, d)


@pytest.fixture(scope="session")
def fsp_pair(rarefoam, work):
    """Debian's freeSpacePeriodic, 20 steps, by rarefoam and by dsmcFoam (ascii, the same
    mesh): (ours, theirs)."""
    need(os.path.isdir(os.path.join(DEBIAN, "freeSpacePeriodic")) and shutil.which("dsmcFoam"),
         "Debian's openfoam and openfoam-examples (dsmcFoam, its tutorials)")
    src = os.path.join(DEBIAN, "freeSpacePeriodic")
    ours = run_rarefoam(rarefoam, copy_case(src, os.path.join(work, "fsp_rarefoam"), "2e-5", "1e-5"))
    theirs = copy_case(src, os.path.join(work, "fsp_dsmcFoam"), "2e-5", "1e-5")
    env = foam_env()
    sh(["blockMesh"], theirs, "log.blockMesh", env)
    sh(["dsmcInitialise"], theirs, "log.dsmcInitialise", env)
    sh(["dsmcFoam"], theirs, "log.dsmcFoam", env)
    return ours, theirs


@pytest.fixture(scope="session")
def sedimentation(rarefoam, work):
    """tutorials/sedimentation, 10 steps (the kinematicCloud and its alpha field)."""
    from rarefoam_tools import sedimentation as s

    d = copy_case(os.path.join(TOP, "tutorials", "sedimentation"),
                  os.path.join(work, "sedimentation"), "0.01", "5")
    s.write_positions(os.path.join(d, "constant", "kinematicCloudPositions"))
    return run_rarefoam(rarefoam, d, init=False)


@pytest.fixture(scope="session")
def sedimentation_mppicfoam(work):
    """The same column in Debian's MPPICFoam (tools' case builder), 5 steps."""
    need(shutil.which("MPPICFoam"), "Debian's openfoam (MPPICFoam)")
    from rarefoam_tools import sedimentation as s

    d = os.path.join(work, "sedimentation_mppicfoam")
    s.build_case(d, s.VARIANTS["tutorial"], 0.005)
    set_entry(os.path.join(d, "system", "controlDict"), "writeInterval", "5")
    sh(["blockMesh"], d, "log.blockMesh", foam_env())
    sh(["MPPICFoam"], d, "log.MPPICFoam", foam_env())
    return d
