#!/usr/bin/env bash
# One swarmgrid search on a Slurm allocation: the coordinator on the first node, one worker on
# every node (srun), resumed from its database when the job is requeued (preemption, node
# failure, or the time limit: see the USR1 trap).
#
#   sbatch deploy/slurm/swarmgrid.sbatch            # uses the settings below
#   sbatch --nodes=8 --export=ALL,SWARMGRID_SPEC=my.json deploy/slurm/swarmgrid.sbatch
#   swarmgrid status --db "$SWARMGRID_DIR/search.db"   # from a login node, any time
#
# ---- What you set -----------------------------------------------------------------------
#SBATCH --job-name=swarmgrid
#SBATCH --nodes=4                  # worker nodes (the first one also runs the coordinator)
#SBATCH --ntasks-per-node=1        # one worker process per node; it runs many threads
#SBATCH --cpus-per-task=32         # cores per node given to simulation threads
#SBATCH --mem-per-cpu=500M         # a paper-scenario job needs a few MB; this is generous
#SBATCH --time=24:00:00
#SBATCH --requeue                  # Slurm may requeue us; we resume from the database
#SBATCH --signal=B:USR1@300        # 5 min before the time limit: stop cleanly and requeue
#SBATCH --open-mode=append         # keep the log of every run of a requeued job
#SBATCH --output=swarmgrid-%j.log
# The search spec (docs/spec.md), or leave empty and set SWARMGRID_PRESET.
SWARMGRID_SPEC=${SWARMGRID_SPEC:-$PWD/search.json}
SWARMGRID_PRESET=${SWARMGRID_PRESET:-}
# Where the database and keys live: shared storage (home or project space) that survives the
# job, so a requeued run on other nodes resumes. See "Why the database is touched by one
# node only" below.
SWARMGRID_DIR=${SWARMGRID_DIR:-$PWD/swarmgrid-$SLURM_JOB_NAME}
# shared: the coordinator opens $SWARMGRID_DIR/search.db in place.
# local:  it works on a copy on node-local disk ($SWARMGRID_LOCAL_DIR) and copies it back
#         with SQLite's online backup every SWARMGRID_SYNC_MINUTES and at the end. Use it
#         when the shared file system has poor locking (Lustre, some NFS set-ups).
SWARMGRID_DB_MODE=${SWARMGRID_DB_MODE:-shared}
SWARMGRID_LOCAL_DIR=${SWARMGRID_LOCAL_DIR:-${TMPDIR:-/tmp}}
SWARMGRID_SYNC_MINUTES=${SWARMGRID_SYNC_MINUTES:-10}
SWARMGRID_PORT=${SWARMGRID_PORT:-5555}
SWARMGRID_WORKER_RESTARTS=${SWARMGRID_WORKER_RESTARTS:-5}   # see run_workers below
SWARMGRID=${SWARMGRID:-swarmgrid}   # or the full path of a build: $HOME/swarmgrid/build/swarmgrid
# ------------------------------------------------------------------------------------------
#
# Why the database is touched by one node only: SQLite in WAL mode coordinates its readers
# and writer through a shared-memory file (search.db-shm) mapped into every process that
# opens the database. Memory maps are not shared between hosts, so two nodes opening the same
# file on NFS/Lustre can corrupt it. Only the coordinator opens the database; workers never
# do (they send results over ZeroMQ). A requeued run starts only after the previous one has
# ended, so even on shared storage one host at a time holds the file. `swarmgrid status` from
# a login node only reads; run it where the coordinator runs if the file system is flaky, or
# read the copy made in local mode.
set -euo pipefail

# Near the time limit (USR1) or on scancel/preemption (TERM): stop the coordinator cleanly
# (exit 130, resumable), copy the database back, and requeue ourselves for USR1. Trapped
# before anything else: an untrapped USR1 would end the shell, and with it the requeue.
requeue=0 stopping=0 coordinator=
stop_coordinator() {
  stopping=1
  [ -z "$coordinator" ] || kill -TERM "$coordinator" 2>/dev/null || true
}
trap 'requeue=1; stop_coordinator' USR1
trap 'stop_coordinator' TERM

head_node=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n1)
endpoint="tcp://$head_node:$SWARMGRID_PORT"
mkdir -p "$SWARMGRID_DIR"
chmod 700 "$SWARMGRID_DIR"
keys=$SWARMGRID_DIR/keys
echo "swarmgrid: job $SLURM_JOB_ID (restart ${SLURM_RESTART_COUNT:-0}) on $SLURM_JOB_NODELIST;" \
     "coordinator on $head_node, endpoint $endpoint"

# CURVE keys (made once, kept for requeued runs): the coordinator binds a non-loopback
# address, so it accepts only workers whose public key is in $keys/allow.
if [ ! -f "$keys/coordinator.key_secret" ]; then
  "$SWARMGRID" keygen --out "$keys" --name coordinator
  "$SWARMGRID" keygen --out "$keys" --name worker
  mkdir -p "$keys/allow"
  cp "$keys/worker.key" "$keys/allow/worker.key"
