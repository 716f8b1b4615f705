#!/usr/bin/env bash
# Multi-host search across network namespaces: the coordinator in one namespace, a worker in
# each of two others, each joined to the coordinator by its own veth pair. Mid-search the
# first worker's link is cut (interface down, longer than the coordinator's liveness timeout)
# and brought back. The search must complete with exactly one result per job, and the cut must
# have bitten: the first worker's leases were taken back (an attempt counted against it) and,
# once its link was back, it rejoined and stored results again.
# Needs root and `ip netns`; if namespaces cannot be made, this fails loudly (never passes).
# Usage: netns_test.sh SWARMGRID_EXE
set -euo pipefail
exe=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
id=$$
ns_c=sgc$id ns_1=sgw1$id ns_2=sgw2$id
scratch=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for n in "$ns_c" "$ns_1" "$ns_2"; do ip netns del "$n" 2>/dev/null || true; done
  rm -rf "$scratch"
}
trap cleanup EXIT
command -v ip >/dev/null || fail "no 'ip' command (apt-get install iproute2): multi-host test NOT run"
[ "$(id -u)" = 0 ] || fail "not root: cannot create network namespaces; multi-host test NOT run"
ip netns add "$ns_c" || fail "this machine cannot create network namespaces: multi-host test NOT run"
ip netns add "$ns_1" && ip netns add "$ns_2" || fail "cannot create worker namespaces"
ip -n "$ns_c" link set lo up
# Pair k: coordinator side 10.213.k.1, worker side 10.213.k.2.
for k in 1 2; do
  wns=$ns_1; [ $k = 2 ] && wns=$ns_2
  ip link add "sgc$k" netns "$ns_c" type veth peer name "sgw$k" netns "$wns" \
    || fail "cannot create veth pairs here: multi-host test NOT run"
  ip -n "$ns_c" addr add "10.213.$k.1/24" dev "sgc$k"
  ip -n "$wns" addr add "10.213.$k.2/24" dev "sgw$k"
  ip -n "$ns_c" link set "sgc$k" up
  ip -n "$wns" link set "sgw$k" up
  ip -n "$wns" link set lo up
done
echo "ok: namespaces $ns_c (10.213.1.1, 10.213.2.1), $ns_1 (10.213.1.2), $ns_2 (10.213.2.2)"

# 120 jobs of a mid-sized scenario: long enough that the cut lands mid-search.
cat >"$scratch/spec.json" <<'JSON'
{"name": "netns", "seeds": 24,
 "scenario": {"groups": 3, "robots_per_group": 25, "arena": 450, "duration": 300},
 "axes": [{"field": "controller.vl2", "values": [-1.0, -0.5, 0.0, 0.5, 1.0]}]}
JSON
jobs=120
db=$scratch/search.db
port=5599

# CURVE keys: a non-loopback bind requires them.
"$exe" --help | grep -Eq '^ +keygen ' || fail "this build has no 'swarmgrid keygen': multi-host test NOT run"
"$exe" keygen --out "$scratch/keys" --name c >/dev/null
"$exe" keygen --out "$scratch/keys" --name w >/dev/null
coord_keys=(--curve-secret "$scratch/keys/c.key_secret" --allow "$scratch/keys/w.key")
w_keys=(--curve-secret "$scratch/keys/w.key_secret" --coordinator-key "$scratch/keys/c.key")
echo "ok: CURVE keys made with swarmgrid keygen"

ip netns exec "$ns_c" "$exe" coordinator --spec "$scratch/spec.json" --db "$db" \
  --bind "tcp://0.0.0.0:$port" "${coord_keys[@]}" --progress lines >"$scratch/coord.log" 2>&1 &
coord=$!; pids+=($coord)
for k in 1 2; do
  wns=$ns_1; [ $k = 2 ] && wns=$ns_2
  ip netns exec "$wns" "$exe" worker --connect "tcp://10.213.$k.1:$port" --threads 1 \
    --patience 60s --name "w$k" "${w_keys[@]}" >"$scratch/w$k.log" 2>&1 &
  pids+=($!)
done
w1=${pids[1]} w2=${pids[2]}

count() { sqlite3 "$db" "SELECT count(*) FROM results;" 2>/dev/null || echo 0; }
deadline=$((SECONDS + 200))
until [ "$(count)" -ge 6 ]; do
  kill -0 "$coord" 2>/dev/null || { cat "$scratch/coord.log"; fail "coordinator exited early"; }
  [ $SECONDS -lt $deadline ] || { cat "$scratch/coord.log"; fail "no results within 200 s"; }
  sleep 0.2
done
before=$(count)
ip -n "$ns_1" link set "sgw1" down
echo "cut: $ns_1's link down at $before/$jobs results"
sleep 8   # longer than the coordinator's liveness (5 heartbeats of 1 s): w1's leases expire
during=$(count)
w1_at_restore=$(sqlite3 "$db" "SELECT count(*) FROM results WHERE worker = 'w1';")
ip -n "$ns_1" link set "sgw1" up
echo "restored: link up at $during/$jobs results"

while kill -0 "$coord" 2>/dev/null; do
  [ $SECONDS -lt $deadline ] || { tail -20 "$scratch/coord.log"; fail "search did not finish within 200 s"; }
  sleep 0.5
done
status=0; wait "$coord" || status=$?
[ $status = 0 ] || { tail -20 "$scratch/coord.log"; fail "coordinator exited with $status"; }
for w in $w1 $w2; do
  for _ in $(seq 60); do kill -0 "$w" 2>/dev/null || break; sleep 0.5; done
done

n=$(count)
distinct=$(sqlite3 "$db" "SELECT count(DISTINCT job_id) FROM results;")
total=$(sqlite3 "$db" "SELECT count(*) FROM jobs;")
dups=$(sqlite3 "$db" "SELECT count(*) FROM (SELECT job_id FROM results GROUP BY job_id HAVING count(*) > 1);")
by_worker=$(sqlite3 "$db" "SELECT group_concat(n, ' ') FROM (SELECT worker || '=' || count(*) AS n FROM results GROUP BY worker);" 2>/dev/null || echo "?")
w1_end=$(sqlite3 "$db" "SELECT count(*) FROM results WHERE worker = 'w1';")
# A lease taken back from a lost worker counts an attempt, with the worker named in jobs.error.
w1_lost=$(sqlite3 "$db" "SELECT count(*) FROM jobs WHERE attempts > 0 AND error LIKE '%w1%';")
echo "w1 lost $w1_lost lease(s) to the cut; rejoined: $((w1_end - w1_at_restore)) results stored after its link came back"
echo "results: $n rows, $distinct distinct jobs of $total, duplicates $dups; by worker: $by_worker"
grep -iE 'dead|requeue|late|lost' "$scratch/coord.log" | head -5 || true
[ "$total" = "$jobs" ] || fail "the search has $total jobs, want $jobs"
[ "$n" = "$jobs" ] && [ "$distinct" = "$jobs" ] && [ "$dups" = 0 ] \
  || fail "want exactly one result per job"
[ "$during" -lt "$jobs" ] || fail "the search finished before the link came back: the cut tested nothing"
[ "$w1_lost" -ge 1 ] || fail "no lease of w1 was taken back during the cut: the cut tested nothing"
[ "$w1_end" -gt "$w1_at_restore" ] || fail "w1 stored no result after its link came back: it never rejoined"
echo "ok: search across namespaces finished with one result per job despite the cut"
