#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang, address and undefined-behaviour
# sanitizers) and runs each for SECONDS (default 10), JOBS at a time (default 2). Seeds: the
# project's own test data and fuzz/seeds/; one dictionary per format in fuzz/dict/. Corpora
# grow in build/fuzz/corpus/ between runs. A crash, leak, sanitizer report or finding (see
# fuzz/fuzz_readers.cpp) stops the script non-zero and leaves the input in build/fuzz/crashes/;
# the last line per target is its execution count.
#   scripts/fuzz.sh 5        # the short run in the test command
#   scripts/fuzz.sh 600      # a long one
#   scripts/fuzz.sh 3600 3 osm_xml sumo_net kubicka   # only these targets
# FUZZ_TIMEOUT (default 20 s) is the time one input may take; raise it on a loaded machine,
# where a starved process can exceed it on an input that takes 2 s alone.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-10} jobs=${2:-2} timeout=${FUZZ_TIMEOUT:-20}
shift $(( $# < 2 ? $# : 2 ))
cmake --preset fuzz >/dev/null
if ! cmake --build --preset fuzz > build/fuzz/build.log 2>&1; then
  tail -30 build/fuzz/build.log >&2; echo "fuzz: the build failed (build/fuzz/build.log)" >&2; exit 1
fi

bin=build/fuzz/fuzz corpus=build/fuzz/corpus crashes=build/fuzz/crashes
mkdir -p "$crashes"
declare -A seeds dicts
seeds[sumo_net]="data/cross.net.xml tests/fixtures/bad_length.net.xml"
seeds[osm_xml]="fuzz/seeds/osm_xml"
seeds[csv_traces]="tests/fixtures/traces_good.csv tests/fixtures/traces_bad.csv"
seeds[gpx]="fuzz/seeds/gpx"
seeds[fcd]="fuzz/seeds/fcd"
seeds[porto_csv]="fuzz/seeds/porto_csv"
seeds[trip_file]="tests/fixtures/cross_trips.txt tests/fixtures/cross_trips_bad.txt tests/fixtures/cross_routes.rou.xml"
seeds[kubicka]="fuzz/seeds/kubicka"
seeds[profile]="data/profiles"
seeds[query]="fuzz/seeds/query"
dicts=([sumo_net]=sumo_net [osm_xml]=osm_xml [csv_traces]=csv [gpx]=gpx [fcd]=fcd
       [porto_csv]=porto_csv [trip_file]=trip_file [kubicka]=kubicka [profile]=profile
       [query]=query)

run_one() {
  local name=$1 dict
  mkdir -p "$corpus/$name"
  for s in ${seeds[$name]}; do cp -r "$s"/. "$corpus/$name"/ 2>/dev/null || cp "$s" "$corpus/$name"/; done
  dict=$(mktemp); cat "fuzz/dict/${dicts[$name]}.dict" > "$dict"
  case $name in sumo_net|osm_xml|gpx|fcd|trip_file) cat fuzz/dict/xml.dict >> "$dict" ;; esac
  local log=build/fuzz/$name.log
  # -rss_limit_mb: a reader that needs more than 2 GB for a file of at most 64 kB is a finding
  if "$bin/fuzz_$name" "$corpus/$name" -dict="$dict" -max_total_time="$seconds" \
      -max_len=65536 -rss_limit_mb=2048 -timeout="$timeout" -print_final_stats=1 \
      -artifact_prefix="$crashes/$name-" >"$log" 2>&1; then
    echo "$name: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') executions, no finding"
  else
    echo "$name: FAILED, see $log and $crashes/" ; grep -E "FINDING|ERROR|SUMMARY" "$log" | head -5
    rm -f "$dict"; return 1
  fi
  rm -f "$dict"
}
# every sanitizer report is fatal, but for the known upstream ones listed in fuzz/ubsan.supp
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$PWD/fuzz/ubsan.supp"
export -f run_one; export bin corpus crashes seconds timeout
status=0
targets=("$@"); [ ${#targets[@]} -gt 0 ] || targets=("${!dicts[@]}")
for name in "${targets[@]}"; do
  [ -n "${dicts[$name]:-}" ] || { echo "fuzz: no target $name (${!dicts[*]})" >&2; exit 2; }
done
for name in "${targets[@]}"; do echo "$name"; done | sort |
  xargs -P "$jobs" -I{} bash -c "$(declare -p seeds dicts); run_one {}" || status=1
exit $status
