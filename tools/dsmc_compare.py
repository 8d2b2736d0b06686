#!/usr/bin/env python3
"""dsmcFoam against rarefoam on a Debian dsmcFoam tutorial: rarefoam_tools.dsmc_compare, runnable
from a checkout without installing the package (`rarefoam-tools dsmc-compare` once installed).

    python3 tools/dsmc_compare.py freeSpacePeriodic [--end 1e-3] [--write 1e-4] [--keep DIR]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rarefoam_tools.dsmc_compare import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
