#!/usr/bin/env bash
# The matcher at sparse rates against ground truth: the 28 Kubicka tracks (1 Hz, true routes)
# thinned to one fix every 15, 30 and 60 s (the first fix, then one each time that many
# seconds have passed, and the last), matched by `routepref match --kubicka`. One JSON line per
# rate: the share of the true routes' length matched, points, points per second.
set -euo pipefail
cd "$(dirname "$0")/.."
src=../shared/data/kubicka-mm
[ -d "$src" ] || { echo "$src is absent" >&2; exit 1; }
out=build/bench-data/kubicka-sparse
for every in 1 15 30 60; do
  rm -rf "$out/$every" && mkdir -p "$out/$every"
  for d in "$src"/*/; do
    name=$(basename "$d"); mkdir -p "$out/$every/$name"
    for f in "$d"*; do
      case "$f" in
        *.track) awk -v every="$every" 'NR == 1 || $3 - last >= every { print; last = $3; kept = NR }
                   { final = $0; n = NR } END { if (kept != n) print final }' "$f" \
                   >"$out/$every/$name/$(basename "$f")" ;;
        *) ln -s "$(realpath "$f")" "$out/$every/$name/" ;;
      esac
    done
  done
  build/release/tools/routepref match --kubicka "$out/$every"/*/ --json 2>/dev/null |
    /usr/bin/python3 -c 'import json, sys
d = json.load(sys.stdin)
print(json.dumps({"every_s": int(sys.argv[1]), "true_length_matched": d["overall_accuracy"],
                  "points": d["points"], "points_per_second": d["points_per_second"]}))' "$every"
done
