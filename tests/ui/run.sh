#!/usr/bin/env bash
# Browser tests of the UI (issue 6): a real daemon on a free 127.0.0.1 port with a temporary
# --data dir (and a second one with --token-file), driven by playwright-core through Debian's
# /usr/bin/chromium (never a downloaded browser).  playwright-core is installed into
# tests/ui/node_modules by `npm ci` from the committed package-lock.json when missing.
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
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

need() { command -v "$1" >/dev/null 2>&1 || { fail "prerequisite $1" "$1 not found ($2)"; summary; exit 1; }; }
need node "Debian package nodejs"
need npm "Debian package npm"
[ -x /usr/bin/chromium ] || { fail "prerequisite chromium" "/usr/bin/chromium missing (Debian package chromium)"; summary; exit 1; }
[ -x "$FA_BIN/flexascentd" ] || { fail "prerequisite flexascentd" "$FA_BIN/flexascentd not built"; summary; exit 1; }

if [ ! -f "$here/node_modules/playwright-core/package.json" ]; then
  echo "installing playwright-core (npm ci) into tests/ui/node_modules"
  if ! (cd "$here" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 timeout 300 npm ci --no-audit --no-fund --loglevel=error); then
    fail "npm ci" "could not install playwright-core from the npm registry"; summary; exit 1
  fi
fi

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
  timeout 400 node "$here/ui.test.mjs"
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
[ "$rc" -eq 0 ] || fail "ui driver" "node exited with $rc (timeout or crash)"
grep -h "ASAN\|Sanitizer\|assert" "$tmp"/*.log >/dev/null 2>&1 && fail "daemon logs" "sanitizer or assert output"
summary
