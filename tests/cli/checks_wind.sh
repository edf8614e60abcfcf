# `flexascent wind` on the fixtures of tests/fixtures/wind (sourced by tests/cli/run.sh; uses
# its $work, $FA, expect_rc, grep_err, check_jq).  The JSON members of issue 11, exit codes
# 0/1/2, selection in multi-sounding files, units, the components against W cos/sin(dir - A).
W="$FA_ROOT/tests/fixtures/wind"

expect_rc "wind --help" 0 "$FA" wind --help
check "wind --help lists the options" grep -q -- '--azimuth DEG' "$work/out"
expect_rc "wind without a file" 2 "$FA" wind
expect_rc "wind with an unknown option" 2 "$FA" wind "$W/uwyo_oun.txt" --fast 1
expect_rc "wind with a missing file" 2 "$FA" wind "$work/none.txt"
expect_rc "wind --units bad" 2 "$FA" wind "$W/uwyo_oun.txt" --units metric
grep_err "wind --units names the rule" "units must be SI or US"
expect_rc "wind with three bad options" 2 "$FA" wind "$W/uwyo_oun.txt" --azimuth east --units metric --above refuse
check "wind: every bad option named, one line each, in order" bash -c \
  "grep -c '^flexascent wind: --' '$work/err' | grep -qx 3 && grep -n '' '$work/err' | grep -q '^1:.*--azimuth' && grep -n '' '$work/err' | grep -q '^2:.*--units' && grep -n '' '$work/err' | grep -q '^3:.*--above: needs max_altitude'"

# UWyo plain: the QC members and the drops in the file's units
expect_rc "wind uwyo" 0 "$FA" wind "$W/uwyo_oun.txt" --azimuth 90
cp "$work/out" uwyo.json
check_jq "wind uwyo: format, counts" uwyo.json '.format == "uwyo" and .levels_read == 32 and .levels_used == 29'
check_jq "wind uwyo: every member of issue 11" uwyo.json \
  'has("format") and has("levels_read") and has("levels_used") and has("dropped") and has("gaps") and has("bottom") and has("top") and has("station_elevation") and has("altitude") and has("headwind") and has("crosswind") and has("u") and has("v") and has("speed") and has("direction")'
check_jq "wind uwyo: dropped are line + reason" uwyo.json \
  '.dropped | length == 3 and all(has("line") and has("reason"))'
check_jq "wind uwyo: 21330 m after 21336 m, in metres" uwyo.json \
  '.dropped[2] == {"line": 36, "code": "order", "reason": "height out of order: 21330 m follows 21336 m (line 35)"}'
check_jq "wind uwyo: arrays of one length" uwyo.json \
  '(.altitude | length) as $n | $n == .levels_used and ([.u, .v, .speed, .direction, .headwind, .crosswind] | all(length == $n))'
check_jq "wind uwyo: headwind = W cos(dir - 90), crosswind = W sin(dir - 90)" uwyo.json \
  '[range(0; .altitude | length) as $i | (.speed[$i] * ((.direction[$i] - 90) * 3.141592653589793 / 180 | cos) - .headwind[$i] | fabs) < 1e-6 and (.speed[$i] * ((.direction[$i] - 90) * 3.141592653589793 / 180 | sin) - .crosswind[$i] | fabs) < 1e-6] | all'
check_jq "wind uwyo: geometric altitude from 9500 gpm" uwyo.json \
  '(.altitude | map(select(. > 9500 and . < 9530)) | .[0]) - 9514.2187 | fabs < 1e-3'
# numbers are printed with 10 significant digits: 1e-4 m at 24 km
check_jq "wind uwyo: gaps with bottom, top, size" uwyo.json \
  '.gaps | length == 8 and all(.size > 1000 and (.top - .bottom - .size | fabs) < 1e-4)'
check_jq "wind uwyo: station from the surface row" uwyo.json \
  '.station_elevation == 357 and .station_elevation_source == "surface" and (.bottom - 357.02 | fabs) < 0.01'
check_jq "wind uwyo: statistics with altitudes" uwyo.json \
  '.stats | (.peak_speed.value > 56 and .peak_speed.value < 57) and (.shear_1km.altitude | type == "number") and has("shear_100m") and has("peak_crosswind")'

