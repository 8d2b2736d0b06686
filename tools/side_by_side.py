#!/usr/bin/env python3
"""A rarefoam case beside a reference case in ParaView (rarefoam_tools/side_by_side.py).

    xvfb-run -a pvpython tools/side_by_side.py CASE REFERENCE --field F [--time T] [--png OUT]
    python3 tools/side_by_side.py CASE REFERENCE --field F ...   (starts pvpython itself)
"""
import os
import runpy
import sys

here = os.path.dirname(os.path.abspath(__file__))
runpy.run_path(os.path.join(here, "rarefoam_tools", "side_by_side.py"), run_name="__main__")
