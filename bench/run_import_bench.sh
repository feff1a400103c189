#!/usr/bin/env bash
# Import benchmark on the DRT network and a netgenerate 100x100 grid (about 40k edges).
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
out=build/bench-data; mkdir -p "$out"
[ -f "$out/grid100.net.xml" ] || netgenerate --grid --grid.number 100 --grid.length 200 \
  --default.lanenumber 1 --no-internal-links -o "$out/grid100.net.xml" >/dev/null
for net in /usr/share/sumo/tools/game/DRT/osm.net.xml "$out/grid100.net.xml"; do
  build/release/bench/import_bench "$net" 7
done
porto=../shared/data/porto/porto_drive.osm.pbf
if [ -f "$porto" ]; then
  for i in 1 2 3; do build/release/bench/import_bench "$porto" 2>/dev/null; done
else
  echo "skipping the Porto OSM import: $porto is absent" >&2
fi
