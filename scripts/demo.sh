#!/usr/bin/env bash
# Sets up (installs packages, builds) and runs the main job on the bundled default data:
# drivers with a known profile on SUMO's Berlin-Adlershof network, learned back by MaxEnt IRL.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export SUMO_HOME=/usr/share/sumo
build/release/tools/routepref demo --profile data/profiles/cautious.json --db routepref-demo.db \
  --figures docs/figures