# US units: ft and ft/s
expect_rc "wind uwyo --units US" 0 "$FA" wind "$W/uwyo_oun.txt" --azimuth 90 --units US
cp "$work/out" uwyo_us.json
check_jq "wind --units US: ft and ft/s" uwyo_us.json '.units == {"altitude": "ft", "speed": "ft/s", "direction": "deg"}'
check "wind --units US: altitudes and headwinds converted exactly" python3 - uwyo.json uwyo_us.json <<'PY'
import json, sys
si, us = (json.load(open(f)) for f in sys.argv[1:3])
ok = all(abs(a / 0.3048 - b) < 1e-6 * max(1, abs(b)) for a, b in zip(si["altitude"], us["altitude"]))
ok &= all(abs(a / 0.3048 - b) < 1e-6 * max(1, abs(b)) for a, b in zip(si["headwind"], us["headwind"]))
ok &= abs(si["gaps"][0]["size"] / 0.3048 - us["gaps"][0]["size"]) < 1e-6
sys.exit(0 if ok else 1)
PY

# no azimuth: no components, said on stderr
expect_rc "wind without --azimuth" 0 "$FA" wind "$W/uwyo_oun.txt"
grep_err "wind without --azimuth says so" "no azimuth"
check_jq "wind without --azimuth: null components" "$work/out" '.headwind == null and .crosswind == null and .azimuth == null'

# HTML with two soundings: ambiguity, selection, the station block
expect_rc "wind uwyo html: two soundings" 2 "$FA" wind "$W/uwyo_oun.html"
grep_err "wind ambiguity lists the soundings" "2011-05-23 00Z"
expect_rc "wind uwyo html --date --hour" 0 "$FA" wind "$W/uwyo_oun.html" --date 2011-05-23 --hour 0
check_jq "wind uwyo html: the station block" "$work/out" \
  '.time == "2011-05-23T00:00Z" and .station_elevation == 357 and .station_elevation_source == "header" and .latitude == 35.18'
expect_rc "wind --heights agl refused for uwyo" 2 "$FA" wind "$W/uwyo_oun.txt" --heights agl --station-elevation 357
grep_err "wind agl names the rule" "above ground applies to csv only"

# ESC: concatenated soundings, QC codes, coverage
expect_rc "wind esc --index 1" 0 "$FA" wind "$W/esc_two.cls" --index 1 --azimuth 45
check_jq "wind esc: QC 99 everywhere counted as unchecked" "$work/out" '.unchecked == .levels_used and .format == "esc"'
check_jq "wind esc: the mandatory level and the dip dropped" "$work/out" \
  '[.dropped[] | select(.code == "order") | .reason] | length == 2 and (.[0] | test("1496 m follows 1502 m")) and (.[1] | test("3044.4 m follows 3049.5 m"))'
check_jq "wind esc: markers never flown" "$work/out" '(.speed | max) < 150 and ([.dropped[] | select(.code == "missing")] | length == 2)'
check_jq "wind esc: the calm surface record noted" "$work/out" '.notes | length == 1 and (.[0].text | test("calm"))'
expect_rc "wind esc 00Z: refused above its top" 1 "$FA" wind "$W/esc_two.cls" --date 2011-05-23 --hour 0 --max-altitude 20000 --above refuse
check_jq "wind esc refused: coverage says so" "$work/out" \
  '.usable == false and .coverage.refused and .coverage.above_top == 17422 and .coverage.above == "refuse"'
grep_err "wind refused on stderr" "refused"
expect_rc "wind esc 00Z: extended with nasa" 0 "$FA" wind "$W/esc_two.cls" --index 2 --max-altitude 20000 --above nasa --azimuth 90
check_jq "wind esc extended: named, from the measured top" "$work/out" \
  '.extended_with == "nasa" and .extended_from == 2578 and .top == 30000 and .coverage.above == "extend"'
expect_rc "wind esc 00Z: held" 0 "$FA" wind "$W/esc_two.cls" --index 2 --launch-altitude 0 --max-altitude 3000
check_jq "wind esc held: below and above" "$work/out" \
  '.coverage.held_below == 3 and .coverage.above_top == 422 and (.coverage.message | test("held above"))'

