#!/usr/bin/env bash
# The OpenAPI document (GET /api) against the daemon's real answers, and a real OGC client.
#   tests/openapi/run.sh            (BUILD=build by default; make test-openapi)
# conform.py: every documented operation probed (success and error answers validated against
# the document's schemas with python3-jsonschema), the reverse (405 and 404 for what the
# document does not list; the token exactly where its security says), the document's
# structure, and the job spec's schema against `flexascent validate`.  owslib_client.py:
# Debian's OWSLib with its default headers.  Four daemons on free loopback ports (the main
# one, one with a token, one with a queue of one, one with a run-time limit of 1 s), stopped by PID at the end.  Debian's
# /usr/bin/python3 runs the scripts (python3-jsonschema and python3-owslib live there).
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"

DAEMON="$FA_BIN/flexascentd"
CLI="$FA_BIN/flexascent"
PY=/usr/bin/python3
for b in "$DAEMON" "$CLI"; do
  [ -x "$b" ] || { fail "binaries" "$b is missing (make first)"; summary; exit 1; }
done
[ -f /usr/share/openapi-specification/schemas/v3.0/schema.json ] || { fail "openapi-specification" "the OpenAPI 3.0 schema is missing (sh scripts/deps.sh test)"; summary; exit 1; }
for m in jsonschema owslib; do
  "$PY" -c "import $m" 2>/dev/null || { fail "python3-$m" "not importable by $PY (sh scripts/deps.sh test)"; summary; exit 1; }
done

T=$(mktemp -d "${TMPDIR:-/tmp}/fa-openapi-test.XXXXXX")
PIDS=()
cleanup() {
  local p
  kill_ours TERM "${PIDS[@]}"   # only those still running as ours (a PID may be reused)
  for p in "${PIDS[@]}"; do
    for _ in $(seq 1 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.05; done
    kill_ours 9 "$p"; wait "$p" 2>/dev/null
  done
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# run_py NAME SCRIPT ARGS...: the script's "ok"/"FAIL" lines become this suite's results
run_py() {
  local name=$1 line rc; shift
  timeout 600 "$PY" "$@" > "$T/$name.out" 2>&1
  rc=$?
  while IFS= read -r line; do
    case "$line" in
      "ok   "*) ok "${line#ok   }" ;;
      "FAIL "*) n=${line#FAIL }; fail "${n%%: *}" "${n#*: }" ;;
      *) echo "$line" ;;
    esac
  done < "$T/$name.out"
  [ "$rc" -eq 0 ] || grep -q '^FAIL ' "$T/$name.out" || fail "$name" "exit status $rc"
}

echo secret-token-for-openapi > "$T/token"
start_daemon A "$T/a" --workers 2 --body-max 1048576 || { fail "start A"; summary; exit 1; }
start_daemon B "$T/b" --token-file "$T/token" --workers 1 || { fail "start B"; summary; exit 1; }
start_daemon Q "$T/q" --workers 1 --queue-max 1 || { fail "start Q"; summary; exit 1; }
start_daemon L "$T/l" --workers 1 --job-time-max 1 || { fail "start L"; summary; exit 1; }

echo "== the daemon against its OpenAPI document"
QUEUE_URL=$URL_Q LIMIT_URL=$URL_L run_py conform "$here/conform.py" "$URL_A" "$URL_B" secret-token-for-openapi "$CLI" "$T" "$FA_ROOT"
echo "== OWSLib (python3-owslib) with its default headers"
run_py owslib "$here/owslib_client.py" "$URL_A" "$URL_B" secret-token-for-openapi

summary
