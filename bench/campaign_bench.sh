#!/usr/bin/env bash
# Campaign figures (printed, never asserted): the per-member cost of a campaign of the
# example vehicle (synthetic members: both planes flown, no rigid comparison, no flight kept)
# on 1 and 2 threads, the parallel efficiency, a 1,000-member campaign with its statistics,
# and the start-up of commands that draw nothing (and that they map no renderer library).
# Each for the example campaign's integrator (`flexascent campaign example`: dopri5) and for
# the example flight's (`flexascent example`: the paper's rk4-richardson), the issue's goals
# printed beside them (issue 13: <= 40 ms core per member, >= 90 % efficiency, 1,000 members
# within 30 s wall).
#
# The machine may be loaded by other work: every figure is a median of REPS runs, and the
# headline figures are CPU time (the campaign's own per-thread CPU clock, and user+sys of the
# process), which a loaded machine distorts far less than the wall clock.  The wall-clock
# figures are printed beside them and say so.
#   Usage: bench/campaign_bench.sh [MEMBERS] [REPS] [BIG]   (defaults 40, 3 and 1000)
set -u
BUILD=${BUILD:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
FA="$root/$BUILD/flexascent"
n=${1:-40}
reps=${2:-3}
big=${3:-1000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$FA" example > "$work/paper.json"
camp_method=$("$FA" campaign example | jq -r .base.integration.method)
flight_method=$(jq -r .integration.method "$work/paper.json")
methods="$camp_method"; [ "$flight_method" != "$camp_method" ] && methods="$methods $flight_method"
label() { # METHOD -> whose integrator it is
  local w=""
  [ "$1" = "$camp_method" ] && w="the example campaign's"
  [ "$1" = "$flight_method" ] && w="${w:+$w and }the example flight's (the paper's)"
  echo "$1, $w"
}

# campaign METHOD COUNT -> campaign file with that integrator and member count
campaign() {
  jq --arg m "$1" --argjson n "$2" '.integration.method = $m |
     {name: "bench", base: ., members: {synthetic: {count: $n}}, outputs: {worst: 0, bootstrap: 1000}}' \
     "$work/paper.json" > "$work/c-$1-$2.json"
  echo "$work/c-$1-$2.json"
}
median() { sort -g | awk '{v[NR] = $1} END {if (NR) print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2)}'; }

# fly CAMPAIGN THREADS OUT -> "core_ms_per_member user_sys_ms_per_member wall_s" of one run
fly() {
  /usr/bin/time -f "%U %S %e" -o "$work/time" "$FA" campaign "$1" -j"$2" -o "$3" || return 1
  read -r u s e < "$work/time"
  jq -r --arg u "$u" --arg s "$s" --arg e "$e" \
    '"\(.timing.cpu_ms_per_member) \((($u | tonumber) + ($s | tonumber)) * 1000 / (.members | length)) \($e) \(.timing.wall_seconds)"' "$3"
}

for method in $methods; do
  c=$(campaign $method "$n")
  : > "$work/r1"; : > "$work/r2"
  for r in $(seq "$reps"); do  # interleaved, so a change of load hits both alike
    fly "$c" 1 "$work/j1.json" >> "$work/r1"
    fly "$c" 2 "$work/j2.json" >> "$work/r2"
  done
  c1=$(cut -d' ' -f1 "$work/r1" | median); c2=$(cut -d' ' -f1 "$work/r2" | median)
  p1=$(cut -d' ' -f2 "$work/r1" | median); p2=$(cut -d' ' -f2 "$work/r2" | median)
  w1=$(cut -d' ' -f4 "$work/r1" | median); w2=$(cut -d' ' -f4 "$work/r2" | median)
  steps=$(jq '[.members[].steps] | add / length | round' "$work/j2.json")
  awk -v m="$(label $method)" -v n="$n" -v r="$reps" -v c1="$c1" -v c2="$c2" -v p1="$p1" -v p2="$p2" \
      -v w1="$w1" -v w2="$w2" -v st="$steps" 'BEGIN {
    printf "campaign, example vehicle, %s, %d synthetic members (both planes), median of %d:\n", m, n, r
    printf "  core time per member: %.1f ms on 1 thread, %.1f ms on 2 (process user+sys: %.1f, %.1f ms); goal <= 40 ms: %s\n", c1, c2, p1, p2, (c2 <= 40 ? "met" : "missed")
    printf "  parallel efficiency 1->2 threads: %.0f %% by core time per member (goal >= 90 %%: %s); %.0f %% by wall clock (load-dependent)\n", c1 / c2 * 100, (c1 / c2 >= 0.9 ? "met" : "missed"), w1 / w2 / 2 * 100
    printf "  members/s on this machine by core time, 2 cores: %.1f; mean steps per member %d\n", 2000 / c2, st }'
done

# BIG (1,000) members with the statistics (bootstrap 1000 per station), 2 threads, one run each
for method in $methods; do
  c=$(campaign $method "$big")
  fly "$c" 2 "$work/k.json" > "$work/r" || continue
  read -r core us wall flying < "$work/r"
  awk -v m="$(label $method)" -v big="$big" -v core="$core" -v us="$us" -v wall="$wall" -v fl="$flying" 'BEGIN {
    printf "campaign, %d members (%s), 2 threads: %.1f s wall with statistics and the document (%.1f s flying; load-dependent; goal <= 30 s: %s), %.1f ms core/member; process user+sys %.1f s, so %.1f s on 2 idle cores\n", big, m, wall, fl, (wall <= 30 ? "met" : "missed"), core, us * big / 1000, us * big / 2000 }'
