#!/usr/bin/env bash
# Checks deploy/systemd: `systemd-analyze verify` on both units (any warning fails, because
# verify exits 0 on unknown keys), `systemd-analyze security --offline` exposure <= 2.0, and
# every ${VAR} of an ExecStart defined in the matching example .env file.
# Usage: systemd_test.sh SOURCE_DIR SWARMGRID_EXE
set -euo pipefail
src=$1/deploy/systemd
exe=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
if ! command -v systemd-analyze >/dev/null; then
  fail "systemd-analyze is not installed here (apt-get install systemd): the units were NOT verified"
fi
systemd-analyze --version | head -n1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# verify insists that ExecStart's program exists: point the copies at the built executable.
for unit in swarmgrid-coordinator.service swarmgrid-worker@.service; do
  [ -f "$src/$unit" ] || fail "missing $src/$unit"
  sed "s#/usr/bin/swarmgrid#$exe#" "$src/$unit" >"$scratch/$unit"
done
cp "$scratch/swarmgrid-worker@.service" "$scratch/swarmgrid-worker@lab.service"

for unit in swarmgrid-coordinator.service swarmgrid-worker@lab.service; do
  if ! out=$(cd "$scratch" && systemd-analyze verify "./$unit" 2>&1); then
    echo "$out" >&2; fail "systemd-analyze verify $unit failed"
  fi
  if [ -n "$out" ]; then
    echo "$out" >&2; fail "systemd-analyze verify $unit printed warnings"
  fi
  echo "ok: systemd-analyze verify $unit"
  sec=$(cd "$scratch" && systemd-analyze security --offline=yes "./$unit" 2>&1 || true)
  level=$(echo "$sec" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p')
  [ -n "$level" ] || { echo "$sec" | tail -n5 >&2; fail "no exposure level for $unit"; }
  awk -v l="$level" 'BEGIN { exit !(l <= 2.0) }' || fail "$unit exposure $level > 2.0"
  echo "ok: $unit exposure level $level (systemd-analyze security --offline)"
  for key in DynamicUser=yes ProtectSystem=strict NoNewPrivileges=yes PrivateTmp=yes LoadCredential=; do
    grep -q "^$key" "$src/${unit/@lab/@}" || fail "$unit lacks $key"
  done
done
grep -q '^StateDirectory=swarmgrid' "$src/swarmgrid-coordinator.service" \
  || fail "coordinator unit keeps its database outside StateDirectory"

# Every variable an ExecStart expands is set in the example environment file.
check_env() {
  local unit=$1 env=$2
  local line; line=$(grep '^ExecStart=' "$src/$unit")
  for v in $(echo "$line" | grep -o '\${\?SWARMGRID_[A-Z_]*' | tr -d '${' | sort -u); do
    grep -q "^$v=" "$src/$env" || fail "$unit uses \$$v but $env does not set it"
  done
  # The credentials it loads are the files it passes.
  for cred in $(grep '^LoadCredential=' "$src/$unit" | sed 's/^LoadCredential=\([^:]*\):.*/\1/'); do
    echo "$line" | grep -q "%d/$cred" || fail "$unit loads credential $cred but never uses it"
  done
  echo "ok: $unit ExecStart variables all set in $env"
}
check_env swarmgrid-coordinator.service coordinator.env
check_env swarmgrid-worker@.service worker.env
# The flags the units pass exist in the CLI.
"$exe" coordinator --help | grep -q -- '--db' || fail "coordinator has no --db"
"$exe" worker --help | grep -q -- '--connect' || fail "worker has no --connect"
