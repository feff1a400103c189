#!/usr/bin/env bash
# An interrupted training run (SIGKILL mid-way) must leave the database valid and the
# previously saved model of the same name untouched.
set -euo pipefail
RP=$1
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
# a 50 x 50 grid (9,800 edges): its training takes about 1 s after the first iteration, long
# enough to be killed in the middle (on DRT the whole fit now takes 0.04 s, often over before
# the kill)
NET=$dir/grid.net.xml
netgenerate --grid --grid.number 50 --grid.length 100 --default.lanenumber 1 \
  --no-internal-links -o "$NET" >/dev/null 2>&1
db=$dir/t.db
"$RP" sample --net $NET --profile "$2" --trips 600 --seed 3 --db "$db" >/dev/null 2>&1
"$RP" train --net $NET --model m --l2 0 --max-iterations 2 --db "$db" >/dev/null 2>&1
before=$("$RP" model export m --db "$db" 2>/dev/null)
"$RP" train --net $NET --model m --l2 0 --db "$db" >/dev/null 2>"$dir/progress" &
pid=$!
# kill it once it reports its first iteration: mid-training, whatever the machine's speed
for _ in $(seq 1 600); do
  grep -q "^iteration" "$dir/progress" && break
  sleep 0.05
done
grep -q "^iteration" "$dir/progress" || { echo "training never started"; exit 1; }
kill -9 $pid 2>/dev/null || { echo "training ended before it could be interrupted"; exit 1; }
wait $pid 2>/dev/null || true
check=$(sqlite3 "$db" "PRAGMA integrity_check")
[ "$check" = "ok" ] || { echo "integrity_check: $check"; exit 1; }
after=$("$RP" model export m --db "$db" 2>/dev/null)
[ "$before" = "$after" ] || { echo "the saved model changed"; exit 1; }
echo "database valid, model intact"
