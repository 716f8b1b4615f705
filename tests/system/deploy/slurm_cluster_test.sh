#!/usr/bin/env bash
# deploy/slurm's two batch scripts on a real single-node Slurm cluster that this test starts
# (slurm_cluster.sh), through real sbatch, squeue, scancel and scontrol. One part per run:
#   batch      swarmgrid.sbatch: coordinator with CURVE keys, the worker placed by srun (its
#              process is in step 0 of the job), `swarmgrid status` agreeing with the job's state
#              while it runs and after; swarmgrid-array.sbatch: three searches as --array=0-2%2
#              (the throttle holds the third back), each finished; the array submitted again finds
#              nothing to do; a task without a spec fails with exit 2.
#   faults     swarmgrid.sbatch: scancel of the worker step mid-search (the script starts a new
#              step), then scancel of the whole job, then the job submitted again: every job has
#              exactly one result, bit-identical to a local `swarmgrid run` of the same spec.
#   timelimit  both scripts with --time=1 and --signal=B:USR1@60: the warning comes, the search
#              stops cleanly, the script requeues itself, the requeued run (SLURM_RESTART_COUNT in
#              its log) resumes the database; the end results are bit-identical to a local run.
# No accounting is configured (no slurmdbd), so a job's end state and exit code are read from
# `scontrol show job`, not sacct.
# Without Slurm installed this skips (exit 77), except under CI=true, where it fails.
# Usage: slurm_cluster_test.sh SOURCE_DIR SWARMGRID_EXE batch|faults|timelimit
set -euo pipefail
src=$1/deploy/slurm
exe=$2
part=$3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=slurm_cluster.sh
source "$here/slurm_cluster.sh"
t_start=$SECONDS

fail() {
  echo "FAIL: $*" >&2
  [ -z "${slurm_cluster_dir:-}" ] || slurm_cluster_logs >&2
  exit 1
}
missing=()
for c in munged mungekey munge unmunge slurmctld slurmd sbatch squeue scancel scontrol sinfo \
         sqlite3 python3; do
  command -v "$c" >/dev/null || missing+=("$c")
