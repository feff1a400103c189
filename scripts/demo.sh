#!/usr/bin/env bash
# Sets up (installs packages, builds) and runs the main job on the bundled default data.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export SUMO_HOME=/usr/share/sumo
build/release/tools/routepref net-info --net /usr/share/sumo/tools/game/DRT/osm.net.xml
