# The verdict from the command line (sourced by tests/cli/run.sh; $res is the example's
# result, $FA the CLI): exit 0 for GO or no allowables, 3 for NO-GO, 1 for a failed flight, 2
# for bad allowables (every problem by path); the verdict on stderr and in the document; the
# crosswind of a wind given as speed and direction flies the yaw plane.

check_jq "no allowables: the verdict is not assessed" "$res" \
  '.summary.verdict.assessed == false and .summary.verdict.go == null and .summary.planes == 1'

# spec_with NAME JQ : the example spec (ex.json in $work) changed by JQ into NAME
spec_with() { jq "$2" ex.json >"$1"; }

spec_with generous.json '.allowables = {"line_load": [{"from": 0, "to": 180, "compression": 1e6, "tension": 1e6}],
  "bending_moment": [{"from": 0, "to": 180, "value": 1e9}], "q_alpha": 20000}'
expect_rc "generous allowables: exit 0 (GO)" 0 "$FA" run generous.json -o generous_res.json
grep_err "GO printed on stderr" "verdict: GO (factor of safety 1.4; least margin +"
check_jq "GO in the document, no violation, a controlling station" generous_res.json \
  '.summary.verdict | .assessed and .go and (.violations | length) == 0 and (.controlling.station | type) == "number" and .controlling.margin > 0'
check_jq "margins per station, all >= 0" generous_res.json \
  '[.summary.margins[].margin] | length == 2 and all(. >= 0)'
check_jq "margin history per station (null only where unloaded)" generous_res.json \
  '.histories.margin | length == 2 and (.[1] | map(select(. != null)) | length > 900)'

spec_with impossible.json '.allowables = {"factor_of_safety": 1.25,
  "line_load": [{"from": 30, "to": 90, "compression": 5000}], "gimbal": 2, "q_alpha": 1000}'
expect_rc "impossible allowables: exit 3 (NO-GO)" 3 "$FA" run impossible.json -o impossible_res.json
grep_err "NO-GO printed on stderr" "verdict: NO-GO (factor of safety 1.25"
grep_err "the line-load violation printed with its station range" "line_load_compression at x = "
grep_err "the gimbal violation printed" "  gimbal, pitch plane, t = "
check "the document is written on NO-GO" test -s impossible_res.json
check_jq "NO-GO in the document: the three criteria, negative margins, the station range inside the allowable's" impossible_res.json \
  '.summary.verdict as $v | ($v.go == false) and ([$v.violations[].criterion] | sort) == ["gimbal", "line_load_compression", "q_alpha"]
   and all($v.violations[]; .margin < 0) and
   ($v.violations[] | select(.criterion == "line_load_compression") | .station_from >= 30 and .station_to <= 90 and .unit == "lbf/ft")'
check_jq "the gimbal criterion in degrees against the given 2 deg" impossible_res.json \
  '.summary.verdict.violations[] | select(.criterion == "gimbal") | .allowable == 2 and .applied > 2 and .unit == "deg"'

spec_with failing.json '.integration.max_steps = 50 | .allowables = {"line_load": [{"from": 0, "to": 180, "compression": 1e6}]}'
expect_rc "a failed flight with allowables: exit 1" 1 "$FA" run failing.json -o failing_res.json
check_jq "a failed flight is NO-GO (criterion flight)" failing_res.json \
  '.summary.status == "failed" and .summary.verdict.go == false and ([.summary.verdict.violations[].criterion] | index("flight") != null)'

# bad allowables: every problem reported with its JSON path, exit 2
spec_with bad_allow.json '.allowables = {"factor_of_safety": -1,
  "line_load": [{"from": 50, "to": 40, "compression": 100}, {"from": 0, "to": 200, "tension": 1}, {"from": 0, "to": 10}],
  "bending_moment": [{"from": 0, "to": 10, "value": -5}], "window": {"time": [50, 20]}, "extra": 1}'
