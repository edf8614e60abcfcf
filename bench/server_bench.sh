#!/usr/bin/env bash
# flexascentd benchmark (figures, not assertions).  Standalone:
#   BUILD=build bench/server_bench.sh [--quick]
#   DAEMON_FLAGS="--worker-nice 0" bench/server_bench.sh    (extra flexascentd flags)
# 1. submission latency (async POST, short flights, keep-alive connections) with 1 and 50
#    concurrent clients: p50/p99 from build/bench/server_bench (goal: p99 < 5 ms at 50);
# 2. throughput: the built-in example through --workers 2, jobs/s from the first submission
#    to the last job successful, against the CLI's single-thread rate (`flexascent run`,
#    back to back) (goal: >= 90 % of 2 x the CLI rate);
# 3. daemon RSS with 1,000 finished jobs (short flights) (goal: < 100 MB).
# The machine is shared: load is printed; the daemon runs on a free 127.0.0.1 port and a
# temporary data directory, both removed at exit.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
BUILD=${BUILD:-build}
B="$root/$BUILD"
QUICK=0; [ "${1:-}" = --quick ] && QUICK=1
for b in flexascentd flexascent bench/server_bench; do
  [ -x "$B/$b" ] || { echo "server_bench: $B/$b missing (make first)"; exit 1; }
done
T=$(mktemp -d "${TMPDIR:-/tmp}/fa-server-bench.XXXXXX")
DPID=""
cleanup() { [ -n "$DPID" ] && kill -9 "$DPID" 2>/dev/null; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()'; }
now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }

start() { # start DATA WORKERS: sets DPID, PORT, URL
  PORT=$(port)
  # shellcheck disable=SC2086
  "$B/flexascentd" --listen "127.0.0.1:$PORT" --data "$1" --workers "$2" --queue-max 100000 \
    ${DAEMON_FLAGS:-} 2>"$T/daemon.log" &
  DPID=$!
  URL="http://127.0.0.1:$PORT"
  local i
  for i in $(seq 1 100); do curl -s -m 1 -o /dev/null "$URL/health" && return 0; sleep 0.05; done
  echo "daemon did not start"; tail "$T/daemon.log"; exit 1
}
stop() { kill -TERM "$DPID"; local i; for i in $(seq 1 100); do kill -0 "$DPID" 2>/dev/null || break; sleep 0.05; done; wait "$DPID" 2>/dev/null; DPID=""; }
# wait_done N SECONDS: until N jobs are finished (successful+failed); prints the time then
wait_done() { "$B/bench/server_bench" "$PORT" wait "$1" "$2" >/dev/null || echo "timeout" >&2; now; }

"$B/flexascent" example > "$T/example.json"
jq -c '{inputs: .}' "$T/example.json" > "$T/example.body"
jq -c '{inputs: (.integration.t_final = 2)}' "$T/example.json" > "$T/short.body"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores; $("$B/flexascentd" --version)${DAEMON_FLAGS:+; flags $DAEMON_FLAGS}"

echo "### submission latency (async POST of a short flight, keep-alive; --workers 2)"
start "$T/lat" 2
curl -s -o /dev/null -X POST -H 'Prefer: respond-async' -H 'Content-Type: application/json' --data-binary @"$T/short.body" "$URL/processes/flight/execution"
n1=400; n50=20; rate=4; [ $QUICK = 1 ] && { n1=100; n50=4; }
echo "1 client:    $("$B/bench/server_bench" "$PORT" 1 $n1 "$T/short.body")"
echo "50 clients:  $("$B/bench/server_bench" "$PORT" 50 $n50 "$T/short.body")"
echo "             (closed loop: 50 requests always in flight, so latency = 50 / rate)"
echo "50 clients:  $("$B/bench/server_bench" "$PORT" 50 $n50 "$T/short.body" - $rate)"
echo "             (open loop: each of 50 clients submits $rate jobs/s, $((50 * rate)) jobs/s in all)"
echo "(the workers fly the submitted jobs meanwhile, on the same $(nproc) cores)"
wait_done $((1 + n1 + 100 * n50)) 300 >/dev/null
stop