done

# Work-precision of a campaign: the members' peak resultant moments at the stations and
# along the body against a dopri5 rtol 1e-9 reference (6 members), and the cost, per method and
# rtol (atol = rtol / 100, the example's ratio).  What a study may trade: the example asks for
# 1e-6; the figures show what a looser base tolerance would cost in accuracy.
tol_campaign() {  # METHOD RTOL -> result file
  jq --arg m "$1" --argjson r "$2" '.integration.method = $m | .integration.rtol = $r |
     .integration.atol = ($r / 100) |
     {name: "tol", base: ., members: {synthetic: {count: 6}}, outputs: {worst: 0, bootstrap: 10}}' \
     "$work/paper.json" > "$work/tol.json"
  "$FA" campaign "$work/tol.json" -j2 -o "$work/tol-$1-$2.json" && echo "$work/tol-$1-$2.json"
}
ref=$(tol_campaign dopri5 1e-9)
echo "campaign work-precision, 6 members, error against dopri5 rtol 1e-9 (max over members):"
for method in rk4-richardson dopri5; do
  for r in 1e-4 1e-5 1e-6; do
    f=$(tol_campaign $method $r) || continue
    jq -r --slurpfile ref "$ref" --arg m $method --arg r $r '
      [range(0; .members | length) as $i | (.members[$i].peak_moment | to_entries[] |
        (.value - $ref[0].members[$i].peak_moment[.key]) / $ref[0].members[$i].peak_moment[.key] | fabs)] as $e |
      [range(0; .members | length) as $i | ((.members[$i].body_peak.value - $ref[0].members[$i].body_peak.value) /
        $ref[0].members[$i].body_peak.value | fabs)] as $b |
      "  \($m) rtol \($r): peak moment error \($e | max * 1e6 | round / 1e4) % at the stations, \($b | max * 1e6 | round / 1e4) % along the body; \([.members[].steps] | add / length | round) steps, \(.timing.cpu_ms_per_member | . * 10 | round / 10) ms core/member"' "$f"
  done
done

# start-up of commands that draw nothing: CPU per run (perf stat task-clock when perf is
# there, else user+sys of 50 runs), and the libraries each maps (no OSMesa/LLVM/GL)
startup() {
  if command -v perf >/dev/null 2>&1 &&
     perf stat -x, -e task-clock -r 50 -o "$work/ps" "$FA" "$@" >/dev/null 2>&1; then
    awk -F, '/task-clock/ {printf "%.2f ms CPU (perf stat task-clock, mean of 50)", $1}' "$work/ps"
  else
    /usr/bin/time -f "%U %S" -o "$work/t" bash -c 'for i in $(seq 50); do "$@" >/dev/null; done' _ "$FA" "$@"
    awk '{printf "%.2f ms CPU (user+sys of 50 runs / 50)", ($1 + $2) * 20}' "$work/t"
  fi
}
"$FA" wind "$root/tests/fixtures/wind/headwind.csv" > /dev/null 2>&1 && wind_ok=1 || wind_ok=0
# run: a 0.1-s flight of the rigid example (start-up, the spec read and checked, the flight,
# its document); and of the example, which adds the bending modes at two table times (the
# eigen-solves are work, not start-up: printed apart)
"$FA" example rigid | jq '.integration.t_final = 0.1 | .integration.output_interval = 0.1' > "$work/tiny-rigid.json"
jq '.integration.t_final = 0.1 | .integration.output_interval = 0.1' "$work/paper.json" > "$work/tiny.json"
for cmd in "--version" "example" "validate $work/paper.json" "run $work/tiny-rigid.json -o /dev/null" \
           "run $work/tiny.json -o /dev/null" "wind $root/tests/fixtures/wind/headwind.csv"; do
  [ "${cmd%% *}" = wind ] && [ $wind_ok = 0 ] && continue
  what=${cmd%% *}
  case $cmd in
    "run $work/tiny-rigid.json"*) what="run (a 0.1-s rigid flight)" ;;
    "run $work/tiny.json"*)
      what="run (a 0.1-s flight with $(jq .vehicle.structure.modes "$work/tiny.json") bending modes: start-up and the eigen-solves of the table times it spans)" ;;
  esac
  # shellcheck disable=SC2086
  libs=$(LD_DEBUG=libs "$FA" $cmd 2>&1 >/dev/null | grep -c 'calling init:')
  # shellcheck disable=SC2086
  gl=$(LD_DEBUG=libs "$FA" $cmd 2>&1 >/dev/null | grep -ciE 'calling init:.*(osmesa|llvm|gallium|libGL)')
  # shellcheck disable=SC2086
  echo "start-up: flexascent $what: $(startup $cmd); $libs libraries initialised, $gl of them OSMesa/LLVM/GL"
done
exit 0
