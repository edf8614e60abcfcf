#!/usr/bin/env bash
# A soak of flexascentd: CLIENTS clients (50) for MINUTES (10; the issue asks for 60) flying a
# short flight of the example (t_final 10 s), reading results, CSV and figures, with the RSS
# sampled every 10 s and its slope printed (bench/soak.py).  Not part of `make bench` (long).
#   BUILD=build nice bench/soak.sh [MINUTES] [CLIENTS]
# The daemon keeps 2,000 finished jobs (--retain-jobs), so its job index reaches a steady
# size within the warm-up half.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
BUILD=${BUILD:-build}
B="$root/$BUILD"
minutes=${1:-10}; clients=${2:-50}
T=$(mktemp -d "${TMPDIR:-/tmp}/fa-soak.XXXXXX")
DPID=""
cleanup() { [ -n "$DPID" ] && kill -9 "$DPID" 2>/dev/null; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
trap 'exit 130' INT TERM
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()')
"$B/flexascent" example | jq -c '{inputs: (.integration.t_final = 10)}' > "$T/body"
"$B/flexascentd" --listen "127.0.0.1:$PORT" --data "$T/data" --workers 2 --retain-jobs 2000 \
  2>"$T/daemon.log" &
DPID=$!
for i in $(seq 1 100); do curl -s -m 1 -o /dev/null "http://127.0.0.1:$PORT/health" && break; sleep 0.05; done
echo "soak: $clients clients, $minutes min, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $("$B/flexascentd" --version)"
python3 "$here/soak.py" "$PORT" "$DPID" "$clients" $((minutes * 60)) "$T/body" 10
echo "store: $(du -sh "$T/data" | cut -f1); daemon log: $(wc -l < "$T/daemon.log") lines, $(grep -c 'mhd:' "$T/daemon.log") from libmicrohttpd"
t0=$(date +%s%3N); kill -TERM "$DPID"; wait "$DPID"; rc=$?; DPID=""
echo "SIGTERM: exit $rc in $(( $(date +%s%3N) - t0 )) ms"
