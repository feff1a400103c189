#!/usr/bin/env bash
# The learners from the command line on 500 trips of the decisive drivers on DRT:
# - train --learner markov stores a model that route, eval and model export work with, and eval
#   of the stored model gives what eval --learners gives for it (stored = in memory);
# - an OptV model (no cost per move) is evaluated the same stored and in memory, `route` gives
#   its most likely route between the same ends (no probability), `destination` refuses it;
# - eval --learners puts one row per learner in the order asked, MaxEnt's and the Markov and
#   action models' NLL defined, MMP's not, and MaxEnt's routes closer than the fastest;
# - destination refuses a model without a route distribution (MMP's), naming it;
# - an unknown learner is refused by name, exit code non-zero.
#   learners_check.sh ROUTEPREF NET PROFILE WORKDIR
set -euo pipefail
R=$1 NET=$2 PROFILE=$3 W=$4
rm -rf "$W"; mkdir -p "$W"
db=$W/learners.db
"$R" sample --net "$NET" --profile "$PROFILE" --trips 500 --seed 3 --db "$db" >/dev/null 2>&1
"$R" train --net "$NET" --learner markov --model mk --db "$db" >"$W/train.json" 2>/dev/null
"$R" route --model mk --db "$db" --from 13.5200,52.4300 --to 13.5400,52.4350 >"$W/route.json"
"$R" eval --model mk --db "$db" --json >"$W/eval.json" 2>/dev/null
"$R" model export mk --db "$db" >"$W/export.json"
"$R" eval --learners maxent,markov,mmp,action,optv --net "$NET" --db "$db" --json \
  >"$W/compare.json" 2>/dev/null
# OptV has no cost per move: eval answers for its stored model, route refuses it by name
"$R" train --net "$NET" --learner optv --model ov --db "$db" >/dev/null 2>&1
"$R" eval --model ov --db "$db" --json >"$W/eval_optv.json" 2>/dev/null
"$R" route --model ov --db "$db" --from 13.5200,52.4300 --to 13.5400,52.4350 \
  >"$W/optv_route.json" 2>/dev/null
if "$R" destination --model ov --db "$db" --edges x >/dev/null 2>"$W/optv_destination.txt"; then
  echo "destination --model ov was not refused"; exit 1
fi
# a model without a route distribution: destination refuses it by name
"$R" train --net "$NET" --learner mmp --model mm --db "$db" >/dev/null 2>&1
if "$R" destination --model mm --db "$db" --edges "$(/usr/bin/python3 -c \
  'import json,sys; print(",".join(json.load(open(sys.argv[1]))["routes"][0]["edges"][:3]))' \
  "$W/route.json")" >/dev/null 2>"$W/mmp_destination.txt"; then
  echo "destination --model mm was not refused"; exit 1
fi
if "$R" train --net "$NET" --learner gail --model x --db "$db" >/dev/null 2>"$W/refused.txt"; then
  echo "train --learner gail was not refused"; exit 1
fi
/usr/bin/python3 - "$W" <<'PY'
import json, sys
w = sys.argv[1]
load = lambda n: json.load(open(f"{w}/{n}.json"))
train, route, ev, export, cmp = (load(n) for n in ("train", "route", "eval", "export", "compare"))
assert train["learner"] == "markov" and train["metrics"]["status"] == "finished", train
assert len(route["routes"][0]["edges"]) > 1 and 0 < route["routes"][0]["probability"] <= 1, route
assert export["learner"] == "markov" and export["parameters"]["alpha"] == 1, export["learner"]
assert len(export["parameters"]["moves"]) > 100
rows = {l["learner"]: l for l in cmp["learners"]}
assert [l["learner"] for l in cmp["learners"]] == ["maxent", "markov", "mmp", "action", "optv"], rows
model = ev["routes"][0]
for key in ("distance_match", "share_90", "exact", "nll_per_trip"):
    assert abs(model[key] - rows["markov"][key]) < 1e-12, (key, model, rows["markov"])
assert all(rows[l]["nll_per_trip"] > 0 for l in ("maxent", "markov", "action", "optv")), rows
optv = load("eval_optv")
assert abs(optv["routes"][0]["distance_match"] - rows["optv"]["distance_match"]) < 1e-12, optv
assert optv["destinations"] == [] and "optv" in optv["not_evaluated"], optv
optv_route = load("optv_route")["routes"][0]
assert optv_route["edges"][0] == route["routes"][0]["edges"][0], optv_route
assert optv_route["edges"][-1] == route["routes"][0]["edges"][-1] and "probability" not in optv_route
assert "(optv) has no distribution over routes" in open(f"{w}/optv_destination.txt").read()
assert "(mmp) has no distribution over routes" in open(f"{w}/mmp_destination.txt").read()
assert rows["mmp"]["nll_per_trip"] is None
fastest = cmp["baselines"][0]
assert fastest["method"] == "shortest_time"
assert rows["maxent"]["distance_match"] > fastest["distance_match"] + 0.1, (rows, fastest)
assert all(l["train_seconds"] > 0 for l in cmp["learners"])
refused = open(f"{w}/refused.txt").read()
assert "gail" in refused and "maxent" in refused, refused
print("learners ok:", ", ".join(f"{l} {rows[l]['distance_match']:.3f}" for l in rows))
PY
