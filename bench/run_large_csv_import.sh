#!/usr/bin/env bash
# A large GPS CSV imported in bounded memory: writes a CSV of about GB gigabytes (default 2;
# 10,000 interleaved traces, one fix per second, every 50th trace's rows shuffled out of time
# order), imports it with `traces import`, and reports the time, the fixes per second and the
# peak memory (GNU time's maximum resident set). The target is a peak under 500 MB.
#   bench/run_large_csv_import.sh [GB]
set -euo pipefail
cd "$(dirname "$0")/.."
gb=${1:-2}
out=build/bench-out/large-csv; mkdir -p "$out"
csv=$out/fixes-${gb}gb.csv db=$out/large.db
if [ ! -f "$csv" ]; then
  echo "writing $csv ..." >&2
  python3 - "$csv" "$gb" <<'PY'
import sys, random
path, gb = sys.argv[1], float(sys.argv[2])
r = random.Random(1)
traces = 10000
target = gb * 1e9
with open(path, "w", buffering=1 << 22) as f:
    f.write("id,time,lat,lon,speed\n")
    written, step = 0, 0
    state = [[52.42 + 0.02 * r.random(), 13.50 + 0.06 * r.random()] for _ in range(traces)]
    while written < target:
        rows = []
        for k in range(traces):
            s = state[k]
            s[0] += r.uniform(-1e-4, 1e-4); s[1] += r.uniform(-1e-4, 1e-4)
            t = 1372636858 + step if k % 50 else 1372636858 + step * 2 + r.randrange(2) * (10**6)
            rows.append(f"car{k},{t},{s[0]:.6f},{s[1]:.6f},{r.uniform(0, 20):.2f}\n")
        chunk = "".join(rows)
        f.write(chunk); written += len(chunk); step += 1
PY
fi
rm -f "$db" "$db-wal" "$db-shm"
ls -l "$csv" >&2
/usr/bin/time -f "%e %M" -o "$out/time.txt" build/release/tools/routepref traces import "$csv" --db "$db" > "$out/report.json"
read -r seconds kb < "$out/time.txt"
python3 - "$csv" "$out/report.json" "$seconds" "$kb" <<'PY'
import json, os, sys
csv, report, seconds, kb = sys.argv[1], json.load(open(sys.argv[2])), float(sys.argv[3]), int(sys.argv[4])
f = report["files"][0]
print(json.dumps({"file_gb": round(os.path.getsize(csv) / 1e9, 2), "traces": f["traces"],
                  "fixes": f["points"], "seconds": seconds,
                  "fixes_per_s": round(f["points"] / seconds), "peak_rss_mb": round(kb / 1024)}))
PY
