#!/usr/bin/env bash
# CLI suite: example -> validate -> run, the structure of the result document (jq), exit codes
# 0/1/2, every problem of a broken spec listed by path, stdin input, a 10^6-level wind table.
# Physics checks on the example's numbers live in tests/cli/checks_*.sh (sourced at the end,
# they see $work, $FA, $res = the example's result document).  Ends with "N passed, N failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"
FA="$FA_BIN/flexascent"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

# expect_rc NAME RC CMD... : passes when CMD exits with RC
expect_rc() {
  local n=$1 want=$2; shift 2
  "$@" >"$work/out" 2>"$work/err"; local rc=$?
  if [ "$rc" -eq "$want" ]; then ok "$n"; else fail "$n" "exit $rc, expected $want: $(head -c 300 "$work/err")"; fi
}
# grep_err NAME PATTERN : the last command's stderr contains PATTERN (fixed string)
grep_err() { if grep -qF -- "$2" "$work/err"; then ok "$1"; else fail "$1" "stderr lacks '$2': $(head -c 300 "$work/err")"; fi; }
# grep_out NAME PATTERN : the last command's stdout contains PATTERN (validate reports there)
grep_out() { if grep -qF -- "$2" "$work/out"; then ok "$1"; else fail "$1" "stdout lacks '$2': $(head -c 300 "$work/out")"; fi; }

[ -x "$FA" ] || { fail "binary" "$FA missing (make first)"; summary; exit 1; }

# ---- usage and exit code 2 ---------------------------------------------------------------
expect_rc "--version" 0 "$FA" --version
check "--version prints the version" grep -qE '^flexascent [0-9]+\.[0-9]+\.[0-9]+' "$work/out"
expect_rc "--help" 0 "$FA" --help
check "--help lists the commands" grep -q 'validate SPEC.json' "$work/out"
expect_rc "no command" 2 "$FA"
expect_rc "unknown command" 2 "$FA" fly
expect_rc "run without a spec" 2 "$FA" run
expect_rc "run with an unknown option" 2 "$FA" run x.json --fast
expect_rc "run with a missing file" 2 "$FA" run "$work/nope.json"
expect_rc "validate with two files" 2 "$FA" validate a b
expect_rc "unknown example" 2 "$FA" example nonesuch
grep_err "unknown example lists the names" "paper"
expect_rc "plot without arguments" 2 "$FA" plot

# ---- example -> validate -> run ----------------------------------------------------------
expect_rc "example" 0 "$FA" example
cp "$work/out" ex.json
check_jq "example is JSON" ex.json 'type == "object"'
expect_rc "example paper" 0 "$FA" example paper
check "example paper is the default" cmp -s "$work/out" ex.json
expect_rc "example rigid" 0 "$FA" example rigid
cp "$work/out" rigid.json
expect_rc "validate example" 0 "$FA" validate ex.json
check "validate prints ok" grep -qx ok "$work/out"
expect_rc "validate rigid" 0 "$FA" validate rigid.json

expect_rc "run example" 0 "$FA" run ex.json -o res.json --csv res.csv
res=res.json
check "no progress on stderr when it is not a terminal" test ! -s "$work/err"
check_jq "result is an object" $res 'type == "object"'
check_jq "status successful" $res '.summary.status == "successful" and (.summary | has("reason") | not)'
check_jq "max_q has value, time, mach, altitude" $res \
  '.summary.max_q | [.value, .time, .mach, .altitude] | all(type == "number")'
check_jq "max_alpha and max_gimbal are peaks" $res \
  '[.summary.max_alpha, .summary.max_gimbal] | all(has("value") and has("time") and has("mach") and has("altitude"))'
check_jq "station peaks, one per outputs.stations" $res \
  '(.summary.stations | length) == (.spec.outputs.stations | length) and (.summary.stations | length) > 0'
check_jq "station peak members" $res \
  '.summary.stations | all(has("station") and has("max") and has("min") and has("time_of_max") and has("time_of_min"))'
check_jq "station peaks name the stations in order" $res \
  '[.summary.stations[].station] == .spec.outputs.stations'
check_jq "solver stats" $res \
  '.summary.solver | (.method | type == "string") and .steps > 0 and (.rejected_steps >= 0) and .rhs_evaluations >= .steps and .wall_seconds > 0'
check_jq "solver method is the spec's" $res '.summary.solver.method == .spec.integration.method'
# the steps land on the wind table's kinks (engine/flight.c wind_levels): a step that straddled
# one was rejected and halved, 1,839 rejections for 8,070 steps of the example (23 %) before
check_jq "rk4-richardson: the steps land on the wind's levels (rejected < 15 % of accepted)" $res \
  '.summary.solver.method == "rk4-richardson" and .summary.solver.rejected_steps < 0.15 * .summary.solver.steps'
