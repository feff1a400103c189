#!/usr/bin/env bash
# The learners side by side (`routepref eval --learners`, docs/learners.md), the README's two
# tables:
#  - drt: SUMO's DRT network, 2000 trips sampled from the `decisive` profile (seed 3), split
#    80/10/10 by hash;
#  - porto: the 600 real Porto taxi trips of ../shared/data/porto, matched and split by time
#    (bench/porto_real.sh makes the database), skipped when the data is absent.
# Every learner trains on the train split with the default features; routes on the test split.
# Prints Markdown tables; the JSON reports stay in build/bench-out/learners_*.json.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
R=$(realpath build/release/tools/routepref)
out=build/bench-out; mkdir -p "$out"
LEARNERS=${LEARNERS:-maxent,markov,lp,projection,maxmargin,mmp,learch,mwal,action,birl,optv}
DRT=/usr/share/sumo/tools/game/DRT/osm.net.xml
drt_db=$out/learners_drt.db; rm -f "$drt_db"*
"$R" sample --net $DRT --profile data/profiles/decisive.json --trips 2000 --seed 3 \
  --db "$drt_db" >/dev/null 2>&1
"$R" eval --learners "$LEARNERS" --net $DRT --db "$drt_db" --out "$out/learners_drt.json" \
  >/dev/null 2>"$out/learners_drt.log"
PORTO=../shared/data/porto
if [ -f "$PORTO/trips_dev.csv" ]; then
  [ -f "$out/porto_real.db" ] || ./bench/porto_real.sh >/dev/null
  "$R" eval --learners "$LEARNERS" --net "$PORTO/porto_drive.osm.pbf" --db "$out/porto_real.db" \
    --out "$out/learners_porto.json" >/dev/null 2>"$out/learners_porto.log"
fi
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
for name, title in (("drt", "DRT, 2000 trips of the decisive drivers"),
                    ("porto", "Porto, the real taxi trips")):
    path = f"{out}/learners_{name}.json"
    if not os.path.exists(path):
        print(f"{title}: skipped (no data)\n"); continue
    r = json.load(open(path))
    print(f"{title}: {r['train_trips']} train trips, {r['n']} test trips\n")
    print("| learner | distance match | share >= 90 % | exact | NLL / trip | train (s) |")
    print("| --- | --- | --- | --- | --- | --- |")
    nll = lambda m: "-" if m["nll_per_trip"] is None else f"{m['nll_per_trip']:.2f}"
    for m in r["learners"]:
        print(f"| {m['learner']} | {m['distance_match']:.3f} | {m['share_90']:.3f} | "
              f"{m['exact']:.3f} | {nll(m)} | {m['train_seconds']:.1f} |")
    for m in r["baselines"]:
        print(f"| {m['method']} | {m['distance_match']:.3f} | {m['share_90']:.3f} | "
              f"{m['exact']:.3f} | - | - |")
    print()
PY