# SHARPpy and IGRA
expect_rc "wind sharppy" 0 "$FA" wind "$W/spc_bna.txt" --azimuth 0
check_jq "wind sharppy: the 3.3 km gap" "$work/out" '[.gaps[] | select(.size > 3300)] | length == 1'
expect_rc "wind igra: four soundings" 2 "$FA" wind "$W/igra_usm00072357.txt"
expect_rc "wind igra --list" 0 "$FA" wind "$W/igra_usm00072357.txt" --list
check_jq "wind igra --list: four, with times" "$work/out" '.soundings | length == 4 and .[3].time == "2011-06-01T12:01Z"'
expect_rc "wind igra --list --month 5 --hour 12" 0 "$FA" wind "$W/igra_usm00072357.txt" --list --month 5 --hour 12
check_jq "wind igra filters" "$work/out" '[.soundings[].index] == [1, 3]'
expect_rc "wind igra --date --hour" 0 "$FA" wind "$W/igra_usm00072357.txt" --date 2011-05-22 --hour 12 --azimuth 270
check_jq "wind igra: columns, -8888, surface" "$work/out" \
  '.levels_used == 13 and (.dropped | map(.reason) | index("QC flag bad: WDIR -8888 (removed by quality assurance)")) != null and .station_elevation == 357'
expect_rc "wind igra: no such date" 2 "$FA" wind "$W/igra_usm00072357.txt" --date 2012-01-01 --hour 0
grep_err "wind igra: no match names what the file holds" "no sounding matches"

# csv: spreadsheets, stdin, headerless, too few levels
expect_rc "wind spreadsheet csv" 0 "$FA" wind "$W/spreadsheet.csv" --azimuth 90
check_jq "wind csv: BOM, semicolons, decimal commas" "$work/out" \
  '.format == "csv" and .levels_used == 5 and (.speed[0] - 5.5 * 1852 / 3600 | fabs) < 1e-9 and .file_units.speed == "kt"'
"$FA" wind - --azimuth 90 <"$W/components.csv" >"$work/out" 2>"$work/err"; rc=$?
check "wind - reads stdin" test "$rc" -eq 0
check_jq "wind csv: hex refused" "$work/out" '.dropped[0].reason == "unreadable value: u \"0x10\" is not a number"'
expect_rc "wind headerless csv" 2 "$FA" wind "$W/headerless.csv"
expect_rc "wind headerless csv --columns" 0 "$FA" wind "$W/headerless.csv" --columns altitude_m,speed_mps,direction_deg
expect_rc "wind headwind csv in US" 0 "$FA" wind "$W/headwind.csv" --units US
check_jq "wind headwind csv: in-plane, as given" "$work/out" '.in_plane_only and .headwind == [10, 60, 150, 20] and (.crosswind | all(. == 0))'
printf 'altitude_m,speed_mps,direction_deg\n0,1,0\n0,2,0\n' >one.csv
expect_rc "wind: one usable level exits 1" 1 "$FA" wind one.csv --azimuth 0
check_jq "wind: unusable profile still reports" "$work/out" '.usable == false and .levels_used == 1 and .dropped[0].code == "duplicate"'
printf 'altitude_m,speed_mps,direction_deg\n-5,1,0\n0,2,0\n100,3,0\n' >agl.csv
expect_rc "wind csv --heights agl" 0 "$FA" wind agl.csv --heights agl --station-elevation 30.48m
check_jq "wind agl: shifted by the elevation, below ground dropped" "$work/out" \
  '.altitude == [30.48, 130.48] and .dropped[0].code == "below_ground" and .file_units.heights == "agl"'
expect_rc "wind --station-elevation in ft" 0 "$FA" wind agl.csv --heights agl --station-elevation 100ft
check_jq "wind station elevation from ft" "$work/out" '.station_elevation == 30.48'

