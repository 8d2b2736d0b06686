#!/usr/bin/env python3
"""Run Debian's dsmcFoam and rarefoam side by side on a dsmcFoam tutorial and compare the
time-averaged fields within their statistical error.

    tools/dsmc_compare.py freeSpacePeriodic [--end 1e-3] [--write 1e-4] [--groups 8]
                          [--rarefoam target/release/rarefoam] [--threads 1] [--keep DIR]

Both codes run the tutorial unchanged except `endTime` / `writeInterval` (when given): Debian's
blockMesh + dsmcInitialise + dsmcFoam in one copy, `rarefoam blockMesh` + `rarefoam
dsmcInitialise` + `rarefoam run` in another. Then for every mean field of the last time
(fieldAverage's `*Mean` and dsmcFields' derived fields) the per-cell difference d = ours - theirs
is formed. If both are unbiased estimates of the same expectation, d has mean zero whatever the
flow looks like (the spatial structure cancels); its scatter from cell to cell measures the
combined statistical error of the two runs. The cells are split into `groups` groups of
consecutive cell labels (slabs of a blockMesh mesh); for each group
    z = mean(d) / (std(d) / sqrt(n))
is a standard normal variable when the codes agree. The check passes when every |z| is below
the two-sided 99.9 % Bonferroni bound for all groups and fields (about 4 for 100 tests); the
relative difference of the group means is printed as the practical measure. Cells that are
empty in either run are left out. Prints a table and a JSON line; exit status 1 on a failure.
"""
import argparse
import gzip
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

TUTORIALS = "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam"
FIELDS = ["rhoNMean", "rhoMMean", "linearKEMean", "internalEMean", "iDofMean",
          "momentumMean", "UMean", "translationalT", "internalT", "overallT", "p"]


def read_text(path):
    if os.path.exists(path):
        with open(path, "rb") as f:
            data = f.read()
    else:
        with gzip.open(path + ".gz", "rb") as f:
            data = f.read()
    return data.decode("latin-1")


def read_internal(path, ncells):
    """internalField of an ascii volScalarField/volVectorField: list of floats or of tuples."""
    t = read_text(path)
    m = re.search(r"internalField\s+(uniform|nonuniform)", t)
    if not m:
        raise SystemExit(f"{path}: no internalField")
    rest = t[m.end():]
    if m.group(1) == "uniform":
        v = rest.strip().split(";")[0].strip()
        if v.startswith("("):
            x = tuple(float(a) for a in v.strip("()").split())
            return [x] * ncells
        return [float(v)] * ncells
    m2 = re.search(r"List<(\w+)>\s*(\d+)\s*\(", rest)
    n = int(m2.group(2))
    body = rest[m2.end():]
    if m2.group(1) == "scalar":
        vals = body.split(None, n)[:n]
        return [float(a) for a in vals]
    out = []
    for mm in re.finditer(r"\(([^()]*)\)", body):
        out.append(tuple(float(a) for a in mm.group(1).split()))
        if len(out) == n:
            break
    return out


def prepare(src, dst, end, write):
    shutil.copytree(src, dst)
    for root, _, files in os.walk(dst):
        for f in files:
            if f.endswith(".gz"):
                p = os.path.join(root, f)
                with gzip.open(p, "rb") as a, open(p[:-3], "wb") as b:
                    b.write(a.read())
                os.remove(p)
    cd = os.path.join(dst, "system", "controlDict")
    text = open(cd).read()
    if end is not None:
        text = re.sub(r"(?m)^endTime\s+[^;]*;", f"endTime {end};", text)
    if write is not None:
        text = re.sub(r"(?m)^writeInterval\s+[^;]*;", f"writeInterval {write};", text)
    open(cd, "w").write(text)


def run(cmd, cwd, env=None, log=None):
    t = time.time()
    r = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if log:
        with open(os.path.join(cwd, log), "wb") as f:
            f.write(r.stdout)
    if r.returncode != 0:
        sys.stderr.write(r.stdout.decode(errors="replace")[-3000:])
        raise SystemExit(f"{' '.join(cmd)} failed in {cwd}")
    return time.time() - t, r.stdout.decode(errors="replace")


def latest_time(case):
    ts = []
    for d in os.listdir(case):
        try:
            v = float(d)
        except ValueError:
            continue
        if os.path.isdir(os.path.join(case, d)) and v > 0:
            ts.append((v, d))
    return max(ts)[1]


