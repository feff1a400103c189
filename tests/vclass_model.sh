#!/usr/bin/env bash
# A model keeps the vehicle class it was trained for. The network has a busway on the diagonal
# that only buses may use (tests/fixtures/busway.*): trips sampled and a model trained with
# --vclass bus must then answer route, destination and eval on the bus network, which has
# edges the car network lacks. The oracle is the network itself: the best bus route between
# the grid's far corners runs on the busway, a car's cannot.
set -euo pipefail
RP=$(realpath "$1")
FIX=$(realpath "$2")
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
cd "$dir"
export SUMO_HOME=/usr/share/sumo
netconvert --node-files "$FIX/busway.nod.xml" --edge-files "$FIX/busway.edg.xml" -o busway.net.xml \
  --no-warnings >/dev/null
db=$dir/v.db
for v in bus passenger; do
  echo "{\"name\": \"$v\", \"weights\": {\"travel_time\": 0.1, \"turn_left\": 0.5, \"turn_uturn\": 3.0}}" >$v.json
  "$RP" sample --net busway.net.xml --vclass $v --profile $v.json --trips 400 --seed 3 \
    --min-distance 300 --db "$db" >/dev/null 2>&1
  "$RP" train --net busway.net.xml --vclass $v --model $v --features travel_time,turn_left,turn_uturn \
    --l2 0 --db "$db" >train_$v.json 2>/dev/null
  grep -q "\"vclass\": \"$v\"" train_$v.json || { echo "model $v does not store its class"; exit 1; }
  # from the edge into the corner n00 to the edge out of the corner n44
  "$RP" route --model $v --db "$db" --from n10_n00 --to n44_n43 >route_$v.json 2>route_$v.log ||
    { cat route_$v.log; exit 1; }
  "$RP" destination --model $v --db "$db" --edges n10_n00 >dest_$v.json 2>dest_$v.log ||
    { cat dest_$v.log; exit 1; }
  "$RP" eval --model $v --db "$db" --json >eval_$v.json 2>eval_$v.log || { cat eval_$v.log; exit 1; }
done
grep -q '"bus_n00_n11"' route_bus.json || { echo "the bus route does not take the busway"; cat route_bus.json; exit 1; }
if grep -q '"bus_' route_passenger.json dest_passenger.json; then
  echo "a car model routes or predicts onto the busway"; exit 1
fi
python3 - <<'PY'
import json
for v in ("bus", "passenger"):
    e = json.load(open(f"eval_{v}.json"))
    assert e["n"] > 0 and e["routes"][0]["method"] == "model", (v, e)
    d = json.load(open(f"dest_{v}.json"))
    assert len(d["top"]) == 5 and abs(sum(t["probability"] for t in d["top"])) <= 1 + 1e-9, (v, d)
b = json.load(open("eval_bus.json"))
p = json.load(open("eval_passenger.json"))
print("bus: %d test trips, distance match %.3f; passenger: %d, %.3f" % (
    b["n"], b["routes"][0]["distance_match"], p["n"], p["routes"][0]["distance_match"]))
PY
