#!/usr/bin/env bash
# How one MaxEnt gradient scales with the network: time per gradient (1 thread and all
# threads, medians), factorisation time and fill, peak memory, for trips of 1-10 km sampled
# from known weights, next to ../shared/bench/ref_maxent.py on the same instance where it
# finishes in reasonable time (one core each). Networks: netgenerate grids of about 10k,
# 100k (and with SCALING_LARGE=1 also 300k and 1M) edges, SUMO's 100x100 grid, and the real
# Porto OSM extract (40k edges) when ../shared is there. One line of JSON per instance on
# stdout; full results in build/bench-out/scaling_*.json.
#   bench/run_scaling_bench.sh                 # about 5 minutes on 2 cores
#   TRIPS=10000 SCALING_LARGE=1 bench/run_scaling_bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
# OpenMP's idle workers sleep between parallel regions instead of spinning: a worker spinning
# on the other core slowed the 1-thread rounds, which run between all-thread ones, by a third
export OMP_WAIT_POLICY=passive
REF=${REF:-../shared/bench/ref_maxent.py}
TRIPS=${TRIPS:-1000}
data=build/bench-data; out=build/bench-out; mkdir -p "$data" "$out"
grid() {  # N -> grid of N x N junctions, 4 N (N - 1) edges
  [ -f "$data/grid$1.net.xml" ] || netgenerate --grid --grid.number "$1" --grid.length 200 \
    --default.lanenumber 1 --no-internal-links -o "$data/grid$1.net.xml" >/dev/null 2>&1
  echo "$data/grid$1.net.xml"
}
run() {  # name net with_reference
  build/release/bench/gradient_bench "$2" "$TRIPS" 1 "$data/$1.json.gz" 3 1000 10000 \
    2>/dev/null > "$out/scaling_$1.json"
  if [ "$3" = yes ] && [ -f "$REF" ]; then
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /usr/bin/python3 "$REF" instance "$data/$1.json.gz" \
      > "$out/scaling_ref_$1.json"
  else
    rm -f "$out/scaling_ref_$1.json"
  fi
  /usr/bin/python3 - "$1" "$out/scaling_$1.json" "$out/scaling_ref_$1.json" <<'PY'
import json, os, sys
name, ours = sys.argv[1], json.load(open(sys.argv[2]))
row = {k: ours[k] for k in ("states", "transitions", "trips", "destinations", "mean_trip_km",
       "move_cost", "ordering", "factor_nonzeros_per_edge", "pattern_s", "factorisation_s",
       "seconds_1_thread",
       "seconds_all_threads", "speedup_all_threads", "extended_blocks", "peak_rss_mb",
       "same_result_any_threads")}
row = {"instance": name, **row}
if os.path.exists(sys.argv[3]):
    ref = json.load(open(sys.argv[3]))
    g_o = ours["grad_edge"] + ours["grad_transition"]
    g_r = ref["grad_edge"][:-1] + ref["grad_transition"]  # its last edge column: the move cost
    row["reference_s"] = ref["seconds"]
    row["speedup_vs_reference_1_thread"] = ref["seconds"] / ours["seconds_1_thread"]
    row["nll_rel_diff"] = abs(ours["nll"] - ref["nll"]) / abs(ref["nll"])
    row["grad_rel_diff"] = max(abs(a - b) for a, b in zip(g_o, g_r)) / max(abs(x) for x in g_r)
print(json.dumps(row))
PY
}
run grid50 "$(grid 50)" yes
[ -f ../shared/data/porto/porto_drive.osm.pbf ] && run porto ../shared/data/porto/porto_drive.osm.pbf yes
run grid100 "$(grid 100)" no
run grid158 "$(grid 158)" no
if [ -n "${SCALING_LARGE:-}" ]; then
  run grid274 "$(grid 274)" no
  run grid500 "$(grid 500)" no
fi
