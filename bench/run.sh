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
if [ -x "$BUILD/bench/wind_bench" ]; then  # issue 11: a 10^6-record ESC file, generated
  echo; echo "## wind"; "$BUILD/bench/wind_bench"
  f=$(mktemp); "$BUILD/bench/wind_bench" --write "$f" && [ -x /usr/bin/time ] && /usr/bin/time -f \
    "  flexascent wind on that file (read + JSON of 7 arrays to /dev/null): %e s, peak RSS %M KB" \
    "$BUILD/flexascent" wind "$f" --azimuth 90 >/dev/null; rm -f "$f"
fi
echo; echo "## campaign"; BUILD=$BUILD bash "$here/campaign_bench.sh"
for s in "$here"/server_bench*.sh; do
  [ -f "$s" ] && { echo; echo "## server"; BUILD=$BUILD bash "$s"; }
done
exit 0
