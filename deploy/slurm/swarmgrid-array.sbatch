#!/usr/bin/env bash
# Many independent searches as one array job: task N runs the search specs/N.json on one node
# with `swarmgrid run` (coordinator and worker in one process, no network port, so no keys).
# Each task has its own database; a requeued task resumes it.
#
#   mkdir specs && cp a.json specs/0.json && cp b.json specs/1.json ...
#   sbatch --array=0-9%4 deploy/slurm/swarmgrid-array.sbatch    # 10 searches, 4 at a time
#   swarmgrid status --db swarmgrid-array/3.db
#
# ---- What you set -----------------------------------------------------------------------
#SBATCH --job-name=swarmgrid-array
#SBATCH --array=0-3                # one task per spec file specs/<index>.json
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=16         # simulation threads per search
#SBATCH --mem-per-cpu=500M
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --signal=B:USR1@300        # stop cleanly before the time limit and requeue the task
#SBATCH --open-mode=append
#SBATCH --output=swarmgrid-array-%A_%a.log
SWARMGRID_SPECS=${SWARMGRID_SPECS:-$PWD/specs}       # holds 0.json, 1.json, ...
# Databases on shared storage so a requeued task resumes on any node. Each file is opened by
# its own task only, i.e. by one host at a time: SQLite WAL keeps its lock state in a
# shared-memory file that cannot be shared across hosts: never point two tasks at one database.
SWARMGRID_DIR=${SWARMGRID_DIR:-$PWD/swarmgrid-array}
SWARMGRID=${SWARMGRID:-swarmgrid}
# ------------------------------------------------------------------------------------------
set -euo pipefail
# Near the time limit (USR1) or on scancel/preemption (TERM): stop the search cleanly (exit
# 130, resumable) and requeue the task for USR1. Trapped before anything else: an untrapped
# USR1 would end the shell, and with it the requeue. TERM, not INT: a background command of a
# script starts with SIGINT ignored, so an INT before `swarmgrid run` sets its handler is lost.
requeue=0 stopping=0 run=
stop_run() {
  stopping=1
  [ -z "$run" ] || kill -TERM "$run" 2>/dev/null || true
}
trap 'requeue=1; stop_run' USR1
trap 'stop_run' TERM
task=${SLURM_ARRAY_TASK_ID:?submit with sbatch --array}
spec=$SWARMGRID_SPECS/$task.json
[ -f "$spec" ] || { echo "swarmgrid-array: no spec $spec for task $task" >&2; exit 2; }
mkdir -p "$SWARMGRID_DIR"
db=$SWARMGRID_DIR/$task.db
echo "swarmgrid-array: task $task (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $spec -> $db"

"$SWARMGRID" run --spec "$spec" --db "$db" --threads "$SLURM_CPUS_PER_TASK" --progress lines &
run=$!
[ "$stopping" -eq 0 ] || stop_run   # a signal came before the search started
status=0
while true; do
  wait "$run" && status=0 || status=$?
  kill -0 "$run" 2>/dev/null || break
done
echo "swarmgrid-array: task $task exited with status $status"
# Requeued unless there is nothing to resume: done (0), bad input (2), failed jobs (4).
if [ "$requeue" -eq 1 ] && [ "$status" -ne 0 ] && [ "$status" -ne 2 ] && [ "$status" -ne 4 ]; then
  echo "swarmgrid-array: time limit near, requeueing task $task to resume"
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${task}"
fi
exit "$status"
