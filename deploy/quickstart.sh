#!/usr/bin/env bash
# From a fresh clone: install the dependencies, build, and run the main job on the embedded
# default: the `demo` grid search (a small version of the paper's grid, about a minute on two
# cores) into out/demo.db, then its heatmap into out/demo-heatmap.png. Run it again to resume.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
swarmgrid="${SWARMGRID_BUILD_DIR:-$root/build}/swarmgrid"
"$root/deploy/setup.sh"
"$root/deploy/build.sh"
mkdir -p "$root/out"
"$swarmgrid" run --preset demo --db "$root/out/demo.db"
"$swarmgrid" heatmap --db "$root/out/demo.db" --out "$root/out/demo-heatmap.png"
"$swarmgrid" heatmap --db "$root/out/demo.db"
echo "quickstart: heatmap in out/demo-heatmap.png; results in out/demo.db (see docs/schema.md)"
