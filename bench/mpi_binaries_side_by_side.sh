#!/usr/bin/env bash
# Two builds of routepref-mpi side by side on one case of bench/run_mpi_bench.sh: for each
# round, each binary trains on 1 process (held on core 0) and on 2 processes, interleaved, each
# run on a fresh copy of the store. Prints wall seconds, the model's L-BFGS-B seconds, its
# iterations and its first three weights.
# Usage: bench/mpi_binaries_side_by_side.sh OLD_DIR NEW_DIR taxi|sampled|grid [ROUNDS]
#   OLD_DIR, NEW_DIR: folders holding a routepref-mpi (e.g. a worktree's build/release/tools);
#   the stores and saved networks are those bench/run_mpi_bench.sh makes (run it once first).
set -euo pipefail
cd "$(dirname "$0")/.."
old=$1 new=$2 case=$3 rounds=${4:-1}
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader
PORTO=build/bench-data/porto.rpgraph
case $case in
  taxi) db=build/bench-out/porto_real.db net=$PORTO extra=() ;;
  sampled) db=build/bench-out/mpi_bench_sampled.db net=$PORTO extra=(--l2 0) ;;
  grid) db=build/bench-out/mpi_bench_grid300k.db net=build/bench-data/grid274.rpgraph
        extra=(--l2 0 --max-iterations 6 --features travel_time,turn_left,turn_right,turn_uturn) ;;
  *) echo "unknown case $case" >&2; exit 2 ;;
esac
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
for _ in $(seq "$rounds"); do
  for bin in "$old" "$new"; do
    for np in 1 2; do
      cp "$db" "$work/t.db"; rm -f "$work/t.db-wal" "$work/t.db-shm"
      pin=(); [ "$np" = 1 ] && pin=(taskset -c 0)
      start=$(date +%s.%N)
      "${pin[@]}" mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$np" \
        "$bin/routepref-mpi" train --net "$net" --db "$work/t.db" --model b --threads 1 \
        "${extra[@]}" 2>/dev/null > "$work/t.json"
      end=$(date +%s.%N)
      python3 - "$work/t.json" "$bin" "$np" "$start" "$end" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]} {sys.argv[3]} processes: {float(sys.argv[5]) - float(sys.argv[4]):.2f} s, "
      f"fit {m['metrics']['seconds']:.3f} s, {m['metrics']['iterations']} iterations, "
      f"weights {list(m['weights'].values())[:3]}")
PY
    done
  done
done
