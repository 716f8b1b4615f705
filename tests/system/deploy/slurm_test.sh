#!/usr/bin/env bash
# Checks deploy/slurm. Static: bash -n, the #SBATCH options a resume needs, every
# `swarmgrid CMD --flag` in the scripts exists in `swarmgrid CMD --help`. Functional: the
# scripts run for real against fake `srun`/`scontrol` shims on this machine (no Slurm here):
#   array   swarmgrid-array.sbatch on the test-tiny preset, then run again (resume: no new work)
#   curve   swarmgrid.sbatch (coordinator + CURVE keys + srun worker) on test-tiny
# Usage: slurm_test.sh SOURCE_DIR SWARMGRID_EXE [static+array | curve]
# A build without `swarmgrid keygen` fails both parts: the scripts need it.
set -euo pipefail
src=$1/deploy/slurm
exe=$2
part=${3:-static+array}
fail() { echo "FAIL: $*" >&2; exit 1; }
echo "note: no Slurm on this machine; srun and scontrol are shell shims that run locally"
scratch=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$scratch"' EXIT

# Fake Slurm: srun drops its options and runs the command once; scontrol knows two verbs.
mkdir -p "$scratch/bin"
cat >"$scratch/bin/srun" <<'SH'
#!/usr/bin/env bash
while [ $# -gt 0 ] && [ "${1#-}" != "$1" ]; do shift; done
exec "$@"
SH
cat >"$scratch/bin/scontrol" <<'SH'
#!/usr/bin/env bash
case "$1 $2" in
  "show hostnames") echo 127.0.0.1 ;;
  requeue*) echo "requeue $2" >>"$FAKE_SLURM_LOG" ;;
  *) echo "fake scontrol: $*" >&2; exit 1 ;;
esac
SH
chmod +x "$scratch/bin/srun" "$scratch/bin/scontrol"
export PATH=$scratch/bin:$PATH FAKE_SLURM_LOG=$scratch/slurm.log SWARMGRID=$exe
export SLURM_JOB_ID=4242 SLURM_JOB_NAME=test SLURM_JOB_NODELIST=node1 SLURM_CPUS_PER_TASK=2

# `swarmgrid keygen --help` prints the top-level help with status 0 when keygen is unknown.
has_keygen() { "$exe" --help | grep -Eq '^ +keygen '; }
done_jobs() {  # the number of stored results, via the CLI
  "$exe" status --db "$1" | tee "$scratch/status.txt" >&2
  sqlite3 "$1" "SELECT count(*) FROM results;" 2>/dev/null || echo "?"
}

if [ "$part" = static+array ]; then
  for f in swarmgrid.sbatch swarmgrid-array.sbatch; do
    bash -n "$src/$f" || fail "$f: syntax error"
    for opt in --requeue --signal=B:USR1 --open-mode=append --cpus-per-task; do
      grep -q "^#SBATCH $opt" "$src/$f" || fail "$f lacks #SBATCH $opt"
    done
    grep -q 'scontrol requeue' "$src/$f" || fail "$f never requeues itself"
    grep -qi 'shared.memory' "$src/$f" || fail "$f does not say why one host holds the database"
  done
  grep -q '^srun .*\(--ntasks-per-node=1\)' "$src/swarmgrid.sbatch" || fail "no srun of workers per node"
  # Flags used against `--help`, the CURVE flags included.
  has_keygen || fail "this build has no 'swarmgrid keygen', which swarmgrid.sbatch runs"
  for f in swarmgrid.sbatch swarmgrid-array.sbatch; do
    # Join continuation lines, then take each "$SWARMGRID" CMD ... line.
    sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$src/$f" | grep '"\$SWARMGRID" [a-z]' |
    while read -r line; do
      cmd=$(echo "$line" | sed 's/.*"\$SWARMGRID" \([a-z]*\).*/\1/')
      "$exe" --help | grep -Eq "^ +$cmd " || fail "$f: swarmgrid has no command $cmd"
      help=$("$exe" "$cmd" --help 2>&1) || fail "$f: swarmgrid $cmd --help fails"
      rest=${line#*\"\$SWARMGRID\" }   # srun's own options come before "$SWARMGRID"
      for flag in $(echo " $rest" | grep -o -- ' --[a-z-]*' | sort -u); do
        echo "$help" | grep -q -- "$flag" || fail "$f: swarmgrid $cmd has no $flag"
      done
    done
  done
  echo "ok: static checks"

  # The array variant, for real, twice: the second run resumes and finds nothing to do.
  mkdir -p "$scratch/work/specs" && cd "$scratch/work"
  "$exe" spec show test-tiny >specs/0.json
  SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_JOB_ID=4242 bash "$src/swarmgrid-array.sbatch" \
    >"$scratch/array1.log" 2>&1 || { cat "$scratch/array1.log"; fail "array task 0 failed"; }
  n=$(done_jobs swarmgrid-array/0.db)
  [ "$n" = 8 ] || fail "array task 0 stored $n results, want 8"
  SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_JOB_ID=4242 bash "$src/swarmgrid-array.sbatch" \
    >"$scratch/array2.log" 2>&1 || { cat "$scratch/array2.log"; fail "array task 0 rerun failed"; }
  n=$(done_jobs swarmgrid-array/0.db)
  [ "$n" = 8 ] || fail "array rerun changed the result count to $n"
  SLURM_ARRAY_TASK_ID=1 bash "$src/swarmgrid-array.sbatch" >"$scratch/array3.log" 2>&1 && \
    fail "array task without a spec exited 0"
  echo "ok: swarmgrid-array.sbatch ran test-tiny (8 results), resumed with nothing to redo"
  exit 0
fi

# curve: the main script, coordinator + one srun worker, on loopback through the fake Slurm.
has_keygen || fail "this build has no 'swarmgrid keygen': swarmgrid.sbatch cannot run"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
mkdir -p "$scratch/work" && cd "$scratch/work"
SWARMGRID_PRESET=test-tiny SWARMGRID_PORT=$port SWARMGRID_DIR=$scratch/work/sg \
  timeout 120 bash "$src/swarmgrid.sbatch" >"$scratch/main.log" 2>&1 \
  || { cat "$scratch/main.log"; fail "swarmgrid.sbatch failed"; }
n=$(done_jobs sg/search.db)
[ "$n" = 8 ] || { cat "$scratch/main.log"; fail "swarmgrid.sbatch stored $n results, want 8"; }
[ "$(stat -c %a sg/keys/coordinator.key_secret)" = 600 ] || fail "secret key is not mode 0600"
echo "ok: swarmgrid.sbatch ran test-tiny with CURVE keys (8 results)"
