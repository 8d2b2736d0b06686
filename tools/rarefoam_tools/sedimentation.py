#!/usr/bin/env python3
"""Sedimentation in vacuum (tutorials/sedimentation) run with Debian's MPPICFoam, for comparison.

    rarefoam-tools sedimentation positions FILE
    rarefoam-tools sedimentation run --rarefoam DIR [--variants ...] [--out DIR]
    (or python3 tools/sedimentation_mppicfoam.py ..., the same)

Builds the MPPICFoam case equivalent to rarefoam's tutorials/sedimentation: a 0.138 x 0.138 x 0.3 m
box of 15 x 15 x 40 cells, walls all round, 0.3 mm grains at 2500 kg/m3, 162,232 parcels of 749
grains (volume fraction 0.3) at rest, gravity 9.8 m/s2, dt 1e-3 s, wall restitution 0.85, explicit
packing with Harris-Crighton (P_s 10 Pa, beta 2, alphaPacked 0.6, eps 1e-7), dual averaging.
The variants (VARIANTS) change the limiter, the isotropy and damping models and their e.

MPPICFoam always solves for a carrier gas; it is made negligible: density 1e-6 kg/m3, no drag,
`coupled false` (no momentum source to the gas), gravity as a particle force (GravityForce:
m g (1 - rho_c/rho_p), here 1 - 4e-10).

Subcommands:
  positions FILE         write the parcel positions (vectorField, seeded) used by the tutorial
  run [--variants ...]   build, run MPPICFoam (if installed) and compare with rarefoam (if a
                         rarefoam result directory is given with --rarefoam DIR)

Profiles: layer-averaged solid volume fraction 1 - alpha.air over the 15 x 15 cells of each of the
40 layers (MPPICFoam's alpha.air is 1 - the cell volume fraction of the cloud, basic averaging),
at t = 0.1, 0.15, 0.2, 0.6 s. Bed top: the height where the layer profile, read from the top down,
first exceeds alpha_cp/2 = 0.3 (linear interpolation between layer centres).

`positions` needs numpy only; reading the runs needs fluidfoam, the plot matplotlib
(pip install tools/, the rarefoam-tools package).
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

from . import foam

L, H = 0.138, 0.3
NX, NY, NZ = 15, 15, 40
N_PARCELS = 162232
N_PARTICLE = 749
D = 3.0e-4
RHO_P = 2500.0
G = 9.8
DT = 1e-3
ALPHA0 = N_PARCELS * N_PARTICLE * np.pi / 6 * D**3 / (L * L * H)
ALPHA_CP = 0.6
TIMES = [0.1, 0.15, 0.2, 0.6]

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  rarefoam tools/sedimentation_mppicfoam.py
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
"""


def header(cls, loc, obj):
    return HEADER.format(cls=cls, loc=loc, obj=obj)


def positions(seed=20011):
    """Uniform random positions in the box, seeded (numpy PCG64)."""
    rng = np.random.default_rng(seed)
    p = rng.random((N_PARCELS, 3))
    p[:, 0] = (p[:, 0] - 0.5) * L
    p[:, 1] = (p[:, 1] - 0.5) * L
    p[:, 2] = p[:, 2] * H
    # keep them strictly inside (the tracker locates points inside cells)
    eps = 1e-9
    p[:, 0:2] = np.clip(p[:, 0:2], -L / 2 + eps, L / 2 - eps)
    p[:, 2] = np.clip(p[:, 2], eps, H - eps)
    return p


def write_positions(path):
    p = positions()
    with open(path, "w") as f:
        f.write(header("vectorField", "constant", "kinematicCloudPositions"))
        f.write("\n%d\n(\n" % len(p))
        for x in p:
            f.write("(%.9g %.9g %.9g)\n" % tuple(x))
        f.write(")\n")


