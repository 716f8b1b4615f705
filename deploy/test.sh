#!/usr/bin/env bash
# From a fresh clone: install the dependencies, build, and run every test (ctest).
# Exits non-zero on any failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SWARMGRID_BUILD_DIR:-$root/build}"
"$root/deploy/setup.sh"
"$root/deploy/build.sh"
cd "$build"
ctest --output-on-failure --timeout 1200 -j "$(nproc)" "$@"
