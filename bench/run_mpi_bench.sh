#!/usr/bin/env bash
# routepref-mpi against routepref train, side by side in one run on this machine:
#  - porto-taxi: the Porto model of bench/porto_real.sh (OSM extract, 523 real train trips,
#    the λ grid), ROUNDS rounds (default 3);
#  - porto-sampled: 4000 trips sampled on the same extract from the decisive profile, λ = 0,
#    ROUNDS rounds;
#  - grid-300k (with the argument 300k): 1000 trips sampled from turn costs on the 274 x 274
#    netgenerate grid (299,208 edges; bench/run_scaling_bench.sh makes it), λ = 0 and 6 L-BFGS-B
#    iterations on the features a uniform grid can tell apart, GRID_ROUNDS rounds (default 1);
# each trained by 1 process x 1 thread, 2 processes x 1 thread and, for comparison, 1 process
# x 2 threads and two runs of 1 process x 1 thread at once ("1+1": what this machine gives two
# independent jobs; its speed-up counts both, twice the one run's time over the pair's),
# interleaved; on two cores also 1 process x 1 thread held on each core (taskset), and a second
# table: 2 x 1 against the faster core alone and the ceiling the two cores' speeds allow; wall
# seconds, medians, the speed-up of the medians, the L-BFGS-B
# seconds of the model (its "seconds": the fit of the chosen λ, after the network, the trips and
# the factor pattern are loaded and made), bytes received per process and whether every run
# gave the same weights; then, for 1 and 2 processes, the run's evaluations, the bytes each
# process received per evaluation and each process's peak memory (its JSON's). Every run reads
# its network saved (`net-info --save`, .rpgraph), as a job on many processes would: each
# process reads the network whole, and a saved graph is read in a fraction of its SUMO or OSM
# source's time.
# Usage: bench/run_mpi_bench.sh [ROUNDS] [300k [GRID_ROUNDS]]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3} large=${2:-} grid_rounds=${3:-1}
R=$(realpath build/release/tools/routepref); RM=$(realpath build/release/tools/routepref-mpi)
out=build/bench-out; mkdir -p "$out"
[ -f "$out/porto_real.db" ] || ./bench/porto_real.sh >/dev/null
PORTO=../shared/data/porto/porto_drive.osm.pbf
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# one machine: shared memory only. Without UCX's and TCP's set-up Open MPI starts and stops in
# 0.24 s instead of 0.45 s (an empty MPI program, 1 or 2 processes alike); on a cluster these
# two must be left out
export OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
# On a machine of two cores, also one process held on each (taskset): on this VM either core is
# at times much slower for memory-bound work (docs/scaling.md), and the tables say how much
pinned=()
[ "$(nproc)" = 2 ] && pinned=("1@0 1" "1@1 1")