BLOCK_MESH = """
convertToMeters 1;
vertices
(
    (-0.069 -0.069 0) (0.069 -0.069 0) (0.069 0.069 0) (-0.069 0.069 0)
    (-0.069 -0.069 0.3) (0.069 -0.069 0.3) (0.069 0.069 0.3) (-0.069 0.069 0.3)
);
blocks ( hex (0 1 2 3 4 5 6 7) (15 15 40) simpleGrading (1 1 1) );
edges ();
boundary
(
    walls
    {
        type wall;
        faces ( (0 3 2 1) (4 5 6 7) (0 1 5 4) (1 2 6 5) (2 3 7 6) (3 0 4 7) );
    }
);
"""


def cloud_properties(v):
    """MPPICFoam's kinematicCloudProperties for a variant dict."""
    iso = v.get("isotropy", "none")
    damp = v.get("damping", "none")
    lim = v.get("limiter", "absolute")
    e_lim = v.get("e_limiter", 0.9)
    e_wall = v.get("e_wall", 0.85)
    e_ts = v.get("e_timescale", 0.9)
    return f"""
solution
{{
    active          true;
    coupled         false;
    transient       yes;
    cellValueSourceCorrection off;
    interpolationSchemes {{ rho.air cell; U.air cellPoint; mu.air cell; }}
    averagingMethod dual;
    integrationSchemes {{ U Euler; }}
    sourceTerms {{ schemes {{ U semiImplicit 1; }} }}
}}

constantProperties
{{
    rho0            {RHO_P};
    alphaMax        0.99;
}}

subModels
{{
    particleForces
    {{
        gravity;
    }}
    injectionModels
    {{
        model1
        {{
            type            manualInjection;
            massTotal       0;
            parcelBasisType fixed;
            nParticle       {N_PARTICLE};
            SOI             0;
            positionsFile   "kinematicCloudPositions";
            U0              (0 0 0);
            sizeDistribution
            {{
                type        fixedValue;
                fixedValueDistribution {{ value {D}; }}
            }}
        }}
    }}
    dispersionModel none;
    patchInteractionModel localInteraction;
    localInteractionCoeffs
    {{
        patches ( walls {{ type rebound; e {e_wall}; mu 0; }} );
    }}
    heatTransferModel none;
    surfaceFilmModel none;
    packingModel explicit;
    explicitCoeffs
    {{
        particleStressModel
        {{
            type HarrisCrighton;
            alphaPacked {ALPHA_CP};
            pSolid {v.get("p_s", 10.0)};
            beta 2.0;
            eps 1.0e-7;
        }}
        correctionLimitingMethod
        {{
            type {lim};
            e {e_lim};
        }}
    }}
    dampingModel {damp};
    relaxationCoeffs
    {{
        timeScaleModel {{ type nonEquilibrium; alphaPacked {ALPHA_CP}; e {e_ts}; }}
    }}
    isotropyModel {iso};
    stochasticCoeffs
    {{
        timeScaleModel {{ type isotropic; alphaPacked {ALPHA_CP}; e {e_ts}; }}
    }}
    stochasticCollisionModel none;
    radiation off;
}}

cloudFunctions {{}}
"""


CONTROL = """
application     MPPICFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {end};
deltaT          {dt};
writeControl    timeStep;
writeInterval   {every};
purgeWrite      0;
writeFormat     ascii;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable no;
"""

FV_SCHEMES = """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    default none;
    div(alphaPhi.air,U.air) Gauss linearUpwindV unlimited;
    div(((alpha.air*nuEff.air)*dev2(T(grad(U.air))))) Gauss linear;
    div(phiGByA,kinematicCloud:alpha) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
"""

FV_SOLUTION = """
solvers
{
    p { solver GAMG; tolerance 1e-6; relTol 0.01; smoother GaussSeidel; }
    pFinal { $p; relTol 0; }
    U.air { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0.1; }
    U.airFinal { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
    kinematicCloud:alpha { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-06; relTol 0; }
}
PIMPLE
{
    nOuterCorrectors 1;
    nCorrectors 2;
    momentumPredictor yes;
    nNonOrthogonalCorrectors 0;
    pRefCell 0;
    pRefValue 0;
}
relaxationFactors {}
"""

