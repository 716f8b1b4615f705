# A real single-node Slurm cluster for the lifetime of a test (sourced by slurm_cluster_test.sh).
#
#   slurm_cluster_start DIR   munged with a fresh key, slurm.conf for this machine's node (its
#                             real CPUs and memory, from `slurmd -C`), slurmctld and slurmd in
#                             the foreground (-D) as children of the test; all state under DIR.
#                             Exports SLURM_CONF, so sbatch/squeue/scancel/scontrol talk to it.
#   slurm_cluster_stop        scancel every job, wait for their steps to end, then stop slurmd,
#                             slurmctld and munged by their pids (TERM, KILL after 15 s).
#   slurm_cluster_logs        the daemons' own last log lines, for a failure message.
#
# Plugins that work in a container without systemd or cgroup delegation: proctrack/linuxproc
# (tracks a job's processes by parentage), task/none, select/cons_tres with CR_Core_Memory, no
# accounting (no slurmdbd: sacct has nothing to read, so tests read a job's end state from
# `scontrol show job`, kept for MinJobAge). AuthInfo cred_expire=5 shortens the wait before a
# requeued job may start again (120 s by default); sched_interval=1 lets it start promptly.
# The daemons run as root, as Slurm's do on a real cluster.

slurm_cluster_pids=()
slurm_cluster_dir=

slurm_cluster_free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

slurm_cluster_logs() {
  local f
  for f in "$slurm_cluster_dir"/log/*; do
    [ -s "$f" ] || continue
    echo "---- last lines of $f"
    tail -n 25 "$f"
  done
}

# Returns 1 with a sentence when the cluster cannot start (slurm_cluster_logs then says why).
# munged wants every directory on the way to its socket searchable by all: DIR's parent must
# not be mode 0700 (mktemp -d's).
slurm_cluster_start() {
  slurm_cluster_dir=$1
  local d=$1 t0=$SECONDS
  # munged checks that every directory on the way to its socket is searchable by all and
  # writable by no one else: mktemp's 0700 is refused.
  mkdir -p "$d/munge" "$d/state" "$d/spool" "$d/log"
  chmod 711 "$d"
  chmod 755 "$d/munge"
  mungekey --create --keyfile="$d/munge/munge.key" || { echo "mungekey failed" >&2; return 1; }
  munged --foreground --socket="$d/munge/socket" --key-file="$d/munge/munge.key" \
    --pid-file="$d/munge/munged.pid" --seed-file="$d/munge/munged.seed" \
    --log-file="$d/log/munged.log" >"$d/log/munged.out" 2>&1 &
  slurm_cluster_pids+=($!)
  local i
  for i in $(seq 100); do
    [ -S "$d/munge/socket" ] && break
    kill -0 "${slurm_cluster_pids[0]}" 2>/dev/null || break
    sleep 0.1
  done
  if ! munge -S "$d/munge/socket" -n </dev/null | unmunge -S "$d/munge/socket" >/dev/null; then
    echo "munged did not start or cannot encode and decode a credential" >&2
    return 1
  fi

  local node ctld_port slurmd_port
  node=$(slurmd -C | head -n 1)   # NodeName=HOST CPUs=... RealMemory=... (this machine)
  case "$node" in NodeName=*CPUs=*RealMemory=*) ;; *)
    echo "slurmd -C did not describe this node: $node" >&2; return 1 ;;
  esac
  ctld_port=$(slurm_cluster_free_port)
  slurmd_port=$(slurm_cluster_free_port)
  cat >"$d/slurm.conf" <<EOF
ClusterName=swarmgridtest
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge/socket,cred_expire=5
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
ReturnToService=2
MinJobAge=3600
KillWait=10
SlurmctldTimeout=30
SlurmdTimeout=30
$node State=UNKNOWN NodeAddr=127.0.0.1
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$d/slurm.conf
  slurmctld -D -f "$SLURM_CONF" >"$d/log/slurmctld.out" 2>&1 &
  slurm_cluster_pids+=($!)
  slurmd -D -f "$SLURM_CONF" >"$d/log/slurmd.out" 2>&1 &
  slurm_cluster_pids+=($!)
  local state=
  while [ $((SECONDS - t0)) -lt 60 ]; do
    state=$(sinfo -h -N -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    for i in "${slurm_cluster_pids[@]}"; do
      kill -0 "$i" 2>/dev/null || { echo "a Slurm daemon (pid $i) exited at start" >&2; break 2; }
    done
    sleep 0.5
  done
  if [ "$state" != idle ]; then
    echo "the Slurm cluster did not come up within 60 s (node state '${state:-none}')" >&2
    return 1
  fi
  echo "slurm: $(sinfo -V) cluster up in $((SECONDS - t0)) s; node: ${node%% UpTime*}"
}

slurm_cluster_stop() {
  [ -n "$slurm_cluster_dir" ] || return 0
  local d=$slurm_cluster_dir i p
  if [ -n "${SLURM_CONF:-}" ] && [ ${#slurm_cluster_pids[@]} -ge 3 ]; then
    scancel --quiet --partition=test 2>/dev/null || true
    # A job's steps run in slurmstepd processes that outlive slurmd; each step holds a socket
    # NODE_JOB.STEP in the spool directory until it has ended.
    for i in $(seq 60); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && [ -z "$(ls "$d/spool" | grep -E '_[0-9]+\.' || true)" ] && break
      sleep 0.5
    done
  fi
  for ((i = ${#slurm_cluster_pids[@]} - 1; i >= 0; i--)); do   # slurmd, slurmctld, munged
    p=${slurm_cluster_pids[i]}
    kill -TERM "$p" 2>/dev/null || continue
    for _ in $(seq 150); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  slurm_cluster_pids=()
}
