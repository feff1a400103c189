#!/usr/bin/env bash
# routepref-mpi against routepref on DRT (1500 sampled trips of the decisive profile): the
# model trained by 1, 2 and 4 processes (and 2 processes x 2 threads) equals the one-process
# `routepref train` to the bit: weights, λ, iterations, the whole per-iteration history and the
# standard errors, each process having read only its share of the train trips; the run's
# evaluations and each process's peak memory, as its JSON reports them, against a count and
# GNU time; a process killed mid-run fails the job and keeps the stored model, and
# --checkpoint resumes; --version and a wrong option are answered once, and no process crashes.
# Usage: mpi_check.sh ROUTEPREF ROUTEPREF_MPI NET PROFILE WORKDIR
set -euo pipefail
RP=$(realpath "$1"); RPMPI=$(realpath "$2"); NET=$3; PROFILE=$(realpath "$4"); WORK=$5
export SUMO_HOME=/usr/share/sumo
# containers forbid the cross-memory attach Open MPI's shared-memory transport tries first
export OMPI_MCA_btl_vader_single_copy_mechanism=none
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
umount "$WORK/small" 2>/dev/null || true  # left mounted by a run that was killed
rm -rf "$WORK"; mkdir -p "$WORK"; db=$WORK/mpi.db

# --version and a wrong option over two processes: the first says it once, every process exits
# cleanly (none crashes at exit) and the job's status is the option's error
version=$("${MPIRUN[@]}" -np 2 "$RPMPI" --version 2>&1) || true
[ "$version" = "routepref-mpi $("$RP" --version | sed 's/^routepref //')" ] ||
  { echo "routepref-mpi --version over 2 processes printed: $version"; exit 1; }
rc=0; "${MPIRUN[@]}" -np 2 "$RPMPI" train --net "$NET" --db "$db" --model m --no-such-option \
  > "$WORK/usage.out" 2> "$WORK/usage.err" || rc=$?
[ "$rc" -ne 0 ] && [ ! -e "$db" ] || { echo "a wrong option exited 0 or made the store"; exit 1; }
[ "$(grep -c -- "--no-such-option" "$WORK/usage.err")" = 1 ] ||
  { echo "the wrong option was not reported once:"; cat "$WORK/usage.err"; exit 1; }
! grep -qiE "signal|segmentation" "$WORK/usage.err" ||
  { echo "a process crashed after a wrong option:"; cat "$WORK/usage.err"; exit 1; }
"$RP" sample --net "$NET" --profile "$PROFILE" --trips 1500 --seed 5 --db "$db" >/dev/null 2>&1
"$RP" train --net "$NET" --db "$db" --model one --threads 1 > "$WORK/one.json" 2>/dev/null
# processes, threads, and how the shares are exchanged: on this one machine through shared
# memory, unless told to send messages as processes on several machines do, or where the
# shared memory Open MPI has for windows is too small (a 1 MiB tmpfs, where root can mount one)
runs=("1 1 messages" "2 1 shared" "4 1 shared" "2 2 shared" "2 1 messages" "4 1 messages")
small=$WORK/small; mkdir -p "$small"
if mount -t tmpfs -o size=1m tmpfs "$small" 2>/dev/null; then
  trap 'umount "$small"' EXIT
  runs+=("2 1 small")
else
  echo "not checked: messages where the shared memory is too small (no tmpfs could be mounted)"
fi
for run in "${runs[@]}"; do
  set -- $run
  name=mpi$1x$2$3
  exchange=()
  [ "$3" = messages ] && exchange=(-x ROUTEPREF_MPI_EXCHANGE=messages)
  [ "$3" = small ] && exchange=(-x OMPI_MCA_osc_sm_backing_directory="$small")
  "${MPIRUN[@]}" "${exchange[@]}" -np "$1" "$RPMPI" train --net "$NET" --db "$db" \
    --model "$name" --threads "$2" > "$WORK/$name.json" 2> "$WORK/$name.err" ||
    { tail -20 "$WORK/$name.err"; exit 1; }
  # the saved model is in the database itself, not in a write-ahead log left beside it
  [ ! -e "$db-wal" ] || { echo "$name left $db-wal beside the store"; exit 1; }
done
/usr/bin/python3 - "$WORK" "${runs[@]}" <<'PY'
import json, sys
work, runs = sys.argv[1], sys.argv[2:]
one = json.load(open(f"{work}/one.json"))
assert one["metrics"]["status"] == "converged", one["metrics"]["status"]
for run in runs:
    p, t, how = run.split()
    m = json.load(open(f"{work}/mpi{p}x{t}{how}.json"))
    assert m["processes"] == int(p), m["processes"]
    # one process exchanges nothing, and reports messages
    want = "shared memory" if how == "shared" else "messages"  # small: messages
    assert m["exchange"] == want, (run, m["exchange"])
    # each process read only its share of the train trips, the shares within one of each other
    read = m["train_trips_read_per_process"]
    assert len(read) == int(p) and sum(read) == m["metrics"]["train_trips"], (run, read)
    assert max(read) - min(read) <= 1, (run, read)
    assert m["weights"] == one["weights"], (run, m["weights"], one["weights"])
    assert m["l2"] == one["l2"]
    # (as JSON text: a standard error the trips cannot identify is NaN, never equal to itself)
    for key in ("iterations", "evaluations", "train_nll_per_trip", "validation_nll_per_trip",
                "l2_grid", "history", "standard_errors"):
        assert json.dumps(m["metrics"][key]) == json.dumps(one["metrics"][key]), (run, key)
    print(f"{p} processes x {t} threads ({m['exchange']}): the same model "
          f"({m['metrics']['iterations']} iterations, {m['bytes_received_per_process']} bytes "
          f"received per process, train trips read "
          f"{read})")