done
if [ ${#missing[@]} -gt 0 ] || [ "$(id -u)" -ne 0 ]; then
  why="needs root and Slurm (missing: ${missing[*]:-none}; uid $(id -u)); deploy/setup.sh installs it"
  [ "${CI:-}" = true ] && fail "$why"
  echo "SKIP: $why"
  exit 77
fi

scratch=$(mktemp -d /tmp/swarmgrid-slurm.XXXXXX)
chmod 711 "$scratch"   # munged refuses a socket below a directory others cannot search
cleanup() {
  slurm_cluster_stop
  if [ -n "${SWARMGRID_KEEP_SCRATCH:-}" ]; then echo "kept $scratch"; else rm -rf "$scratch"; fi
}
trap cleanup EXIT
slurm_cluster_start "$scratch/cluster" || fail "the Slurm cluster did not start"
work=$scratch/work
mkdir -p "$work"
cd "$work"
export SWARMGRID=$exe

# ---- helpers ------------------------------------------------------------------------------
show() { [ ! -f "$1" ] || cat "$1" >&2; }   # a job's log, before a failure message
sql() { sqlite3 -cmd ".timeout 5000" "$@"; }
count() { sql "$1" "SELECT count(*) FROM results;" 2>/dev/null || echo 0; }
# One field of `scontrol show job` (JobState, ExitCode, Restarts, ...).
job_field() {
  scontrol show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1
}
final_state() {
  case "$1" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE) return 0 ;; esac
  return 1
}
# Waits until the job (or array task) has ended for good; prints its JobState.
wait_end() {
  local job=$1 limit=$2 deadline=$((SECONDS + $2)) st
  while true; do
    st=$(job_field "$job" JobState)
    final_state "$st" && { echo "$st"; return 0; }
    [ $SECONDS -lt $deadline ] || { echo "job $job still $st after $limit s" >&2; return 1; }
    sleep 0.5
  done
}
expect_end() {   # JOB LIMIT STATE EXITCODE LOG
  local st ec
  st=$(wait_end "$1" "$2") || { show "$5"; fail "job $1 did not end"; }
  ec=$(job_field "$1" ExitCode)
  [ "$st" = "$3" ] && [ "$ec" = "$4" ] || { show "$5"; fail "job $1 ended $st $ec, want $3 $4"; }
}
# Waits until the file has at least N results while JOB runs.
wait_results() {   # DB N JOB LOG LIMIT
  local deadline=$((SECONDS + $5))
  until [ "$(count "$1")" -ge "$2" ]; do
    ! final_state "$(job_field "$3" JobState)" \
      || { show "$4"; fail "job $3 ended $(job_field "$3" JobState) before $2 results"; }
    [ $SECONDS -lt $deadline ] || { show "$4"; fail "fewer than $2 results in $1 after $5 s"; }
    sleep 0.2
  done
}
# Every job exactly one result, each bit-identical (REAL compares every bit) to the reference.
same_as_reference() {   # DB REFERENCE WHAT
  local row
  row=$(sql "$1" "ATTACH DATABASE '$2' AS ref;
    SELECT (SELECT count(*) FROM jobs), (SELECT count(*) FROM results),
           (SELECT count(DISTINCT job_id) FROM results),
           (SELECT count(*) FROM jobs WHERE state <> 'done'),
           (SELECT count(*) FROM ref.results),
           (SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id
              JOIN ref.jobs rj ON rj.key = j.key JOIN ref.results rr ON rr.job_id = rj.id
             WHERE r.cost = rr.cost AND r.d = rr.d AND r.u = rr.u AND r.pc = rr.pc
               AND r.groups_json = rr.groups_json AND r.steps = rr.steps AND r.seed = rr.seed
               AND r.sim_version = rr.sim_version);")
  IFS='|' read -r jobs results distinct undone ref_results equal <<<"$row"
  echo "$3: $jobs jobs, $results results ($distinct distinct), $undone not done; $equal of" \
       "$ref_results equal to the local run"
  [ "$results" = "$jobs" ] && [ "$distinct" = "$jobs" ] && [ "$undone" = 0 ] \
    || fail "$3: want exactly one result per job"
  [ "$ref_results" = "$jobs" ] && [ "$equal" = "$jobs" ] \
    || fail "$3: $equal of $jobs results are bit-identical to the local run"
}
# The reference: the same spec by `swarmgrid run` on this machine, outside Slurm.
start_reference() {   # SPEC DB
  "$exe" run --spec "$1" --db "$2" --threads 2 --progress none >"$2.log" 2>&1 &
  reference_pid=$!
}
finish_reference() {
  wait "$reference_pid" || { show "$1.log"; fail "the local reference run failed"; }
}
# A search spec: 3 groups of 10 robots, DURATION simulated seconds, SEEDS seeds x 4 controllers.
write_spec() {   # FILE NAME SEEDS DURATION
  cat >"$1" <<JSON
{"name": "$2", "seeds": $3,
 "scenario": {"groups": 3, "robots_per_group": 10, "arena": 200, "duration": $4},
 "axes": [{"field": "controller.vl2", "values": [-1.0, -0.5, 0.0, 0.5]}]}
JSON
}
# Submits swarmgrid.sbatch on the spec DIR.json with its files in DIR; prints the job id.
# Variables for the script beyond these: main_env=",NAME=VALUE,...".
main_job() {   # DIR CPUS EXTRA_SBATCH_OPTIONS...
  local dir=$1 cpus=$2
  shift 2
  sbatch --parsable --nodes=1 --cpus-per-task="$cpus" --job-name="sg-$(basename "$dir")" "$@" \
    --export="ALL,SWARMGRID_SPEC=$dir.json,SWARMGRID_DIR=$dir,SWARMGRID_PORT=$(slurm_cluster_free_port)${main_env:-}" \
    "$src/swarmgrid.sbatch"
}

# ---- batch: swarmgrid.sbatch and swarmgrid-array.sbatch, undisturbed --------------------------
if [ "$part" = batch ]; then
  # 24 jobs of about 0.1 s: a few seconds on one core, long enough to be seen running. The
  # time limits leave room for the scripts' USR1@300: the warning would come at once with
  # --time=5 or less.
  write_spec main.json slurm-main 6 600
  job=$(main_job "$work/main" 1 --time=10) || fail "sbatch refused swarmgrid.sbatch"
  log=$work/swarmgrid-$job.log
  db=$work/main/search.db
  # While it runs: squeue says RUNNING, `swarmgrid status` names a live coordinator whose pid
  # is a process of this job, and the worker's pid (in its name HOST/PID) is in step 0.
  seen=0 deadline=$((SECONDS + 120))
  while [ $SECONDS -lt $deadline ]; do
    state=$(squeue -h -j "$job" -o %T)
    [ -n "$state" ] || break
    if [ "$state" = RUNNING ] && [ -f "$db" ] && [ "$(count "$db")" -gt 0 ]; then
      status=$("$exe" status --db "$db" 2>&1) || true
      coordinator_pid=$(sed -n 's/^coordinator: running on .* (pid \([0-9]*\)).*/\1/p' <<<"$status")
      worker_name=$(sed -n 's|^  \([^ ]*/[0-9]*\)  host .*|\1|p' <<<"$status" | head -n 1)
      worker_pid=${worker_name##*/}
      pids=$(scontrol listpids "$job" 2>/dev/null || true)
      if [ -n "$coordinator_pid" ] && [ -n "$worker_pid" ] && [ "$(squeue -h -j "$job" -o %T)" = RUNNING ]; then
        echo "$status"
        echo "$pids"
        awk -v p="$coordinator_pid" '$1 == p && $3 == "batch"' <<<"$pids" | grep -q . \
          || fail "status names coordinator pid $coordinator_pid, not a process of job $job's batch step"
        awk -v p="$worker_pid" '$1 == p && $3 == "0"' <<<"$pids" | grep -q . \
          || fail "the worker (pid $worker_pid) is not a process of job $job's srun step 0"
        seen=1
        break
      fi
    fi
    sleep 0.2
  done
  [ $seen = 1 ] || { show "$log"; fail "job $job was never seen running with a live coordinator"; }
  echo "ok: while job $job runs, swarmgrid status names its coordinator (pid $coordinator_pid," \
       "batch step) and its worker (pid $worker_pid, srun step $job.0)"
  expect_end "$job" 120 COMPLETED 0:0 "$log"
  [ -z "$(squeue -h -j "$job" -o %T)" ] || fail "squeue still lists the finished job $job"
  status=$("$exe" status --db "$db")
  echo "$status"
  grep -q '^jobs: *24 done (100.0%), 0 failed, 0 running, 0 pending' <<<"$status" \
    && grep -q '^coordinator: not running' <<<"$status" && grep -q '^progress: finished' <<<"$status" \
    || fail "status after job $job COMPLETED does not say the search finished"
  grep -q 'listening on tcp://0.0.0.0:[0-9]* with CURVE, 1 allowed key' "$log" \
    || { show "$log"; fail "the coordinator did not listen with CURVE keys"; }
  [ "$(stat -c %a main/keys/coordinator.key_secret)" = 600 ] \
    && [ "$(stat -c %a main/keys/worker.key_secret)" = 600 ] || fail "a secret key is not mode 0600"
  [ "$(sql "$db" "SELECT count(*) FROM results WHERE worker = '$worker_name';")" = 24 ] \
    || fail "not every result came from the srun-placed worker"
  echo "ok: swarmgrid.sbatch: job $job COMPLETED (exit 0:0), 24 results over CURVE; status agrees"

  # SWARMGRID_DB_MODE=local: the coordinator works on a copy on node-local disk, which is
  # copied back to SWARMGRID_DIR at the end and then removed.
  "$exe" spec show test-tiny >local.json
  mkdir -p node-local
  job=$(main_env=",SWARMGRID_DB_MODE=local,SWARMGRID_LOCAL_DIR=$work/node-local" \
    main_job "$work/local" 1 --time=10) || fail "sbatch refused swarmgrid.sbatch"
  expect_end "$job" 120 COMPLETED 0:0 "$work/swarmgrid-$job.log"
  [ "$(count local/search.db)" = 8 ] || fail "local mode: $work/local/search.db lacks the 8 results"
  [ -z "$(ls node-local)" ] || fail "local mode left $(ls node-local) on node-local disk"
  echo "ok: swarmgrid.sbatch with SWARMGRID_DB_MODE=local: 8 results copied back, the local copy removed"

  # The array: three searches, at most two at a time.
  mkdir -p specs
  for i in 0 1 2; do write_spec "specs/$i.json" "slurm-array-$i" $((4 + i)) 600; done
  array_job() {   # ARRAY_SPEC: submits swarmgrid-array.sbatch, prints the job id
    sbatch --parsable --array="$1" --cpus-per-task=1 --time=10 \
      --export="ALL,SWARMGRID_SPECS=$work/specs,SWARMGRID_DIR=$work/array" "$src/swarmgrid-array.sbatch"
  }
  job=$(array_job 0-2%2) || fail "sbatch refused swarmgrid-array.sbatch"
  [ "$(job_field "$job" ArrayTaskThrottle)" = 2 ] || fail "array job $job has no throttle of 2"
  max_running=0 throttled=0
  while [ -n "$(squeue -h -j "$job" -o %i)" ]; do
    running=$(squeue -h -r -j "$job" -t RUNNING -o %i | wc -l)
    [ "$running" -le "$max_running" ] || max_running=$running
    squeue -h -r -j "$job" -t PENDING -o %r | grep -q JobArrayTaskLimit && throttled=1
    sleep 0.2
  done
  squeue -h -j "$job" -o %i
  for i in 0 1 2; do
    expect_end "${job}_$i" 60 COMPLETED 0:0 "$work/swarmgrid-array-${job}_$i.log"
    n=$(count "array/$i.db")
    [ "$n" = $((4 * (4 + i))) ] || fail "array task $i stored $n results, want $((4 * (4 + i)))"
  done
  echo "array job $job: at most $max_running tasks ran at once; a task waited on the throttle: $throttled"
  [ "$max_running" -le 2 ] || fail "$max_running array tasks ran at once despite %2"
  [ "$throttled" = 1 ] || fail "no task was ever seen pending on the array throttle (JobArrayTaskLimit)"
  echo "ok: swarmgrid-array.sbatch --array=0-2%2: three searches COMPLETED (16, 20, 24 results)"

  first=$job
  job=$(array_job 0-2%2) || fail "sbatch refused swarmgrid-array.sbatch"
  for i in 0 1 2; do
    log=$work/swarmgrid-array-${job}_$i.log
    expect_end "${job}_$i" 60 COMPLETED 0:0 "$log"
    grep -q 'restart 0' "$log" || { show "$log"; fail "array task $i's log lacks its restart count"; }
    grep -q 'this run dispatched 0 job(s)' "$log" || { show "$log"; fail "the rerun of task $i had work to do"; }
    runs=$(sql "array/$i.db" "SELECT group_concat(event, ',') FROM provenance;")
    [ "$runs" = create,resume ] || fail "array task $i's database has runs $runs, want create,resume"
    [ "$(count "array/$i.db")" = $((4 * (4 + i))) ] || fail "the rerun changed task $i's results"
  done
  echo "ok: the array submitted again (job $job after $first): every task resumed and found nothing to do"

  job=$(array_job 3) || fail "sbatch refused swarmgrid-array.sbatch"
  log=$work/swarmgrid-array-${job}_3.log
  expect_end "${job}_3" 60 FAILED 2:0 "$log"
  grep -q 'no spec .*3.json' "$log" || { show "$log"; fail "the task without a spec did not say so"; }
  echo "ok: an array task without a spec FAILED with exit 2 and said why"
fi

# ---- faults: scancel of the worker step, then of the whole job, then a resubmission -----------
if [ "$part" = faults ]; then
  # 80 jobs of about 0.2 s (18 CPU seconds here), on two cores.
  write_spec faults.json slurm-faults 20 1500
  start_reference "$work/faults.json" "$work/reference.db"
  db=$work/faults/search.db
  job=$(main_job "$work/faults" 2 --time=10) || fail "sbatch refused swarmgrid.sbatch"
  log=$work/swarmgrid-$job.log
  wait_results "$db" 8 "$job" "$log" 180
  first_worker=$(sql "$db" "SELECT worker FROM results LIMIT 1;")
  squeue -h -s -j "$job" -o %i | grep -qx "$job.0" || fail "no worker step $job.0 while the search runs"
  at_step_cancel=$(count "$db")
  scancel "$job.0"
  echo "scancel $job.0 (the worker step) at $at_step_cancel/80 results"
  deadline=$((SECONDS + 60))
  until squeue -h -s -j "$job" -o %i | grep -qx "$job.1"; do
    [ $SECONDS -lt $deadline ] || { show "$log"; fail "no new worker step within 60 s of scancel $job.0"; }
    [ "$(job_field "$job" JobState)" = RUNNING ] || { show "$log"; fail "job $job ended after scancel $job.0"; }
    sleep 0.2
  done
  wait_results "$db" $((at_step_cancel + 8)) "$job" "$log" 120
  grep -q 'worker step ended .* starting it again (restart 1 of' "$log" \
    || { show "$log"; fail "the script did not say it restarted the worker step"; }
  second_worker=$(sql "$db" "SELECT worker FROM results ORDER BY id DESC LIMIT 1;")
  [ "$second_worker" != "$first_worker" ] || fail "the results after scancel $job.0 still come from $first_worker"
  at_job_cancel=$(count "$db")
  [ "$at_job_cancel" -lt 80 ] || fail "the search finished before the job was cancelled: make it longer"
  scancel "$job"
  echo "scancel $job (the whole job) at $at_job_cancel/80 results"
  expect_end "$job" 60 CANCELLED 130:0 "$log"   # the script's own exit: TERM caught
  status=$("$exe" status --db "$db")
  echo "$status"
  grep -q '^coordinator: not running' <<<"$status" && grep -q '^progress: no coordinator running' <<<"$status" \
    || fail "status after job $job was CANCELLED does not say that no coordinator runs"
  grep -q 'coordinator exited with status 130' "$log" || { show "$log"; fail "the coordinator did not stop cleanly on scancel"; }
  job2=$(main_job "$work/faults" 2 --time=10) || fail "sbatch refused swarmgrid.sbatch"
  log2=$work/swarmgrid-$job2.log
  expect_end "$job2" 180 COMPLETED 0:0 "$log2"
  runs=$(sql "$db" "SELECT group_concat(event, ',') FROM provenance;")
  [ "$runs" = create,resume ] || fail "the database has runs $runs, want create,resume"
  echo "ok: job $job2 resumed and finished the search"
  finish_reference "$work/reference.db"
  same_as_reference "$db" "$work/reference.db" "after scancel of the step, the job, and a resubmission"
  echo "ok: scancel of a worker step and of the whole job, then resubmission: one result per job, bit-identical"
fi

# ---- timelimit: the USR1 warning before the time limit, requeue, resume -------------------------
if [ "$part" = timelimit ]; then
  # 160 jobs of about 0.2 s (36 CPU seconds here) on one core, sharing the machine with the
  # reference run: well beyond the 31 s within which the first warning comes.
  # slurmctld looks at time limits every 30 s, so with --time=1 and USR1@60 the signal comes at
  # its first look after the job started: within 0 to 31 s.
  write_spec timelimit.json slurm-timelimit 40 1500
  start_reference "$work/timelimit.json" "$work/reference.db"
  warn=(--time=1 --signal=B:USR1@60)
  main=$(main_job "$work/timelimit" 1 "${warn[@]}") || fail "sbatch refused swarmgrid.sbatch"
  mkdir -p specs && cp timelimit.json specs/0.json
  array=$(sbatch --parsable --array=0 --cpus-per-task=1 "${warn[@]}" \
    --export="ALL,SWARMGRID_SPECS=$work/specs,SWARMGRID_DIR=$work/array" "$src/swarmgrid-array.sbatch") \
    || fail "sbatch refused swarmgrid-array.sbatch"
  check_requeued() {   # JOB LOG DB WHAT START_LINE STOP_LINE
    local job=$1 log=$2 db=$3 what=$4 restarts runs k by_run
    expect_end "$job" 400 COMPLETED 0:0 "$log"
    restarts=$(job_field "$job" Restarts)
    echo "$what (job $job): COMPLETED after $restarts requeue(s); its log:"
    grep -E "restart [0-9]+|requeue|exited with status" "$log" || true
    [ "$restarts" -ge 1 ] || { show "$log"; fail "$what: the search finished before the time-limit warning"; }
    for k in $(seq 0 "$restarts"); do   # one start per run, numbered by SLURM_RESTART_COUNT
      [ "$(grep -c "$5 (restart $k)" "$log")" = 1 ] || { show "$log"; fail "$what: no single log line for restart $k"; }
    done
    [ "$(grep -c "$6 130" "$log")" = "$restarts" ] \
      || { show "$log"; fail "$what: not every warned run stopped cleanly (exit 130)"; }
    [ "$(grep -c 'time limit near, requeueing' "$log")" = "$restarts" ] \
      || { show "$log"; fail "$what: not every warned run requeued itself"; }
    runs=$(sql "$db" "SELECT group_concat(event, ',') FROM provenance;")
    [ "$runs" = "create$(printf ',resume%.0s' $(seq "$restarts"))" ] \
      || fail "$what: the database has runs $runs, want create and $restarts resume(s)"
    by_run=$(sql "$db" "SELECT group_concat(n, ' ') FROM (SELECT count(*) AS n FROM results GROUP BY run_id ORDER BY run_id);")
    echo "$what: results stored by each run: $by_run"
    [ "$(wc -w <<<"$by_run")" -ge 2 ] || fail "$what: the results come from one run only: nothing was resumed"
  }
  check_requeued "$main" "$work/swarmgrid-$main.log" "$work/timelimit/search.db" swarmgrid.sbatch \
    "swarmgrid: job $main" "coordinator exited with status"
  check_requeued "${array}_0" "$work/swarmgrid-array-${array}_0.log" "$work/array/0.db" \
    swarmgrid-array.sbatch "swarmgrid-array: task 0" "task 0 exited with status"
  finish_reference "$work/reference.db"
  same_as_reference "$work/timelimit/search.db" "$work/reference.db" "swarmgrid.sbatch after requeues"
  same_as_reference "$work/array/0.db" "$work/reference.db" "swarmgrid-array.sbatch after requeues"
  echo "ok: the USR1 warning stopped both scripts cleanly; they requeued and resumed, results bit-identical"
fi

echo "slurm $part: passed in $((SECONDS - t_start)) s"
