#!/usr/bin/env bash
# Record the outputs of every tutorial, benchmark case and coupled fixture, short cuts of each,
# as a manifest of file hashes, so that a refactoring can be checked byte for byte:
#
#   tools/regression/record.sh BINARY OUTDIR [CASE...]
#   tools/regression/compare.sh OUTDIR_BEFORE OUTDIR_AFTER
#
# BINARY is a rarefoam binary; OUTDIR receives manifest.txt (path and sha256 of every file a
# case's commands wrote, except logs), the text outputs (check, checkMesh, verify --quick with
# its run times removed) and the case directories themselves. The Debian dsmcFoam tutorials are
# included when openfoam-examples is installed. CASE names restrict the run (see `cases` below).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
bin=$(realpath "$1")
out=$(mkdir -p "$2" && cd "$2" && pwd)
shift 2
only=("$@")
threads=${THREADS:-2}
trap 'echo "record.sh: failed at line $LINENO: $BASH_COMMAND" >&2' ERR
debian=/usr/share/doc/openfoam-examples/examples/discreteMethods/dsmcFoam

# set_entry FILE KEY VALUE: replace the top-level entry `KEY ...;` of a dictionary.
set_entry() {
    sed -i -E "s|^($2[[:space:]]+)[^;]*;|\\1$3;|" "$1"
    grep -qE "^$2[[:space:]]+$3;" "$1" || { echo "cannot set $2 in $1" >&2; exit 1; }
}

# Drop the lines that carry wall times or thread counts, and write the output folder as OUT.
scrub() { sed "s|$out|OUT|g" | grep -vE 'ExecutionTime|ClockTime|[0-9.]+ ?s/step|particle-steps/s| time: |threads|/tmp/|Wrote ' || true; }

want() {
    [ ${#only[@]} -eq 0 ] && return 0
    local c
    for c in "${only[@]}"; do [ "$c" = "$1" ] && return 0; done
    return 1
}

# run_case NAME SRC END WRITE [INIT]: copy SRC, shorten it to END (writeInterval WRITE), mesh,
# check, initialise (unless INIT is "noinit"), run.
run_case() {
    local name=$1 src=$2 end=$3 write=$4 init=${5:-init}
    want "$name" || return 0
    local d="$out/cases/$name"
    rm -rf "$d"; mkdir -p "$out/cases"; cp -r "$src" "$d"
    find "$d" -name '*.gz' -exec gunzip -f {} +
    rm -rf "$d"/log.* "$d"/[1-9]* "$d"/0.[0-9]* "$d"/constant/polyMesh "$d"/VTK "$d"/processor*
    set_entry "$d/system/controlDict" endTime "$end"
    set_entry "$d/system/controlDict" writeInterval "$write"
    if [ "$name" = sedimentation ]; then
        ${PYTHON:-python3} "$top/tools/sedimentation_mppicfoam.py" positions "$d/constant/kinematicCloudPositions"
    fi
    "$bin" blockMesh -case "$d" > "$d/log.blockMesh" 2>&1 || { cat "$d/log.blockMesh"; exit 1; }
    "$bin" checkMesh -case "$d" 2>&1 | scrub > "$out/$name.checkMesh.txt"
    if [ "$init" = init ] && [ -f "$d/system/dsmcInitialiseDict" ]; then
        "$bin" dsmcInitialise -case "$d" > "$d/log.dsmcInitialise" 2>&1 ||
            { cat "$d/log.dsmcInitialise"; exit 1; }
    fi
    "$bin" check -case "$d" 2>&1 | scrub > "$out/$name.check.txt"
    "$bin" run -case "$d" --threads "$threads" > "$d/log.run" 2>&1 || { tail "$d/log.run"; exit 1; }
    echo "$name: $(grep -E '^End:' "$d/log.run" | sed -E 's/ in [0-9.]+ s.*//')"
}

# coupled NAME FIXTURE STEPS: the axisymmetric plume tutorial, its domain filled with a moving
# water-vapour gas (so that the gas reaches the bed at once), and the regolith cloud of FIXTURE.
coupled() {
    local name=$1 fixture=$2 end=$3
    want "$name" || return 0
    local src="$out/src-$name"
    rm -rf "$src"; cp -r "$top/tutorials/lunarPSI/axisymmetricPlume" "$src"
    cp "$here/coupled/$fixture" "$src/constant/kinematicCloudProperties"
    cp "$here/coupled/dsmcInitialiseDict" "$src/system/dsmcInitialiseDict"
    run_case "$name" "$src" "$end" 100
    rm -rf "$src"
}

run_case flatPlate "$top/tutorials/dsmc/flatPlate" 1e-4 5e-5
run_case nozzleSlot "$top/tutorials/dsmc/nozzleSlot" 1e-5 5e-6
run_case collideBox "$top/tutorials/benchmarks/collideBox" 7e-8 10
run_case axisymmetricPlume "$top/tutorials/lunarPSI/axisymmetricPlume" 1e-6 200
run_case axisymmetricBed "$top/tutorials/lunarPSI/axisymmetricBed" 0.1 50
run_case sedimentation "$top/tutorials/sedimentation" 0.1 50
coupled coupledIndirectCollide indirectCollide 5e-7
coupled coupledDirect direct 5e-7
coupled coupledOneWayLoth oneWayLoth 5e-7
coupled coupledMppic mppic 5e-7
if [ -d "$debian" ]; then
    run_case freeSpacePeriodic "$debian/freeSpacePeriodic" 2e-4 1e-4
    run_case freeSpaceStream "$debian/freeSpaceStream" 2e-4 1e-4
    run_case supersonicCorner "$debian/supersonicCorner" 2e-4 1e-4
    run_case wedge15Ma5 "$debian/wedge15Ma5" 4e-4 2e-4
fi

# toVTK and foamDictionary on one case each.
if want flatPlate; then
    "$bin" toVTK -case "$out/cases/flatPlate" > /dev/null 2>&1
    (cd "$out/cases/flatPlate" && "$bin" foamDictionary constant/dsmcProperties) > "$out/flatPlate.foamDictionary.txt" 2>&1
fi

# The verification suite's quick ladders, run times removed.
if want verify; then
    : > "$out/verify.txt"
    for c in $("$bin" verify --list | sed 's/:.*//'); do
        "$bin" verify "$c" --quick 2>/dev/null | grep '^{' | python3 -c '
import json, re, sys
for line in sys.stdin:
    o = json.loads(line)
    for r in o.get("rungs", []):
        r.pop("run_time_s", None)
    o["notes"] = [re.sub(r"[0-9.e+-]+ us/parcel-step \(wall[^)]*\)", "", n) for n in o.get("notes", [])]
    print(json.dumps(o, sort_keys=True))' >> "$out/verify.txt" || echo "$c: failed" >> "$out/verify.txt"
    done
fi

# The manifest: every file the commands wrote, logs and this script's copies excluded.
(cd "$out/cases" && find . -type f ! -name 'log.*' -print0 | sort -z | xargs -0 sha256sum) > "$out/manifest.txt"
echo "recorded $(wc -l < "$out/manifest.txt") files in $out/manifest.txt"
