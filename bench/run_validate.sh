#!/usr/bin/env bash
# routepref validate on three SUMO networks, drivers with the bundled `decisive` profile,
# GPS every 1 s with 5 m noise: DRT (Berlin-Adlershof, 2000 trips), Braunschweig (SUMO's bs3d
# game network, signal program rebuilt, 1000 trips) and SUMO's netconvert of the Porto OSM
# extract (1000 trips, origin and destination at most 1.2 km apart, l2 fixed at 0, at most 100
# iterations, as in the runs reported before the move cost; needs ../shared/data).
# Reports in build/bench-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=/usr/share/sumo
out=build/bench-out
mkdir -p "$out"
R=build/release/tools/routepref
P=data/profiles/decisive.json
run() {  # NAME NET ARGS...
  local name=$1 net=$2; shift 2
  rm -f "$out/validate_$name.db"*
  /usr/bin/time -f "$name: %e s, %M KB peak" $R validate --net "$net" --profile $P \
    --db "$out/validate_$name.db" --out "$out/validate_$name.json" "$@" \
    > "$out/validate_$name.txt" 2> "$out/validate_$name.err" || true
  tail -1 "$out/validate_$name.err"
  cat "$out/validate_$name.txt"
}
run drt /usr/share/sumo/tools/game/DRT/osm.net.xml --vehicles 2000
# bs3d's one signal program leaves some movements without green (SUMO warns "Missing green
# phase" and teleports the cars that wait for it): rebuild it with netconvert
[ -f "$out/bs_rebuilt.net.xml" ] || netconvert -s /usr/share/sumo/tools/game/bs3d/bs.net.xml \
  --tls.discard-loaded --tls.set cluster_104171179_28142770_28298581_28298587 \
  -o "$out/bs_rebuilt.net.xml" >/dev/null 2>&1
run braunschweig "$out/bs_rebuilt.net.xml" --vehicles 1000
porto=../shared/data/porto/porto_drive.osm.gz
if [ -f "$porto" ]; then
  [ -f "$out/porto.net.xml" ] || netconvert --osm-files "$porto" -o "$out/porto.net.xml" >/dev/null 2>&1
  run porto "$out/porto.net.xml" --vehicles 1000 --max-distance 1200 --l2 0 --max-iterations 100
else
  echo "$porto is absent: Porto skipped" >&2
fi
