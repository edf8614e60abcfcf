# POST /winds/qc (server/winds.c) and wind specs flown by the daemon (sourced by
# tests/server/run.sh; uses its start_daemon, stop_daemon, submit, wait_status, $T, $CLI).
# The route answers with exactly what `flexascent wind FILE` prints for the same options.
WF="$FA_ROOT/tests/fixtures/wind"
start_daemon WQ "$T/wq-data" --workers 1 --body-max 200000 || { fail "winds: daemon starts" "see $T/WQ.log"; return; }
# qc NAME QUERY FILE [curl args]: POSTs FILE as text/plain; the answer in $T/wq.out, the status in $code
qc() {
  code=$(curl -s -m 20 -o "$T/wq.out" -w '%{http_code}' -X POST -H 'Content-Type: text/plain' \
    --data-binary @"$3" "$URL_WQ/winds/qc?$2")
}
# same_as_cli NAME FILE QUERY CLI-ARGS...: the daemon's answer is the CLI's stdout, byte for byte
same_as_cli() {
  local name=$1 file=$2 query=$3; shift 3
  qc "$name" "$query" "$file"
  "$CLI" wind "$file" "$@" >"$T/wq.cli" 2>/dev/null
  if [ "$code" = 200 ] && cmp -s "$T/wq.out" "$T/wq.cli"; then ok "winds/qc = flexascent wind: $name"
  else fail "winds/qc = flexascent wind: $name" "HTTP $code; $(cmp "$T/wq.out" "$T/wq.cli" 2>&1 | head -c 200)"; fi
}
same_as_cli "uwyo, azimuth 90" "$WF/uwyo_oun.txt" "azimuth=90" --azimuth 90
same_as_cli "uwyo, US units, station elevation in ft" "$WF/uwyo_oun.txt" "azimuth=45&units=US&station_elevation=1171ft" \
  --azimuth 45 --units US --station-elevation 1171ft
same_as_cli "uwyo html by date and hour" "$WF/uwyo_oun.html" "date=2011-05-23&hour=0&azimuth=0" --date 2011-05-23 --hour 0 --azimuth 0
same_as_cli "esc, the first of two" "$WF/esc_two.cls" "format=esc&index=1&azimuth=45" --format esc --index 1 --azimuth 45
same_as_cli "sharppy" "$WF/spc_bna.txt" "azimuth=0" --azimuth 0
same_as_cli "igra by date and hour" "$WF/igra_usm00072357.txt" "date=2011-05-22&hour=12&azimuth=270" --date 2011-05-22 --hour 12 --azimuth 270
same_as_cli "spreadsheet csv" "$WF/spreadsheet.csv" "azimuth=90" --azimuth 90
same_as_cli "no azimuth: components null" "$WF/uwyo_oun.txt" "" 
check_jq "winds/qc: no azimuth gives null components" "$T/wq.out" '.headwind == null and .crosswind == null and .azimuth == null'
same_as_cli "igra listing" "$WF/igra_usm00072357.txt" "list=true" --list
same_as_cli "esc: above its top, refused" "$WF/esc_two.cls" "index=2&max_altitude=20000&above=refuse" --index 2 --max-altitude 20000 --above refuse
check_jq "winds/qc: refused above the top is a document saying so" "$T/wq.out" '.usable == false and .coverage.refused == true'
qc "" "azimuth=90" "$WF/uwyo_oun.txt"
check_jq "winds/qc: the QC members" "$T/wq.out" \
  '.format == "uwyo" and .levels_read == 32 and .levels_used == 29 and (.dropped | length) == 3 and .dropped[0].line == 7 and (.dropped[0].reason | test("missing")) and (.altitude | length) == 29 and (.headwind | length) == 29 and (.crosswind | length) == 29 and .bottom == .altitude[0]'
# bad input: problem+json naming the field
qc "" "azimuth=east" "$WF/uwyo_oun.txt"
check_jq "winds/qc: a bad azimuth is 400 naming azimuth ($code)" "$T/wq.out" \
  '.status == 400 and .type == "/problems/bad-parameters" and .errors[0].path == "azimuth" and (.errors[0].message | test("east"))'
