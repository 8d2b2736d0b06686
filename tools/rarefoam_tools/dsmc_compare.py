#!/usr/bin/env python3
"""Run Debian's dsmcFoam and rarefoam side by side on a dsmcFoam tutorial and compare the
time-averaged fields within their statistical error.

    rarefoam-tools dsmc-compare freeSpacePeriodic [--end 1e-3] [--write 1e-4] [--groups 8]
                          [--rarefoam BIN] [--threads 1] [--keep DIR] [--side-by-side FIELD]

(python3 tools/dsmc_compare.py ... from a checkout, the same.)

Both codes run the tutorial unchanged except `endTime` / `writeInterval` (when given): Debian's
blockMesh + dsmcInitialise + dsmcFoam in one copy, `rarefoam blockMesh` + `rarefoam
dsmcInitialise` + `rarefoam run` in another. Then for every mean field of the last time
(fieldAverage's `*Mean` and dsmcFields' derived fields) the per-cell difference d = ours - theirs
is formed. If both are unbiased estimates of the same expectation, d has mean zero whatever the
flow looks like (the spatial structure cancels). The cells are split into `groups` groups of
consecutive cell labels (slabs of a blockMesh mesh) and the group means d_g of the difference
are formed. Neighbouring cells are not independent (the particles of one initial sample drift
through them together, so a fluctuation of the initial state persists in a whole slab), so the
statistical error is taken from the scatter of the group means d_g between groups (groups much
larger than the correlation length are nearly independent), not from cell-to-cell scatter.
A second part of the error never averages out in time: what the conserved totals of a closed
box (particles, energy, momentum) got from the initial sample. It is at most the error of the
domain mean of one snapshot, sigma_snap = std_cells(X_instantaneous) / sqrt(cells), taken
from the instantaneous fields of the last time of each run (rhoN, linearKE, ... and the derived
quantities formed per cell from them), and added in quadrature:
    t = mean_g(d_g) / sqrt(var_g(d_g) / G + sigma_snap_ours^2 + sigma_snap_theirs^2)
is close to Student-t with G-1 degrees of freedom when the codes agree. The check passes when |t| of
every field is below the two-sided 99.9 % Bonferroni bound over the fields; the relative
difference of the domain means and its one-sigma error are printed as the practical measure,
with each group's d_g / std_g(d_g). Cells that are empty in either run are left out. Speeds
are per core from the CPU time of each process (getrusage), so that a loaded machine does not
bias the ratio. Prints a table and a JSON line; exit status 1 on a failure. The fields are read
with fluidfoam (rarefoam_tools.foam). `--side-by-side FIELD` then draws FIELD of both runs and their
difference at the last time with ParaView (rarefoam_tools.side_by_side; needs --keep).
"""
import argparse
import gzip
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

from . import foam, locate

TUTORIALS = "/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam"
FIELDS = ["rhoNMean", "rhoMMean", "linearKEMean", "internalEMean", "iDofMean",
          "momentumMean", "UMean", "translationalT", "internalT", "overallT", "p"]


def read_text(path):
    with open(path, "rb") as f:
        return f.read().decode("latin-1")


def read_internal(path, ncells):
    """internalField of a vol field at CASE/TIME/NAME through fluidfoam: a list of floats, or
    of [x, y, z] for a vector."""
    time_dir = os.path.dirname(path)
    case = os.path.dirname(time_dir)
    return foam.read_cells(case, os.path.basename(time_dir), os.path.basename(path),
                           ncells).tolist()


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
    """Run; returns (wall s, cpu s of the child, output)."""
    t = time.time()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if log:
        with open(os.path.join(cwd, log), "wb") as f:
            f.write(r.stdout)
    if r.returncode != 0:
        sys.stderr.write(r.stdout.decode(errors="replace")[-3000:])
        raise SystemExit(f"{' '.join(cmd)} failed in {cwd}")
    return time.time() - t, cpu, r.stdout.decode(errors="replace")


KB = 1.380649e-23


def snapshot(case, time, ncells):
    """Per-cell values of the instantaneous fields and of the derived quantities formed from
    them, keyed by the name of the corresponding mean field."""
    r = lambda n: read_internal(os.path.join(case, time, n), ncells)
    rn, rm, lke, ie, idof, mom = (r("rhoN"), r("rhoM"), r("linearKE"), r("internalE"),
                                  r("iDof"), r("momentum"))
    out = {k: [] for k in FIELDS}
    for i in range(ncells):
        if rn[i] <= 0 or rm[i] <= 0:
            continue
        ux = mom[i][0] / rm[i]
        u2 = sum((c / rm[i]) ** 2 for c in mom[i])
        th = lke[i] - 0.5 * rm[i] * u2
        ttr = 2.0 / (3.0 * KB * rn[i]) * th
        out["rhoNMean"].append(rn[i])
        out["rhoMMean"].append(rm[i])
        out["linearKEMean"].append(lke[i])
        out["internalEMean"].append(ie[i])
        out["iDofMean"].append(idof[i])
        out["momentumMean"].append(mom[i][0])
        out["UMean"].append(ux)
        out["translationalT"].append(ttr)
        if idof[i] > 0:
            out["internalT"].append(2.0 / KB * ie[i] / idof[i])
        out["overallT"].append(2.0 / (KB * (3.0 * rn[i] + idof[i])) * (th + ie[i]))
        out["p"].append(rn[i] * KB * ttr)
    return out