# run --wind: the example flown through a file without editing the spec (ex.json from run.sh)
expect_rc "run --wind uwyo needs --azimuth" 2 "$FA" run ex.json --wind "$W/uwyo_oun.html" --date 2011-05-22 --hour 12
grep_err "run --wind: no silent azimuth" "wind.flight_azimuth: required member missing"
expect_rc "run --wind uwyo: two soundings, none selected" 2 "$FA" run ex.json --wind "$W/uwyo_oun.html" --azimuth 0
grep_err "run --wind: the soundings listed, at wind.sounding" "wind.sounding: the file holds 2 soundings"
expect_rc "run --wind options need --wind" 2 "$FA" run ex.json --azimuth 10
expect_rc "run --wind --azimuth not a number" 2 "$FA" run ex.json --wind "$W/spc_bna.txt" --azimuth east
grep_err "run --azimuth names the rule" "--azimuth needs a number, got 'east'"
expect_rc "run --wind uwyo html at azimuth 0" 0 "$FA" run ex.json --wind "$W/uwyo_oun.html" --azimuth 0 --date 2011-05-22 --hour 12 -o runw.json
grep_err "run --wind: QC summary on stderr" 'wind: uwyo "72357 OUN Norman" 2011-05-22T12:00Z: 29 of 32 levels used, 3 dropped'
grep_err "run --wind: dropped levels by line, in the file's units" "line 39: height out of order: 21330 m follows 21336 m (line 38)"
grep_err "run --wind: held below the profile's bottom" "below its bottom: 1171.33 ft from the pad"
check_jq "run --wind: wind_qc members" runw.json \
  '.wind_qc | .format == "uwyo" and .levels_read == 32 and .levels_used == 29 and (.dropped | length == 3 and all(has("line") and has("reason"))) and (.gaps | length == 8) and has("bottom") and has("top") and .station_elevation > 1171 and .above_top == "hold" and .left_table == null'
# flying north from 170 deg at 12 kt: tailwind (negative headwind), crosswind from the right
check_jq "run --wind: both components with the signs of WINDS.md §1" runw.json \
  '.spec.wind.flight_azimuth == 0 and .planes == null and .summary.planes == 2 and .histories.wind[0] < 0 and .histories.crosswind[0] > 0 and ((.histories.crosswind[0] - 12 * 1852 / 3600 / 0.3048 * (170 * 3.141592653589793 / 180 | sin)) | fabs) < 1e-9'
check_jq "run --wind: the page echoed once" runw.json \
  '[.spec.wind | .. | strings | select(test("University of Wyoming"))] | length == 1'
check_jq "run --wind: summary.wind from the profile" runw.json \
  '.summary.wind | (.peak_speed.value > 0) and (.shear_1km.altitude | type == "number") and (.shear_100m.altitude | type == "number") and has("peak_headwind") and has("peak_crosswind") and .crosswind_flown.time >= 0'
expect_rc "run --wind esc (999 markers)" 0 "$FA" run ex.json --wind "$W/esc_two.cls" --azimuth 45 --date 2011-05-22 --hour 12 -o runesc.json
check_jq "run --wind esc: no 999 flown (every wind under 30 m/s)" runesc.json \
  '[.histories.wind[], .histories.crosswind[]] | all(fabs < 30 / 0.3048)'
grep_err "run --wind esc: the marker rows named" "line 217: missing value: Ucmp 9999"
# the ESC profile ends at 10.5 kft: the flight leaves it, and says where and when
grep_err "run --wind esc: left the profile with time and altitude" "above its top (hold): the flight left it at t = "
check_jq "run --wind esc: the warning names wind.sounding with the top and the time" runesc.json \
  '[.warnings[] | select(.path == "wind.sounding" and (.message | test("above the top of the wind table \\(10475.7 ft\\) at t = [0-9.]+ s")))] | length == 1'
check_jq "run --wind esc: wind_qc.left_table" runesc.json '.wind_qc.left_table.time > 0 and .wind_qc.left_table.altitude > .wind_qc.top'
expect_rc "run --wind igra by date and hour" 0 "$FA" run ex.json --wind "$W/igra_usm00072357.txt" --azimuth 90 --date 2011-05-22 --hour 0 -o runigra.json
check_jq "run --wind igra: the 00Z sounding" runigra.json '.wind_qc.format == "igra" and .wind_qc.levels_used == 13 and (.wind_qc.time | startswith("2011-05-22T00"))'
jq '.wind = {"csv": "altitude_m,speed_mps,direction_deg\n0,5,270\n3000,20,270\n", "flight_azimuth": 90, "above_top": "refuse"}' ex.json >refuse.json
expect_rc "validate: above_top refuse is a valid spec (it runs)" 0 "$FA" validate refuse.json
expect_rc "run: above_top refuse, a profile ending below the flight: flown, NO-GO (exit 3)" 3 "$FA" run refuse.json -o refuse-out.json
grep_err "run: the NO-GO says where the wind ended and when" "wind_table: the wind ended at 9842.52 ft, the flight passed it at t = "
grep_err "run: refuse without allowables names no factor of safety" "verdict: NO-GO (no allowables given: the wind's cover of the flight alone"
check_jq "run: refuse without allowables: factor_of_safety null (none applied)" refuse-out.json '.summary.verdict.factor_of_safety == null'
check_jq "run: refuse: flown to the end, verdict NO-GO by wind_table at the time it left" refuse-out.json \
  '.summary.verdict.assessed and .summary.verdict.go == false and ([.summary.verdict.violations[] | select(.criterion == "wind_table")] | length) == 1 and .summary.verdict.violations[0].time == .wind_qc.left_table.time and .summary.verdict.violations[0].allowable == .wind_qc.top and .wind_qc.refused == true and (.histories.t | last) >= .spec.integration.t_final - 1e-6'
