#!/usr/bin/env bash
# routepref-mpi against routepref on DRT (1500 sampled trips of the decisive profile): the
# model trained by 1, 2 and 4 processes (and 2 processes x 2 threads) equals the one-process
# `routepref train` to the bit: weights, λ, iterations and the whole per-iteration history.
# Usage: mpi_check.sh ROUTEPREF ROUTEPREF_MPI NET PROFILE WORKDIR
set -euo pipefail
RP=$(realpath "$1"); RPMPI=$(realpath "$2"); NET=$3; PROFILE=$(realpath "$4"); WORK=$5
export SUMO_HOME=/usr/share/sumo
# containers forbid the cross-memory attach Open MPI's shared-memory transport tries first
export OMPI_MCA_btl_vader_single_copy_mechanism=none
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
rm -rf "$WORK"; mkdir -p "$WORK"; db=$WORK/mpi.db
"$RP" sample --net "$NET" --profile "$PROFILE" --trips 1500 --seed 5 --db "$db" >/dev/null 2>&1
"$RP" train --net "$NET" --db "$db" --model one --threads 1 > "$WORK/one.json" 2>/dev/null
runs=("1 1" "2 1" "4 1" "2 2")
for run in "${runs[@]}"; do
  set -- $run
  "${MPIRUN[@]}" -np "$1" "$RPMPI" train --net "$NET" --db "$db" --model "mpi$1x$2" \
    --threads "$2" > "$WORK/mpi$1x$2.json" 2> "$WORK/mpi$1x$2.err" ||
    { tail -20 "$WORK/mpi$1x$2.err"; exit 1; }
done
/usr/bin/python3 - "$WORK" "${runs[@]}" <<'PY'
import json, sys
work, runs = sys.argv[1], sys.argv[2:]
one = json.load(open(f"{work}/one.json"))
assert one["metrics"]["status"] == "converged", one["metrics"]["status"]
for run in runs:
    p, t = run.split()
    m = json.load(open(f"{work}/mpi{p}x{t}.json"))
    assert m["processes"] == int(p), m["processes"]
    assert m["weights"] == one["weights"], (run, m["weights"], one["weights"])
    assert m["l2"] == one["l2"]
    for key in ("iterations", "evaluations", "train_nll_per_trip", "validation_nll_per_trip",
                "l2_grid", "history"):
        assert m["metrics"][key] == one["metrics"][key], (run, key)
    print(f"{p} processes x {t} threads: the same model ({m['metrics']['iterations']} iterations, "
          f"{m['bytes_received_per_process']} bytes received per process)")
print("mpi ok")
PY
