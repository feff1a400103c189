#!/usr/bin/env bash
# The real Porto taxi trips end to end (../shared/data/porto): import the 600 trips, match
# them on the OSM extract, train with the default lambda grid, then route (k = 1 and 3),
# destination and eval must answer with the model. Prints "porto real trips skipped" without
# the shared data (a failure under CI, where it is always there).
set -euo pipefail
RP=$(realpath "$1")
DATA=$(realpath -m "$2")/data/porto
if [ ! -f "$DATA/porto_drive.osm.pbf" ]; then
  [ -z "${CI:-}" ] || { echo "CI: $DATA is missing" >&2; exit 1; }
  echo "porto real trips skipped: $DATA not found"; exit 0
fi
NET=$DATA/porto_drive.osm.pbf
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
cd "$dir"
db=$dir/p.db
"$RP" traces import "$DATA/trips_dev.csv" --db "$db" >/dev/null 2>&1
"$RP" match --net "$NET" --db "$db" >/dev/null 2>&1
"$RP" train --net "$NET" --db "$db" --model porto > train.json 2>/dev/null
"$RP" route --db "$db" --model porto --from -8.6100,41.1496 --to -8.5900,41.1600 > k1.json 2>/dev/null
"$RP" route --db "$db" --model porto --from -8.6100,41.1496 --to -8.5900,41.1600 -k 3 > k3.json 2>/dev/null
printf -- '-8.6100,41.1496\n-8.6050,41.1520\n' > so_far.txt
"$RP" destination --db "$db" --model porto --trace so_far.txt -k 5 > dest.json 2>/dev/null
"$RP" eval --db "$db" --model porto --trips test --json > eval.json 2>/dev/null
/usr/bin/python3 - "$db" <<'PY'
import json, math, sqlite3, sys
train = json.load(open("train.json"))
assert train["metrics"]["status"] == "converged", train["metrics"]
assert len(train["metrics"]["l2_grid"]) == 4
k1, k3 = json.load(open("k1.json"))["routes"], json.load(open("k3.json"))["routes"]
assert len(k1) == 1 and len(k3) == 3, (len(k1), len(k3))
assert k1[0]["edges"] == k3[0]["edges"]          # the most likely route comes first
assert len({tuple(r["edges"]) for r in k3}) == 3   # three different routes
p = [r["probability"] for r in k3]
assert all(0 < x <= 1 for x in p) and p[0] >= p[1] >= p[2] and sum(p) <= 1 + 1e-12, p
# the most likely route is the cheapest: its probability is the largest of any route
assert k3[0]["cost"] <= min(r["cost"] for r in k3[1:])
dest = json.load(open("dest.json"))
q = [d["probability"] for d in dest["top"]]
assert len(q) == 5 and all(a >= b for a, b in zip(q, q[1:])) and 0 < sum(q) <= 1 + 1e-12, q
a = [x["probability"] for x in dest["areas"]]   # the k most probable areas
assert a and all(x >= y for x, y in zip(a, a[1:])) and sum(a) <= 1 + 1e-12, a
ev = json.load(open("eval.json"))
n_test = sqlite3.connect(sys.argv[1]).execute(
    "SELECT COUNT(*) FROM trips WHERE split = 'test' AND json_array_length(edges) > 1").fetchone()[0]
assert ev["n"] == n_test > 50, (ev["n"], n_test)
assert len(ev["destinations"]) == 12               # model, prior, here after 20/40/60/80 %
for d in ev["destinations"]:                       # destinations for every test trip
    assert d["trips"] == n_test, d
assert [x["method"] for x in ev["next_edges"]] == ["model", "fastest"]
for x in ev["next_edges"]:                         # junctions of the true routes
    assert x["choices"] > n_test and 0 <= x["accuracy"] <= 1, x
model = next(r for r in ev["routes"] if r["method"] == "model")
assert math.isfinite(model["nll_per_trip"]) and model["trips"] == n_test
print("porto real trips ok:", n_test, "test trips, model distance match",
      round(model["distance_match"], 3))
PY
