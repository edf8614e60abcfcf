#!/usr/bin/env bash
# Browser tests of the UI (issue 6): a real daemon on a free 127.0.0.1 port with a temporary
# --data dir (and a second one with --token-file), driven by tests/ui/ui_test.py: Debian's
# python3-selenium steering Debian's /usr/bin/chromium through /usr/bin/chromedriver (packages
# python3-selenium, chromium, chromium-driver of deps/test.txt).  Nothing is fetched, no Node.
# Screenshots go to tests/ui/artifacts/ (gitignored).  Ends with "N passed, N failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=../lib.sh
. "$here/../lib.sh"

artifacts="$here/artifacts"
mkdir -p "$artifacts"
tmp=$(mktemp -d /tmp/fa-ui.XXXXXX)
pids=()
cleanup() {
  local p
  kill_ours TERM "${pids[@]}"   # ours only (a PID may be reused)
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Debian's own interpreter, whatever python3 comes first on PATH: python3-selenium lives there
py=/usr/bin/python3
need() { [ -x "$1" ] || { fail "prerequisite $1" "$1 missing (Debian package $2: make deps-test)"; summary; exit 1; }; }
need "$py" python3
need /usr/bin/chromium chromium
need /usr/bin/chromedriver chromium-driver
"$py" -c 'import selenium' 2>/dev/null || { fail "prerequisite selenium" "$py cannot import selenium (Debian package python3-selenium: make deps-test)"; summary; exit 1; }
# chromedriver and selenium talk to each other and to chromium through "localhost"
getent hosts localhost >/dev/null || { fail "prerequisite localhost" "the name localhost does not resolve (no /etc/hosts? a Debian install writes '127.0.0.1 localhost' there)"; summary; exit 1; }
[ -x "$FA_BIN/flexascentd" ] || { fail "prerequisite flexascentd" "$FA_BIN/flexascentd not built"; summary; exit 1; }

token="ui-test-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
printf '%s\n' "$token" >"$tmp/token"
# Started here, not in a $(...) subshell, so that the trap knows their pids.
port1=$(free_port); port2=$(free_port)
"$FA_BIN/flexascentd" --listen "127.0.0.1:$port1" --data "$tmp/open-data" --workers 2 >"$tmp/open.log" 2>&1 &
pids+=($!)
"$FA_BIN/flexascentd" --listen "127.0.0.1:$port2" --data "$tmp/token-data" --workers 2 \
  --token-file "$tmp/token" >"$tmp/token.log" 2>&1 &
pids+=($!)
up() { local i; for i in $(seq 1 100); do curl -fsS "$1/health" >/dev/null 2>&1 && return 0; sleep 0.1; done; return 1; }
url1="http://127.0.0.1:$port1"; url2="http://127.0.0.1:$port2"
if up "$url1" && up "$url2"; then ok "daemons start (open and --token-file)"; else
  fail "daemons start" "$(tail -5 "$tmp"/*.log)"; summary; exit 1; fi

"$FA_BIN/flexascent" example >"$tmp/example.json"

results="$tmp/results.txt"
FA_URL=$url1 FA_TOKEN_URL=$url2 FA_TOKEN=$token FA_ARTIFACTS=$artifacts FA_TMP=$tmp \
  FA_EXAMPLE="$tmp/example.json" FA_RESULTS=$results \
  timeout 420 "$py" -u "$here/ui_test.py"
rc=$?

# The driver writes "ok NAME" / "fail NAME<TAB>DETAIL" lines; count them here.
if [ -f "$results" ]; then
  while IFS=$'\t' read -r kind name detail; do
    case $kind in
      ok) ok "$name" ;;
      fail) fail "$name" "$detail" ;;
    esac
  done <"$results"
fi
[ "$rc" -eq 0 ] || fail "ui driver" "ui_test.py exited with $rc (timeout or crash)"
grep -h "ASAN\|Sanitizer\|assert" "$tmp"/*.log >/dev/null 2>&1 && fail "daemon logs" "sanitizer or assert output"
summary