print("mpi same model ok")
PY

# The run's evaluations and each process's peak memory, in its JSON: against the count of a
# fit with one λ (its L-BFGS-B evaluations, then one of the validation trips and the standard
# errors' 2 per feature) and against the kernel's own account of each process (GNU time's
# maximum resident set, taken when the process has ended)
"${MPIRUN[@]}" -np 2 sh -c '/usr/bin/time -f %M -o "$0.$OMPI_COMM_WORLD_RANK" "$@"' \
  "$WORK/peak_kb" "$RPMPI" train --net "$NET" --db "$db" --model peak --threads 1 --l2 0 \
  > "$WORK/peak.json" 2> "$WORK/peak.err" || { tail -20 "$WORK/peak.err"; exit 1; }
/usr/bin/python3 - "$WORK" <<'PY'
import json, sys
work = sys.argv[1]
m = json.load(open(f"{work}/peak.json"))
fit = m["metrics"]["evaluations"]
assert m["evaluations_in_run"] == fit + 1 + 2 * len(m["features"]), (m["evaluations_in_run"], fit)
peaks = m["peak_rss_mb_per_process"]
kernel = [int(open(f"{work}/peak_kb.{r}").read().split()[-1]) / 1024 for r in range(2)]
# the report is taken before MPI_Finalize, which may touch a few pages more (0.5 MB: less
# than the two processes' peaks differ here, so a swap or one peak for both fails)
for r in range(2):
    assert 0 <= kernel[r] - peaks[r] <= 0.5, (r, peaks, kernel)
print(f"peak memory per process {peaks} MB (kernel: {kernel}), {m['evaluations_in_run']} "
      f"evaluations, {m['bytes_received_per_process'] / m['evaluations_in_run']:.0f} bytes "
      f"received per evaluation")
PY

# A process killed mid-run: the job fails with a message naming it, the stored model stays as
# it was, and the run resumes from its checkpoint to the same optimum. Process 1 is stopped
# at the first progress line (the run has ~90 iterations left), then killed.
"$RP" train --net "$NET" --db "$db" --model kept --max-iterations 2 >/dev/null 2>&1 || true
before=$("$RP" model show kept --db "$db" --json)
ck=$WORK/kept.checkpoint
"${MPIRUN[@]}" -np 2 "$RPMPI" train --net "$NET" --db "$db" --model kept --threads 1 \
  --checkpoint "$ck" > "$WORK/killed.json" 2> "$WORK/killed.err" &
job=$!
victim=""
for _ in $(seq 3000); do
  if grep -q "iteration" "$WORK/killed.err" 2>/dev/null; then
    for p in $(pgrep -f "routepref-mpi train" || true); do
      grep -qz "^OMPI_COMM_WORLD_RANK=1$" "/proc/$p/environ" 2>/dev/null && victim=$p
    done
    [ -n "$victim" ] && { kill -STOP "$victim"; break; }
  fi
  sleep 0.01
done
[ -n "$victim" ] || { echo "no process 1 to kill"; exit 1; }
sleep 0.5
kill -KILL "$victim"
rc=0; wait "$job" || rc=$?
[ "$rc" -ne 0 ] || { echo "the job exited 0 with a process killed"; exit 1; }
grep -qiE "signal 9|killed" "$WORK/killed.err" || { echo "no message about the killed process"; tail "$WORK/killed.err"; exit 1; }
after=$("$RP" model show kept --db "$db" --json)
[ "$before" = "$after" ] || { echo "the stored model changed"; exit 1; }
[ -s "$ck" ] || { echo "no checkpoint was kept"; exit 1; }
"${MPIRUN[@]}" -np 2 "$RPMPI" train --net "$NET" --db "$db" --model kept --threads 1 \
  --checkpoint "$ck" > "$WORK/resumed.json" 2> "$WORK/resumed.err" ||
  { tail -20 "$WORK/resumed.err"; exit 1; }
grep -q "resuming from" "$WORK/resumed.err" || { echo "did not resume"; exit 1; }
[ ! -e "$ck" ] || { echo "the checkpoint outlived the saved model"; exit 1; }
/usr/bin/python3 - "$WORK" <<'PY'
import json, sys
work = sys.argv[1]
one, resumed = (json.load(open(f"{work}/{n}.json")) for n in ("one", "resumed"))
assert resumed["l2"] == one["l2"] and resumed["metrics"]["status"] == "converged"
# A weight the trips do not identify (no standard error) is held only by the L2 penalty,
# whose per-trip loss curves there by 2 l2 / n: two runs that stopped with projected gradients
# g1 and g2 (unscaled for a feature no trip uses) can be up to (g1 + g2) n / (2 l2) apart.
se = dict(zip(one["features"], one["metrics"]["standard_errors"]))
l2, n = one["l2"], one["metrics"]["train_trips"]
stopped = one["metrics"]["projected_gradient_norm"] + resumed["metrics"]["projected_gradient_norm"]
for f, w in one["weights"].items():
    if se[f] is None and l2 > 0:
        tolerance = stopped * n / (2 * l2)
    else:
        tolerance = 2e-3 * max(1.0, abs(w))
    assert abs(resumed["weights"][f] - w) <= tolerance, (f, resumed["weights"][f], w, tolerance)
print("killed process: the job failed, the model was kept, the checkpoint resumed to the optimum")
print("mpi ok")
PY
