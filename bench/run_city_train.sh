#!/usr/bin/env bash
# The default `train` (lambda grid included) on a real city, timed end to end (wall clock,
# peak memory), needs ../shared/data/porto:
#  1. the Porto OSM extract with the 600 real taxi trips (traces import, match, train), then
#     route -k 3, destination and eval on the model it made;
#  2. SUMO's netconvert of the same extract with 800 duarouter routes of at least 1.5 km
#     (randomTrips.py --min-distance 1500; trips import, train).
# Logs and databases in build/bench-out/city_*.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
out=build/bench-out; mkdir -p "$out"
R=$(realpath build/release/tools/routepref)
D=../shared/data/porto
timed() {  # LABEL COMMAND...
  local label=$1; shift
  /usr/bin/time -f "$label: %e s, %M KB peak" "$@" 2> >(grep -F -e "$label:" -e warning >&2)
}
db=$out/city_porto_osm.db; rm -f "$db"*
$R traces import "$D/trips_dev.csv" --db "$db" > /dev/null 2>&1
$R match --net "$D/porto_drive.osm.pbf" --db "$db" > /dev/null 2>&1
timed "porto-osm train (600 taxi trips)" $R train --net "$D/porto_drive.osm.pbf" --db "$db" \
  --model porto > "$out/city_porto_osm_model.json"
timed "porto-osm route -k 3" $R route --db "$db" --model porto --from -8.6100,41.1496 \
  --to -8.5900,41.1600 -k 3 > /dev/null
printf -- '-8.6100,41.1496\n-8.6050,41.1520\n' > "$out/city_so_far.txt"
timed "porto-osm destination" $R destination --db "$db" --model porto \
  --trace "$out/city_so_far.txt" > /dev/null
timed "porto-osm eval" $R eval --db "$db" --model porto --trips test > "$out/city_porto_osm_eval.txt"
cat "$out/city_porto_osm_eval.txt"

net=$out/porto.net.xml
[ -f "$net" ] || netconvert --osm-files "$D/porto_drive.osm.gz" -o "$net" >/dev/null 2>&1
routes=$out/city_porto_netconvert.rou.xml
if [ ! -f "$routes" ]; then
  /usr/bin/python3 $SUMO_HOME/tools/randomTrips.py -n "$net" -o "$out/city_trips.xml" -e 800 \
    -p 1 --seed 7 --min-distance 1500 > /dev/null 2>&1
  duarouter -n "$net" --route-files "$out/city_trips.xml" -o "$routes" --ignore-errors \
    --no-warnings > /dev/null 2>&1
fi
db=$out/city_porto_netconvert.db; rm -f "$db"*
$R trips import --net "$net" --db "$db" "$routes" > /dev/null 2>&1
timed "porto-netconvert train (800 duarouter routes >= 1.5 km)" $R train --net "$net" --db "$db" \
  --model porto > "$out/city_porto_netconvert_model.json"
/usr/bin/python3 - "$out/city_porto_osm_model.json" "$out/city_porto_netconvert_model.json" <<'PY'
import json, sys
for path in sys.argv[1:]:
    m = json.load(open(path))["metrics"]
    print(path, {k: m[k] for k in ("status", "iterations", "train_trips", "train_nll_per_trip",
          "validation_nll_per_trip", "move_cost")}, [g["l2"] for g in m["l2_grid"]])
PY