# dopri5 with the PI step control of dopri5.f (engine/ode.c): 1,629 of 5,538 (29 %) before
jq '.integration.method = "dopri5"' ex.json > ex-dopri5.json
expect_rc "run: the example with dopri5" 0 "$FA" run ex-dopri5.json -o res-dopri5.json
check_jq "dopri5: PI control and the wind's levels (rejected < 12 % of accepted)" res-dopri5.json \
  '.summary.solver.method == "dopri5" and .summary.solver.rejected_steps < 0.12 * .summary.solver.steps'
check_jq "required histories present" $res \
  '.histories | has("t") and has("altitude") and has("range") and has("velocity") and has("airspeed") and has("mach") and has("dynamic_pressure") and has("density") and has("speed_of_sound") and has("theta") and has("theta_command") and has("gamma") and has("alpha") and has("alpha_wind") and has("delta") and has("wind") and has("mode_q") and has("slosh") and has("bending_moment") and has("shear") and has("bending_moment_md")'
check_jq "every history has a unit and every unit a history" $res '(.units | keys) == (.histories | keys)'
check_jq "units in the spec's system (US)" $res \
  '.units.t == "s" and .units.altitude == "ft" and .units.velocity == "ft/s" and .units.dynamic_pressure == "lbf/ft^2" and .units.bending_moment == "lbf*ft" and .units.shear == "lbf"'
check_jq "angle histories in degrees" $res \
  '[.units.theta, .units.theta_command, .units.gamma, .units.alpha, .units.alpha_wind, .units.delta] | all(. == "deg")'
check_jq "scalar histories all the same length" $res \
  '(.histories.t | length) as $n | [.histories[] | select(.[0] | type != "array") | length] | all(. == $n)'
check_jq "per-mode/tank/station histories the same length" $res \
  '(.histories.t | length) as $n | [.histories[] | select(.[0] | type == "array") | .[] | length] | all(. == $n)'
check_jq "samples every output_interval" $res \
  '(.histories.t[1] - .histories.t[0] - .spec.integration.output_interval | fabs) < 1e-9'
check_jq "samples cover t_final" $res \
  '(.histories.t | length) == ((.spec.integration.t_final / .spec.integration.output_interval) + 1.5 | floor) and .summary.samples == (.histories.t | length)'
check_jq "mode_q: one history per mode" $res '(.histories.mode_q | length) == .spec.vehicle.structure.modes'
check_jq "slosh: one history per sloshing tank" $res \
  '(.histories.slosh | length) == ([.spec.vehicle.tanks[] | select(.slosh)] | length) + (.spec.vehicle.slosh | length)'
check_jq "bending_moment and shear: one per station" $res \
  '(.histories.bending_moment | length) == (.spec.outputs.stations | length) and (.histories.shear | length) == (.spec.outputs.stations | length) and (.histories.bending_moment_md | length) == (.spec.outputs.stations | length)'
# modes as flown: every table time up to the first one past t_final (later ones are never used)
check_jq "modes at every table time flown" $res \
  '.spec.integration.t_final as $tf | .spec.vehicle.table_times as $tt | ([$tt[] | select(. <= $tf)] + [[$tt[] | select(. > $tf)][0] // empty]) as $flown | (.modes.time == $flown) and (.modes.frequency | length) == ($flown | length)'
check_jq "modes: frequency, damping, generalized_mass per mode" $res \
  '.spec.vehicle.structure.modes as $m | [.modes.frequency[], .modes.damping[], .modes.generalized_mass[] | length] | all(. == $m)'
check_jq "mode frequencies positive" $res '[.modes.frequency[][]] | all(. > 0)'
check_jq "mode shapes on the stations" $res \
  '(.modes.stations | length) as $s | [.modes.shapes[][] | length] | all(. == $s)'
check_jq "envelope arrays the same length" $res \
  '.envelope | (.station | length) as $n | $n > 1 and (.max | length) == $n and (.min | length) == $n and (.at_max_q | length) == $n'
check_jq "envelope max >= min" $res '.envelope | [range(0; .station | length) as $i | .max[$i] >= .min[$i]] | all'
check_jq "warnings are path+message" $res '.warnings | type == "array" and all(has("path") and has("message"))'
check_jq "spec echo with defaults" $res \
  '.spec.integration | has("method") and has("rtol") and has("atol") and has("dt_initial") and has("dt_min") and has("dt_max") and has("t_final") and has("output_interval")'
check_jq "spec echo in degrees" $res '.spec.control.delta_max == 8 or (.spec.control.delta_max > 1)'
check_jq "spec_hash is 64 hex digits" $res '.spec_hash | test("^[0-9a-f]{64}$")'
check "csv header" bash -c "head -1 res.csv | grep -q '^t \[s\],altitude \[ft\],'"
check "csv has a row per sample" test "$(($(wc -l <res.csv) - 1))" -eq "$(jq '.histories.t | length' $res)"

