#!/usr/bin/env bash
# Configures and builds swarmgrid into build/ (Release, the portable flags results need).
# Extra arguments go to the CMake configure step. Used by quickstart.sh and test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SWARMGRID_BUILD_DIR:-$root/build}"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSWARMGRID_WERROR="$werror" "$@" >/dev/null
cmake --build "$build" --parallel "$(nproc)"
