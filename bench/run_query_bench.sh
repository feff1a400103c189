#!/usr/bin/env bash
# Query latency (p50, p99 over 1000 random queries, one query per Google Benchmark repetition)
# of route and destination predictions on the DRT network, a netgenerate 100x100 grid and the
# Porto OSM extract (when ../shared is there). One thread. One JSON line per network.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
data=build/bench-data; mkdir -p "$data"
[ -f "$data/grid100.net.xml" ] || netgenerate --grid --grid.number 100 --grid.length 200 \
  --default.lanenumber 1 --no-internal-links -o "$data/grid100.net.xml" >/dev/null
nets=(/usr/share/sumo/tools/game/DRT/osm.net.xml "$data/grid100.net.xml")
PORTO=../shared/data/porto/porto_drive.osm.pbf
if [ -f "$PORTO" ]; then nets+=("$PORTO"); else echo "skipping Porto: $PORTO is absent" >&2; fi
for net in "${nets[@]}"; do
  build/release/bench/query_bench "$net" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c '
import json, sys
r = {"net": sys.argv[1], "queries": 1000}
for b in json.load(sys.stdin)["benchmarks"]:
    if b.get("aggregate_name") in ("p50", "p99"):
        r["%s_%s_ms" % (b["run_name"].split("/")[0].lower(), b["aggregate_name"])] = b["real_time"]
    if b.get("aggregate_name") == "p50" and "edges" in b:
        r["edges"] = int(b["edges"])
print(json.dumps(r))' "$net"
done
