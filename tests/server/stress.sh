#!/usr/bin/env bash
# The server suite repeated under load (issue 9, item 4): every repetition runs
# tests/server/run.sh with daemon A at --workers 1 while busy loops keep every CPU busy.  The
# busy loops run at the caller's priority and the suite STRESS_NICE (10) below it, as on a
# shared machine where the tests are niced and other people's work is not.
#   tests/server/stress.sh [REPS (50)] [HOGS (2 per CPU)] [STREAMS (1)]
# STREAMS repetitions run at once (each its own daemons, ports and directories), so the suites
# load each other as well as the busy loops: more contention per repetition, and REPS done in
# less time than REPS one after another.  Not part of `make test` (it takes REPS times the
# suite's time, several times longer under load).  A failed repetition keeps its logs in
# build/stress/rep-N/; the last line is "N passed, N failed" counting repetitions.
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"
reps=${1:-50}
hogs=${2:-$(( $(nproc) * 2 ))}
streams=${3:-1}
out="$FA_ROOT/$BUILD/stress"
rm -rf "$out"; mkdir -p "$out/snap/tests/server" "$out/bin"
# run a snapshot of the suite and the binaries: editing or rebuilding meanwhile changes nothing
# (the whole suite directory: its helpers, trickle.py and the rest, come with it; the rest of
# the tree, which check-docker.sh reads, is linked)
cp "$FA_ROOT/tests/lib.sh" "$out/snap/tests/"
cp -r "$here"/. "$out/snap/tests/server/"
cp "$FA_BIN/flexascent" "$FA_BIN/flexascentd" "$out/bin/" || exit 1
for d in "$FA_ROOT"/* "$FA_ROOT"/.dockerignore; do
  case ${d##*/} in tests|"${BUILD%%/*}") ;; *) ln -sfn "$d" "$out/snap/${d##*/}" ;; esac
done
mkdir -p "$(dirname "$out/snap/$BUILD")"; ln -sfn "$FA_ROOT/$BUILD" "$out/snap/$BUILD"
HOG_PIDS=()
STREAM_PIDS=()
stop_all() {
  local p
  for p in "${STREAM_PIDS[@]}"; do is_ours "$p" && pkill -TERM -P "$p" 2>/dev/null; done
  kill_ours TERM "${STREAM_PIDS[@]}" "${HOG_PIDS[@]}"   # ours only (a PID may be reused)
  for p in "${HOG_PIDS[@]}" "${STREAM_PIDS[@]}"; do wait "$p" 2>/dev/null; done
}
trap stop_all EXIT
trap 'exit 130' INT TERM
for i in $(seq 1 "$hogs"); do
  ( while :; do :; done ) &
  HOG_PIDS+=($!)
done
# rep R: one run of the suite; "R RC SECONDS SUMMARY" in rep-R.result, a line on stdout as it ends
rep() {
  local r=$1 t0 rc line secs
  t0=$(date +%s)
  FA_ROOT="$FA_ROOT" BUILD="$BUILD/stress/bin" FA_TEST_WORKERS=1 FA_TEST_KEEP="$out/rep-$r" \
    nice -n "${STRESS_NICE:-10}" "$out/snap/tests/server/run.sh" > "$out/rep-$r.log" 2>&1
  rc=$?
  line=$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$out/rep-$r.log" | tail -1)
  secs=$(( $(date +%s) - t0 ))
  echo "$r $rc $secs ${line:-no summary}" > "$out/rep-$r.result"
  echo "  repetition $r ended: rc $rc, ${line:-no summary}, $secs s, load $(cut -d' ' -f1 /proc/loadavg)"
  [ "$rc" -eq 0 ] && rm -f "$out/rep-$r.log"
}
echo "stress: $reps repetitions of the server suite ($FA_BIN), daemon A --workers 1, $streams at once, $hogs busy loops on $(nproc) CPUs, the suite at nice +${STRESS_NICE:-10}"
for s in $(seq 1 "$streams"); do
  ( for r in $(seq "$s" "$streams" "$reps"); do rep "$r"; done ) &
  STREAM_PIDS+=($!)
done
for p in "${STREAM_PIDS[@]}"; do wait "$p"; done
STREAM_PIDS=()
for r in $(seq 1 "$reps"); do
  read -r _ rc secs line < "$out/rep-$r.result" 2>/dev/null || { fail "repetition $r" "no result"; continue; }
  if [ "$rc" -eq 0 ]; then
    ok "repetition $r ($line, $secs s)"
  else
    fail "repetition $r" "$line (log: $out/rep-$r.log)"
    grep '^FAIL' "$out/rep-$r.log" | head -5 | sed 's/^/      /'
  fi
done
summary