U_AIR = """
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField { walls { type noSlip; } }
"""

P_FIELD = """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField { walls { type fixedFluxPressure; value $internalField; } }
"""


def build_case(d, v, end):
    if os.path.exists(d):
        shutil.rmtree(d)
    for sub in ("0", "constant", "system"):
        os.makedirs(os.path.join(d, sub))

    def w(rel, cls, obj, body):
        loc = rel.split("/")[0]
        with open(os.path.join(d, rel), "w") as f:
            f.write(header(cls, loc, obj) + body)

    every = int(round(0.05 / DT))
    w("system/controlDict", "dictionary", "controlDict", CONTROL.format(end=end, dt=DT, every=every))
    w("system/blockMeshDict", "dictionary", "blockMeshDict", BLOCK_MESH)
    w("system/fvSchemes", "dictionary", "fvSchemes", FV_SCHEMES)
    w("system/fvSolution", "dictionary", "fvSolution", FV_SOLUTION)
    w("constant/g", "uniformDimensionedVectorField", "g",
      f"\ndimensions [0 1 -2 0 0 0 0];\nvalue (0 0 -{G});\n")
    w("constant/transportProperties", "dictionary", "transportProperties",
      "\ncontinuousPhase air;\nrho.air 1e-6;\ntransportModel Newtonian;\nnu 1e-05;\n")
    w("constant/turbulenceProperties.air", "dictionary", "turbulenceProperties.air",
      "\nsimulationType laminar;\n")
    w("constant/kinematicCloudProperties", "dictionary", "kinematicCloudProperties",
      cloud_properties(v))
    w("0/U.air", "volVectorField", "U.air", U_AIR)
    w("0/p", "volScalarField", "p", P_FIELD)
    write_positions(os.path.join(d, "constant/kinematicCloudPositions"))


def read_internal_scalar(case, time, name):
    """A cell scalar field through fluidfoam (uniform fields expanded to the cells)."""
    return foam.read_cells(case, time, name, NX * NY * NZ)


def layer_profile(alpha_cells):
    """Layer means (cells ordered x fastest, then y, then z)."""
    return alpha_cells.reshape(NZ, NY, NX).mean(axis=(1, 2))


def bed_top(profile):
    """Height where the profile, from the top down, first exceeds ALPHA_CP/2."""
    dz = H / NZ
    zc = (np.arange(NZ) + 0.5) * dz
    thr = ALPHA_CP / 2
    for k in range(NZ - 1, -1, -1):
        if profile[k] > thr:
            if k == NZ - 1:
                return H
            a0, a1 = profile[k], profile[k + 1]
            return zc[k] + (a0 - thr) / (a0 - a1) * dz
    return 0.0


def mppicfoam_profiles(case, times):
    """MPPICFoam writes the gas fraction alpha.air = 1 - the cloud's cell volume fraction."""
    out = {}
    for t in times:
        td = foam.find_time(case, t)
        if td is None or not foam.has_field(case, td, "alpha.air"):
            continue
        out[t] = layer_profile(1.0 - read_internal_scalar(case, td, "alpha.air"))
    return out


def rarefoam_profiles(case, times):
    """rarefoam writes the cloud's volume fraction as <time>/alpha.<cloud> (cell values)."""
    out = {}
    for t in times:
        td = foam.find_time(case, t)
        if td is None:
            continue
        cands = [f for f in os.listdir(os.path.join(case, td))
                 if f.startswith("alpha") and f != "alpha.air"]
        if not cands:
            continue
        out[t] = layer_profile(read_internal_scalar(case, td, sorted(cands)[0]))
    return out


def run_mppicfoam(case, log):
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    with open(os.path.join(case, "log.blockMesh"), "w") as f:
        subprocess.run(["blockMesh"], cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env,
                       check=True)
    t0 = time.time()
    with open(os.path.join(case, log), "w") as f:
        r = subprocess.run(["MPPICFoam"], cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env)
    return r.returncode, time.time() - t0


