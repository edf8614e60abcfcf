#!/usr/bin/env bash
# Campaign figures (printed, never asserted): the per-member cost of a campaign of the
# example vehicle (synthetic members, no rigid comparison, no flight kept) on 1 and 2 threads,
# the parallel efficiency, a 1,000-member campaign with its statistics, and the start-up time
# of commands that draw nothing.  Usage: bench/campaign_bench.sh [MEMBERS] (default 40).
set -u
BUILD=${BUILD:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
FA="$root/$BUILD/flexascent"
n=${1:-40}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$FA" example > "$work/paper.json"
now() { date +%s.%N; }

# campaign METHOD COUNT -> campaign file with that integrator and member count
campaign() {
  jq --arg m "$1" --argjson n "$2" '.integration.method = $m |
     {name: "bench", base: ., members: {synthetic: {count: $n}}, outputs: {worst: 0, bootstrap: 1000}}' \
     "$work/paper.json" > "$work/c-$1-$2.json"
  echo "$work/c-$1-$2.json"
}
for method in rk4-richardson dopri5; do
  c=$(campaign $method "$n")
  "$FA" campaign "$c" -j1 -o "$work/j1.json"
  "$FA" campaign "$c" -j2 -o "$work/j2.json"
  jq -n -r --arg m $method --argjson n "$n" --slurpfile a "$work/j1.json" --slurpfile b "$work/j2.json" '
    ($a[0].timing) as $t1 | ($b[0].timing) as $t2 |
    "campaign, example vehicle, \($m), \($n) synthetic members: 1 thread \($t1.cpu_ms_per_member | . * 10 | round / 10) ms core/member, \($t1.members_per_second | . * 10 | round / 10) members/s; 2 threads \($t2.cpu_ms_per_member | . * 10 | round / 10) ms core/member, \($t2.members_per_second | . * 10 | round / 10) members/s; parallel efficiency 1->2 threads \(($t1.wall_seconds / $t2.wall_seconds / 2 * 100) | round) % by wall clock (load-dependent), \(($t1.cpu_ms_per_member / $t2.cpu_ms_per_member * 100) | round) % by core time per member; mean steps \([$b[0].members[].steps] | add / length | round)"'
done

# 1,000 members with the statistics (bootstrap 1000 per station), 2 threads, wall clock
for method in rk4-richardson dopri5; do
  c=$(campaign $method 1000)
  t0=$(now)
  "$FA" campaign "$c" -j2 -o "$work/k.json"
  t1=$(now)
  jq -r --arg w "$(echo "$t1 - $t0" | bc)" --arg m $method '
    "campaign, 1,000 members (\($m)), 2 threads: \($w | tonumber | . * 10 | round / 10) s wall with statistics and the document (\(.timing.wall_seconds | . * 10 | round / 10) s flying), \(.timing.cpu_ms_per_member | . * 10 | round / 10) ms core/member"' "$work/k.json"
done

# start-up of commands that draw nothing (50 runs each; the mean)
for cmd in "--version" "validate $work/paper.json"; do
  t0=$(now)
  for i in $(seq 50); do "$FA" $cmd >/dev/null; done
  t1=$(now)
  echo "start-up: flexascent ${cmd%% *}: $(echo "($t1 - $t0) * 1000 / 50" | bc -l | xargs printf '%.1f') ms per run (mean of 50)"
done
exit 0
