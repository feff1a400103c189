#!/usr/bin/env bash
# Import benchmark on the DRT network, a netgenerate 100x100 grid (about 40k edges) and, where
# bench/run_scaling_bench.sh has made it, the 274x274 grid (299,208 edges, a 309 MB file): our
# SUMO import next to pugixml (a DOM, what the reader used before it streamed) and expat (the
# streaming parser it uses) merely parsing the same file, side by side in one run.
#  - cold: a fresh process per run (what one CLI call pays), 7 runs of each alternating (3 on
#    the 274x274 grid), medians: seconds and peak memory
#  - warm: 7 runs of each in one process (allocations already mapped; Google Benchmark), medians
#    (not on the 274x274 grid)
# Then the Porto OSM import (time and peak memory) when ../shared/data is present.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
B=build/release/bench/import_bench
out=build/bench-data; mkdir -p "$out"
[ -f "$out/grid100.net.xml" ] || netgenerate --grid --grid.number 100 --grid.length 200 \
  --default.lanenumber 1 --no-internal-links -o "$out/grid100.net.xml" >/dev/null
nets=(/usr/share/sumo/tools/game/DRT/osm.net.xml "$out/grid100.net.xml")
[ -f "$out/grid274.net.xml" ] && nets+=("$out/grid274.net.xml")
for net in "${nets[@]}"; do
  runs=7; [[ $net == *grid274* ]] && runs=3
  for i in $(seq $runs); do
    echo "parse $($B --once parse "$net")"
    echo "expat $($B --once expat "$net")"
    echo "import $($B --once import "$net")"
  done | /usr/bin/python3 -c '
import sys, statistics, json
rows = [l.split() for l in sys.stdin]
med = lambda kind, col: statistics.median(float(r[col]) for r in rows if r[0] == kind)
print(json.dumps({"net": sys.argv[1], "mode": "cold", "edges": int(rows[2][3]),
  "import_s": med("import", 1), "pugixml_parse_s": med("parse", 1), "expat_parse_s": med("expat", 1),
  "ratio": med("import", 1) / med("parse", 1), "peak_rss_mb": med("import", 2),
  "pugixml_peak_rss_mb": med("parse", 2), "expat_peak_rss_mb": med("expat", 2)}))' "$net"
  [[ $net == *grid274* ]] && continue
  $B "$net" 7 | /usr/bin/python3 -c '
import json, sys
med = {b["run_name"].split("/")[0]: b["real_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1}[b["time_unit"]]
       for b in json.load(sys.stdin)["benchmarks"] if b.get("aggregate_name") == "median"}
print(json.dumps({"net": sys.argv[1], "mode": "warm", "import_s": med["import"],
  "pugixml_parse_s": med["pugixml_parse"], "expat_parse_s": med["expat_parse"],
  "ratio": med["import"] / med["pugixml_parse"]}))' "$net"
done
porto=../shared/data/porto/porto_drive.osm.pbf
if [ -f "$porto" ]; then
  for i in 1 2 3; do $B "$porto" 2>/dev/null; done
else
  echo "skipping the Porto OSM import: $porto is absent" >&2
fi
