#!/usr/bin/env bash
# Compare two recordings of tools/regression/record.sh: the manifests and the text outputs.
# Exit status 0 when everything is byte-identical; otherwise the differing files are listed.
set -uo pipefail
a=$1 b=$2
status=0
if ! diff <(sort "$a/manifest.txt") <(sort "$b/manifest.txt") > /tmp/regression-manifest.diff; then
    echo "files that differ or exist on one side only:"
    grep -E '^[<>]' /tmp/regression-manifest.diff | awk '{print $1, $3}' | sort -k2 | uniq -f1 -c | sed 's/^/  /'
    status=1
fi
for f in "$a"/*.txt; do
    n=$(basename "$f")
    [ "$n" = manifest.txt ] && continue
    if ! diff -q "$f" "$b/$n" > /dev/null 2>&1; then
        echo "text output differs: $n"
        diff "$f" "$b/$n" | head -20 | sed 's/^/  /'
        status=1
    fi
done
[ $status -eq 0 ] && echo "identical: $(wc -l < "$a/manifest.txt") files and the text outputs"
exit $status
