#!/usr/bin/env bash
# flexascentd tests: real daemons on free 127.0.0.1 ports, driven by curl.
#   tests/server/run.sh            (BUILD=build by default; make test-server)
# Data-driven cases: tests/server/cases/*.case (see cases/README); the scenarios below cover
# what one request cannot: async/sync runs compared with `flexascent run`, progress,
# cancellation, the full queue, 50 concurrent clients, kill -9 and SIGTERM restarts, a failing
# store.  Every wait is bounded; every daemon started is stopped by the EXIT trap.
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"

DAEMON="$FA_BIN/flexascentd"
CLI="$FA_BIN/flexascent"
for b in "$DAEMON" "$CLI"; do
  [ -x "$b" ] || { fail "binaries" "$b is missing (make first)"; summary; exit 1; }
done
for t in curl jq awk; do
  command -v $t >/dev/null || { fail "tools" "$t is missing"; summary; exit 1; }
done

T=$(mktemp -d "${TMPDIR:-/tmp}/fa-server-test.XXXXXX")
PIDS=()
cleanup() {
  local p
  kill_ours 9 "${PIDS[@]}"   # only those still running as ours (a PID may be reused)
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null; done
  # FA_TEST_KEEP=DIR keeps the daemons' logs and the case files of a failed run there
  if [ "$FAIL" -gt 0 ] && [ -n "${FA_TEST_KEEP:-}" ]; then
    mkdir -p "$FA_TEST_KEEP" && cp -r "$T"/*.log "$T/cases" "$FA_TEST_KEEP"/ 2>/dev/null
  fi
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------
# stop_daemon PID [SIGNAL]: signal (TERM), wait up to 5 s, then kill -9; the exit status is
# left in STOP_RC (not echoed: `wait` must run in this shell, the daemon's parent)
stop_daemon() {
  local pid=$1 sig=${2:-TERM} i
  kill_ours "$sig" "$pid"
  for i in $(seq 1 100); do
    is_ours "$pid" || break
    sleep 0.05
  done
  if is_ours "$pid"; then kill -9 "$pid"; wait "$pid" 2>/dev/null; STOP_RC=137; return; fi
  wait "$pid" 2>/dev/null; STOP_RC=$?
}

# submit URL BODYFILE: async submission; prints the job ID (empty on failure)
submit() {
  curl -s -m 10 -X POST -H 'Content-Type: application/json' -H 'Prefer: respond-async' \
    --data-binary @"$2" "$1/processes/flight/execution" | jq -r '.jobID // empty'
}

job_status() { curl -s -m 5 "$1/jobs/$2" | jq -r '.status // empty'; }

# wait_status URL ID STATUS SECONDS: poll every 50 ms; 0 when reached
wait_status() {
  local url=$1 id=$2 want=$3 secs=$4 i s
  local n=$((secs * 20))
  for i in $(seq 1 "$n"); do
    s=$(job_status "$url" "$id")
    [ "$s" = "$want" ] && return 0
    case "$s" in successful|failed|dismissed) [ "$s" != "$want" ] && return 1 ;; esac
    sleep 0.05
  done
  return 1
}

# normalize FILE: canonical JSON without the wall-clock time
normalize() { jq -S 'del(.summary.solver.wall_seconds)' "$1"; }
same_result() { cmp -s <(normalize "$1") <(normalize "$2"); }

wrap() { jq -c '{inputs: .}' "$1" > "$2"; }

now_ms() { date +%s%3N; }

# idle_since URL T0_MS: the milliseconds from T0 until /health says no worker flies (polled for
# up to ~20 s; empty when it never did).  The checks below bound it at STOP_MS: the flights they
# stop would run for minutes (long: dt_max 2e-5 s; slowbuild: a ~1 minute model build), so a
# stop within 15 s shows the cancel reached them; the measured figure is printed (it is tens of
# ms on an idle machine).  A tighter bound would time the machine's load, not the daemon.
STOP_MS=15000
idle_since() {
  local i
  for i in $(seq 1 400); do
    [ "$(curl -s -m 2 "$1/health" | jq .busy)" = 0 ] && { echo $(( $(now_ms) - $2 )); return; }
    sleep 0.05
  done
}

# ---------------------------------------------------------------------------------------------
# Specs
# ---------------------------------------------------------------------------------------------
mkdir -p "$T/bodies"
"$CLI" example > "$T/example.json" || { fail "example" "flexascent example failed"; summary; exit 1; }
wrap "$T/example.json" "$T/bodies/example"
# short: a few seconds of flight; medium: ~2-4 s of wall time; long: far longer than any test
jq '.integration.t_final = 2' "$T/example.json" > "$T/short.json"
jq '.integration.dt_max = 0.0004' "$T/example.json" > "$T/medium.json"
jq '.integration.dt_max = 0.00002' "$T/example.json" > "$T/long.json"
# fails in flight (the step size falls below dt_min a few seconds after lift-off) and before
# it (thrust below weight)
jq '.integration.dt_min = 0.0009 | .integration.rtol = 1e-13 | .integration.atol = 1e-14' \
  "$T/example.json" > "$T/failing.json"
jq '.vehicle.propulsion.thrust.value |= map(. * 0.2)' "$T/example.json" > "$T/noliftoff.json"
# 900,000 samples without the envelope: ~1 GB of result document (the budget refuses it)
jq '.integration.output_interval = (.integration.t_final / 900000) | .outputs.envelope = false' \
  "$T/example.json" > "$T/huge-result.json"
for s in short medium long failing noliftoff huge-result; do wrap "$T/$s.json" "$T/bodies/$s"; done
# names that are not UTF-8 (a byte 0xff, an overlong '/', an encoded surrogate) and a NUL escape
python3 - "$T/short.json" "$T/bodies" <<'PY'
import json, sys
spec = json.load(open(sys.argv[1]))
spec["name"] = "NAME-HERE"
text = json.dumps({"inputs": spec}).encode()
for name, raw in [("utf8-ff", b"a\xffb"), ("utf8-overlong", b"\xc0\xaf"),
                  ("utf8-surrogate", b"\xed\xa0\x80"), ("nul-escape", b"a\\u0000b")]:
    open(sys.argv[2] + "/" + name, "wb").write(text.replace(b"NAME-HERE", raw))
PY
jq -c '{inputs: ., outputs: {}, response: "document"}' "$T/short.json" > "$T/bodies/short-ogc"
jq -c '{inputs: (.units = "XX" | .vehicle.length = -1 | .integration.rtol = -1 | .bogus = 1)}' \
  "$T/example.json" > "$T/bodies/bad-spec"
# 16 MiB + 1 byte: one past the default limit
{ printf '{"inputs": "'; head -c $((16 * 1024 * 1024 - 13)) /dev/zero | tr '\0' x; printf '"}'; } > "$T/bodies/big"
[ "$(stat -c %s "$T/bodies/big")" -eq $((16 * 1024 * 1024 + 1)) ] || echo "note: big body size $(stat -c %s "$T/bodies/big")"

# campaigns: every kind of bad field at once; more members than the service flies; a directory
"$CLI" campaign example > "$T/campaign-example.json"
jq -c '{inputs: (.members.synthetic.count = 0 | .azimuths = [90, 90] | .base.vehicle.length = -1 | .outputs.worst = 1000)}' \
  "$T/campaign-example.json" > "$T/bodies/campaign-bad"
jq -c '{inputs: (.members.synthetic.count = 100000)}' "$T/campaign-example.json" > "$T/bodies/campaign-too-many"
jq -c '{inputs: (.members = {soundings: {directory: "/tmp"}})}' "$T/campaign-example.json" > "$T/bodies/campaign-directory"

"$CLI" run "$T/example.json" -o "$T/cli-example.json" 2>/dev/null
"$CLI" run "$T/short.json" -o "$T/cli-short.json" 2>/dev/null
"$CLI" run "$T/medium.json" -o "$T/cli-medium.json" 2>/dev/null
check "cli reference runs" test -s "$T/cli-example.json" -a -s "$T/cli-short.json" -a -s "$T/cli-medium.json"

# FA_SERVER_ONLY=campaign: only the campaign scenarios (tests/server/campaign.sh)
if [ "${FA_SERVER_ONLY:-}" = campaign ]; then . "$here/campaign.sh"; summary; exit; fi

# ---------------------------------------------------------------------------------------------
# Daemon A: the main one (2 workers; FA_TEST_WORKERS overrides, tests/server/stress.sh uses 1)
# ---------------------------------------------------------------------------------------------
start_daemon A "$T/a" --workers "${FA_TEST_WORKERS:-2}" || { fail "start A"; summary; exit 1; }
A=${URL_A:-http://127.0.0.1:9}

echo "== example, async"
hdr="$T/async.hdr"
curl -s -D "$hdr" -o "$T/async.json" -X POST -H 'Content-Type: application/json' \
  -H 'Prefer: respond-async' --data-binary @"$T/bodies/example" "$A/processes/flight/execution"
check "async: 201 Created" grep -q '^HTTP/1.1 201' "$hdr"
OK=$(jq -r .jobID "$T/async.json")
check "async: Location /jobs/{id}" grep -qi "^Location: /jobs/$OK" "$hdr"
check_jq "async: status info accepted" "$T/async.json" '.status == "accepted" and .type == "process" and .processID == "flight"'
check_jq "async: status info carries the spec's name" "$T/async.json" ".name == $(jq .name "$T/example.json")"
check "async: polled to successful" wait_status "$A" "$OK" successful 60
curl -s -D "$T/res.hdr" -o "$T/async-result.json" "$A/jobs/$OK/results"
check "async: results are application/json" grep -qi '^Content-Type: application/json' "$T/res.hdr"
check "async: results equal flexascent run (value for value)" same_result "$T/async-result.json" "$T/cli-example.json"

echo "== example, sync"
code=$(curl -s -m 60 -o "$T/sync.json" -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
  --data-binary @"$T/bodies/example" "$A/processes/flight/execution")
check "sync: 200" test "$code" = 200
check "sync: result equals flexascent run" same_result "$T/sync.json" "$T/cli-example.json"
check "sync: went through the queue (a job is listed)" \
  test "$(curl -s "$A/jobs?status=successful" | jq '.jobs | length')" -ge 2

echo "== results as CSV and selections"
curl -s -o "$T/r.csv" "$A/jobs/$OK/results?format=csv"
n=$(jq '.histories.t | length' "$T/cli-example.json")
check "csv: one header row + one row per sample" test "$(wc -l < "$T/r.csv")" -eq $((n + 1))
check "csv: header names t with its unit" grep -q '^t \[s\],' "$T/r.csv"
curl -s -o "$T/r2.csv" "$A/jobs/$OK/results?format=csv&variables=t,altitude&stride=10"
check "csv: variables and stride" test "$(head -1 "$T/r2.csv")" = 't [s],altitude [ft]' -a \
  "$(wc -l < "$T/r2.csv")" -eq $(( (n + 9) / 10 + 1 ))
alt_cli=$(jq '.histories.altitude[10]' "$T/cli-example.json")
alt_csv=$(sed -n 3p "$T/r2.csv" | cut -d, -f2)
# CSV numbers are printed to round-trip: equal to the JSON value to the last digit
check "csv: values equal the JSON result ($alt_csv)" awk -v a="$alt_cli" -v b="$alt_csv" 'BEGIN { d = a - b; if (d < 0) d = -d; m = a < 0 ? -a : a; exit !(d <= 1e-12 * (m > 1 ? m : 1)) }'
curl -s -o "$T/sel.json" "$A/jobs/$OK/results?variables=t,altitude&stride=10"
check_jq "select: only the chosen histories, decimated" "$T/sel.json" \
  "(.histories | keys) == [\"altitude\",\"t\"] and (.histories.t | length) == $(( (n + 9) / 10 ))"

echo "== data-driven cases (daemon A)"
MISSING=$(cat /proc/sys/kernel/random/uuid)
# a rigid job (no modes, no slosh): figures that need modes must be refused for it
"$CLI" example rigid | jq '.integration.t_final = 2' > "$T/rigid.json"
wrap "$T/rigid.json" "$T/bodies/rigid"
RIGID=$(submit "$A" "$T/bodies/rigid")
check "rigid job for the cases: successful" wait_status "$A" "$RIGID" successful 60
run_case() {
  local file=$1 base=$2 name method=GET path="" body="" status="" line key val
  local -a hdrs=() jqs=() hexp=()
  name=$(basename "$(dirname "$file")")/$(basename "$file" .case)
  name=${name#cases/}
  while IFS= read -r line || [ -n "$line" ]; do
    case "$line" in ''|'#'*) continue ;; esac
    key=${line%%:*}; val=${line#*:}; val=${val# }
    val=${val//\{ok\}/$OK}; val=${val//\{rigid\}/${RIGID:-}}; val=${val//\{missing\}/$MISSING}; val=${val//\{token\}/${TOKEN:-}}; val=${val//\{workers\}/${FA_TEST_WORKERS:-2}}; val=${val//\{host\}/${base#http://}}
    case "$key" in
      method) method=$val ;;
      path) path=$val ;;
      header) hdrs+=(-H "$val") ;;
      body) body=$val ;;
      status) status=$val ;;
      jq) jqs+=("$val") ;;
      expect-header) hexp+=("$val") ;;
      *) fail "case $name" "unknown key '$key'"; return ;;
    esac
  done < "$file"
  # each case its own fresh files: a request that gets no answer leaves an empty body, never
  # the previous case's
  local stem="$T/cases/${name//\//_}"
  mkdir -p "$T/cases"
  local out="$stem.out" hdr="$stem.hdr"
  rm -f "$out" "$hdr"; : > "$out"; : > "$hdr"
  local -a data=()
  if [ -n "$body" ]; then
    if [ "${body:0:1}" = @ ]; then data=(--data-binary @"$T/bodies/${body:1}")
    else printf '%s' "$body" > "$stem.body"; data=(--data-binary @"$stem.body"); fi
    # JSON unless the case names its own Content-Type (an empty one: none is sent)
    printf '%s\n' "${hdrs[@]}" | grep -qi '^content-type:' || data+=(-H 'Content-Type: application/json')
  fi
  local code
  code=$(curl -s -m 30 -o "$out" -D "$hdr" -w '%{http_code}' -X "$method" "${hdrs[@]}" "${data[@]}" "$base$path")
  local bad=""
  [ "$code" = "$status" ] || bad="status $code, expected $status; body: $(head -c 300 "$out")"
  local e hname hre
  for e in "${hexp[@]}"; do
    [ -n "$bad" ] && break
    hname=${e%%:*}; hre=${e#*:}; hre=${hre# }
    grep -i "^$hname:" "$hdr" | sed 's/^[^:]*: *//' | tr -d '\r' | grep -Eq "$hre" \
      || bad="header $hname !~ /$hre/ (got: $(grep -i "^$hname:" "$hdr" | tr -d '\r'))"
  done
  for e in "${jqs[@]}"; do
    [ -n "$bad" ] && break
    jq -e "$e" "$out" >/dev/null 2>&1 || bad="jq '$e' is false on $(head -c 300 "$out")"
  done
  if [ -z "$bad" ]; then ok "case $name"; else fail "case $name" "$bad"; fi
}
for f in "$here"/cases/*.case; do run_case "$f" "$A"; done
check "cases: the daemon survived the 413s" curl -s -f -o /dev/null "$A/health"

echo "== progress, result-not-ready, cancellation"
L=$(submit "$A" "$T/bodies/long")
check "long: accepted" test -n "$L"
wait_status "$A" "$L" running 10
code=$(curl -s -o "$T/nr.json" -w '%{http_code}' "$A/jobs/$L/results")
check "result-not-ready while running: 404" test "$code" = 404
check_jq "result-not-ready: type" "$T/nr.json" '.type | endswith("/result-not-ready")'
u1=$(curl -s "$A/jobs/$L" | jq -r '.updated')
sleep 1.1
u2=$(curl -s "$A/jobs/$L" | jq -r '.updated')
check "updated moves at least every second" test "$u1" != "$u2"
p1=""; p2=""
for i in $(seq 1 200); do   # up to 10 s: progress is an integer percentage of t_final
  p=$(curl -s "$A/jobs/$L" | jq '.progress')
  [ -z "$p1" ] && p1=$p
  [ "$p" -gt "$p1" ] && { p2=$p; break; }
  sleep 0.05
done
check "progress follows simulated time ($p1 -> ${p2:-no change in 10 s})" test -n "$p2"
t0=$(now_ms)
code=$(curl -s -o "$T/del.json" -w '%{http_code}' -X DELETE "$A/jobs/$L")
check "DELETE running: 200" test "$code" = 200
check_jq "DELETE running: status dismissed" "$T/del.json" '.status == "dismissed"'
stopped=$(idle_since "$A" "$t0")
check "DELETE running: the flight stops at once (${stopped:-never} ms; bound $STOP_MS)" test -n "$stopped" -a "${stopped:-99999}" -lt "$STOP_MS"
check "DELETE running: status stays dismissed" test "$(job_status "$A" "$L")" = dismissed
code=$(curl -s -o "$T/gone.json" -w '%{http_code}' "$A/jobs/$L/results")
check "results of a dismissed job: 410" test "$code" = 410
code=$(curl -s -o /dev/null -w '%{http_code}' -X DELETE "$A/jobs/$L")
check "DELETE again: 200 (idempotent)" test "$code" = 200

echo "== a failing flight"
F=$(submit "$A" "$T/bodies/failing")
check "failing flight: ends failed" wait_status "$A" "$F" failed 60
check_jq "failing flight: message gives the reason" <(curl -s "$A/jobs/$F") '.message | test("dt_min")'
F2=$(submit "$A" "$T/bodies/noliftoff")
check "no lift-off: ends failed" wait_status "$A" "$F2" failed 60
check_jq "no lift-off: message gives the reason" <(curl -s "$A/jobs/$F2") '.message | test("weight")'
# a flight that fails numerically keeps its partial history (as the CLI writes it)
code=$(curl -s -o "$T/partial.json" -w '%{http_code}' "$A/jobs/$F/results")
check "results of a failed flight: 200 with the partial history" test "$code" = 200
check_jq "partial history: status failed, reason, samples up to the failure" "$T/partial.json" \
  '.summary.status == "failed" and (.summary.reason | test("dt_min")) and (.histories.t | length) > 1 and (.histories.t[-1] < .spec.integration.t_final)'
check_jq "failed flight: status links to the partial results" <(curl -s "$A/jobs/$F") \
  '[.links[].href] | any(endswith("/results"))'
code=$(curl -s -o "$T/nolift.json" -w '%{http_code}' "$A/jobs/$F2/results")
check "results of a job that never flew: 422" test "$code" = 422
check_jq "never flew: problem names the reason" "$T/nolift.json" '.type | endswith("/flight-failed")'
code=$(curl -s -m 60 -o "$T/syncfail.json" -w '%{http_code}' -X POST -H 'Content-Type: application/json' --data-binary @"$T/bodies/failing" "$A/processes/flight/execution")
check "sync failing flight: 422 problem with the reason" test "$code" = 422
check_jq "sync failing flight: problem type" "$T/syncfail.json" '.type | endswith("/flight-failed")'

echo "== 50 concurrent submissions"
mkdir -p "$T/c50"
cpids=()
for i in $(seq 1 50); do
  curl -s -m 30 -o "$T/c50/$i.json" -w '%{http_code}' -X POST -H 'Prefer: respond-async' \
    -H 'Content-Type: application/json' --data-binary @"$T/bodies/short" "$A/processes/flight/execution" > "$T/c50/$i.code" &
  cpids+=($!)
done
wait "${cpids[@]}"   # bounded by curl -m 30
check "50 concurrent: all answered 201" test "$(cat "$T"/c50/*.code | tr -d '\n' | sed 's/201//g')" = ""
ids=$(cat "$T"/c50/*.json | jq -r .jobID | sort -u)
check "50 concurrent: 50 distinct job IDs" test "$(echo "$ids" | grep -c .)" -eq 50
allok=1
for id in $ids; do wait_status "$A" "$id" successful 120 || { allok=0; echo "job $id: $(job_status "$A" "$id")"; }; done
check "50 concurrent: all successful" test $allok = 1
allsame=1
for id in $ids; do
  curl -s -o "$T/c50/r.json" "$A/jobs/$id/results"
  same_result "$T/c50/r.json" "$T/cli-short.json" || { allsame=0; echo "job $id differs"; }
done
check "50 concurrent: every result equals flexascent run" test $allsame = 1

echo "== metrics"
curl -s -o "$T/metrics.txt" "$A/metrics"
check "metrics: jobs by status" grep -q '^flexascent_jobs{status="successful"} [0-9]' "$T/metrics.txt"
check "metrics: queue depth" grep -q '^flexascent_queue_depth [0-9]' "$T/metrics.txt"
check "metrics: duration histogram" grep -q '^flexascent_job_duration_seconds_bucket{le="+Inf"} [0-9]' "$T/metrics.txt"
check "metrics: requests by code" grep -q '^flexascent_http_requests_total{code="201"} [0-9]' "$T/metrics.txt"
check "metrics: TYPE lines" test "$(grep -c '^# TYPE' "$T/metrics.txt")" -ge 5
check "log: one line per request (method path status bytes ms)" \
  grep -Eq 'http GET /jobs/[0-9a-f-]+ 200 [0-9]+ [0-9.]+ms' "$T/A.log"
check "log: job state changes" grep -Eq "job $OK successful" "$T/A.log"
check "log: no MHD complaints" bash -c "! grep -q 'mhd:' '$T/A.log'"

echo "== the write-ahead logs (daemon A, idle after ~60 jobs)"
# the workers checkpoint after every job, the housekeeper empties the logs once idle: the
# stored pages are in the database files, not in an ever-growing log
wal_bytes() { local t=0 f; for f in "$1"/*.db-wal; do [ -f "$f" ] && t=$((t + $(stat -c %s "$f"))); done; echo $t; }
for i in $(seq 1 100); do [ "$(wal_bytes "$T/a")" = 0 ] && break; sleep 0.05; done
check "WAL: both logs emptied when idle ($(wal_bytes "$T/a") bytes left)" test "$(wal_bytes "$T/a")" = 0
check "WAL: the results are in results.db ($(stat -c %s "$T/a/results.db") bytes)" \
  test "$(stat -c %s "$T/a/results.db")" -gt 1000000

stop_daemon "$PID_A"; rc=$STOP_RC
check "daemon A: SIGTERM exits 0" test "$rc" = 0

# ---------------------------------------------------------------------------------------------
echo "== token (daemon B)"
TOKEN=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')
printf '%s\n' "$TOKEN" > "$T/token"
start_daemon B "$T/b" --workers 1 --token-file "$T/token" || fail "start B"
for f in "$here"/cases/token/*.case; do run_case "$f" "$URL_B"; done
code=$(curl -s -o /dev/null -w '%{http_code}' -X POST -H "Authorization: Bearer $TOKEN" \
  -H 'Prefer: respond-async' -H 'Content-Type: application/json' --data-binary @"$T/bodies/short" "$URL_B/processes/flight/execution")
check "token: submission with the token: 201" test "$code" = 201
stop_daemon "$PID_B"

# ---------------------------------------------------------------------------------------------
echo "== full queue and dismissed queued job (daemon C: --workers 1 --queue-max 1)"
start_daemon C "$T/c" --workers 1 --queue-max 1 || fail "start C"
C=${URL_C:-http://127.0.0.1:9}
timeout 5 "$DAEMON" --listen "127.0.0.1:$(free_port)" --data "$T/c" >"$T/second.log" 2>&1
check "a second daemon on the same --data is refused (exit 1)" test $? = 1 -a -n "$(grep 'in use' "$T/second.log")"
L1=$(submit "$C" "$T/bodies/long")
wait_status "$C" "$L1" running 10
Q1=$(submit "$C" "$T/bodies/short")
check "queue: second job queued" test "$(job_status "$C" "$Q1")" = accepted
code=$(curl -s -D "$T/503.hdr" -o "$T/503.json" -w '%{http_code}' -X POST -H 'Prefer: respond-async' \
  -H 'Content-Type: application/json' --data-binary @"$T/bodies/short" "$C/processes/flight/execution")
check "queue full: 503" test "$code" = 503
check "queue full: Retry-After" grep -qi '^Retry-After: [0-9]' "$T/503.hdr"
check_jq "queue full: problem type" "$T/503.json" '.type | endswith("/queue-full")'
code=$(curl -s -m 10 -o /dev/null -w '%{http_code}' -X POST -H 'Content-Type: application/json' --data-binary @"$T/bodies/short" "$C/processes/flight/execution")
check "queue full: a sync request also gets 503" test "$code" = 503
code=$(curl -s -o "$T/dq.json" -w '%{http_code}' -X DELETE "$C/jobs/$Q1")
check "DELETE queued: 200 dismissed" test "$code" = 200 -a "$(jq -r .status "$T/dq.json")" = dismissed
curl -s -o /dev/null -X DELETE "$C/jobs/$L1"
Q2=$(submit "$C" "$T/bodies/short")
check "after the dismissals a new job runs" wait_status "$C" "$Q2" successful 60
check_jq "dismissed queued job never ran (no start time)" <(curl -s "$C/jobs/$Q1") '.status == "dismissed" and (has("started") | not)'
check "dismissed queued job never ran (log)" bash -c "! grep -q 'job $Q1 running' '$T/C.log'"
stop_daemon "$PID_C"

# ---------------------------------------------------------------------------------------------
echo "== kill -9 with jobs queued and running, restart on the same data (daemon D)"
start_daemon D "$T/d" --workers 1 || fail "start D"
E1=$(submit "$URL_D" "$T/bodies/example")
wait_status "$URL_D" "$E1" successful 60
curl -s -o "$T/d-e1-before.json" "$URL_D/jobs/$E1/results"
M1=$(submit "$URL_D" "$T/bodies/medium")
S1=$(submit "$URL_D" "$T/bodies/short"); S2=$(submit "$URL_D" "$T/bodies/short"); S3=$(submit "$URL_D" "$T/bodies/example")
wait_status "$URL_D" "$M1" running 10
check "kill -9: one running, three queued" test "$(job_status "$URL_D" "$M1")" = running -a \
  "$(curl -s "$URL_D/jobs?status=accepted" | jq '.jobs | length')" = 3
kill -9 "$PID_D"; wait "$PID_D" 2>/dev/null
start_daemon D2 "$T/d" --workers 1 || fail "restart D"
check "restart: the requeued jobs are logged" grep -q '4 jobs requeued' "$T/D2.log"
allok=1
for id in $M1 $S1 $S2 $S3; do wait_status "$URL_D2" "$id" successful 120 || { allok=0; echo "$id: $(job_status "$URL_D2" "$id")"; }; done
check "restart: every job ends successful" test $allok = 1
curl -s -o "$T/d-e1-after.json" "$URL_D2/jobs/$E1/results"
check "restart: the earlier result is intact (byte for byte)" cmp -s "$T/d-e1-before.json" "$T/d-e1-after.json"
check_jq "restart: the job keeps its name" <(curl -s "$URL_D2/jobs/$E1") '.name | length > 0'
curl -s -o "$T/d-m1.json" "$URL_D2/jobs/$M1/results"
check "restart: the re-run job's result equals flexascent run" same_result "$T/d-m1.json" "$T/cli-medium.json"
curl -s -o "$T/d-s3.json" "$URL_D2/jobs/$S3/results"
check "restart: the queued example's result equals flexascent run" same_result "$T/d-s3.json" "$T/cli-example.json"

echo "== SIGTERM with a job running (daemon D2), restart"
M2=$(submit "$URL_D2" "$T/bodies/medium")
wait_status "$URL_D2" "$M2" running 10
t0=$(now_ms)
stop_daemon "$PID_D2" TERM; rc=$STOP_RC
el=$(( $(now_ms) - t0 ))
check "SIGTERM: exit status 0" test "$rc" = 0
check "SIGTERM: exits within 5 s ($el ms)" test "$el" -lt 5000
check "SIGTERM: the running job was requeued" grep -q "job $M2 accepted (requeued at shutdown)" "$T/D2.log"
start_daemon D3 "$T/d" --workers 1 || fail "restart D3"
check "SIGTERM: the job runs after the restart" wait_status "$URL_D3" "$M2" successful 60
curl -s -o "$T/d-m2.json" "$URL_D3/jobs/$M2/results"
check "SIGTERM: its result equals flexascent run" same_result "$T/d-m2.json" "$T/cli-medium.json"
echo "== SIGTERM with a sync client waiting"
curl -s -m 20 -o "$T/sync-term.json" -w '%{http_code}' -X POST -H 'Content-Type: application/json' --data-binary @"$T/bodies/long" \
  "$URL_D3/processes/flight/execution" > "$T/sync-term.code" &
cpid=$!
sleep 1
stop_daemon "$PID_D3" TERM; rc=$STOP_RC
wait $cpid
check "SIGTERM: exits 0 with a sync client waiting" test "$rc" = 0
check "SIGTERM: the waiting sync client gets 503" test "$(cat "$T/sync-term.code")" = 503

# ---------------------------------------------------------------------------------------------
echo "== a failing store (daemon E: --store-max-pages)"
# 120 pages of 4 KiB: the schema and a few specs fit, a result (MBs) never does, and
# submissions fail once the specs fill it.
start_daemon E "$T/e" --workers 1 --store-max-pages 120 || fail "start E"
E=${URL_E:-http://127.0.0.1:9}
first=$(submit "$E" "$T/bodies/example")
check "store: a job is accepted while there is room" test -n "$first"
wait_status "$E" "$first" failed 60
check_jq "store: a result that cannot be stored fails the job with the reason" <(curl -s "$E/jobs/$first") \
  '.status == "failed" and (.message | test("store|full"; "i"))'
got=""
for i in $(seq 1 200); do
  code=$(curl -s -o "$T/full.json" -w '%{http_code}' -X POST -H 'Prefer: respond-async' \
    -H 'Content-Type: application/json' --data-binary @"$T/bodies/example" "$E/processes/flight/execution")
  case $code in 201) continue ;; *) got=$code; break ;; esac
done
check "store full: submission answered 5xx ($got)" test "${got:-0}" -ge 500 -a "${got:-0}" -lt 600
check_jq "store full: problem+json names the store" "$T/full.json" '.type | endswith("/store-unavailable")'
check "store full: the daemon keeps serving /health" curl -s -f -o "$T/h.json" "$E/health"
check_jq "store full: /health reports the store" "$T/h.json" '.status == "ok" and .store == "failing"'
check "store full: job status still served" test "$(job_status "$E" "$first")" = failed
check "store full: the daemon is alive" kill -0 "$PID_E"
stop_daemon "$PID_E"; rc=$STOP_RC
check "store full: SIGTERM still exits 0" test "$rc" = 0

# ---------------------------------------------------------------------------------------------
echo "== disk per job, and progress updates that leave the spec alone (daemon G)"
start_daemon G "$T/g" --workers 1 || fail "start G"
G=${URL_G:-http://127.0.0.1:9}
ids=""
for i in 1 2 3 4 5; do ids="$ids $(submit "$G" "$T/bodies/example")"; done
allok=1
for id in $ids; do wait_status "$G" "$id" successful 120 || allok=0; done
check "disk: five example jobs successful" test $allok = 1
for i in $(seq 1 100); do [ "$(wal_bytes "$T/g")" = 0 ] && break; sleep 0.05; done
disk=$(( $(stat -c %s "$T"/g/* | paste -sd+ | bc) ))
# zstd level 1 stores the example's 2.7 MB document in 1.24 MB; the goal is 1.5 MB a job
# with the logs and indexes
check "disk: $((disk / 5)) bytes per finished example job (<= 1.5 MB, WAL and indexes included)" \
  test $((disk / 5)) -le 1500000
# a 1.3 MB spec (a 60,000-level wind table) flown slowly: its progress is written every second
python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
n = 60000
top = s["wind"]["altitude"][-1]
s["wind"] = {"altitude": [top * i / (n - 1) for i in range(n)], "headwind": [20.0 + (i % 7) for i in range(n)]}
s["integration"]["dt_max"] = 0.00002
print(json.dumps({"inputs": s}))' "$T/example.json" > "$T/bodies/bigwind"
BW=$(submit "$G" "$T/bodies/bigwind")
wait_status "$G" "$BW" running 30
w1=$(stat -c %s "$T/g/jobs.db-wal" 2>/dev/null || echo 0)
sleep 3.5
w2=$(stat -c %s "$T/g/jobs.db-wal" 2>/dev/null || echo 0)
check "progress: 3 s of progress updates grew jobs.db-wal by $((w2 - w1)) bytes (< 64 KiB; the spec is $(stat -c %s "$T/bodies/bigwind") bytes)" \
  test $((w2 - w1)) -lt 65536
check_jq "progress: the job is still running" <(curl -s "$G/jobs/$BW") '.status == "running" and .progress >= 0'
curl -s -o /dev/null -X DELETE "$G/jobs/$BW"
t0=$(now_ms)
stop_daemon "$PID_G"; rc=$STOP_RC
check "disk: SIGTERM exits 0 in $(( $(now_ms) - t0 )) ms" test "$rc" = 0

# ---------------------------------------------------------------------------------------------
echo "== memory after 8 concurrent 11 MB submissions (daemon R)"
python3 - "$T/example.json" > "$T/bodies/big11" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
n = 700000
top = s["wind"]["altitude"][-1]
s["wind"] = {"altitude": [round(top * i / (n - 1), 3) for i in range(n)],
             "headwind": [round(20.0 + 10.0 * ((i * 7919) % 1000) / 1000.0, 3) for i in range(n)]}
s["integration"]["t_final"] = 2
print(json.dumps({"inputs": s}, separators=(",", ":")))
PY
# One HTTP thread and a 3 s request deadline: the bodies are only copied on the HTTP thread and
# parsed on the task threads, so all eight arrive in time (parsed on the HTTP thread, one 11 MB
# spec after another, seven of eight were cut off at the deadline).
start_daemon R "$T/r" --workers 2 --http-threads 1 --request-timeout 3 || fail "start R"
R=${URL_R:-http://127.0.0.1:9}
curl -s -o /dev/null "$R/jobs"; sleep 0.5
rss_of() { awk '/VmRSS/{print $2}' "/proc/$1/status"; }
r0=$(rss_of "$PID_R")
cpids=()
for i in $(seq 1 8); do
  curl -s -m 120 -o /dev/null -w '%{http_code}\n' -H 'Prefer: respond-async' -H 'Content-Type: application/json' \
    --data-binary @"$T/bodies/big11" "$R/processes/flight/execution" > "$T/r$i.code" &
  cpids+=($!)
done
wait "${cpids[@]}"
check "memory: 8 concurrent $(( $(stat -c %s "$T/bodies/big11") / 1000000 )) MB submissions accepted by one HTTP thread ($(sort "$T"/r*.code | uniq -c | xargs))" test "$(cat "$T"/r*.code | grep -c '^201$')" = 8
# (each flight builds its model from a 700,000-level wind table on a niced worker: on a loaded
# machine the eight take minutes; the RSS means nothing until they have all ended)
deadline=$(( $(date +%s) + 900 ))
while [ "$(curl -s -m 5 "$R/health" | jq '.jobs.successful')" != 8 ] && [ "$(date +%s)" -lt "$deadline" ]; do sleep 0.2; done
check_jq "memory: the eight jobs ended successful before the RSS is read" <(curl -s "$R/health") '.jobs.successful == 8'
sleep 2
r1=$(rss_of "$PID_R")
# the pages of a freed 11 MB body or spec go back (mmapped): idle RSS returns near the start
# (it stayed ~2.4 x the start, and grew with every round, when they came from the heap)
check "memory: idle RSS $((r1 / 1024)) MB after them, start $((r0 / 1024)) MB (within 30 %)" test $((r1 * 10)) -le $((r0 * 13))
stop_daemon "$PID_R"

# ---------------------------------------------------------------------------------------------
echo "== retention (daemons H: --retain-jobs 2, I: --retain-age 2s, J: --retain-bytes 3M)"
start_daemon H "$T/h" --workers 2 --retain-jobs 2 || fail "start H"
H=${URL_H:-http://127.0.0.1:9}
HL=$(submit "$H" "$T/bodies/long")
wait_status "$H" "$HL" running 10
hs=()
for i in 1 2 3 4; do id=$(submit "$H" "$T/bodies/short"); hs+=("$id"); wait_status "$H" "$id" successful 60; done
gone=""
for i in $(seq 1 100); do
  [ "$(curl -s -o /dev/null -w '%{http_code}' "$H/jobs/${hs[1]}")" = 404 ] && { gone=1; break; }
  sleep 0.05
done
check "retain-jobs: the two oldest finished jobs are removed" test -n "$gone" -a \
  "$(curl -s -o /dev/null -w '%{http_code}' "$H/jobs/${hs[0]}")" = 404
check "retain-jobs: the two newest are kept, with their results" test \
  "$(curl -s -o /dev/null -w '%{http_code}' "$H/jobs/${hs[2]}/results")" = 200 -a \
  "$(curl -s -o /dev/null -w '%{http_code}' "$H/jobs/${hs[3]}/results")" = 200
check "retain-jobs: the running job (the oldest of all) is never removed" test "$(job_status "$H" "$HL")" = running
check "retain-jobs: the removed job's results are gone too" test \
  "$(curl -s -o /dev/null -w '%{http_code}' "$H/jobs/${hs[0]}/results")" = 404
check "retain-jobs: /metrics counts the removals" grep -q '^flexascent_retention_removed_total 2$' <(curl -s "$H/metrics")
curl -s -o /dev/null -X DELETE "$H/jobs/$HL"
stop_daemon "$PID_H"
start_daemon H2 "$T/h" --workers 1 --retain-jobs 2 || fail "restart H"
# the dismissed long job is now the newest finished one: one more goes at start-up
for i in $(seq 1 40); do [ "$(curl -s "$URL_H2/jobs" | jq '.jobs | length')" = 2 ] && break; sleep 0.05; done
check "retain-jobs: after a restart the policy holds (2 jobs: the dismissed one and the newest)" test \
  "$(curl -s "$URL_H2/jobs" | jq -c '[.jobs[].jobID] | sort')" = "$(printf '%s\n' "$HL" "${hs[3]}" | jq -R . | jq -sc 'sort')"
stop_daemon "$PID_H2"

start_daemon I "$T/i" --workers 2 --retain-age 2s || fail "start I"
I=${URL_I:-http://127.0.0.1:9}
IL=$(submit "$I" "$T/bodies/long")
IS=$(submit "$I" "$T/bodies/short")
wait_status "$I" "$IS" successful 60
check "retain-age: a finished job is there at first" test "$(job_status "$I" "$IS")" = successful
gone=""
for i in $(seq 1 160); do   # up to 8 s for a 2 s age (the housekeeper looks every 0.25 s)
  [ "$(curl -s -o /dev/null -w '%{http_code}' "$I/jobs/$IS")" = 404 ] && { gone=1; break; }
  sleep 0.05
done
check "retain-age: removed once older than 2 s" test -n "$gone"
check "retain-age: the running job, older than 2 s, stays" test "$(job_status "$I" "$IL")" = running
curl -s -o /dev/null -X DELETE "$I/jobs/$IL"
stop_daemon "$PID_I"

start_daemon J "$T/j" --workers 1 --retain-bytes 3M || fail "start J"
J=${URL_J:-http://127.0.0.1:9}
js=()
for i in 1 2 3 4; do id=$(submit "$J" "$T/bodies/example"); js+=("$id"); wait_status "$J" "$id" successful 120; done
sleep 0.6
n_kept=$(curl -s "$J/jobs" | jq '.jobs | length')
# 1.24 MB a document: two fit in 3 MiB, three do not
check "retain-bytes: the finished jobs' documents are kept under 3 MiB ($n_kept jobs kept)" test "$n_kept" = 2
check "retain-bytes: the newest are the ones kept" test "$(job_status "$J" "${js[3]}")" = successful -a \
  "$(job_status "$J" "${js[2]}")" = successful -a "$(curl -s -o /dev/null -w '%{http_code}' "$J/jobs/${js[0]}")" = 404
stop_daemon "$PID_J"

# ---------------------------------------------------------------------------------------------
echo "== cross-origin requests allowed by flag (daemon K: --allow-origin, --allow-host)"
start_daemon K "$T/k" --workers 1 --allow-origin http://ui.example:3000 --allow-host flexascent.example || fail "start K"
K=${URL_K:-http://127.0.0.1:9}
curl -s -D "$T/k1.hdr" -o "$T/k1.json" -H 'Origin: http://ui.example:3000' "$K/jobs"
check "cors: an allowed origin is answered" grep -q '^HTTP/1.1 200' "$T/k1.hdr"
check "cors: with Access-Control-Allow-Origin naming it" grep -qi '^Access-Control-Allow-Origin: http://ui.example:3000' "$T/k1.hdr"
code=$(curl -s -D "$T/k2.hdr" -o /dev/null -w '%{http_code}' -X OPTIONS -H 'Origin: http://ui.example:3000' \
  -H 'Access-Control-Request-Method: POST' -H 'Access-Control-Request-Headers: content-type' "$K/processes/flight/execution")
check "cors: the preflight gets 204" test "$code" = 204
check "cors: the preflight allows POST and Content-Type" bash -c \
  "grep -qi '^Access-Control-Allow-Methods:.*POST' '$T/k2.hdr' && grep -qi '^Access-Control-Allow-Headers:.*Content-Type' '$T/k2.hdr'"
code=$(curl -s -o /dev/null -w '%{http_code}' -X OPTIONS -H 'Origin: http://other.example' \
  -H 'Access-Control-Request-Method: POST' "$K/processes/flight/execution")
check "cors: another origin's preflight is refused (403)" test "$code" = 403
check "cors: by default no CORS header at all (daemon A's same-origin answer had none)" \
  bash -c "! grep -qi '^Access-Control' '$T/cases/origin-same.hdr'"
code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Host: flexascent.example:8080' "$K/jobs")
check "allow-host: a name given by the flag is answered" test "$code" = 200
code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Host: flexascent.example.evil:8080' "$K/jobs")
check "allow-host: any other name is not (421)" test "$code" = 421
stop_daemon "$PID_K"

# ---------------------------------------------------------------------------------------------
echo "== slow clients (daemon L: --max-connections 100 --per-ip-connections 50 --request-timeout 3)"
start_daemon L "$T/l" --workers 1 --max-connections 100 --per-ip-connections 50 --request-timeout 3 \
  --body-max 1048576 || fail "start L"
L=${URL_L:-http://127.0.0.1:9}
# 150 connections from 127.0.0.2 trickle one header line a second for 7 s; /health is asked
# from 127.0.0.1 four times a second meanwhile
out=$(timeout 20 python3 "$here/trickle.py" "${L##*:}" 150 7)
echo "trickle: $out"
check_jq "slow clients: every /health probe answered within 2 s" <(echo "$out") '.probes > 10 and .probes_ok == .probes'
check_jq "slow clients: one address holds at most 50 connections" <(echo "$out") '.opened <= 50 and .opened > 0'
check_jq "slow clients: every trickling connection closed at the deadline (3 s; within 6 s)" <(echo "$out") \
  '.closed == .opened and .last_close <= 6'
check "slow clients: counted in /metrics" grep -Eq '^flexascent_slow_clients_total [1-9]' <(curl -s "$L/metrics")
# a chunked body far over --body-max is not read to its end: closed after the limit + 1 MiB
head -c 104857600 /dev/zero > "$T/100m"
curl -s -m 30 -o /dev/null -w '%{size_upload}' -X POST -H 'Content-Type: application/json' \
  -H 'Transfer-Encoding: chunked' --data-binary @"$T/100m" "$L/processes/flight/execution" > "$T/up.txt"
rm -f "$T/100m"
check "chunked 100 MB over a 1 MiB limit: dropped after $(cat "$T/up.txt") bytes (< 8 MB)" test "$(cut -d. -f1 < "$T/up.txt")" -lt 8000000
# a chunk of size 2^64-1 that never comes: closed by the request deadline
out=$(timeout 20 python3 -c '
import socket, sys, time
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])))
s.sendall(b"POST /processes/flight/execution HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\nffffffffffffffff\r\n{\"inputs\":")
t0 = time.monotonic(); s.settimeout(15)
try:
    while s.recv(4096): pass
except OSError: pass
print("%.1f" % (time.monotonic() - t0))' "${L##*:}")
check "a chunk of 2^64-1 bytes that never comes: closed at the deadline ($out s; within 6 s)" \
  awk -v t="$out" 'BEGIN { exit !(t != "" && t <= 6) }'
check "slow clients: the daemon still answers" curl -s -f -m 5 -o /dev/null "$L/health"
stop_daemon "$PID_L"

# ---------------------------------------------------------------------------------------------
echo "== figures while every worker flies; the run-time limit (daemon M: --workers 1 --worker-nice 0 --job-time-max 10)"
# (the worker at the daemon's priority and 10 s: on a loaded machine a niced worker could spend
# a 4 s limit before the long job's first step, and a stop with no step has no history to keep)
start_daemon M "$T/m" --workers 1 --worker-nice 0 --job-time-max 10 || fail "start M"
M=${URL_M:-http://127.0.0.1:9}
MS=$(submit "$M" "$T/bodies/short")
wait_status "$M" "$MS" successful 60
ML=$(submit "$M" "$T/bodies/long")
wait_status "$M" "$ML" running 10
code=$(curl -s -m 20 -o "$T/m.png" -w '%{http_code}' "$M/jobs/$MS/figures/trajectory.png?width=320&height=240")
check "figure: answered while the only worker flies a long job ($code)" test "$code" = 200
check "figure: the long job was still running meanwhile" test "$(job_status "$M" "$ML")" = running
code=$(curl -s -m 20 -o /dev/null -w '%{http_code}' "$M/jobs/$MS/results?format=csv&stride=10")
check "conversion: answered while the only worker flies ($code)" test "$code" = 200
# a job whose model build alone takes about a minute (1,000 table times of a 2,000-element beam)
jq '.vehicle.structure.elements = 2000 | .outputs.envelope = false |
    .vehicle.table_times = [range(0; 1000) | . * 0.15]' "$T/example.json" | jq -c '{inputs: .}' > "$T/bodies/slowbuild"
check "time limit: the long job is stopped and fails" wait_status "$M" "$ML" failed 60
check_jq "time limit: its message names the limit" <(curl -s "$M/jobs/$ML") '.message | test("run-time limit of 10 s")'
code=$(curl -s -o "$T/m-partial.json" -w '%{http_code}' "$M/jobs/$ML/results")
check "time limit: its history up to the stop is kept ($code)" test "$code" = 200
check_jq "time limit: the partial history has samples" "$T/m-partial.json" '(.histories.t | length) > 1'
MB=$(submit "$M" "$T/bodies/slowbuild")
wait_status "$M" "$MB" running 10
sleep 1   # inside the model build (progress 0: no step flown yet)
check_jq "model build: the job is building (progress 0)" <(curl -s "$M/jobs/$MB") '.status == "running" and .progress == 0'
t0=$(now_ms)
curl -s -o /dev/null -X DELETE "$M/jobs/$MB"
stopped=$(idle_since "$M" "$t0")
check "model build: DELETE frees the worker at once (${stopped:-never} ms; bound $STOP_MS)" test -n "$stopped" -a "${stopped:-99999}" -lt "$STOP_MS"
check "model build: the log says where it stopped" grep -q "job $MB flight stopped after dismissal" "$T/M.log"
stop_daemon "$PID_M"

# ---------------------------------------------------------------------------------------------
echo "== winds: POST /winds/qc, wind specs flown"
# ---------------------------------------------------------------------------------------------
. "$here/checks_winds.sh"

# ---------------------------------------------------------------------------------------------
. "$here/campaign.sh"

echo "== Dockerfile packages = deps/build.txt"
check "docker: package lists agree" "$here/check-docker.sh"
sed 's/^ARG RUNTIME_PACKAGES="/&vim /' "$FA_ROOT/docker/Dockerfile" > "$T/Dockerfile.extra"
check "docker: the check refuses a runtime package outside the rule" \
  bash -c "! DOCKERFILE='$T/Dockerfile.extra' '$here/check-docker.sh' >/dev/null"
sed 's|^RUN sh scripts/deps.sh|RUN apt-get update \&\& apt-get install -y vim \&\& sh scripts/deps.sh|' "$FA_ROOT/docker/Dockerfile" > "$T/Dockerfile.vim"
check "docker: the check refuses an extra build package" \
  bash -c "! DOCKERFILE='$T/Dockerfile.vim' '$here/check-docker.sh' >/dev/null"

summary
