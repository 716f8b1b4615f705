#!/bin/sh
# Throughput of `swarmgrid run` (a coordinator and a local worker on every core): 200 jobs of
# the paper grid (bench/specs/paper-grid-slice-200.json). Prints simulations per second, the
# projected wall time of the whole grid (13,230 jobs), and how many of the 200 results equal
# docs/results/paper-grid.db's bit for bit (matched by job key). A benchmark: it asserts
# nothing about speed. Run it on an otherwise idle machine.
#   bench/run_throughput.sh [SWARMGRID] [THREADS]     (defaults: build/swarmgrid, nproc)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
exe=${1:-$root/build/swarmgrid}
threads=${2:-$(nproc)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

start=$(date +%s.%N)
"$exe" run --spec "$root/bench/specs/paper-grid-slice-200.json" --db "$work/slice.db" \
    --threads "$threads" >"$work/run.log" 2>&1
end=$(date +%s.%N)

sqlite3 "$work/slice.db" "ATTACH '$root/docs/results/paper-grid.db' AS grid;
  SELECT COUNT(*) FROM jobs j JOIN results r ON r.job_id = j.id
    JOIN grid.jobs gj ON gj.key = j.key JOIN grid.results gr ON gr.job_id = gj.id
  WHERE r.cost = gr.cost AND r.d = gr.d AND r.u = gr.u AND r.pc = gr.pc
    AND r.groups_json = gr.groups_json;" >"$work/same"
awk -v s="$start" -v e="$end" -v t="$threads" -v same="$(cat "$work/same")" 'BEGIN {
  wall = e - s; rate = 200 / wall; grid = 13230 / rate;
  printf "200 simulations on %d threads in %.1f s: %.3f simulations/s (%.3f per thread)\n", t, wall, rate, rate / t;
  printf "projected paper grid (13,230): %.0f s = %.2f h\n", grid, grid / 3600;
  printf "bit-identical to docs/results/paper-grid.db: %d of 200\n", same;
}'
