#!/usr/bin/env bash
# From a fresh clone: install the dependencies, build, and run the main job on the embedded
# default (one simulation of the paper's scenario, printed as JSON).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/setup.sh"
"$root/deploy/build.sh"
"${SWARMGRID_BUILD_DIR:-$root/build}/swarmgrid" simulate
