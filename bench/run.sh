#!/usr/bin/env bash
# make bench: every benchmark, figures printed (no assertions; these machines are noisy, so
# each figure is a median of repeated runs where it says so).
set -u
here=$(cd "$(dirname "$0")" && pwd)
BUILD=${BUILD:-build}
root=$(cd "$here/.." && pwd)
cd "$root"
echo "# flexascent benchmarks — $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo; echo "## engine"; "$BUILD/bench/engine_bench" "$@"
if [ -x "$BUILD/bench/render_bench" ]; then echo; echo "## render"; "$BUILD/bench/render_bench"; fi
echo; echo "## campaign"; BUILD=$BUILD bash "$here/campaign_bench.sh"
for s in "$here"/server_bench*.sh; do
  [ -f "$s" ] && { echo; echo "## server"; BUILD=$BUILD bash "$s"; }
done
exit 0
