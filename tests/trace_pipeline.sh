#!/usr/bin/env bash
# The GPS trip log end to end through the CLI: SUMO drives vehicles on DRT and writes geo FCD
# and its own record of the routes and edge exit times (the oracle); routepref imports the FCD
# (twice: the second adds nothing), matches it, and the stored trips must be SUMO's routes with
# SUMO's exit times. Then training runs on the matched trips and the export holds both the
# matched routes and the raw points.
set -euo pipefail
RP=$(realpath "$1")
FIX=$(realpath "$2")
NET=/usr/share/sumo/tools/game/DRT/osm.net.xml
export SUMO_HOME=/usr/share/sumo
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
cd "$dir"
/usr/bin/python3 $SUMO_HOME/tools/randomTrips.py -n $NET -o trips.xml -e 100 -p 4 --seed 5 \
  --min-distance 800 >/dev/null 2>&1
duarouter -n $NET --route-files trips.xml -o routes.rou.xml --ignore-errors --no-warnings >/dev/null 2>&1
sumo -n $NET -r routes.rou.xml --fcd-output fcd.xml --fcd-output.geo true --device.fcd.period 1 \
  --vehroute-output vehroutes.xml --vehroute-output.exit-times --end 3000 --seed 1 \
  --no-step-log --no-warnings >/dev/null 2>&1
db=$dir/t.db
"$RP" traces import fcd.xml --db "$db" > first.json 2>/dev/null
grep -q '"status": "imported"' first.json
"$RP" traces import fcd.xml --db "$db" > second.json 2>/dev/null
grep -q '"imported_traces": 0' second.json
"$RP" match --net $NET --db "$db" > match.json 2>/dev/null
/usr/bin/python3 - "$db" <<'PY'
import difflib, json, sqlite3, statistics, sys, xml.etree.ElementTree as ET
truth = {}
for v in ET.parse("vehroutes.xml").getroot().iter("vehicle"):
    r = v.find("route")
    truth[v.get("id")] = (r.get("edges").split(), [float(x) for x in r.get("exitTimes").split()])
db = sqlite3.connect(sys.argv[1])
rows = db.execute("SELECT tr.name, t.edges, t.exit_times FROM trips t JOIN matches m ON "
                  "m.id = t.match_id JOIN traces tr ON tr.id = m.trace_id").fetchall()
inner_ok, common, matched, true_len, errors = 0, 0, 0, 0, []
for name, edges, exits in rows:
    edges, exits = json.loads(edges), json.loads(exits)
    te, tx = truth[name]
    ops = difflib.SequenceMatcher(None, te, edges, autojunk=False).get_opcodes()
    # the first and last edge are ambiguous (a trace starts at a junction): a difference may
    # touch only the first or the last edge, on either side; the rest must agree
    def at_an_end(o):
        one_edge = o[2] - o[1] <= 1 and o[4] - o[3] <= 1
        return one_edge and (o[1] == 0 or o[2] == len(te))
    inner_ok += all(o[0] == "equal" or at_an_end(o) for o in ops)
    common += len(set(te) & set(edges)); matched += len(edges); true_len += len(te)
    for o in ops:
        if o[0] == "equal":
            errors += [abs(exits[o[3] + k] - tx[o[1] + k]) for k in range(o[2] - o[1])
                       if o[1] + k + 1 < len(te)]
print(f"{len(rows)} trips, {len(truth)} vehicles, {inner_ok} agree but for the end edges, "
      f"edge recall {common / true_len:.3f}, precision {common / matched:.3f}, "
      f"median exit-time error {statistics.median(errors):.2f} s")
assert len(rows) == len(truth), "one trip per vehicle"
assert inner_ok >= 0.9 * len(truth), "matched routes differ from SUMO's inside"
assert common >= 0.97 * true_len and common >= 0.97 * matched, "edges differ from SUMO's"
assert statistics.median(errors) < 1.0, "exit times far from SUMO's"
PY
"$RP" train --net $NET --model m --l2 0 --features travel_time,turn_left --db "$db" >/dev/null 2>&1
"$RP" trips export --net $NET --db "$db" --limit 3 --out export.geojson 2>/dev/null
/usr/bin/python3 -c "
import json; f = json.load(open('export.geojson'))['features']
kinds = [x['properties']['kind'] for x in f]
assert kinds == ['matched', 'raw'] * 3, kinds
assert all(len(x['geometry']['coordinates']) > 1 for x in f)"

COLS="--id-column vehicle --time-column timestamp --lat-column latitude --lon-column longitude"
# bad rows: the import fails naming file, line and row, and nothing of any file is written
before=$(sqlite3 "$db" "SELECT count(*) FROM traces")
if "$RP" traces import "$FIX/traces_good.csv" "$FIX/traces_bad.csv" $COLS --db "$db" 2> err.txt >/dev/null; then
  echo "a malformed row must fail the import"; exit 1
fi
grep -q "traces_bad.csv:4: lat 'north' is not a latitude in row: 'car3" err.txt || { cat err.txt; exit 1; }
[ "$(sqlite3 "$db" "SELECT count(*) FROM traces")" = "$before" ] || { echo "half-written import"; exit 1; }
"$RP" traces import "$FIX/traces_good.csv" "$FIX/traces_bad.csv" $COLS --skip-bad --db "$db" > ok.json 2>/dev/null
grep -q "traces_bad.csv:4: lat 'north'" ok.json
[ "$(sqlite3 "$db" "SELECT count(*) FROM points p JOIN traces t ON t.id = p.trace_id WHERE t.name = 'car3'")" = 3 ]
echo "trace pipeline ok"
