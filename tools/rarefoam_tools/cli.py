"""The `rarefoam-tools` command: one entry point, a subcommand per tool.

    rarefoam-tools plot-case CASE FIELD [--time T] [--out PNG]     a picture of one case
    rarefoam-tools side-by-side CASE REFERENCE --field F [...]       ParaView: both and their difference
    rarefoam-tools dsmc-compare TUTORIAL [...]                       rarefoam against Debian's dsmcFoam
    rarefoam-tools sedimentation positions FILE | run [...]          tutorials/sedimentation, MPPICFoam
    rarefoam-tools tools-dir                                         where the package lives
"""
import sys

COMMANDS = {
    "plot-case": ("rarefoam_tools.plot_case", "a PNG of a field (and clouds) of one case"),
    "side-by-side": ("rarefoam_tools.side_by_side", "ParaView PNG + .pvsm: case, reference, difference"),
    "dsmc-compare": ("rarefoam_tools.dsmc_compare", "rarefoam against Debian's dsmcFoam on a tutorial"),
    "sedimentation": ("rarefoam_tools.sedimentation", "tutorials/sedimentation against MPPICFoam"),
}


def usage():
    lines = ["usage: rarefoam-tools COMMAND [ARGS...]   (COMMAND --help for its options)", ""]
    lines += [f"  {k:<14} {v[1]}" for k, v in COMMANDS.items()]
    lines += [f"  {'tools-dir':<14} print the folder of the installed package"]
    return "\n".join(lines)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(usage())
        return 0
    cmd, rest = argv[0], argv[1:]
    if cmd == "tools-dir":
        from . import locate
        print(locate.PACKAGE_DIR)
        return 0
    if cmd not in COMMANDS:
        print(f"rarefoam-tools: unknown command {cmd!r}\n\n{usage()}", file=sys.stderr)
        return 2
    import importlib
    mod = importlib.import_module(COMMANDS[cmd][0])
    return mod.main(rest) or 0


if __name__ == "__main__":
    sys.exit(main())