def particle_steps(log):
    """Sum of the particle counts dsmcFoam prints each step."""
    return sum(int(m.group(1)) for m in re.finditer(r"Number of dsmc particles\s*=\s*(\d+)", log))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tutorial")
    ap.add_argument("--end")
    ap.add_argument("--write")
    ap.add_argument("--groups", type=int, default=8)
    ap.add_argument("--rarefoam", default=os.path.join(os.path.dirname(__file__), "..",
                                                       "target", "release", "rarefoam"))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--keep")
    a = ap.parse_args()
    src = os.path.join(TUTORIALS, a.tutorial)
    if not os.path.isdir(src):
        raise SystemExit(f"{src}: no such tutorial (Debian's openfoam-examples)")
    if shutil.which("dsmcFoam") is None:
        raise SystemExit("dsmcFoam is not installed (Debian's openfoam)")
    work = a.keep or tempfile.mkdtemp(prefix="dsmc_compare_")
    os.makedirs(work, exist_ok=True)
    theirs = os.path.join(work, "dsmcFoam")
    ours = os.path.join(work, "rarefoam")
    for d in (theirs, ours):
        if os.path.exists(d):
            shutil.rmtree(d)
    prepare(src, theirs, a.end, a.write)
    prepare(src, ours, a.end, a.write)
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    run(["blockMesh"], theirs, env, "log.blockMesh")
    run(["dsmcInitialise"], theirs, env, "log.dsmcInitialise")
    t_theirs, log_theirs = run(["dsmcFoam"], theirs, env, "log.dsmcFoam")
    rf = os.path.abspath(a.rarefoam)
    run([rf, "blockMesh"], ours, None, "log.blockMesh")
    run([rf, "dsmcInitialise"], ours, None, "log.dsmcInitialise")
    renv = dict(os.environ)
    t_ours, log_ours = run([rf, "run", "--threads", str(a.threads)], ours, renv, "log.run")
    ps_theirs = particle_steps(log_theirs)
    m = re.search(r"End: (\d+) steps, ([0-9.e+-]+) particle-steps in ([0-9.]+) s", log_ours)
    ps_ours = float(m.group(2)) if m else float("nan")
    loop_ours = float(m.group(3)) if m else float("nan")
    tt = latest_time(theirs)
    to = latest_time(ours)
    if tt != to:
        raise SystemExit(f"last times differ: dsmcFoam {tt}, rarefoam {to}")
    ncells = len(read_internal(os.path.join(ours, to, "rhoNMean"), 0) or [])
    nt = read_internal(os.path.join(theirs, tt, "dsmcRhoNMean"), ncells)
    no = read_internal(os.path.join(ours, to, "dsmcRhoNMean"), ncells)
    keep = [i for i in range(ncells) if nt[i] > 0 and no[i] > 0]
    results = []
    worst = 0.0
    ntests = 0
    for f in FIELDS:
        pt = os.path.join(theirs, tt, f)
        if not (os.path.exists(pt) or os.path.exists(pt + ".gz")):
            continue
        vt = read_internal(pt, ncells)
        vo = read_internal(os.path.join(ours, to, f), ncells)
        comps = [None] if not isinstance(vt[0], tuple) else [0]
        for comp in comps:
            name = f if comp is None else f + ".x"
            get = (lambda v, i: v[i]) if comp is None else (lambda v, i: v[i][comp])
            size = max(1, len(keep) // a.groups)
            for g in range(a.groups):
                idx = keep[g * size:(g + 1) * size] if g < a.groups - 1 else keep[g * size:]
                if len(idx) < 10:
                    continue
                d = [get(vo, i) - get(vt, i) for i in idx]
                mt = sum(get(vt, i) for i in idx) / len(idx)
                mo = sum(get(vo, i) for i in idx) / len(idx)
                md = sum(d) / len(d)
                sd = math.sqrt(sum((x - md) ** 2 for x in d) / (len(d) - 1))
                se = sd / math.sqrt(len(d))
                z = md / se if se > 0 else (0.0 if md == 0 else float("inf"))
                rel = (mo - mt) / mt if mt != 0 else float("nan")
                rel_se = se / abs(mt) if mt != 0 else float("nan")
                ntests += 1
                worst = max(worst, abs(z))
                results.append({"field": name, "group": g, "cells": len(idx), "dsmcFoam": mt,
                                "rarefoam": mo, "rel_diff": rel, "rel_sigma": rel_se, "z": z})
    # Two-sided Bonferroni bound at 99.9 % overall.
    p = 0.001 / max(ntests, 1)
    bound = math.sqrt(2) * erfcinv(p)
    print(f"{a.tutorial}: time {to}, {len(keep)} of {ncells} cells sampled in both runs")
    print(f"{'field':<16}{'grp':>4}{'dsmcFoam':>14}{'rarefoam':>14}{'rel.diff':>11}{'rel.sigma':>11}{'z':>8}")
    for r in results:
        print(f"{r['field']:<16}{r['group']:>4}{r['dsmcFoam']:>14.6g}{r['rarefoam']:>14.6g}"
              f"{r['rel_diff']:>11.2e}{r['rel_sigma']:>11.2e}{r['z']:>8.2f}")
    ok = worst < bound
    speed = {
        "dsmcFoam_s": t_theirs, "rarefoam_s": t_ours,
        "dsmcFoam_particle_steps": ps_theirs, "rarefoam_particle_steps": ps_ours,
        "dsmcFoam_psps": ps_theirs / t_theirs if t_theirs > 0 else None,
        "rarefoam_psps": ps_ours / loop_ours if loop_ours > 0 else None,
        "rarefoam_threads": a.threads,
    }
    print(f"max |z| = {worst:.2f} over {ntests} tests (bound {bound:.2f}): "
          f"{'AGREE' if ok else 'DISAGREE'}")
    print(f"dsmcFoam {t_theirs:.1f} s ({speed['dsmcFoam_psps'] or 0:.3e} particle-steps/s, 1 core), "
          f"rarefoam {t_ours:.1f} s ({speed['rarefoam_psps'] or 0:.3e} particle-steps/s in the loop, "
          f"{a.threads} threads)")
    print(json.dumps({"tutorial": a.tutorial, "time": to, "max_abs_z": worst, "bound": bound,
                      "tests": ntests, "agree": ok, **speed}))
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    sys.exit(0 if ok else 1)


def erfcinv(p):
    """Inverse complementary error function by bisection (p in (0, 2))."""
    lo, hi = -10.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if math.erfc(mid) > p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


if __name__ == "__main__":
    main()
