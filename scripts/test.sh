#!/usr/bin/env bash
# Sets up (installs packages, builds) and runs the whole test suite, then a short fuzz run.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export SUMO_HOME=/usr/share/sumo
ctest --preset release -j2
# every reader fuzzed for a few seconds (libFuzzer, sanitizers): a regression shows up here
./scripts/fuzz.sh 5
