#!/usr/bin/env bash
# routepref-mpi against routepref train, side by side in one run on this machine: the Porto
# taxi model of bench/porto_real.sh (OSM extract, 523 train trips, the λ grid), trained by
# 1 process x 1 thread, 2 processes x 1 thread and (for comparison) 1 process x 2 threads,
# ROUNDS rounds (default 3) interleaved; wall seconds, their medians, the speed-ups of the
# medians, bytes received per process and that every run gave the same weights.
# Usage: bench/run_mpi_bench.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
R=$(realpath build/release/tools/routepref); RM=$(realpath build/release/tools/routepref-mpi)
out=build/bench-out; mkdir -p "$out"
[ -f "$out/porto_real.db" ] || ./bench/porto_real.sh >/dev/null
NET=../shared/data/porto/porto_drive.osm.pbf
db=$out/mpi_bench.db; cp "$out/porto_real.db" "$db"
export OMPI_MCA_btl_vader_single_copy_mechanism=none
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
: > "$out/mpi_bench.txt"
for round in $(seq "$rounds"); do
  for run in "1 1" "2 1" "1 2"; do
    set -- $run
    start=$(date +%s.%N)
    if [ "$1" = 1 ] && [ "$2" = 2 ]; then
      "$R" train --net "$NET" --db "$db" --model b --threads 2 > "$out/mpi_bench_$1x$2.json" 2>/dev/null
    else
      "${MPIRUN[@]}" -np "$1" "$RM" train --net "$NET" --db "$db" --model b --threads "$2" \
        > "$out/mpi_bench_$1x$2.json" 2>/dev/null
    fi
    end=$(date +%s.%N)
    python3 -c "import json,sys; m=json.load(open('$out/mpi_bench_$1x$2.json')); print('$1 $2', $end - $start, json.dumps(m['weights'], sort_keys=True), m.get('bytes_received_per_process', 0))" >> "$out/mpi_bench.txt"
  done
done
/usr/bin/python3 - "$out/mpi_bench.txt" <<'PY'
import statistics, sys
rows = [l.split(" ", 3) for l in open(sys.argv[1]).read().splitlines()]
runs = {}
for p, t, secs, rest in rows:
    weights, received = rest.rsplit(" ", 1)
    runs.setdefault((p, t), []).append((float(secs), weights, int(received)))
same = len({w for v in runs.values() for _, w, _ in v}) == 1
base = statistics.median(s for s, _, _ in runs[("1", "1")])
print("| processes x threads | runs (s) | median (s) | speed-up | bytes received per process |")
print("| --- | --- | --- | --- | --- |")
for (p, t), v in runs.items():
    med = statistics.median(s for s, _, _ in v)
    print(f"| {p} x {t} | {', '.join(f'{s:.1f}' for s, _, _ in v)} | {med:.1f} | "
          f"{base / med:.2f}x | {v[0][2]:,} |")
print(f"same weights in every run: {same}")
PY