# bench LABEL DB ROUNDS: the train arguments in EXTRA
bench() {
  local label=$1 db=$2 n=$3
  local log=$out/mpi_bench_$label.txt; : > "$log"
  for round in $(seq "$n"); do
    for run in "1 1" "${pinned[@]}" "2 1" "1 2" "1+1 1"; do
      local p=${run% *} t=${run#* } start end json=$out/mpi_bench_${label}_${run/ /x}.json
      start=$(date +%s.%N)
      if [ "$p" = 1+1 ]; then  # two one-process runs at once, each on a copy of the store
        cp "$db" "$db.copy"
        "${MPIRUN[@]}" -np 1 "$RM" train --net "$NET" --db "$db.copy" --model b --threads 1 \
          "${EXTRA[@]}" > "$json.copy" 2>/dev/null &
        "${MPIRUN[@]}" -np 1 "$RM" train --net "$NET" --db "$db" --model b --threads 1 \
          "${EXTRA[@]}" > "$json" 2>/dev/null
        wait
        rm -f "$db.copy"
      elif [[ $p == 1@* ]]; then  # one process held on one core
        taskset -c "${p#1@}" "${MPIRUN[@]}" -np 1 "$RM" train --net "$NET" --db "$db" --model b \
          --threads 1 "${EXTRA[@]}" > "$json" 2>/dev/null
      elif [ "$p" = 1 ] && [ "$t" = 2 ]; then
        "$R" train --net "$NET" --db "$db" --model b --threads 2 "${EXTRA[@]}" > "$json" 2>/dev/null
      else
        "${MPIRUN[@]}" -np "$p" "$RM" train --net "$NET" --db "$db" --model b --threads "$t" \
          "${EXTRA[@]}" > "$json" 2>/dev/null
      fi
      end=$(date +%s.%N)
      python3 -c "import json; m=json.load(open('$json')); print('$p $t', $end - $start, m['metrics']['seconds'], m.get('evaluations_in_run', 0), ','.join(f'{x:.1f}' for x in m.get('peak_rss_mb_per_process', [])) or '-', json.dumps(m['weights'], sort_keys=True), m.get('bytes_received_per_process', 0))" >> "$log"
    done
  done
  /usr/bin/python3 - "$log" "$label" "$ceilings" "$traffic" <<'PY'
import statistics, sys
rows = [l.split(" ", 6) for l in open(sys.argv[1]).read().splitlines()]
runs, traffic = {}, {}
for p, t, secs, fit, evaluations, peaks, rest in rows:
    weights, received = rest.rsplit(" ", 1)
    runs.setdefault((p, t), []).append((float(secs), float(fit), weights, int(received)))
    if peaks != "-" and p in ("1", "2"):
        traffic.setdefault(p, []).append((int(evaluations), int(received),
                                          [float(x) for x in peaks.split(",")]))
same = len({w for v in runs.values() for _, _, w, _ in v}) == 1
base = statistics.median(s for s, _, _, _ in runs[("1", "1")])
base_fit = statistics.median(f for _, f, _, _ in runs[("1", "1")])
for (p, t), v in runs.items():
    med = statistics.median(s for s, _, _, _ in v)
    fit = statistics.median(f for _, f, _, _ in v)
    # two runs at once: the work of two in that time (the machine's own ceiling for 2 cores)
    n = 2 if p == "1+1" else 1
    where = f"1 x {t} on core {p[2:]}" if p.startswith("1@") else f"{p} x {t}"
    print(f"| {sys.argv[2]} | {where} | {', '.join(f'{s:.1f}' for s, _, _, _ in v)} | {med:.1f} | "
          f"{n * base / med:.2f}x | {fit:.1f} | {n * base_fit / fit:.2f}x | {v[0][3]:,} | "
          f"{'yes' if same else 'NO'} |")
# Each core alone: where one is slower, two processes cannot be twice the faster one. Their
# ceiling is the work both cores do at once, each at its own speed: 1 + fast / slow.
cores = {p: statistics.median(s for s, _, _, _ in v) for (p, _), v in runs.items() if p.startswith("1@")}
fits = {p: statistics.median(f for _, f, _, _ in v) for (p, _), v in runs.items() if p.startswith("1@")}
# What each process receives per evaluation (the run's bytes over its evaluations: the fits,
# the validations and the standard errors), and each process's peak memory, medians over the
# rounds
with open(sys.argv[4], "a") as out:
    for p, v in sorted(traffic.items()):
        evaluations = statistics.median(e for e, _, _ in v)
        per = statistics.median(r / e for e, r, _ in v)
        peaks = [statistics.median(x[i] for _, _, x in v) for i in range(len(v[0][2]))]
        print(f"| {sys.argv[2]} | {p} x 1 | {evaluations:.0f} | {per:,.0f} | "
              f"{', '.join(f'{x:.0f}' for x in peaks)} |", file=out)
if len(cores) == 2:
    two = statistics.median(s for s, _, _, _ in runs[("2", "1")])
    two_fit = statistics.median(f for _, f, _, _ in runs[("2", "1")])
    for what, alone, pair in (("whole run", cores, two), ("L-BFGS-B", fits, two_fit)):
        fast, slow = min(alone.values()), max(alone.values())
        with open(sys.argv[3], "a") as out:
            print(f"| {sys.argv[2]} | {what} | {slow / fast:.2f}x | {fast / pair:.2f}x | "
                  f"{1 + fast / slow:.2f}x | {fast / pair / (1 + fast / slow):.0%} |", file=out)
PY
}
ceilings=$out/mpi_bench_ceilings.txt; : > "$ceilings"
traffic=$out/mpi_bench_traffic.txt; : > "$traffic"
echo "| case | processes x threads | runs (s) | median (s) | speed-up | L-BFGS-B (s) | its speed-up | bytes received per process | same weights |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
# save NAME SOURCE: SOURCE's graph saved as build/bench-data/NAME.rpgraph
save() {
  mkdir -p build/bench-data
  "$R" net-info --net "$2" --save "build/bench-data/$1.rpgraph" >/dev/null 2>&1
  echo "build/bench-data/$1.rpgraph"
}
taxi=$out/mpi_bench_taxi.db; cp "$out/porto_real.db" "$taxi"
NET=$(save porto "$PORTO") EXTRA=()
bench porto-taxi "$taxi" "$rounds"
sampled=$out/mpi_bench_sampled.db
if [ ! -f "$sampled" ]; then
  "$R" sample --net "$PORTO" --profile data/profiles/decisive.json --trips 4000 --seed 3 \
    --db "$sampled" >/dev/null 2>&1
fi
EXTRA=(--l2 0)
bench porto-sampled "$sampled" "$rounds"
if [ "$large" = 300k ]; then
  GRID=build/bench-data/grid274.net.xml
  [ -f "$GRID" ] || netgenerate --grid --grid.number 274 --grid.length 200 --default.lanenumber 1 \
    --no-internal-links -o "$GRID" >/dev/null
  grid=$out/mpi_bench_grid300k.db
  if [ ! -f "$grid" ]; then
    echo '{"name": "turns", "weights": {"travel_time": 0.05, "turn_left": 1.0, "turn_right": 0.5, "turn_uturn": 3.0}}' \
      > "$out/turns.json"
    "$R" sample --net "$GRID" --profile "$out/turns.json" --trips 1000 --seed 3 --min-distance 1000 \
      --db "$grid" >/dev/null 2>&1
  fi
  NET=$(save grid274 "$GRID")
  EXTRA=(--l2 0 --max-iterations 6 --features travel_time,turn_left,turn_right,turn_uturn)
  bench grid-300k "$grid" "$grid_rounds"
fi
echo
echo "| case | processes x threads | evaluations in the run | bytes received per process per evaluation | peak memory per process (MB) |"
echo "| --- | --- | --- | --- | --- |"
cat "$traffic"
if [ -s "$ceilings" ]; then
  echo
  echo "| case | what | the slower core alone takes | 2 x 1 against the faster core alone | the two cores' ceiling (1 + fast / slow) | share of the ceiling |"
  echo "| --- | --- | --- | --- | --- | --- |"
  cat "$ceilings"
fi
