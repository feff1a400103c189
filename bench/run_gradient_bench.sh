#!/usr/bin/env bash
# One full MaxEnt gradient: 2000 trips on the DRT network and 5000 trips on a netgenerate
# 100x100 grid, ours (1 thread and all threads, medians) next to the scipy.sparse reference
# ../shared/bench/ref_maxent.py on the same instance. The reference takes about half an hour
# on the 5000-trip grid (GRID_TRIPS=500 gives a 3-minute run). Results: build/bench-out/*.json
# and one summary line per instance on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
REF=${REF:-../shared/bench/ref_maxent.py}
data=build/bench-data; out=build/bench-out; mkdir -p "$data" "$out"
[ -f "$data/grid100.net.xml" ] || netgenerate --grid --grid.number 100 --grid.length 200 \
  --default.lanenumber 1 --no-internal-links -o "$data/grid100.net.xml" >/dev/null
run() {  # name net trips repeats
  build/release/bench/gradient_bench "$2" "$3" 1 "$data/$1.json.gz" "$4" > "$out/gradient_$1.json"
  /usr/bin/python3 "$REF" instance "$data/$1.json.gz" > "$out/ref_$1.json"
  /usr/bin/python3 - "$out/gradient_$1.json" "$out/ref_$1.json" <<'PY'
import json, sys
ours, ref = (json.load(open(p)) for p in sys.argv[1:3])
g_o = ours["grad_edge"] + ours["grad_transition"]
g_r = ref["grad_edge"] + ref["grad_transition"]
scale = max(abs(x) for x in g_r)
rel_nll = abs(ours["nll"] - ref["nll"]) / abs(ref["nll"])
rel_grad = max(abs(a - b) for a, b in zip(g_o, g_r)) / scale
print(json.dumps({"instance": sys.argv[1], "states": ours["states"], "trips": ours["trips"],
    "destinations": ours["destinations"], "ours_1_thread_s": ours["seconds_1_thread"],
    "ours_all_threads_s": ours["seconds_all_threads"], "reference_s": ref["seconds"],
    "speedup_1_thread": ref["seconds"] / ours["seconds_1_thread"],
    "nll_rel_diff": rel_nll, "grad_rel_diff": rel_grad,
    "effective_gb_per_s_1_thread": ours["effective_gb_per_s_1_thread"],
    "same_result_any_threads": ours["same_result_any_threads"]}))
PY
}
run drt2000 /usr/share/sumo/tools/game/DRT/osm.net.xml 2000 5
GRID_TRIPS=${GRID_TRIPS:-5000}
run grid$GRID_TRIPS "$data/grid100.net.xml" "$GRID_TRIPS" 1
