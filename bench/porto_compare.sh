#!/usr/bin/env bash
# The OSM importer on Porto next to SUMO's netconvert of the same extract: edges, length and
# largest strongly connected component, per road class, with and without service roads
# (netconvert's typemap gives cars no service roads), and SUMO's length measured from
# junction centre to junction centre (its edges stop at the junction shape).
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
porto=../shared/data/porto
[ -f "$porto/porto_drive.osm.pbf" ] || { echo "$porto is absent" >&2; exit 1; }
out=build/bench-data; mkdir -p "$out"
[ -f "$out/porto.net.xml" ] || netconvert --osm-files "$porto/porto_drive.osm.gz" -o "$out/porto.net.xml" >/dev/null 2>&1
R=build/release/tools/routepref
$R net-info --net "$porto/porto_drive.osm.pbf" --json 2>/dev/null > "$out/porto_osm_info.json"
$R net-info --net "$porto/porto_drive.osm.pbf" --exclude-class service --json 2>/dev/null > "$out/porto_osm_noservice_info.json"
$R net-info --net "$out/porto.net.xml" --json 2>/dev/null > "$out/porto_sumo_info.json"
/usr/bin/python3 - "$out" <<'PY'
import json, math, os, sys
sys.path.append(os.path.join(os.environ["SUMO_HOME"], "tools"))
import sumolib
out = sys.argv[1]
osm = json.load(open(f"{out}/porto_osm_info.json")); sumo = json.load(open(f"{out}/porto_sumo_info.json"))
nosvc = json.load(open(f"{out}/porto_osm_noservice_info.json"))
net = sumolib.net.readNet(f"{out}/porto.net.xml")
c2c = stubs = 0
for e in net.getEdges(withInternal=False):
    if not e.allows("passenger"): continue
    s = e.getShape()
    c2c += e.getLength() + math.dist(e.getFromNode().getCoord(), s[0]) + math.dist(s[-1], e.getToNode().getCoord())
    stubs += e.getLength() <= 0.5
print(json.dumps({
  "routepref_osm": {"edges": osm["edges"], "km": osm["total_length_m"] / 1e3,
                    "largest_scc": osm["strongly_connected_components"]["largest_edges"]},
  "routepref_osm_without_service": {"edges": nosvc["edges"], "km": nosvc["total_length_m"] / 1e3,
                                    "largest_scc": nosvc["strongly_connected_components"]["largest_edges"]},
  "netconvert": {"edges": sumo["edges"], "km": sumo["total_length_m"] / 1e3,
                 "km_junction_centre_to_centre": c2c / 1e3, "edges_of_at_most_0.5_m": stubs,
                 "largest_scc": sumo["strongly_connected_components"]["largest_edges"]},
  "classes": {c: [osm["road_classes"].get(c, {}).get("edges", 0), sumo["road_classes"].get(c, {}).get("edges", 0)]
              for c in sorted(set(osm["road_classes"]) | set(sumo["road_classes"]))}}, indent=1))
PY