qc "" "fast=1" "$WF/uwyo_oun.txt"
check_jq "winds/qc: an unknown option is 400 naming it" "$T/wq.out" '.status == 400 and .errors[0].path == "fast"'
qc "" "heights=agl" "$WF/uwyo_oun.txt"
check_jq "winds/qc: agl without a station elevation names station_elevation" "$T/wq.out" '.status == 400 and .errors[0].path == "station_elevation"'
qc "" "units=metric" "$WF/uwyo_oun.txt"
check_jq "winds/qc: bad units named" "$T/wq.out" '.status == 400 and .errors[0].path == "units"'
qc "" "azimuth=east&units=metric&fast=1&above=refuse" "$WF/uwyo_oun.txt"
check_jq "winds/qc: every bad option named, in order (4)" "$T/wq.out" \
  '.status == 400 and ([.errors[].path] == ["azimuth", "units", "fast", "above"]) and (.errors[1].message | test("metric"))'
printf 'this is not a sounding\n' >"$T/wq-bad.txt"
qc "" "azimuth=0" "$T/wq-bad.txt"
check_jq "winds/qc: an unreadable file is 400 bad-sounding naming the body and the line ($code)" "$T/wq.out" \
  '.status == 400 and .type == "/problems/bad-sounding" and .errors[0].path == "body" and (.errors[0].message | test("line 1"))'
qc "" "" "$WF/uwyo_oun.html"
check_jq "winds/qc: two soundings, none selected: says which" "$T/wq.out" '.status == 400 and (.errors[0].message | test("2011-05-2"))'
: >"$T/wq-empty.txt"
qc "" "azimuth=0" "$T/wq-empty.txt"
check_jq "winds/qc: an empty body is 400" "$T/wq.out" '.status == 400 and .errors[0].path == "body"'
printf 'altitude_m,speed_mps,direction_deg\n0,5,270\n' >"$T/wq-one.csv"
qc "" "azimuth=0" "$T/wq-one.csv"
check_jq "winds/qc: one usable level is a document with usable false ($code)" "$T/wq.out" '.usable == false and .levels_used == 1'
# bounded body: --body-max 200000 here
head -c 250000 /dev/zero | tr '\0' '1' >"$T/wq-big.txt"
qc "" "azimuth=0" "$T/wq-big.txt"
check "winds/qc: a body over --body-max is 413 ($code)" test "$code" = 413
code=$(curl -s -o "$T/wq.out" -w '%{http_code}' -X POST -H 'Content-Type: application/json' --data-binary @"$WF/uwyo_oun.txt" "$URL_WQ/winds/qc")
check "winds/qc: a JSON content type is 415 ($code)" test "$code" = 415
code=$(curl -s -o /dev/null -w '%{http_code}' "$URL_WQ/winds/qc")
check "winds/qc: GET is 405 ($code)" test "$code" = 405
# many bad rows: the list is capped, the total counted
{ echo altitude_m,speed_mps,direction_deg; echo 0,5,270
  for i in $(seq 1 1500); do echo "$((i * 10)),,270"; done; echo 20000,30,270; } >"$T/wq-manybad.csv"
qc "" "azimuth=90" "$T/wq-manybad.csv"
check_jq "winds/qc: 1500 bad rows: 200 listed, 1500 counted, truncated" "$T/wq.out" \
  '(.dropped | length) == 200 and .dropped_total == 1500 and .dropped_truncated == true'
# above_top "refuse": the daemon flies a profile ending below the flight and says NO-GO
jq -c '{inputs: (.wind = {"sounding": "altitude_m,speed_mps,direction_deg\n0,5,270\n3000,20,270\n", "flight_azimuth": 90, "above_top": "refuse"})}' \
  "$T/example.json" >"$T/wq-refuse.json"
RJ=$(submit "$URL_WQ" "$T/wq-refuse.json")
check "refuse: the daemon accepts the spec and flies it to the end" wait_status "$URL_WQ" "$RJ" successful 120
curl -s "$URL_WQ/jobs/$RJ/results" >"$T/wq-refuse-res.json"
check_jq "refuse: the daemon's verdict is NO-GO by wind_table, at the time the flight left the profile" "$T/wq-refuse-res.json" \
  '.summary.verdict.go == false and .summary.verdict.violations[0].criterion == "wind_table" and .summary.verdict.violations[0].time == .wind_qc.left_table.time and .wind_qc.refused == true and .wind_qc.above_top == "refuse"'
jq '.inputs' "$T/wq-refuse.json" >"$T/wq-refuse-spec.json"
"$CLI" run "$T/wq-refuse-spec.json" -o "$T/wq-refuse-cli.json" 2>/dev/null
check "refuse: the daemon's verdict is the CLI's" bash -c "cmp -s <(jq -c .summary.verdict '$T/wq-refuse-res.json') <(jq -c .summary.verdict '$T/wq-refuse-cli.json')"
stop_daemon "$PID_WQ"
