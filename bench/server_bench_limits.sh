#!/usr/bin/env bash
# flexascentd under load and over time (issue 10): figures, not assertions.  Standalone:
#   BUILD=build bench/server_bench_limits.sh [--quick]
# 1. disk per finished example job (databases, write-ahead logs and indexes; goal <= 1.5 MB);
# 2. 1,000 example jobs: the write-ahead logs while they finish and once idle, then the time
#    SIGTERM takes (goal: bounded logs, under 1 s);
# 3. RSS: at start, after 8 concurrent 11 MB submissions (a 700,000-level wind table each),
#    after their flights, and idle (goal: back within 20 % of the start);
# 4. DELETE to a free worker at each stage of a job: queued, model build (1,000 table times of
#    a 2,000-element beam), flight, and a sync request waiting (goal: under 1 s).
# The machine is shared: load is printed; daemons run on free 127.0.0.1 ports and temporary
# data directories, removed at exit.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
BUILD=${BUILD:-build}
B="$root/$BUILD"
QUICK=0; [ "${1:-}" = --quick ] && QUICK=1
for b in flexascentd flexascent bench/server_bench; do
  [ -x "$B/$b" ] || { echo "server_bench_limits: $B/$b missing (make first)"; exit 1; }
done
T=$(mktemp -d "${TMPDIR:-/tmp}/fa-limits-bench.XXXXXX")
DPID=""
cleanup() { [ -n "$DPID" ] && kill -9 "$DPID" 2>/dev/null; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()'; }
now_ms() { date +%s%3N; }
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
rss_mb() { awk '/VmRSS/{printf "%.1f", $2 / 1024}' "/proc/$DPID/status"; }
files() { stat -c %s "$1"/* 2>/dev/null | awk '{s += $1} END {print s + 0}'; }
wal() { stat -c %s "$1"/*-wal 2>/dev/null | awk '{s += $1} END {print s + 0}'; }

start() { # start DATA WORKERS [flags]: sets DPID, PORT, URL
  local data=$1 workers=$2; shift 2
  PORT=$(port)
  "$B/flexascentd" --listen "127.0.0.1:$PORT" --data "$data" --workers "$workers" \
    --queue-max 100000 --retain-jobs 0 "$@" 2>>"$T/daemon.log" &
  DPID=$!
  URL="http://127.0.0.1:$PORT"
  local i
  for i in $(seq 1 100); do curl -s -m 1 -o /dev/null "$URL/health" && return 0; sleep 0.05; done
  echo "daemon did not start"; tail "$T/daemon.log"; exit 1
}
stop() { # prints the milliseconds SIGTERM took
  local t0 i; t0=$(now_ms)
  kill -TERM "$DPID"
  for i in $(seq 1 400); do kill -0 "$DPID" 2>/dev/null || break; sleep 0.025; done
  wait "$DPID" 2>/dev/null; DPID=""
  echo $(( $(now_ms) - t0 ))
}
submit() { curl -s -H 'Prefer: respond-async' -H 'Content-Type: application/json' \
  --data-binary @"$1" "$URL/processes/flight/execution" | jq -r .jobID; }
status() { curl -s "$URL/jobs/$1" | jq -r .status; }
wait_status() { local i; for i in $(seq 1 2400); do [ "$(status "$1")" = "$2" ] && return 0; sleep 0.05; done; return 1; }
idle_ms() { # milliseconds until /health says no worker is busy
  local t0 i; t0=$(now_ms)
  for i in $(seq 1 400); do [ "$(curl -s "$URL/health" | jq .busy)" = 0 ] && break; sleep 0.01; done
  echo $(( $(now_ms) - t0 ))
}

"$B/flexascent" example > "$T/example.json"
jq -c '{inputs: .}' "$T/example.json" > "$T/example.body"
jq -c '{inputs: (.integration.dt_max = 0.00002)}' "$T/example.json" > "$T/long.body"
jq -c '{inputs: (.vehicle.structure.elements = 2000 | .outputs.envelope = false |
        .vehicle.table_times = [range(0; 1000) | . * 0.15])}' "$T/example.json" > "$T/slowbuild.body"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores; $("$B/flexascentd" --version)"

echo "### disk per finished example job"
start "$T/disk" 2
n=20; [ $QUICK = 1 ] && n=6
"$B/bench/server_bench" "$PORT" 2 $((n / 2)) "$T/example.body" >/dev/null
"$B/bench/server_bench" "$PORT" wait $n 600 >/dev/null
sleep 2 # idle: the housekeeper empties the logs
d=$(files "$T/disk")
printf '%d example jobs: %.2f MB of files = %.3f MB a job (goal <= 1.5; the document is 2.72 MB as JSON)\n' \
  $n "$(calc "$d / 1e6")" "$(calc "$d / $n / 1e6")"
ls -l "$T/disk" | awk 'NR > 1 {printf "  %-16s %10d\n", $NF, $5}'
stop >/dev/null

echo "### write-ahead logs and SIGTERM after 1,000 example jobs (--workers 2)"
start "$T/wal" 2
n=1000; [ $QUICK = 1 ] && n=100
max_wal=0
"$B/bench/server_bench" "$PORT" 10 $((n / 10)) "$T/example.body" >/dev/null &
spid=$!
while kill -0 $spid 2>/dev/null || [ "$(curl -s "$URL/health" | jq '.jobs.successful')" -lt $n ]; do
  w=$(wal "$T/wal"); [ "$w" -gt "$max_wal" ] && max_wal=$w
  sleep 0.2
done
wait $spid
w_end=$(wal "$T/wal"); sleep 2; w_idle=$(wal "$T/wal")
printf '%d jobs: WAL at most %.1f MB while they ran, %.1f MB at the last, %.1f MB idle; store %.0f MB\n' \
  $n "$(calc "$max_wal / 1e6")" "$(calc "$w_end / 1e6")" "$(calc "$w_idle / 1e6")" "$(calc "$(files "$T/wal") / 1e6")"
printf 'SIGTERM: %d ms (goal < 1000)\n' "$(stop)"
start "$T/wal" 2
printf 'restart with %s jobs; SIGTERM with 3 flights running and 20 queued: ' "$(curl -s "$URL/health" | jq '.jobs.successful')"
for i in $(seq 1 23); do submit "$T/long.body" >/dev/null; done
sleep 1
printf '%d ms\n' "$(stop)"

echo "### RSS: 8 concurrent 11 MB submissions (a 700,000-level wind table each)"
python3 - "$T/example.json" > "$T/big.body" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
n = 700000
top = s["wind"]["altitude"][-1]
s["wind"] = {"altitude": [round(top * i / (n - 1), 3) for i in range(n)],
             "headwind": [round(20.0 + 10.0 * ((i * 7919) % 1000) / 1000.0, 3) for i in range(n)]}
print(json.dumps({"inputs": s}, separators=(",", ":")))
PY
printf 'body: %.1f MB\n' "$(calc "$(stat -c %s "$T/big.body") / 1e6")"
start "$T/rss" 2
curl -s -o /dev/null "$URL/jobs"
sleep 1
r0=$(rss_mb)
for round in 1 2 3; do
  cpids=()
  for i in $(seq 1 8); do
    curl -s -o /dev/null -w '%{http_code} ' -H 'Prefer: respond-async' -H 'Content-Type: application/json' \
      --data-binary @"$T/big.body" "$URL/processes/flight/execution" > "$T/big.$i" &
    cpids+=($!)
  done
  wait "${cpids[@]}"
  r1=$(rss_mb)
  "$B/bench/server_bench" "$PORT" wait $((8 * round)) 900 >/dev/null
  r2=$(rss_mb)
  sleep 10
  r3=$(rss_mb)
  printf 'round %d (%s): RSS %s MB at start, %s MB after the submissions, %s MB after the flights, %s MB idle 10 s later (%+.0f %% of the start)\n' \
    $round "$(cat "$T"/big.* | tr ' ' '\n' | grep -c '^201$') x 201" \
    "$r0" "$r1" "$r2" "$r3" "$(calc "100 * ($r3 - $r0) / $r0")"
done
stop >/dev/null

echo "### DELETE to a free worker (--workers 1), each stage"
start "$T/del" 1
L=$(submit "$T/long.body"); wait_status "$L" running
Q=$(submit "$T/example.body")
t0=$(now_ms); curl -s -o /dev/null -X DELETE "$URL/jobs/$Q"
printf 'queued:        %d ms to dismissed (it never runs)\n' $(( $(now_ms) - t0 ))
sleep 1
curl -s -o /dev/null -X DELETE "$URL/jobs/$L"
printf 'flying:        %d ms to a free worker\n' "$(idle_ms)"
S=$(submit "$T/slowbuild.body"); wait_status "$S" running; sleep 2
curl -s -o /dev/null -X DELETE "$URL/jobs/$S"
printf 'model build:   %d ms to a free worker (1,000 table times x 2,000 elements)\n' "$(idle_ms)"
curl -s -o "$T/sync.out" -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$T/long.body" \
  "$URL/processes/flight/execution" > "$T/sync.code" &
cpid=$!
sleep 1.5
W=$(curl -s "$URL/jobs?status=running" | jq -r '.jobs[0].jobID')
curl -s -o /dev/null -X DELETE "$URL/jobs/$W"
printf 'sync waiting:  %d ms to a free worker; the waiting client got %s\n' "$(idle_ms)" "$(wait $cpid; cat "$T/sync.code")"
stop >/dev/null