echo "### throughput: the example, --workers 2, vs the CLI single-thread rate"
nj=20; [ $QUICK = 1 ] && nj=6
t0=$(now)
# the CLI runs at the workers' nice (19, the daemon's default) so both meet the machine's
# other load on equal terms
for i in $(seq 1 $nj); do nice -n 19 "$B/flexascent" run "$T/example.json" -o "$T/cli.json" 2>/dev/null; done
t1=$(now)
cli_rate=$(calc "$nj / ($t1 - $t0)")
printf 'CLI:     %d flights in %.2f s = %.3f jobs/s (one process each: start, flight, JSON file; nice 19)\n' $nj "$(calc "$t1 - $t0")" "$cli_rate"
start "$T/thr" 2
nd=$((nj * 2))
t0=$(now)
"$B/bench/server_bench" "$PORT" 4 $((nd / 4)) "$T/example.body" >/dev/null
t1=$(wait_done $nd 600)
d_rate=$(calc "$nd / ($t1 - $t0)")
printf 'daemon:  %d jobs in %.2f s = %.3f jobs/s (--workers 2: parse, flight, JSON, SQLite commit)\n' $nd "$(calc "$t1 - $t0")" "$d_rate"
printf 'ratio:   %.1f %% of workers x CLI rate (goal >= 90 %%)\n' "$(calc "100 * $d_rate / (2 * $cli_rate)")"
echo "         results in the store: $(du -sh "$T/thr" | cut -f1)"
stop

echo "### figure endpoint latency (the example, 1200x800, --workers 2, idle daemon)"
start "$T/fig" 2
fid=$(curl -s -H 'Prefer: respond-async' -H 'Content-Type: application/json' --data-binary @"$T/example.body" "$URL/processes/flight/execution" | jq -r .jobID)
for i in $(seq 1 200); do [ "$(curl -s "$URL/jobs/$fid" | jq -r .status)" = successful ] && break; sleep 0.05; done
for f in trajectory deformed bending; do
  first=$(curl -s -o /dev/null -w '%{time_total}' "$URL/jobs/$fid/figures/$f.png?width=1200&height=800")
  cached=$(curl -s -o /dev/null -w '%{time_total}' "$URL/jobs/$fid/figures/$f.png?width=1200&height=800")
  printf '%-18s first %.1f ms (load result, render on a worker), cached %.2f ms\n' "$f" \
    "$(calc "$first * 1000")" "$(calc "$cached * 1000")"
done
t_other=$(curl -s -o /dev/null -w '%{time_total}' "$URL/jobs/$fid/figures/deformed.png?width=1200&height=800&time=50")
printf '%-18s another time, result already loaded: %.1f ms\n' "deformed t=50" "$(calc "$t_other * 1000")"
stop

echo "### RSS with 1,000 finished jobs (short flights)"
start "$T/rss" 2
rss0=$(awk '/VmRSS/{print $2}' /proc/$DPID/status)
"$B/bench/server_bench" "$PORT" 10 100 "$T/short.body" "$T/ids" >/dev/null
wait_done 1000 600 >/dev/null
for id in $(head -20 "$T/ids"); do curl -s -o /dev/null "$URL/jobs/$id/results"; done
curl -s -o /dev/null "$URL/jobs?limit=1000"
rss=$(awk '/VmRSS/{print $2}' /proc/$DPID/status); hwm=$(awk '/VmHWM/{print $2}' /proc/$DPID/status)
anon=$(awk '/^Rss:/{r=$2} /^Anonymous:/{a=$2} END{print a}' /proc/$DPID/smaps_rollup 2>/dev/null)
printf 'RSS: %.1f MB at start, %.1f MB with %s finished jobs (peak %.1f MB; goal < 100 MB)\n' \
  "$(calc "$rss0/1024")" "$(calc "$rss/1024")" \
  "$(curl -s "$URL/health" | jq '.jobs.successful')" "$(calc "$hwm/1024")"
[ -n "$anon" ] && printf '     of which anonymous (heap, stacks) %.1f MB; the rest are mapped library pages (OSMesa/LLVM)\n' "$(calc "$anon/1024")"
stop
