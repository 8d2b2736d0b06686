"""Where the rarefoam binary and the repository's files are, from any working directory."""
import os
import shutil

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


def checkout_root():
    """The repository root when the package runs from a checkout (tools/rarefoam_tools), else
    None (an installed copy in site-packages)."""
    top = os.path.dirname(os.path.dirname(PACKAGE_DIR))
    return top if os.path.exists(os.path.join(top, "Cargo.toml")) else None


def rarefoam_binary(explicit=None):
    """The rarefoam binary: `explicit`, else $RAREFOAM, else `rarefoam` on PATH, else the
    checkout's target/release/rarefoam."""
    for c in (explicit, os.environ.get("RAREFOAM")):
        if c:
            return os.path.abspath(c) if os.sep in c else (shutil.which(c) or c)
    on_path = shutil.which("rarefoam")
    if on_path:
        return on_path
    top = checkout_root()
    if top:
        b = os.path.join(top, "target", "release", "rarefoam")
        if os.path.exists(b):
            return b
    raise FileNotFoundError("no rarefoam binary: set RAREFOAM=/path/to/rarefoam, put rarefoam "
                            "on PATH or build the checkout (cargo build --release)")