VARIANTS = {
    # the tutorial's models: absolute limiter e 0.85, stochastic isotropy (isotropic time scale,
    # e 0.85): what rarefoam's tutorials/sedimentation runs
    "tutorial": dict(limiter="absolute", e_limiter=0.85, isotropy="stochastic", e_timescale=0.85),
    # the absolute limiter alone (e 0.85): the bed keeps rebounding in vacuum
    "absolute": dict(limiter="absolute", e_limiter=0.85, e_timescale=0.85),
    # issue 6's observation: absolute limiter e 0.9, alone and with stochastic isotropy
    "absolute_e0.9": dict(limiter="absolute", e_limiter=0.9),
    "absolute_stochastic_e0.9": dict(limiter="absolute", e_limiter=0.9, isotropy="stochastic"),
    # the absolute limiter with relaxation damping (nonEquilibrium time scale)
    "absolute_relaxation": dict(limiter="absolute", e_limiter=0.9, damping="relaxation"),
    # relative limiter alone
    "relative": dict(limiter="relative", e_limiter=0.9),
}

# What a reader of the plot and the table is told each run is.
LABELS = {
    "tutorial": "MPPICFoam, the tutorial's models (absolute limiter e 0.85 + stochastic isotropy)",
    "absolute": "MPPICFoam, absolute limiter e 0.85 alone (no isotropy model)",
    "absolute_e0.9": "MPPICFoam, absolute limiter e 0.9 alone",
    "absolute_stochastic_e0.9": "MPPICFoam, absolute limiter e 0.9 + stochastic isotropy",
    "absolute_relaxation": "MPPICFoam, absolute limiter e 0.9 + relaxation damping",
    "relative": "MPPICFoam, relative limiter e 0.9 alone",
}
DEFAULT_VARIANTS = ["tutorial", "absolute"]
SETTLED = H * ALPHA0 / ALPHA_CP  # the settled bed top, 0.150 m


def kinematic(t):
    """Top of the falling suspension and top of the rising bed of the kinematic solution (free
    fall, packing at alpha_cp), until the two fronts meet."""
    top = H - 0.5 * G * t * t
    bed = ALPHA0 / (ALPHA_CP - ALPHA0) * 0.5 * G * t * t
    return top, bed


def kinematic_profile(t, zc):
    """Layer volume fraction of the kinematic solution at t: alpha_cp in the bed, alpha0 in the
    falling suspension, 0 above it; the settled bed once the fronts have met."""
    top, bed = kinematic(t)
    if bed >= top:
        return np.where(zc < SETTLED, ALPHA_CP, 0.0)
    return np.where(zc < bed, ALPHA_CP, np.where(zc < top, ALPHA0, 0.0))


def table(results):
    """The markdown table and the JSON summary of the profiles."""
    lines = ["| run | t (s) | bed top (m) | kinematic bed (m) | kinematic top (m) | max layer alpha | alpha above 0.16 m |",
             "|---|---|---|---|---|---|---|"]
    summary = {}
    for run, prof in results.items():
        for t in TIMES:
            if t not in prof:
                continue
            pr = prof[t]
            top, bed = kinematic(t)
            above = pr[int(round(0.16 / (H / NZ))):].mean()
            lines.append(f"| {run} | {t} | {bed_top(pr):.4f} | {min(bed, SETTLED):.4f} | "
                         f"{max(top, SETTLED):.4f} | {pr.max():.3f} | {above:.4f} |")
            summary.setdefault(run, {})[str(t)] = dict(bed_top=bed_top(pr), max=float(pr.max()),
                                                        profile=[float(x) for x in pr])
    return "\n".join(lines), summary