fi

db=$SWARMGRID_DIR/search.db
if [ "$SWARMGRID_DB_MODE" = local ]; then
  work_db=$SWARMGRID_LOCAL_DIR/swarmgrid-$SLURM_JOB_ID.db
  [ -f "$db" ] && sqlite3 "$db" ".backup '$work_db'"
else
  work_db=$db
fi
sync_back() {   # SQLite's online backup: a consistent copy while the coordinator writes.
  [ "$SWARMGRID_DB_MODE" = local ] && [ -f "$work_db" ] || return 0
  sqlite3 "$work_db" ".backup '$db.part'" && mv -f "$db.part" "$db"
}

search=(--spec "$SWARMGRID_SPEC")
[ -n "$SWARMGRID_PRESET" ] && search=(--preset "$SWARMGRID_PRESET")
"$SWARMGRID" coordinator "${search[@]}" --db "$work_db" --bind "tcp://0.0.0.0:$SWARMGRID_PORT" \
  --curve-secret "$keys/coordinator.key_secret" --allow "$keys/allow" --progress lines &
coordinator=$!
[ "$stopping" -eq 0 ] || stop_coordinator   # a signal came before the coordinator started

# One worker per node, every core of the task. --patience covers the coordinator's start-up.
# The worker step is started again when it ends while the coordinator still runs (`scancel` of
# the step, a worker that crashed): without workers the coordinator would wait, idle, until the
# time limit. After SWARMGRID_WORKER_RESTARTS such restarts the coordinator is stopped (the
# search resumes when the job is submitted again). TERM is passed on to the running step.
run_workers() {
  local restarts=0 step= step_status=0 leaving=0
  trap 'leaving=1; [ -z "$step" ] || kill -TERM "$step" 2>/dev/null || true' TERM
  while true; do
    srun --ntasks-per-node=1 --cpus-per-task="$SLURM_CPUS_PER_TASK" --kill-on-bad-exit=0 \
      "$SWARMGRID" worker --connect "$endpoint" --threads "$SLURM_CPUS_PER_TASK" --patience 10m \
      --curve-secret "$keys/worker.key_secret" --coordinator-key "$keys/coordinator.key" &
    step=$!
    while true; do   # `wait` returns early when a trapped signal arrives: wait again.
      wait "$step" && step_status=0 || step_status=$?
      kill -0 "$step" 2>/dev/null || break
    done
    step=
    # A finished search: the workers leave first, and the coordinator exits right after.
    for _ in $(seq 50); do
      [ "$leaving" -eq 0 ] && kill -0 "$coordinator" 2>/dev/null || return 0
      sleep 0.1
    done
    restarts=$((restarts + 1))
    if [ "$restarts" -gt "$SWARMGRID_WORKER_RESTARTS" ]; then
      echo "swarmgrid: the worker step ended $restarts times while the coordinator ran;" \
           "stopping the coordinator (submit the job again to resume)"
      kill -TERM "$coordinator" 2>/dev/null || true
      return 1
    fi
    echo "swarmgrid: the worker step ended (status $step_status) while the coordinator runs;" \
         "starting it again (restart $restarts of $SWARMGRID_WORKER_RESTARTS)"
  done
}
run_workers &
workers=$!

if [ "$SWARMGRID_DB_MODE" = local ]; then
  ( while sleep "$((SWARMGRID_SYNC_MINUTES * 60))"; do sync_back || true; done ) &
  syncer=$!
fi

status=0
while true; do   # `wait` returns early when a trapped signal arrives: wait again.
  wait "$coordinator" && status=0 || status=$?
  kill -0 "$coordinator" 2>/dev/null || break
done
[ -n "${syncer:-}" ] && kill "$syncer" 2>/dev/null || true
if sync_back; then   # the copy on node-local disk is no longer needed
  [ "$SWARMGRID_DB_MODE" != local ] || rm -f "$work_db" "$work_db-wal" "$work_db-shm"
else
  echo "swarmgrid: could not copy $work_db back to $db; it stays on $(hostname)" >&2
fi
echo "swarmgrid: coordinator exited with status $status"

# Done (0) or failed jobs (4): the workers see the search end and exit; give them a minute.
# Stopped (130): end the workers; their running jobs go back to the queue on resume.
if [ "$status" -ne 0 ] && [ "$status" -ne 4 ]; then kill -TERM "$workers" 2>/dev/null || true; fi
for _ in $(seq 60); do kill -0 "$workers" 2>/dev/null || break; sleep 1; done
kill -TERM "$workers" 2>/dev/null || true
wait "$workers" 2>/dev/null || true

# Requeued unless there is nothing to resume: done (0), bad input (2), failed jobs (4).
if [ "$requeue" -eq 1 ] && [ "$status" -ne 0 ] && [ "$status" -ne 2 ] && [ "$status" -ne 4 ]; then
  echo "swarmgrid: time limit near, requeueing job $SLURM_JOB_ID to resume"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$status"
