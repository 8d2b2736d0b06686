#!/usr/bin/env python3
"""tutorials/sedimentation against Debian's MPPICFoam: rarefoam_tools.sedimentation, runnable from
a checkout without installing the package (`rarefoam-tools sedimentation` once installed).

    python3 tools/sedimentation_mppicfoam.py positions FILE
    python3 tools/sedimentation_mppicfoam.py run --rarefoam DIR [--variants ...] [--out DIR]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rarefoam_tools.sedimentation import *  # noqa: E402,F401,F403  (build_case, positions, ...)
from rarefoam_tools.sedimentation import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
