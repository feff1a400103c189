#!/usr/bin/env bash
# routepref-mpi against routepref train, side by side in one run on this machine:
#  - porto-taxi: the Porto model of bench/porto_real.sh (OSM extract, 523 real train trips,
#    the λ grid), ROUNDS rounds (default 3);
#  - porto-sampled: 4000 trips sampled on the same extract from the decisive profile, λ = 0,
#    one round (a run takes minutes);
# each trained by 1 process x 1 thread, 2 processes x 1 thread and (for comparison) 1 process
# x 2 threads, interleaved; wall seconds, medians, the speed-up of the medians, bytes received
# per process and whether every run gave the same weights. Usage: bench/run_mpi_bench.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
R=$(realpath build/release/tools/routepref); RM=$(realpath build/release/tools/routepref-mpi)
out=build/bench-out; mkdir -p "$out"
[ -f "$out/porto_real.db" ] || ./bench/porto_real.sh >/dev/null
NET=../shared/data/porto/porto_drive.osm.pbf
export OMPI_MCA_btl_vader_single_copy_mechanism=none
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)

# bench LABEL DB ROUNDS: the train arguments in EXTRA
bench() {
  local label=$1 db=$2 n=$3
  local log=$out/mpi_bench_$label.txt; : > "$log"
  for round in $(seq "$n"); do
    for run in "1 1" "2 1" "1 2"; do
      local p=${run% *} t=${run#* } start end json=$out/mpi_bench_${label}_${run/ /x}.json
      start=$(date +%s.%N)
      if [ "$p" = 1 ] && [ "$t" = 2 ]; then
        "$R" train --net "$NET" --db "$db" --model b --threads 2 "${EXTRA[@]}" > "$json" 2>/dev/null
      else
        "${MPIRUN[@]}" -np "$p" "$RM" train --net "$NET" --db "$db" --model b --threads "$t" \
          "${EXTRA[@]}" > "$json" 2>/dev/null
      fi
      end=$(date +%s.%N)
      python3 -c "import json; m=json.load(open('$json')); print('$p $t', $end - $start, json.dumps(m['weights'], sort_keys=True), m.get('bytes_received_per_process', 0))" >> "$log"
    done
  done
  /usr/bin/python3 - "$log" "$label" <<'PY'
import statistics, sys
rows = [l.split(" ", 3) for l in open(sys.argv[1]).read().splitlines()]
runs = {}
for p, t, secs, rest in rows:
    weights, received = rest.rsplit(" ", 1)
    runs.setdefault((p, t), []).append((float(secs), weights, int(received)))
same = len({w for v in runs.values() for _, w, _ in v}) == 1
base = statistics.median(s for s, _, _ in runs[("1", "1")])
for (p, t), v in runs.items():
    med = statistics.median(s for s, _, _ in v)
    print(f"| {sys.argv[2]} | {p} x {t} | {', '.join(f'{s:.1f}' for s, _, _ in v)} | {med:.1f} | "
          f"{base / med:.2f}x | {v[0][2]:,} | {'yes' if same else 'NO'} |")
PY
}
echo "| case | processes x threads | runs (s) | median (s) | speed-up | bytes received per process | same weights |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
taxi=$out/mpi_bench_taxi.db; cp "$out/porto_real.db" "$taxi"
EXTRA=()
bench porto-taxi "$taxi" "$rounds"
sampled=$out/mpi_bench_sampled.db
if [ ! -f "$sampled" ]; then
  "$R" sample --net "$NET" --profile data/profiles/decisive.json --trips 4000 --seed 3 \
    --db "$sampled" >/dev/null 2>&1
fi
EXTRA=(--l2 0)
bench porto-sampled "$sampled" 1
