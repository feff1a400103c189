#!/usr/bin/env bash
# Results on real data: the 600 real Porto taxi trips of ../shared/data/porto (one fix every
# 15 s) on the OSM extract. Imports and matches trips_dev.csv, splits the trips by time (the
# earliest 80 % train, the next 10 % choose lambda, the latest 10 % test), trains with the
# default features and lambda grid, and evaluates on the test trips. Prints the README's
# real-data table (Markdown) and leaves the JSON reports in build/bench-out/porto_real_*, and
# the README's figure of a test trip in build/bench-out/porto-route.svg.
set -euo pipefail
cd "$(dirname "$0")/.."
D=../shared/data/porto
[ -f "$D/trips_dev.csv" ] || { echo "$D is absent" >&2; exit 1; }
R=$(realpath build/release/tools/routepref)
out=build/bench-out; mkdir -p "$out"
db=$out/porto_real.db; rm -f "$db"*
NET=$D/porto_drive.osm.pbf
$R traces import "$D/trips_dev.csv" --db "$db" > "$out/porto_real_import.json" 2>/dev/null
$R match --net "$NET" --db "$db" > "$out/porto_real_match.json" 2>/dev/null
$R trips split --net "$NET" --db "$db" --by time > "$out/porto_real_split.json" 2>/dev/null
$R train --net "$NET" --db "$db" --model porto > "$out/porto_real_train.json" 2>/dev/null
$R eval --db "$db" --model porto --trips test --json > "$out/porto_real_eval.json" 2>/dev/null
# the README's Porto figure: the fourth test trip by id, driven, learned and fastest
trip=$(sqlite3 "$db" "SELECT id FROM trips WHERE split = 'test' ORDER BY id LIMIT 1 OFFSET 3")
$R plot route --db "$db" --model porto --trip "$trip" --out "$out/porto-route.svg" 2>/dev/null
/usr/bin/python3 - "$out" <<'PY'
import json, sys, time
out = sys.argv[1]
m = json.load(open(f"{out}/porto_real_match.json"))
s = json.load(open(f"{out}/porto_real_split.json"))
model = json.load(open(f"{out}/porto_real_train.json"))
t = model["metrics"]
e = json.load(open(f"{out}/porto_real_eval.json"))
day = lambda x: time.strftime("%Y-%m-%d %H:%M", time.gmtime(x))
print(f"matched: {m['points']} fixes, {m['outside_points']} beyond the extract, "
      f"{m['unmatched_points']} inside it unmatched; {m['trips']} trips, {m['breaks']} breaks")
print(f"split by time: {s['train']} train, {s['validation']} validation (from "
      f"{day(s['validation_from'])} UTC), {s['test']} test (from {day(s['test_from'])} UTC)")
print(f"trained on {t['train_trips']} trips: {t['status']} after {t['iterations']} iterations "
      f"({t['seconds']:.1f} s), lambda {model['l2']}, move cost {t['move_cost']:.2f}; weights "
      + ", ".join(f"{f} {model['weights'][f]:.3g}" for f in model["features"]) + "\n")
print(f"Routes of the {e['n']} test trips:\n")
print("| method | distance match | share >= 90 % | exact | NLL / trip |")
print("| --- | --- | --- | --- | --- |")
for r in e["routes"]:
    nll = "-" if r["nll_per_trip"] is None else f"{r['nll_per_trip']:.2f}"
    print(f"| {r['method']} | {r['distance_match']:.3f} | {r['share_90']:.3f} | {r['exact']:.3f} | {nll} |")
print("\nNext edge at each junction of the test trips' routes:\n")
print("| method | accuracy | junctions |")
print("| --- | --- | --- |")
for n in e["next_edges"]:
    print(f"| {n['method']} | {n['accuracy']:.3f} | {n['choices']} |")
print("\nDestinations, mean error in metres (top-5 hit rate):\n")
print("| observed | model | prior | here (the trip ends where it is now) |")
print("| --- | --- | --- | --- |")
by = {}
for d in e["destinations"]:
    by.setdefault(d["fraction"], {})[d["method"]] = d
for f, d in sorted(by.items()):
    cell = lambda x: f"{x['mean_error_m']:.0f}" + ("" if x["top5"] is None else f" ({x['top5']:.3f})")
    print(f"| {int(f * 100)} % | {cell(d['model'])} | {cell(d['prior'])} | {cell(d['here'])} |")
PY
