#!/usr/bin/env bash
# Static checks of deploy/slurm, which need no Slurm: bash -n; the #SBATCH options a resume
# needs (the cluster test overrides --time and --signal on the sbatch command line, so only
# this test notices a script that lost its own USR1 warning); every `swarmgrid CMD --flag` in
# the scripts exists in `swarmgrid CMD --help`, on every path of the scripts (the cluster test
# runs only the paths its jobs take). The scripts run on a real Slurm cluster in
# slurm_cluster_test.sh.
# Usage: slurm_test.sh SOURCE_DIR SWARMGRID_EXE
set -euo pipefail
src=$1/deploy/slurm
exe=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
# `swarmgrid keygen --help` prints the top-level help with status 0 when keygen is unknown.
has_keygen() { "$exe" --help | grep -Eq '^ +keygen '; }

for f in swarmgrid.sbatch swarmgrid-array.sbatch; do
  bash -n "$src/$f" || fail "$f: syntax error"
  for opt in --requeue --signal=B:USR1 --open-mode=append --cpus-per-task; do
    grep -q "^#SBATCH $opt" "$src/$f" || fail "$f lacks #SBATCH $opt"
  done
  grep -q 'scontrol requeue' "$src/$f" || fail "$f never requeues itself"
  grep -qi 'shared.memory' "$src/$f" || fail "$f does not say why one host holds the database"
done
grep -q '^ *srun .*--ntasks-per-node=1' "$src/swarmgrid.sbatch" || fail "no srun of workers per node"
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
echo "ok: static checks of deploy/slurm"