expect_rc "bad allowables: exit 2" 2 "$FA" validate bad_allow.json
grep_out "factor of safety path" "allowables.factor_of_safety: must be > 0"
grep_out "from >= to path" "allowables.line_load[0].to: must be > from (50), got 40"
grep_out "range off the vehicle path" "allowables.line_load[1].to: must be on the vehicle"
grep_out "no compression nor tension" "allowables.line_load[2]: needs a compression or a tension allowable"
grep_out "negative moment allowable" "allowables.bending_moment[0].value: must be > 0, got -5"
grep_out "window not increasing" "allowables.window: must satisfy 0 <= from < to, got [50, 20]"
grep_out "unknown member named" "allowables.extra"
spec_with empty_allow.json '.allowables = {}'
expect_rc "empty allowables: exit 2" 2 "$FA" validate empty_allow.json
grep_out "empty allowables named" "allowables: needs at least one member"
spec_with late_window.json '.allowables = {"window": {"time": [10, 500]}}'
expect_rc "a window past t_final: exit 2" 2 "$FA" validate late_window.json
grep_out "window past t_final named" "allowables.window: the time window [10, 500] s must end by t_final (100 s)"

# a wind from 30 deg off the azimuth: the yaw plane flies, crosswind = W sin(30 deg)
spec_with cross.json '.wind = {"altitude": .wind.altitude, "speed": (.wind.headwind | map(fabs)),
  "direction": (.wind.headwind | map(if . >= 0 then 30 else 210 end)), "flight_azimuth": 0}'
expect_rc "crosswind example flies" 0 "$FA" run cross.json -o cross_res.json
check_jq "two planes flown, the crosswind half the wind, beta and the yaw moment nonzero" cross_res.json \
  '.summary.planes == 2 and ([range(0; .histories.t | length) as $i | (.histories.crosswind[$i] - 0.5 * (.histories.wind[$i] / 0.8660254037844387)) | fabs] | max < 1e-9)
   and (.summary.max_beta.value | fabs) > 1 and (.summary.stations_yaw[1].max > 1e6)'
check_jq "the resultant at least each plane's moment" cross_res.json \
  '. as $d | [range(0; $d.histories.t | length) as $i | range(0; 2) as $s |
   ($d.histories.bending_moment_resultant[$s][$i] - ([($d.histories.bending_moment[$s][$i] | fabs), ($d.histories.bending_moment_yaw[$s][$i] | fabs)] | max))] | min >= 0'
spec_with cross_po.json '.wind = {"altitude": .wind.altitude, "speed": (.wind.headwind | map(fabs)),
  "direction": (.wind.headwind | map(if . >= 0 then 30 else 210 end)), "flight_azimuth": 0} | .model.pitch_only = true'
expect_rc "pitch_only flies" 0 "$FA" run cross_po.json -o cross_po_res.json
check_jq "pitch_only: one plane, the yaw histories zero" cross_po_res.json \
  '.summary.planes == 1 and (.histories.psi | map(fabs) | max) == 0 and (.histories.bending_moment_yaw[0] | map(fabs) | max) == 0'
# the yaw plane does not act on the pitch plane; with a moving yaw plane its errors take part
# in the step-size control, so the pitch plane agrees to the integration tolerance (rtol 1e-6:
# measured 1.2e-5 of the peak moment), not bit for bit (that holds at a zero crosswind)
check "pitch_only: the pitch plane as with the yaw plane, to the integration tolerance" \
  python3 -c "
import json, sys
a, b = (json.load(open(f))['histories'] for f in ('cross_res.json', 'cross_po_res.json'))
worst = max(max(abs(x - y) for x, y in zip(a[k][s], b[k][s])) / max(abs(y) for y in b[k][s])
            for k in ('bending_moment',) for s in range(2))
worst = max(worst, max(abs(x - y) for x, y in zip(a['alpha'], b['alpha'])) / max(map(abs, b['alpha'])))
sys.exit(0 if worst < 1e-4 else 1)"
spec_with full_cross.json '.wind = {"altitude": .wind.altitude, "speed": (.wind.headwind | map(fabs)),
  "direction": (.wind.headwind | map(if . >= 0 then 30 else 210 end)), "flight_azimuth": 0} | .model.equations = "full"'
expect_rc "full equations with a crosswind refused" 2 "$FA" validate full_cross.json
grep_out "full equations named" "model.equations: the full equations are the pitch plane's"
