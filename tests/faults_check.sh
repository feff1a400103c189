#!/usr/bin/env bash
# Faults and concurrent use of one database (issue 19), with the row counts checked before and
# after each. Usage: faults_check.sh ROUTEPREF ROUTEPREF_SIM PROFILE concurrent|killed|full_disk
#  concurrent  two imports at once both succeed; an import while training both succeed; a
#              write lock held past the busy timeout stops an import with "database is busy"
#              and nothing changed; readers keep working while a writer holds the lock
#  killed      kill -9 during traces import, match, simulate: PRAGMA integrity_check is ok,
#              the step is all there or not at all, and running it again completes it
#  full_disk   a database on a full tmpfs: a clear error, exit non-zero, nothing lost (exit 77,
#              skipped, where this machine may not mount a tmpfs)
set -euo pipefail
RP=$1 SIM=$2 PROFILE=$3 what=$4
NET=/usr/share/sumo/tools/game/DRT/osm.net.xml
dir=$(mktemp -d); trap 'umount "$dir/small" 2>/dev/null || true; rm -rf "$dir"' EXIT
export SUMO_HOME=/usr/share/sumo

count() { sqlite3 "$1" "SELECT (SELECT count(*) FROM traces) || ' ' || (SELECT count(*) FROM points) || ' ' || (SELECT count(*) FROM trips) || ' ' || (SELECT count(*) FROM models)"; }
valid() { local c; c=$(sqlite3 "$1" "PRAGMA integrity_check"); [ "$c" = ok ] || { echo "integrity_check: $c"; exit 1; }; }
fail() { echo "FAIL: $*"; exit 1; }

# traces.csv: N traces of 2000 fixes each around the DRT network (lon 13.50-13.56)
make_csv() {
  python3 - "$1" "$2" "$3" <<'EOF'
import sys, random
path, n, tag = sys.argv[1], int(sys.argv[2]), sys.argv[3]
r = random.Random(n)
with open(path, "w") as f:
    f.write("id,time,lat,lon\n")
    for k in range(n):
        lat, lon = 52.42 + 0.02 * r.random(), 13.50 + 0.06 * r.random()
        for i in range(2000):
            lat += r.uniform(-1e-4, 1e-4); lon += r.uniform(-1e-4, 1e-4)
            f.write(f"{tag}{k},{1372636858 + i},{lat:.6f},{lon:.6f}\n")
EOF
}

case $what in
concurrent)
  db=$dir/c.db
  make_csv "$dir/a.csv" 100 a; make_csv "$dir/b.csv" 100 b
  # two imports at once
  "$RP" traces import "$dir/a.csv" --db "$db" >/dev/null 2>"$dir/a.err" & pa=$!
  "$RP" traces import "$dir/b.csv" --db "$db" >/dev/null 2>"$dir/b.err" & pb=$!
  wait $pa || { cat "$dir/a.err"; fail "the first of two imports"; }
  wait $pb || { cat "$dir/b.err"; fail "the second of two imports"; }
  [ "$(count "$db")" = "200 400000 0 0" ] || fail "after two imports: $(count "$db")"
  # an import while a training runs
  "$RP" sample --net $NET --profile "$PROFILE" --trips 400 --db "$db" >/dev/null 2>&1
  "$RP" train --net $NET --model m --l2 0 --db "$db" >/dev/null 2>"$dir/train.err" & pt=$!
  make_csv "$dir/c.csv" 50 c
  "$RP" traces import "$dir/c.csv" --db "$db" >/dev/null 2>"$dir/c.err" || { cat "$dir/c.err"; fail "import while training"; }
  wait $pt || { cat "$dir/train.err"; fail "training while importing"; }
  [ "$(count "$db")" = "250 500000 400 1" ] || fail "after import and training: $(count "$db")"
  # a write lock held past the busy timeout: the import stops, nothing changes; readers work
  before=$(count "$db")
  python3 - "$db" "$dir/locked" <<'EOF' & pl=$!