# same document on stdout, from stdin, and from the spec echo
strip() { jq -S 'del(.summary.solver.wall_seconds)' "$1"; }
expect_rc "run to stdout" 0 "$FA" run ex.json
cp "$work/out" res_stdout.json
check "stdout result equals -o result" cmp -s <(strip res.json) <(strip res_stdout.json)
"$FA" run - -o res_stdin.json <ex.json 2>"$work/err"
check "run - reads stdin" cmp -s <(strip res.json) <(strip res_stdin.json)
check "validate - reads stdin" bash -c "'$FA' validate - <ex.json | grep -qx ok"
jq .spec $res >echo.json
expect_rc "validate the spec echo" 0 "$FA" validate echo.json
expect_rc "run the spec echo" 0 "$FA" run echo.json -o res_echo.json
check "echo run: same hash" test "$(jq -r .spec_hash res_echo.json)" = "$(jq -r .spec_hash $res)"
check "echo run: same histories" cmp -s <(jq -c .histories res_echo.json) <(jq -c .histories $res)
jq -S . ex.json >reordered.json   # members sorted: a different text, the same spec
expect_rc "run reordered spec" 0 "$FA" run reordered.json -o res_reord.json
check "member order does not change the hash" test "$(jq -r .spec_hash res_reord.json)" = "$(jq -r .spec_hash $res)"

# ---- a broken spec: every problem, each with its path ----------------------------------
jq '.vehicle.length = -3 | .vehicle.tanks[1].radius = "big" | .wind.altitude[37] = 0
    | .vehicle.bogus = 1 | .integration.method = "euler" | del(.control.gain_attitude)
    | .outputs.stations[0] = -5 | .trajectory.pitch_program.kick_duration = 0' ex.json >broken.json
expect_rc "validate broken spec exits 2" 2 "$FA" validate broken.json
for p in "vehicle.length: must be > 0, got -3" "vehicle.tanks[1].radius: must be a number" \
         "wind.altitude[37]: " "vehicle.bogus: unknown member" "integration.method: must be one of" \
         "control.gain_attitude: required" "outputs.stations[0]: " \
         "trajectory.pitch_program.kick_duration: must be > 0"; do
  grep_out "broken spec lists '${p%%:*}'" "$p"
done
check "validate broken spec: one line per problem" test "$(wc -l <"$work/out")" -eq 8
expect_rc "run broken spec exits 2" 2 "$FA" run broken.json -o broken_res.json
grep_err "run lists the problems on stderr" "vehicle.length: must be > 0, got -3"
check "run broken spec: nothing on stdout" test ! -s "$work/out"
check "run broken spec writes no result" test ! -e broken_res.json
printf '{"units": "US", "vehicle": {' >syntax.json
expect_rc "JSON syntax error exits 2" 2 "$FA" validate syntax.json
grep_out "syntax error names the place" "line 1"
echo '{"units":"US"}' | "$FA" validate - >"$work/out" 2>"$work/err"; rc=$?
check "validate - on a broken stdin spec exits 2" test "$rc" -eq 2
grep_out "missing sections reported" "vehicle: required member missing"
jq '.wind = {"csv": "altitude_ft,speed_kt,direction_deg\n0,10,90\n50000,40,270\n", "flight_azimuth": 90}' ex.json >csvwind.json
expect_rc "csv wind validates" 0 "$FA" validate csvwind.json

# ---- the flight fails: exit 1, reason printed, partial result written --------------------
jq '.integration.max_steps = 50' ex.json >fail.json
expect_rc "failed flight exits 1" 1 "$FA" run fail.json -o fail_res.json
grep_err "failed flight prints the reason" "too many steps"
check_jq "failed flight: status failed with a reason" fail_res.json \
  '.summary.status == "failed" and (.summary.reason | length) > 0'
check_jq "failed flight keeps its partial history" fail_res.json \
  '(.histories.t | length) >= 1 and (.histories.t | length) == (.histories.altitude | length)'
jq '.vehicle.propulsion.thrust.value = [1000, 1000]' ex.json >noliftoff.json
expect_rc "no lift-off exits 1" 1 "$FA" run noliftoff.json -o nolift_res.json
grep_err "no lift-off names the thrust" "thrust"

# ---- a wind table of 10^6 levels (file of tens of MB, from stdin too) ---------------------
python3 - ex.json big.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
n = 1000000
s["wind"] = {"altitude": [i * 0.08 for i in range(n)],
             "headwind": [50.0 + 10.0 * ((i % 1000) / 1000.0) for i in range(n)]}
s["integration"]["t_final"] = 5
json.dump(s, open(sys.argv[2], "w"))
PY
expect_rc "validate 10^6-level wind" 0 "$FA" validate big.json
"$FA" run - -o big_res.json <big.json 2>"$work/err"; rc=$?
check "run 10^6-level wind from stdin" test "$rc" -eq 0
check_jq "10^6-level wind echoed" big_res.json '(.spec.wind.altitude | length) == 1000000'
python3 -c "
import json; s = json.load(open('big.json')); s['wind']['altitude'].append(1e9); s['wind']['headwind'].append(0)
json.dump(s, open('toobig.json', 'w'))"
expect_rc "10^6 + 1 levels rejected" 2 "$FA" validate toobig.json
grep_out "too many levels named" "wind.altitude: at most 1000000"

# ---- physics checks by the lead, if present ----------------------------------------------
for f in "$here"/checks_*.sh; do
  [ -f "$f" ] && . "$f"
done
summary
