#!/usr/bin/env bash
# Map-matching speed (points per second on one core) and peak memory: the 28 Kubicka tracks
# (1 Hz, each on its own map) and the 600 Porto taxi trips (15 s, on the OSM graph of Porto).
# Three runs each; needs ../shared/data.
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/data
[ -d "$data/kubicka-mm" ] || { echo "$data is absent" >&2; exit 1; }
mkdir -p build/bench-out
for i in 1 2 3; do
  build/release/tools/routepref match --kubicka "$data"/kubicka-mm/* --json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps({"set": "kubicka", "points": d["points"], "accuracy": d["overall_accuracy"], "points_per_second": d["points_per_second"], "peak_rss_mb": d["peak_rss_mb"]}))'
done
for i in 1 2 3; do
  build/release/bench/porto_match "$data/porto/porto_drive.osm.pbf" "$data/porto/trips_dev.csv" \
    build/bench-out/porto_matched.geojson 2>/dev/null
done
