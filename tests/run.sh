#!/usr/bin/env bash
# Runs test suites and sums their results.  Usage: tests/run.sh all|unit|cli|campaign|slurm|server|openapi|render|ui
# Unit tests are cmocka binaries (build/tests/test_*); every other suite is a script
# tests/SUITE/run.sh that ends with a line "N passed, N failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
export BUILD=${BUILD:-build}
export FA_ROOT=$(cd "$here/.." && pwd)
suites=${1:-all}
[ "$suites" = all ] && suites="unit cli campaign slurm render server openapi ui"
total_pass=0; total_fail=0
log_dir="$FA_ROOT/$BUILD/test-logs"; mkdir -p "$log_dir"

run_unit() {
  local bin out p f
  for bin in "$FA_ROOT/$BUILD"/tests/test_*; do
    [ -x "$bin" ] || continue
    out="$log_dir/$(basename "$bin").log"
    (cd "$FA_ROOT" && timeout 600 "$bin") >"$out" 2>&1
    local rc=$?
    p=$(grep -Eo '^\[  PASSED  \] [0-9]+' "$out" | awk '{s+=$NF} END {print s+0}')
    f=$(grep -Eo '^\[  FAILED  \] [0-9]+ test' "$out" | awk '{s+=$(NF-1)} END {print s+0}')
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi   # crashed or timed out
    printf '  %-28s %3d passed, %d failed\n' "$(basename "$bin")" "$p" "$f"
    [ "$f" -gt 0 ] && grep -E 'FAILED|ERROR|error|Assert|LEAK' "$out" | head -20 | sed 's/^/      /'
    total_pass=$((total_pass + p)); total_fail=$((total_fail + f))
  done
}

run_script() {
  local suite=$1 script="$here/$1/run.sh" out line p f
  [ -f "$script" ] || { echo "FAIL $suite: no suite $script"; total_fail=$((total_fail + 1)); return; }
  out="$log_dir/$suite.log"
  timeout 1200 bash "$script" >"$out" 2>&1
  local rc=$?
  line=$(grep -E '^([A-Za-z]+: )?[0-9]+ passed, [0-9]+ failed' "$out" | tail -1)
  p=$(echo "$line" | grep -Eo '[0-9]+ passed' | grep -Eo '[0-9]+'); p=${p:-0}
  f=$(echo "$line" | grep -Eo '[0-9]+ failed' | grep -Eo '[0-9]+'); f=${f:-0}
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  printf '  %-28s %3d passed, %d failed\n' "$suite" "$p" "$f"
  [ "$f" -gt 0 ] && grep -E '^(FAIL|not ok)' "$out" | head -20 | sed 's/^/      /'
  total_pass=$((total_pass + p)); total_fail=$((total_fail + f))
}

for s in $suites; do
  echo "== $s"
  if [ "$s" = unit ]; then run_unit; else run_script "$s"; fi
done
echo "logs: $log_dir"
echo "$total_pass passed, $total_fail failed"
[ "$total_fail" -eq 0 ]