def plot(results, path):
    """Layer profiles at TIMES, one panel a time: each run, the kinematic solution, the settled
    bed top."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, len(TIMES), figsize=(4 * len(TIMES), 5.6), sharey=True)
    zc = (np.arange(NZ) + 0.5) * H / NZ
    styles = [dict(color="C0", lw=2.0), dict(color="C1", lw=1.4, ls="--"),
              dict(color="C2", lw=1.4, ls="-."), dict(color="C4", lw=1.2, ls=":")]
    for ax, t in zip(axs, TIMES):
        ax.step(kinematic_profile(t, zc), zc, where="mid", color="0.5", lw=3, alpha=0.45,
                label="kinematic solution (free fall onto a bed at alpha 0.6)")
        for k, (run, prof) in enumerate(results.items()):
            if t in prof:
                ax.plot(prof[t], zc, label=run, **styles[k % len(styles)])
        ax.axhline(SETTLED, color="k", lw=0.8, ls=":",
                   label=f"settled bed top H alpha0/alpha_cp = {SETTLED:.3f} m")
        ax.set_title(f"t = {t} s")
        ax.set_xlabel("layer-averaged solid volume fraction")
        ax.set_xlim(0, 0.8)
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("height z (m)")
    handles, labels = axs[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle("Sedimentation in vacuum (tutorials/sedimentation): rarefoam and Debian's "
                 "MPPICFoam v1912, 162,232 parcels")
    fig.tight_layout(rect=(0, 0.12, 1, 0.96))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("positions")
    p.add_argument("file")
    r = sub.add_parser("run")
    r.add_argument("--variants", nargs="+", default=DEFAULT_VARIANTS, choices=list(VARIANTS))
    r.add_argument("--work", default="/tmp/sedimentation_mppicfoam")
    r.add_argument("--end", type=float, default=0.6)
    r.add_argument("--rarefoam", action="append", default=[],
                   help="DIR or LABEL=DIR of a rarefoam run of tutorials/sedimentation")
    r.add_argument("--rarefoam-json", action="append", default=[],
                   help="LABEL=FILE written by `cargo bench --bench mppic -- 600 --json FILE`")
    r.add_argument("--out", default="tutorials/sedimentation/comparison")
    r.add_argument("--no-run", action="store_true", help="only compare existing runs")
    a = ap.parse_args(argv)
    if a.cmd == "positions":
        write_positions(a.file)
        return 0

    have = shutil.which("MPPICFoam") is not None
    if not have:
        print("MPPICFoam is not installed: only rarefoam results are tabulated", file=sys.stderr)
        if os.environ.get("CI"):
            return 1
    results = {}
    timing = {}
    for spec in a.rarefoam:
        name, d = spec.split("=", 1) if "=" in spec else ("rarefoam, tutorials/sedimentation", spec)
        results[name] = rarefoam_profiles(d, TIMES)
    for spec in a.rarefoam_json:
        name, f = spec.split("=", 1)
        with open(f) as fh:
            j = json.load(fh)
        prof = {}
        for e in j["profiles"]:
            for t in TIMES:
                if abs(e["t"] - t) < 1e-9:
                    prof[t] = np.array(e["profile"])
        results[name] = prof
    for name in a.variants:
        case = os.path.join(a.work, name)
        if have and not a.no_run:
            build_case(case, VARIANTS[name], a.end)
            rc, wall = run_mppicfoam(case, "log.MPPICFoam")
            steps = int(round(a.end / DT))
            timing[name] = dict(rc=rc, wall_s=wall, us_per_parcel_step=wall / steps / N_PARCELS * 1e6)
            print(f"{name}: rc {rc}, {wall:.1f} s, {timing[name]['us_per_parcel_step']:.2f} us/parcel-step")
        if os.path.isdir(case):
            results[LABELS[name]] = mppicfoam_profiles(case, TIMES)
    os.makedirs(a.out, exist_ok=True)
    text, summary = table(results)
    print(text)
    with open(os.path.join(a.out, "sedimentation_mppicfoam.md"), "w") as f:
        f.write(text + "\n")
    with open(os.path.join(a.out, "sedimentation_mppicfoam.json"), "w") as f:
        json.dump(dict(timing=timing, summary=summary), f, indent=1)
    try:
        plot(results, os.path.join(a.out, "sedimentation_mppicfoam.png"))
    except ImportError:
        print("matplotlib missing: no plot (pip install matplotlib)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
