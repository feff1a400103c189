#!/usr/bin/env bash
# The 274 x 274 grid's training run to convergence (bench/run_mpi_bench.sh stops it after 6
# L-BFGS-B iterations to keep its rounds short): 2 processes x 1 thread, then 1 x 1, ROUNDS
# times (default 1), side by side; wall seconds of each, the speed-up of the medians, and
# whether the weights are the same. Needs the data bench/run_mpi_bench.sh ... 300k makes
# (build/bench-data/grid274.rpgraph, build/bench-out/mpi_bench_grid300k.db). A round takes
# about 15 minutes on this machine (2 cores).
# Usage: bench/mpi_grid_converged.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-1}
RM=$(realpath build/release/tools/routepref-mpi)
NET=build/bench-data/grid274.rpgraph db=build/bench-out/mpi_bench_grid300k.db
if [ ! -f "$NET" ] || [ ! -f "$db" ]; then
  echo "run bench/run_mpi_bench.sh 1 300k first" >&2
  exit 1
fi
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader
out=build/bench-out/mpi_grid_converged; mkdir -p "$out"; log=$out/runs.txt; : > "$log"
for _ in $(seq "$rounds"); do
  for p in 2 1; do
    rm -f "$out"/run.db*  # no journal of the last run beside a fresh copy
    cp "$db" "$out/run.db"
    start=$(date +%s.%N)
    mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$p" "$RM" train --net "$NET" \
      --db "$out/run.db" --model b --threads 1 --l2 0 \
      --features travel_time,turn_left,turn_right,turn_uturn > "$out/$p.json" 2> "$out/$p.err"
    end=$(date +%s.%N)
    python3 -c "import json; m=json.load(open('$out/$p.json')); print($p, $end - $start, m['metrics']['iterations'], m['metrics']['evaluations'], json.dumps(m['weights'], sort_keys=True))" >> "$log"
  done
done
python3 - "$log" <<'PY'
import statistics, sys
rows = [l.split(" ", 4) for l in open(sys.argv[1]).read().splitlines()]
runs = {}
for p, secs, iterations, evaluations, weights in rows:
    runs.setdefault(p, []).append((float(secs), iterations, evaluations, weights))
same = len({w for v in runs.values() for *_, w in v}) == 1
base = statistics.median(s for s, *_ in runs["1"])
print("| processes x threads | runs (s) | median (s) | speed-up | iterations | evaluations | same weights |")
print("| --- | --- | --- | --- | --- | --- | --- |")
for p in ("1", "2"):
    v = runs[p]
    med = statistics.median(s for s, *_ in v)
    print(f"| {p} x 1 | {', '.join(f'{s:.1f}' for s, *_ in v)} | {med:.1f} | {base / med:.2f}x | "
          f"{v[0][1]} | {v[0][2]} | {'yes' if same else 'NO'} |")
PY
