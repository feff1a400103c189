#!/usr/bin/env bash
# Query latency (p50, p99 over 1000 random queries) of route and destination predictions on
# the DRT network, a netgenerate 100x100 grid and the Porto OSM extract (when ../shared is
# there). One thread.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
data=build/bench-data; mkdir -p "$data"
[ -f "$data/grid100.net.xml" ] || netgenerate --grid --grid.number 100 --grid.length 200 \
  --default.lanenumber 1 --no-internal-links -o "$data/grid100.net.xml" >/dev/null
build/release/bench/query_bench /usr/share/sumo/tools/game/DRT/osm.net.xml 1000
build/release/bench/query_bench "$data/grid100.net.xml" 1000
PORTO=../shared/data/porto/porto_drive.osm.pbf
[ -f "$PORTO" ] && build/release/bench/query_bench "$PORTO" 1000
