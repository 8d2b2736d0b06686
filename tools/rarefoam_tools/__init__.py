"""rarefoam-tools: plots of rarefoam cases and comparisons with OpenFOAM's solvers.

Subcommands of the `rarefoam-tools` command (rarefoam_tools.cli): plot-case, side-by-side,
dsmc-compare, sedimentation, tools-dir.
"""
__version__ = "0.1.0"