import sqlite3, sys, time, pathlib
c = sqlite3.connect(sys.argv[1], isolation_level=None)
c.execute("BEGIN IMMEDIATE")
c.execute("INSERT INTO networks (path, fingerprint, edges, transitions) VALUES ('x', 'held', 0, 0)")
pathlib.Path(sys.argv[2]).touch()
time.sleep(4)
c.execute("ROLLBACK")
EOF
  for _ in $(seq 1 100); do [ -e "$dir/locked" ] && break; sleep 0.05; done
  [ -e "$dir/locked" ] || fail "the lock was never taken"
  make_csv "$dir/d.csv" 5 d
  if ROUTEPREF_BUSY_TIMEOUT_MS=500 "$RP" traces import "$dir/d.csv" --db "$db" >/dev/null 2>"$dir/d.err"; then
    fail "an import went through a held write lock"
  fi
  grep -q "database is busy: another process kept it locked for more than 0.50 s; nothing was changed" "$dir/d.err" || { cat "$dir/d.err"; fail "no busy message"; }
  "$RP" model list --db "$db" | grep -q "^m " || fail "model list while a writer holds the lock"
  "$RP" route --net $NET --model m --db "$db" --from 13.52,52.43 --to 13.54,52.435 >/dev/null 2>&1 || fail "route while a writer holds the lock"
  wait $pl
  [ "$(count "$db")" = "$before" ] || fail "the refused import changed the counts: $(count "$db")"
  # once the lock is gone the same import goes through
  "$RP" traces import "$dir/d.csv" --db "$db" >/dev/null 2>&1 || fail "the import after the lock"
  [ "$(count "$db")" = "255 510000 400 1" ] || fail "after the retried import: $(count "$db")"
  valid "$db"
  echo "concurrent use ok: $(count "$db")"
  ;;
killed)
  # kill -9 at several moments of each step; the step is then all there or not at all
  make_csv "$dir/big.csv" 300 k
  kill_during() {  # DELAY_S COMMAND... : runs it, kills it after DELAY_S unless it ended
    local delay=$1; shift
    "$@" >/dev/null 2>&1 & local p=$!
    sleep "$delay"; kill -9 $p 2>/dev/null || true; wait $p 2>/dev/null || true
  }
  killed_any=0
  for delay in 0.3 1 2 3; do
    db=$dir/import$delay.db
    kill_during $delay "$RP" traces import "$dir/big.csv" --db "$db"
    valid "$db"
    c=$(count "$db")
    case $c in "0 0 0 0") killed_any=1 ;; "300 600000 0 0") ;; *) fail "import killed after $delay s left $c";; esac
    "$RP" traces import "$dir/big.csv" --db "$db" >/dev/null 2>&1 || fail "import after the kill"
    [ "$(count "$db")" = "300 600000 0 0" ] || fail "import rerun: $(count "$db")"
  done
  [ $killed_any = 1 ] || fail "no import was killed before it committed: the check proves nothing"
  # match: simulated traces on DRT, then kill -9 while matching
  db=$dir/match.db
  "$SIM" simulate --net $NET --profile "$PROFILE" --vehicles 600 --db "$db" >/dev/null 2>&1
  full=$(count "$db")
  matched() { sqlite3 "$db" "SELECT count(*) FROM matches"; }
  killed_any=0
  for delay in 0.2 0.5 1; do
    kill_during $delay "$RP" match --net $NET --db "$db"
    valid "$db"
    m=$(matched)
    [ "$m" = 0 ] && killed_any=1
    [ "$m" = 0 ] || [ "$m" = 600 ] || fail "match killed after $delay s left $m matches"
    [ "$m" = 600 ] && break
  done
  [ $killed_any = 1 ] || fail "no match was killed before it committed"
  "$RP" match --net $NET --db "$db" >/dev/null 2>&1 || fail "match after the kill"
  [ "$(matched)" = 600 ] || fail "match rerun: $(matched) matches"
  # simulate: killed mid-run, then run again
  db=$dir/sim.db
  kill_during 2 "$SIM" simulate --net $NET --profile "$PROFILE" --vehicles 600 --db "$db"
  valid "$db"
  c=$(count "$db")
  [ "$c" = "0 0 0 0" ] || [ "$c" = "$full" ] || fail "simulate killed left $c (a full run gives $full)"
  "$SIM" simulate --net $NET --profile "$PROFILE" --vehicles 600 --db "$db" >/dev/null 2>&1 || fail "simulate after the kill"
  [ "$(count "$db")" = "$full" ] || fail "simulate rerun: $(count "$db") against $full"
  echo "killed steps ok"
  ;;
full_disk)
  mkdir "$dir/small"
  mount -t tmpfs -o size=4m tmpfs "$dir/small" 2>/dev/null || { echo "cannot mount a tmpfs here: skipped"; exit 77; }
  db=$dir/small/full.db
  make_csv "$dir/small.csv" 2 s
  "$RP" traces import "$dir/small.csv" --db "$db" >/dev/null 2>&1 || fail "the first, small import"
  before=$(count "$db")
  make_csv "$dir/huge.csv" 100 h  # 200,000 points: more than the 4 MB left
  if "$RP" traces import "$dir/huge.csv" --db "$db" >/dev/null 2>"$dir/full.err"; then
    fail "an import larger than the disk succeeded"
  fi
  grep -q "full.db: the disk is full" "$dir/full.err" || { cat "$dir/full.err"; fail "no clear message"; }
  valid "$db"
  [ "$(count "$db")" = "$before" ] || fail "the failed import changed the counts: $(count "$db")"
  echo "full disk ok: $(head -c 300 "$dir/full.err")"
  ;;
esac
