#!/usr/bin/env bash
# How long routepref-mpi's processes take to read the trips, 1 process against 2, side by side:
# the Porto store of bench/run_mpi_bench.sh (porto-sampled, 4000 trips) with its trips copied
# COPIES times (default 10: 40,000 trips) into build/bench-out/mpi_trip_read.db. Each run is
# stopped once its progress says "training ... (... read in S s)": S is the seconds from the
# start of the read to every process having read its share, summarised it and gathered the
# others'. Prints each round's seconds and the medians.
# Usage: bench/mpi_trip_read.sh [COPIES] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
copies=${1:-10} rounds=${2:-3}
RM=$(realpath build/release/tools/routepref-mpi)
sampled=build/bench-out/mpi_bench_sampled.db net=build/bench-data/porto.rpgraph
if [ ! -f "$sampled" ] || [ ! -f "$net" ]; then
  echo "run bench/run_mpi_bench.sh once first" >&2; exit 2
fi
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_pml=ob1 OMPI_MCA_btl=self,vader
db=build/bench-out/mpi_trip_read.db
rm -f "$db" "$db-wal" "$db-shm"; cp "$sampled" "$db"
# the same trips again under new ids (and new sources: a source is imported once)
for i in $(seq 2 "$copies"); do
  sqlite3 "$db" "INSERT INTO trips (network_id, edges, times, source, split)
                 SELECT network_id, edges, times, source || '#copy$i', split FROM trips
                 WHERE source NOT LIKE '%#copy%'"
done
echo "$(sqlite3 "$db" 'SELECT COUNT(*) FROM trips') trips"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
# read_seconds NP: the seconds the trips took on NP processes
read_seconds() {
  local err=$work/err
  : > "$err"
  mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$1" "$RM" train --net "$net" \
    --db "$db" --model b --threads 1 --l2 0 2> "$err" > /dev/null &
  local job=$!
  for _ in $(seq 6000); do grep -q "read in" "$err" && break; sleep 0.01; done
  kill "$job" 2>/dev/null; wait "$job" 2>/dev/null || true
  sed -n 's/.*read in \([0-9.]*\) s.*/\1/p' "$err"
}
declare -A runs
for round in $(seq "$rounds"); do
  for np in 1 2; do
    s=$(read_seconds "$np")
    runs[$np]+="$s "
    echo "round $round, $np processes: $s s"
  done
done
python3 - "${runs[1]}" "${runs[2]}" <<'PY'
import statistics, sys
one, two = (statistics.median(map(float, a.split())) for a in sys.argv[1:3])
print(f"median: 1 process {one:.3f} s, 2 processes {two:.3f} s, {one / two:.2f}x")
PY
