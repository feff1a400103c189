#!/usr/bin/env bash
# Checks that a refactoring changed no result: builds BASE (a commit, default the parent of
# HEAD) in a worktree beside the release build, runs the same three jobs with both binaries and
# diffs their outputs byte for byte:
#   - the demo's stdout (DRT network, cautious profile),
#   - `eval --json` of the demo's model on DRT,
#   - `match --kubicka --json` over the shared Kubicka tracks (timings and memory removed),
#     when ../shared/data/kubicka-mm is there.
# Exit 0 when all are identical, 1 with the diff otherwise.
# Usage: scripts/compare_behaviour.sh [BASE]
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
base=$(git rev-parse --short "${1:-HEAD~1}")
out=build/compare-behaviour
tree=$out/tree-$base
mkdir -p "$out"
if [ ! -d "$tree" ]; then
  git worktree add --detach "$tree" "$base" >&2
fi
cmake -S "$tree" -B "$tree/build" -DCMAKE_BUILD_TYPE=Release -DROUTEPREF_BUILD_TESTS=OFF \
  -DROUTEPREF_BUILD_BENCH=OFF >&2
cmake --build "$tree/build" -j2 --target routepref routepref-sim >&2
cmake --build --preset release --target routepref routepref-sim >&2

kubicka=../shared/data/kubicka-mm
run_jobs() {  # BINARY_DIR RESULT_DIR
  local bin=$1/tools/routepref dir=$2
  rm -rf "$dir" && mkdir -p "$dir"
  "$bin" demo --profile data/profiles/cautious.json --db "$dir/demo.db" >"$dir/demo.txt" 2>"$dir/demo.log"
  "$bin" eval --model demo --db "$dir/demo.db" --json >"$dir/eval.json" 2>"$dir/eval.log"
  # the demo's text names its database: the same job, so the same name in both
  sed -i "s|$dir/demo.db|DEMO.db|" "$dir/demo.txt"
  if [ -d "$kubicka" ]; then
    "$bin" match --kubicka "$kubicka"/*/ --json 2>"$dir/match.log" |
      python3 -c 'import json, sys
r = json.load(sys.stdin)
for k in ("peak_rss_mb", "points_per_second"): r.pop(k)
for t in r["tracks"]: t.pop("seconds")
print(json.dumps(r, indent=2, sort_keys=True))' >"$dir/match.json"
  fi
}
echo "running the base ($base) ..." >&2
run_jobs "$tree/build" "$out/base"
echo "running the working tree ..." >&2
run_jobs build/release "$out/head"
status=0
for f in demo.txt eval.json match.json; do
  [ -f "$out/base/$f" ] || { echo "$f: skipped (no $kubicka)"; continue; }
  if diff -u "$out/base/$f" "$out/head/$f"; then
    echo "$f: identical"
  else
    status=1
  fi
done
exit $status
