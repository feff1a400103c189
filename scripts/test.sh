#!/usr/bin/env bash
# Sets up (installs packages, builds) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export SUMO_HOME=/usr/share/sumo
ctest --preset release -j2