def snap_sigma(vals):
    n = len(vals)
    if n < 2:
        return 0.0
    m = sum(vals) / n
    return math.sqrt(sum((v - m) ** 2 for v in vals) / (n - 1) / n)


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


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("tutorial")
    ap.add_argument("--end")
    ap.add_argument("--write")
    ap.add_argument("--groups", type=int, default=16)
    ap.add_argument("--rarefoam", help="the binary (default: $RAREFOAM, rarefoam on PATH, "
                    "the checkout's target/release/rarefoam)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--keep")
    ap.add_argument("--reuse", action="store_true",
                    help="with --keep: compare the runs already there (no timing)")
    ap.add_argument("--side-by-side", metavar="FIELD",
                    help="with --keep: KEEP/FIELD.png and .pvsm of FIELD in both runs (ParaView)")
    a = ap.parse_args(argv)
    src = os.path.join(TUTORIALS, a.tutorial)
    if not os.path.isdir(src):
        raise SystemExit(f"{src}: no such tutorial (Debian's openfoam-examples)")
    if shutil.which("dsmcFoam") is None:
        raise SystemExit("dsmcFoam is not installed (Debian's openfoam)")
    work = a.keep or tempfile.mkdtemp(prefix="dsmc_compare_")
    os.makedirs(work, exist_ok=True)
    theirs = os.path.join(work, "dsmcFoam")
    ours = os.path.join(work, "rarefoam")
    if a.reuse:
        log_theirs = read_text(os.path.join(theirs, "log.dsmcFoam"))
        log_ours = read_text(os.path.join(ours, "log.run"))
        t_theirs = cpu_theirs = t_ours = cpu_ours = float("nan")
    else:
        for d in (theirs, ours):
            if os.path.exists(d):
                shutil.rmtree(d)
        prepare(src, theirs, a.end, a.write)
        prepare(src, ours, a.end, a.write)
        env = dict(os.environ)
        env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
        run(["blockMesh"], theirs, env, "log.blockMesh")
        run(["dsmcInitialise"], theirs, env, "log.dsmcInitialise")
        t_theirs, cpu_theirs, log_theirs = run(["dsmcFoam"], theirs, env, "log.dsmcFoam")
        rf = locate.rarefoam_binary(a.rarefoam)
        run([rf, "blockMesh"], ours, None, "log.blockMesh")
        run([rf, "dsmcInitialise"], ours, None, "log.dsmcInitialise")
        t_ours, cpu_ours, log_ours = run([rf, "run", "--threads", str(a.threads)], ours,
                                         dict(os.environ), "log.run")
    ps_theirs = particle_steps(log_theirs)
    m = re.search(r"End: (\d+) steps, ([0-9.e+-]+) particle-steps in ([0-9.]+) s", log_ours)
    ps_ours = float(m.group(2)) if m else float("nan")
    loop_ours = float(m.group(3)) if m else float("nan")
    tt = latest_time(theirs)
    to = latest_time(ours)
    if tt != to:
        raise SystemExit(f"last times differ: dsmcFoam {tt}, rarefoam {to}")
    ncells = foam.n_cells(ours)
    nt = read_internal(os.path.join(theirs, tt, "dsmcRhoNMean"), ncells)
    no = read_internal(os.path.join(ours, to, "dsmcRhoNMean"), ncells)
    keep = [i for i in range(ncells) if nt[i] > 0 and no[i] > 0]
    snap_t = snapshot(theirs, tt, ncells)
    snap_o = snapshot(ours, to, ncells)
    fields = []
    for f in FIELDS:
        pt = os.path.join(theirs, tt, f)
        if not (os.path.exists(pt) or os.path.exists(pt + ".gz")):
            continue
        vt = read_internal(pt, ncells)
        vo = read_internal(os.path.join(ours, to, f), ncells)
        comp = None if not isinstance(vt[0], (tuple, list)) else 0
        name = f if comp is None else f + ".x"
        get = (lambda v, i: v[i]) if comp is None else (lambda v, i: v[i][0])
        size = max(1, len(keep) // a.groups)
        dg, mt_all, mo_all = [], [], []
        for g in range(a.groups):
            idx = keep[g * size:(g + 1) * size] if g < a.groups - 1 else keep[g * size:]
            if not idx:
                continue
            mt = sum(get(vt, i) for i in idx) / len(idx)
            mo = sum(get(vo, i) for i in idx) / len(idx)
            dg.append(mo - mt)
            mt_all.append(mt)
            mo_all.append(mo)
        G = len(dg)
        if G < 3:
            continue
        # A field that is zero in both codes (internal energy of a monatomic gas; dsmcFoam
        # leaves denormal round-off like 1e-281 in iDofMean) carries no information.
        if max(abs(x) for x in mt_all + mo_all) < 1e-200:
            continue
        md = sum(dg) / G
        sd = math.sqrt(sum((x - md) ** 2 for x in dg) / (G - 1))
        s_snap = math.hypot(snap_sigma(snap_t[f]), snap_sigma(snap_o[f]))
        se = math.sqrt(sd * sd / G + s_snap * s_snap)
        tval = md / se if se > 0 else (0.0 if md == 0 else float("inf"))
        mt = sum(mt_all) / G
        mo = sum(mo_all) / G
        fields.append({"field": name, "groups": G, "dsmcFoam": mt, "rarefoam": mo,
                       "rel_diff": (mo - mt) / mt if mt else float("nan"),
                       "rel_sigma": se / abs(mt) if mt else float("nan"), "t": tval,
                       "group_z": [x / sd if sd > 0 else 0.0 for x in dg]})
    # Two-sided Bonferroni bound at 99.9 % overall, Student-t with G-1 degrees of freedom.
    nf = max(len(fields), 1)
    dof = (fields[0]["groups"] - 1) if fields else 1
    bound = t_quantile(1.0 - 0.001 / (2 * nf), dof)
    worst = max((abs(r["t"]) for r in fields), default=0.0)
    print(f"{a.tutorial}: time {to}, {len(keep)} of {ncells} cells sampled in both runs, "
          f"{a.groups} groups")
    print(f"{'field':<16}{'dsmcFoam':>14}{'rarefoam':>14}{'rel.diff':>11}{'rel.sigma':>11}{'t':>8}"
          f"   group d_g/std")
    for r in fields:
        gz = " ".join(f"{x:+.1f}" for x in r["group_z"])
        print(f"{r['field']:<16}{r['dsmcFoam']:>14.6g}{r['rarefoam']:>14.6g}"
              f"{r['rel_diff']:>11.2e}{r['rel_sigma']:>11.2e}{r['t']:>8.2f}   {gz}")
    ok = worst < bound
    speed = {
        "dsmcFoam_wall_s": t_theirs, "dsmcFoam_cpu_s": cpu_theirs,
        "rarefoam_wall_s": t_ours, "rarefoam_cpu_s": cpu_ours,
        "dsmcFoam_particle_steps": ps_theirs, "rarefoam_particle_steps": ps_ours,
        "dsmcFoam_psps_per_core": ps_theirs / cpu_theirs if cpu_theirs > 0 else None,
        "rarefoam_psps_per_core": ps_ours / cpu_ours if cpu_ours > 0 else None,
        "rarefoam_threads": a.threads,
    }
    ratio = (speed["rarefoam_psps_per_core"] or 0) / (speed["dsmcFoam_psps_per_core"] or 1)
    speed["ratio_per_core"] = ratio
    print(f"max |t| = {worst:.2f} over {len(fields)} fields (bound {bound:.2f}, {dof} dof): "
          f"{'AGREE' if ok else 'DISAGREE'}")
    print(f"dsmcFoam {t_theirs:.1f} s wall, {cpu_theirs:.1f} s cpu: "
          f"{speed['dsmcFoam_psps_per_core'] or 0:.3e} particle-steps/s/core; rarefoam "
          f"{t_ours:.1f} s wall, {cpu_ours:.1f} s cpu ({a.threads} threads, whole run incl. "
          f"writes): {speed['rarefoam_psps_per_core'] or 0:.3e} particle-steps/s/core; "
          f"ratio {ratio:.2f}")
    print(json.dumps({"tutorial": a.tutorial, "time": to, "max_abs_t": worst, "bound": bound,
                      "fields": [{k: v for k, v in r.items() if k != "group_z"} for r in fields],
                      "agree": ok, **speed}))
    if a.side_by_side and a.keep:
        from . import side_by_side
        png = os.path.join(work, f"{a.tutorial}_{a.side_by_side}.png")
        side_by_side.run_pvpython([ours, theirs, "--field", a.side_by_side, "--time", to,
                                   "--png", png, "--label", "rarefoam", "--reference-label",
                                   "dsmcFoam"])
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if ok else 1


def betacf(a, b, x):
    """Continued fraction of the incomplete beta function (Numerical Recipes 6.4)."""
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > 1e-300 else 1e-300
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > 1e-300 else 1e-300
        de = d * c
        h *= de
        if abs(de - 1.0) < 1e-15:
            break
    return h


def betai(a, b, x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    bt = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                  + a * math.log(x) + b * math.log(1.0 - x))
    if x < (a + 1.0) / (a + b + 2.0):
        return bt * betacf(a, b, x) / a
    return 1.0 - bt * betacf(b, a, 1.0 - x) / b


def t_cdf(t, nu):
    x = nu / (nu + t * t)
    p = 0.5 * betai(0.5 * nu, 0.5, x)
    return 1.0 - p if t > 0 else p


def t_quantile(p, nu):
    """The p quantile of Student's t with nu degrees of freedom (bisection)."""
    lo, hi = -1e3, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, nu) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


if __name__ == "__main__":
    sys.exit(main())