# the same profile held: flown, not assessed (no allowables), refused false
jq '.wind.above_top = "hold"' refuse.json >hold.json
expect_rc "run: the same profile held is not refused" 0 "$FA" run hold.json -o hold-out.json
check_jq "run: held: not assessed, refused false, same histories as refused" hold-out.json '.summary.verdict.assessed == false and .wind_qc.refused == false'
check "run: refuse flies the same histories as hold (the top wind held)" bash -c "cmp -s <(jq -c .histories refuse-out.json) <(jq -c .histories hold-out.json)"
# a profile covering the flight with refuse: GO is not blocked
jq '.wind = {"csv": "altitude_m,speed_mps,direction_deg\n0,5,270\n40000,20,270\n", "flight_azimuth": 90, "above_top": "refuse"}' ex.json >refuse-ok.json
expect_rc "run: refuse with a profile above the flight: GO (exit 0)" 0 "$FA" run refuse-ok.json -o refuse-ok-out.json
check_jq "run: refuse covered: assessed, GO, refused false" refuse-ok-out.json '.summary.verdict.assessed and .summary.verdict.go == true and .wind_qc.refused == false and .wind_qc.left_table == null' 
# a table ending below the flight: run says so on stderr, with the top, the time and the altitude
jq '.wind = {"altitude": [0, 10000], "headwind": [10, 50]}' ex.json >topwind.json
expect_rc "run: a wind table ending below the flight" 0 "$FA" run topwind.json -o /dev/null
grep_err "run prints the leaving-the-table warning with where and when" "warning: wind.altitude: flight went above the top of the wind table (10000 ft) at t = "
# a file of many bad rows: the list is capped (WIND_QC_MAX_DROPPED = 200), every row counted
{ echo altitude_m,speed_mps,direction_deg; echo 0,5,270
  for i in $(seq 1 1500); do echo "$((i * 10)),,270"; done; echo 20000,30,270; } >manybad.csv
expect_rc "wind: a file of 1500 bad rows" 0 "$FA" wind manybad.csv --azimuth 90
cp "$work/out" manybad.json
check_jq "wind: dropped capped at 200, total 1500, truncated" manybad.json \
  '(.dropped | length) == 200 and .dropped_total == 1500 and .dropped_truncated == true and .dropped_by_reason.missing == 1500 and .dropped[0].line == 3 and .dropped[199].line == 202'
expect_rc "wind esc (a few dropped)" 0 "$FA" wind "$W/esc_two.cls" --index 1 --azimuth 45
check_jq "wind: a short list is not truncated" "$work/out" '.dropped_truncated == false and .dropped_total == (.dropped | length) and .dropped_total > 0'
jq --rawfile c manybad.csv '.wind = {"csv": $c, "flight_azimuth": 90}' ex.json >manybad-spec.json
expect_rc "run: a csv of 1500 bad rows" 0 "$FA" run manybad-spec.json -o manybad-run.json
grep_err "run: the QC summary counts every dropped row" "levels used, 1500 dropped"
grep_err "run: and lists ten of them, the rest counted" "... and 1490 more dropped"
check_jq "run: wind_qc.dropped capped, total and truncation reported" manybad-run.json \
  '(.wind_qc.dropped | length) == 200 and .wind_qc.dropped_total == 1500 and .wind_qc.dropped_truncated == true'
