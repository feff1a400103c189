#!/usr/bin/env bash
# Load on `routepref serve`, on loopback only (127.0.0.1), with wrk: 1, 8 and 32 concurrent
# connections for 5 s each, at most 100,000 requests per wrk thread (bench/serve_load.lua);
# requests per second, latency p50 and p99 (wrk's), the server's peak memory (VmHWM); medians
# of three rounds.
#  - DRT (SUMO's Berlin-Adlershof network), a model learned from 2000 sampled trips: routes;
#  - Porto (../shared/data/porto), the model of bench/porto_real.sh: routes and destinations.
# The queries are random point pairs on the network that have a route (drawn from the server
# itself before the runs). The server runs 32 worker threads, one per connection at the
# highest load (httplib holds a thread per kept-alive connection). Results in build/bench-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
R=$(realpath build/release/tools/routepref)
out=build/bench-out; mkdir -p "$out"
command -v wrk >/dev/null || { echo "wrk is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
DRT=/usr/share/sumo/tools/game/DRT/osm.net.xml
drt_db=$out/serve_drt.db
if [ ! -f "$drt_db" ]; then
  $R sample --net $DRT --profile data/profiles/decisive.json --trips 2000 --seed 3 --db "$drt_db" >/dev/null 2>&1
  $R train --net $DRT --model drt --db "$drt_db" >/dev/null 2>&1
fi
[ -f "$out/porto_real.db" ] || ./bench/porto_real.sh >/dev/null

# serve DB MODEL LABEL KIND: start the server, draw queries, run wrk at 1, 8, 32 connections
run() {
  local db=$1 model=$2 label=$3 kind=$4
  local log=$out/serve_$label.log
  $R serve --db "$db" --model "$model" --port 0 --threads 32 2>"$log" >/dev/null &
  local pid=$!
  trap "kill $pid 2>/dev/null" RETURN
  local port=""
  for _ in $(seq 600); do
    port=$(grep -o '127\.0\.0\.1:[0-9]*' "$log" | head -1 | cut -d: -f2) || true
    [ -n "$port" ] && break; sleep 0.1
  done
  [ -n "$port" ] || { echo "the server did not start: $log" >&2; exit 1; }
  /usr/bin/python3 - "$port" "$model" "$kind" > "$out/serve_$label.paths" <<'PY'
import json, random, sys, urllib.request, urllib.error
port, model, kind = sys.argv[1:4]
base = f"http://127.0.0.1:{port}"
box = json.load(urllib.request.urlopen(base + "/models"))["models"][0]["network"]
rng = random.Random(11)
# points along the model's own routes: a random pair of snapped nodes of the network
nearest = lambda lon, lat: json.load(urllib.request.urlopen(f"{base}/nearest/v1/{lon},{lat}"))
lons = {"drt": (13.515, 13.545), "porto": (-8.66, -8.57)}
lats = {"drt": (52.425, 52.440), "porto": (41.14, 41.18)}
area = "drt" if "DRT" in box else "porto"
paths = []
while len(paths) < 300:
    a = f"{rng.uniform(*lons[area]):.5f},{rng.uniform(*lats[area]):.5f}"
    b = f"{rng.uniform(*lons[area]):.5f},{rng.uniform(*lats[area]):.5f}"
    path = f"/route/v1/{model}/{a};{b}" if kind == "route" else None
    if kind == "destination":
        try:
            r = json.load(urllib.request.urlopen(f"{base}/route/v1/fastest/{a};{b}"))
        except urllib.error.HTTPError:
            continue
        line = r["geojson"]["features"][0]["geometry"]["coordinates"]
        fixes = [line[0], line[len(line) // 3], line[2 * len(line) // 3]]
        path = f"/destination/v1/{model}/" + ";".join(f"{x:.6f},{y:.6f}" for x, y in fixes)
    try:
        urllib.request.urlopen(base + path)
        paths.append(path)
    except urllib.error.HTTPError:
        pass
print("\n".join(paths))
PY
  # three rounds of 1, 8 and 32 connections, side by side on the same warm server; each
  # figure is the median of its three runs, the ratio that of the medians
  for round in 1 2 3; do
    for c in 1 8 32; do
      # the time limit (5 s) ends a run; the cap (100,000 per thread) only bounds it
      PATHS=$out/serve_$label.paths MAX_PER_THREAD=100000 wrk -t $(( c < 2 ? 1 : 2 )) -c $c -d 5s \
        --latency -s bench/serve_load.lua "http://127.0.0.1:$port" > "$out/serve_${label}_c${c}_r$round.txt"
    done
  done
  /usr/bin/python3 - "$out" "$label" "$pid" <<'PY'
import re, statistics, sys
out, label, pid = sys.argv[1:4]
def ms(text, tag):
    m = re.search(rf"\b{tag}%\s+([\d.]+)(us|ms|s)\b", text)
    v = float(m.group(1)); return {"us": v / 1000, "ms": v, "s": v * 1000}[m.group(2)]
hwm = int(next(l for l in open(f"/proc/{pid}/status") if l.startswith("VmHWM")).split()[1]) / 1024
rps_at = {}
for c in (1, 8, 32):
    runs = [open(f"{out}/serve_{label}_c{c}_r{r}.txt").read() for r in (1, 2, 3)]
    med = lambda f: statistics.median(f(t) for t in runs)
    rps = med(lambda t: float(re.search(r"Requests/sec:\s+([\d.]+)", t).group(1)))
    n = med(lambda t: int(re.search(r"(\d+) requests in", t).group(1)))
    bad = sum(int(m.group(1)) for t in runs for m in [re.search(r"Non-2xx or 3xx responses: (\d+)", t)] if m)
    rps_at[c] = rps
    print(f"| {label} | {c} | {n:.0f} | {rps:.0f} | {med(lambda t: ms(t, 50)):.2f} | "
          f"{med(lambda t: ms(t, 99)):.2f} | {hwm:.0f} MB |" + (f" {bad} non-2xx" if bad else ""))
print(f"| {label}: throughput at 8 / at 1 | | | {rps_at[8] / rps_at[1]:.2f}x | | | |")
PY
}
echo "| server, query | connections | requests | requests/s | p50 (ms) | p99 (ms) | peak memory |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
run "$drt_db" drt drt-route route
run "$out/porto_real.db" porto porto-route route
run "$out/porto_real.db" porto porto-destination destination
