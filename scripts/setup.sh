#!/usr/bin/env bash
# Installs every Debian 12 package routepref needs (skipping what is installed), then
# configures and builds the release preset. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config git
  sumo sumo-tools
  libboost-graph-dev libeigen3-dev liblbfgspp-dev libsqlite3-dev sqlite3
  libmetis-dev                  # nested-dissection orderings of the MaxEnt LU
  libglpk-dev                   # the linear programmes of Ng & Russell IRL (baselines/lp)
  libgtest-dev libgmock-dev libbenchmark-dev
  libpugixml-dev zlib1g-dev libproj-dev
  libosmium2-dev libprotozero-dev libexpat1-dev libbz2-dev liblz4-dev
  libcli11-dev nlohmann-json3-dev libcpp-httplib-dev
  librsvg2-bin                  # rsvg-convert: routepref plot ... --out FILE.png
  libjs-leaflet                 # the map page of routepref serve
  chromium                      # the map page's browser test only
  libopenmpi-dev openmpi-bin    # routepref-mpi (data-parallel training over MPI)
  time                          # GNU time: the MPI test's check of peak memory
  wrk                           # the server's load benchmark in bench/ only
  python3-numpy python3-scipy   # for the reference in bench/ only
  clang libclang-rt-14-dev libomp-dev  # the libFuzzer targets (scripts/fuzz.sh)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  # the package manager's output on stderr: stdout holds only the result of what runs next
  $SUDO apt-get update >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y "${missing[@]}" >&2
fi

cmake --preset release >&2
cmake --build --preset release >&2
