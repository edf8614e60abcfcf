# Shared helpers for shell test suites.  Source it; call ok/fail/check; finish with `summary`.
# Each suite prints "FAIL name: detail" for failures and ends with "N passed, N failed".
PASS=0; FAIL=0
BUILD=${BUILD:-build}
FA_ROOT=${FA_ROOT:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}
FA_BIN="$FA_ROOT/$BUILD"
ok()   { PASS=$((PASS + 1)); echo "ok   $1"; }
fail() { FAIL=$((FAIL + 1)); echo "FAIL $1: ${2:-}"; }
# check NAME CMD... : passes when CMD exits 0
check() { local n=$1; shift; if "$@"; then ok "$n"; else fail "$n" "command failed: $*"; fi; }
# check_jq NAME FILE FILTER: FILE holds at least one JSON value and FILTER is true of every one
# (jq 1.6's -e exits 0 on empty input, so a missing document would pass).  FILE may be a
# process substitution: it is read once, into a temporary copy.
check_jq() {
  local f; f=$(mktemp "${TMPDIR:-/tmp}/fa-check.XXXXXX"); cat "$2" > "$f" 2>/dev/null
  if jq -e -s "length > 0 and (map($3) | all)" "$f" >/dev/null 2>&1; then ok "$1"
  elif [ ! -s "$f" ]; then fail "$1" "jq '$3': no input"
  else fail "$1" "jq '$3' is false: $(jq -c "$3" "$f" 2>&1 | head -c 300)"; fi
  rm -f "$f"
}
summary() { echo "$PASS passed, $FAIL failed"; [ "$FAIL" -eq 0 ]; }
# A free TCP port on 127.0.0.1 (the kernel picks it).
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()'; }
# kill_ours SIGNAL PID...: signal each PID that is still a child of this shell.  A process
# that has ended leaves its PID free, and on a busy machine the kernel soon gives it to
# another process (another suite's, a user's): an EXIT trap that signalled every PID it ever
# started killed a concurrent suite that way (tests/server/stress.sh, 5 suites at once).
is_ours() { [ "$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f2)" = "$$" ]; }
kill_ours() {
  local sig=$1 p; shift
  for p in "$@"; do is_ours "$p" && kill "-$sig" "$p" 2>/dev/null; done
  return 0
}
# start_daemon NAME DATA_DIR [flags...]: a daemon ($DAEMON) on a free loopback port, its PID
# appended to PIDS (the caller's EXIT trap stops them); sets PID_<NAME>, URL_<NAME>; log in
# $T/NAME.log
start_daemon() {
  local name=$1 data=$2; shift 2
  local port i
  for i in 1 2 3; do
    port=$(free_port)
    "$DAEMON" --listen "127.0.0.1:$port" --data "$data" "$@" >>"$T/$name.log" 2>&1 &
    local pid=$!
    PIDS+=("$pid")
    local k
    for k in $(seq 1 100); do     # up to 5 s for /health, answered by this daemon (its own
      # "listening" line: another test's daemon may have bound the port between free_port and
      # this one's bind, and this one then exits with "cannot listen")
      if curl -s -m 1 -o /dev/null "http://127.0.0.1:$port/health" &&
         grep -qF "listening on 127.0.0.1:$port;" "$T/$name.log"; then
        printf -v "PID_$name" '%s' "$pid"; printf -v "URL_$name" '%s' "http://127.0.0.1:$port"
        return 0
      fi
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.05
    done
    kill_ours 9 "$pid"; wait "$pid" 2>/dev/null
  done
  echo "daemon $name did not start; log:"; tail -20 "$T/$name.log"
  return 1
}
