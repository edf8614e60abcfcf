# flexascentd campaign scenarios (sourced by tests/server/run.sh: its helpers, $T, $CLI, PIDS).
# A campaign job against `flexascent campaign` on the same spec, interrupted by kill -9 and
# resumed; progress in members; the member table; a member re-flown as a flight from its
# route; DELETE of a running campaign.  Real daemons on free loopback ports, bounded waits.

echo "== campaign: kill -9 mid-campaign, restart, resume (daemon N)"
# 12 members (6 turbulence realisations x 2 azimuths) of the example vehicle, shortened
# (t_final 40 s: max q is at ~70 s, so the loads are smaller but every code path runs) so that
# the suite stays short on a loaded machine; one worst flight kept, 50 bootstrap resamples;
# the paper's integrator (the example campaign's dopri5 is about twice as fast), so that the
# members take long enough for the kill -9 and DELETE below to land in mid-campaign
jq '.members.synthetic.count = 6 | .base.integration.t_final = 40 | .base.integration.method = "rk4-richardson" |
    .outputs = {worst: 1, bootstrap: 50}' \
  "$T/campaign-example.json" > "$T/camp.json"
jq -c '{inputs: .}' "$T/camp.json" > "$T/bodies/camp"
"$CLI" campaign "$T/camp.json" -j 2 -o "$T/camp-cli.json" 2>/dev/null
check "campaign: the CLI reference ran" test -s "$T/camp-cli.json"
# the document without its timing fields (docs/campaign.md)
camp_norm() { jq -S 'del(.timing) | del(.flights[]?.result.summary.solver.wall_seconds)' "$1"; }
NMEM=$(jq '.members | length' "$T/camp-cli.json")

start_daemon N "$T/n" --workers 2 --worker-nice 0 || fail "start N"
N=${URL_N:-http://127.0.0.1:9}
hdr="$T/camp.hdr"
curl -s -m 30 -D "$hdr" -o "$T/camp-sub.json" -X POST -H 'Content-Type: application/json' \
  -H 'Prefer: respond-async' --data-binary @"$T/bodies/camp" "$N/processes/campaign/execution"
check "campaign: 201 Created with Location" grep -qi '^Location: /jobs/' "$hdr"
CJ=$(jq -r '.jobID // empty' "$T/camp-sub.json")
check_jq "campaign: status info names the process and the members" "$T/camp-sub.json" \
  ".processID == \"campaign\" and .members.total == $NMEM and .members.done == 0"
check_jq "campaign: listed in /jobs with its process" <(curl -s "$N/jobs?limit=5") \
  "[.jobs[] | select(.jobID == \"$CJ\") | .processID] == [\"campaign\"]"
# progress in members: wait (up to 240 s) until some, not all, members are stored, then kill -9
done_n=0
for i in $(seq 1 2400); do
  curl -s -m 2 -o "$T/camp-st.json" "$N/jobs/$CJ"
  done_n=$(jq '.members.done // 0' "$T/camp-st.json")
  [ "$done_n" -ge 3 ] && break
  sleep 0.1
done
check "campaign: progress follows the members ($done_n of $NMEM done)" \
  test "$done_n" -ge 3 -a "$done_n" -lt "$NMEM" -a "$(jq .progress "$T/camp-st.json")" -eq $((100 * done_n / NMEM))
kill -9 "$PID_N"; wait "$PID_N" 2>/dev/null
stored=$(sqlite3 "$T/n/results.db" "SELECT count(*) FROM members WHERE id = '$CJ'")
check "campaign: $stored members were stored before kill -9 (some, not all)" \
  test "$stored" -ge "$done_n" -a "$stored" -lt "$NMEM"
# the jobs row is small: progress updates never rewrote the spec (it is in its own table)
check "campaign: the jobs row holds no spec" \
  test "$(sqlite3 "$T/n/jobs.db" "SELECT length(message) + length(name) < 400 FROM jobs WHERE id = '$CJ'")" = 1
start_daemon N "$T/n" --workers 2 --worker-nice 0 || fail "restart N"
N=${URL_N:-http://127.0.0.1:9}
check "campaign: requeued at start-up and successful" wait_status "$N" "$CJ" successful 300
msg=$(curl -s "$N/jobs/$CJ" | jq -r .message)
flown=$(echo "$msg" | sed -n 's/.* (\([0-9]*\) flown now, \([0-9]*\) stored before).*/\1/p')
before=$(echo "$msg" | sed -n 's/.* (\([0-9]*\) flown now, \([0-9]*\) stored before).*/\2/p')
check "campaign: after the restart only the missing members flew ($msg)" \
  test -n "$flown" -a "${flown:-99}" -lt "$NMEM" -a "${before:-0}" -eq "$stored" -a $(( ${flown:-0} + ${before:-0} )) -eq "$NMEM"
check "campaign: the resumed job logged the members it found" \
  grep -q "job $CJ: $stored of $NMEM members already stored" "$T/N.log"
curl -s -o "$T/camp-d.json" "$N/jobs/$CJ/results"
check "campaign: the resumed result equals flexascent campaign (byte for byte but timing)" \
  cmp -s <(camp_norm "$T/camp-d.json") <(camp_norm "$T/camp-cli.json")
check_jq "campaign: the result holds every member and the statistics" "$T/camp-d.json" \
  "(.members | length) == $NMEM and ([.members[].index] == [range($NMEM)]) and (.statistics.availability.n == $NMEM)"
check "campaign: the stored members are gone once the result is stored" \
  test "$(sqlite3 "$T/n/results.db" "SELECT count(*) FROM members WHERE id = '$CJ'")" = 0
check_jq "campaign: status members done = total" <(curl -s "$N/jobs/$CJ") \
  ".members.done == $NMEM and .progress == 100 and ([.links[].href] | any(endswith(\"/results\")))"

echo "== campaign: member table, figures, a member re-flown as a flight"
curl -s -D "$T/camp-csv.hdr" -o "$T/camp.csv" "$N/jobs/$CJ/results?format=csv"
check "campaign csv: text/csv" grep -qi '^Content-Type: text/csv' "$T/camp-csv.hdr"
check "campaign csv: a header and one row per member" test "$(wc -l < "$T/camp.csv")" -eq $((NMEM + 1))
k=5
pk_csv=$(awk -F, -v k=$k 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^peak_moment@/) { c = i; break } } NR == k + 2 { print $c }' "$T/camp.csv")
pk_row=$(jq ".members[$k].peak_moment[0]" "$T/camp-d.json")
check "campaign csv: member $k's peak moment as in the document ($pk_csv)" \
  awk -v a="$pk_csv" -v b="$pk_row" 'BEGIN { exit !(a == b) }'
code=$(curl -s -o "$T/camp-sel.json" -w '%{http_code}' "$N/jobs/$CJ/results?variables=t")
check "campaign results: variables refused by name (400)" test "$code" = 400
check_jq "campaign results: the problem names variables" "$T/camp-sel.json" '[.errors[].path] == ["variables"]'
for f in exceedance availability design-envelope; do
  code=$(curl -s -o "$T/camp-$f.png" -w '%{http_code}' "$N/jobs/$CJ/figures/$f.png?width=640&height=400")
  check "campaign figure $f: 200 PNG 640x400" test "$code" = 200 -a \
    "$(od -An -tx1 -N8 "$T/camp-$f.png" | tr -d ' \n')" = 89504e470d0a1a0a -a \
    "$(od -An -tu1 -j16 -N8 "$T/camp-$f.png" | awk '{ print $3 * 256 + $4, $7 * 256 + $8 }')" = "640 400"
done
code=$(curl -s -o "$T/camp-mh.json" -w '%{http_code}' "$N/jobs/$CJ/figures/margin-histogram.png")
check "campaign figure margin-histogram without allowables: 400 naming why" \
  test "$code" = 400 -a "$(jq -r '.detail | test("allowables")' "$T/camp-mh.json")" = true
code=$(curl -s -o "$T/camp-wind.json" -w '%{http_code}' "$N/jobs/$CJ/figures/wind.png")
check "campaign: a flight's figure is not a campaign's (404)" test "$code" = 404
code=$(curl -s -o "$T/camp-m.json" -w '%{http_code}' "$N/jobs/$CJ/members/$k/spec")
check "member spec: 200" test "$code" = 200
check "member spec: equals flexascent campaign member" \
  cmp -s <(jq -S . "$T/camp-m.json") <("$CLI" campaign member "$T/camp.json" $k | jq -S .)
code=$(curl -s -o /dev/null -w '%{http_code}' "$N/jobs/$CJ/members/$NMEM/spec")
check "member spec: index past the members is 404" test "$code" = 404
jq -c '{inputs: .}' "$T/camp-m.json" > "$T/bodies/camp-m"
code=$(curl -s -m 120 -o "$T/camp-m-res.json" -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
  --data-binary @"$T/bodies/camp-m" "$N/processes/flight/execution")
check "member re-flown as a flight job: 200" test "$code" = 200
# the member row's peak is the resultant moment (the pitch plane's when no yaw plane flew)
pk_fl=$(jq '(.summary.stations_resultant // .summary.stations)[0].max' "$T/camp-m-res.json")
check "member re-flown: peak moment equals the member row ($pk_fl = $pk_row)" \
  awk -v a="$pk_fl" -v b="$pk_row" 'BEGIN { exit !(a == b) }'

echo "== campaign: DELETE of a running campaign"
# 8,000 members (4,000 realisations x 2 azimuths): flown alone it runs for a minute or more
# (4,000 took 31 s on 2 idle cores here after the engine's speed-ups), so idle within STOP_MS
# (15 s) shows the cancel reached its flights, on a loaded machine too (a 1 s bound on 80
# members timed the machine: 1,232 ms at load 7 in a stress run)
jq -c '{inputs: (.members.synthetic.count = 4000)}' "$T/camp.json" > "$T/bodies/camp-big"
CB=$(curl -s -m 30 -X POST -H 'Content-Type: application/json' -H 'Prefer: respond-async' \
  --data-binary @"$T/bodies/camp-big" "$N/processes/campaign/execution" | jq -r '.jobID // empty')
for i in $(seq 1 2400); do   # until at least one member is stored (bounded: 240 s)
  curl -s -m 2 -o "$T/camp-big-st.json" "$N/jobs/$CB"
  [ "$(jq '.members.done // 0' "$T/camp-big-st.json")" -ge 1 ] && break
  sleep 0.1
done
check_jq "campaign DELETE: sent while it runs (members flown, not all)" "$T/camp-big-st.json" \
  '.status == "running" and .members.done >= 1 and .members.done < .members.total'
t0=$(now_ms)
code=$(curl -s -o "$T/camp-del.json" -w '%{http_code}' -X DELETE "$N/jobs/$CB")
check "campaign DELETE while running: 200 dismissed" test "$code" = 200 -a "$(jq -r .status "$T/camp-del.json")" = dismissed
stopped=$(idle_since "$N" "$t0")
check "campaign DELETE: its flights stop (${stopped:-never} ms; bound $STOP_MS)" test -n "$stopped" -a "${stopped:-99999}" -lt "$STOP_MS"
check "campaign DELETE: its stored members are deleted" \
  test "$(sqlite3 "$T/n/results.db" "SELECT count(*) FROM members WHERE id = '$CB'")" = 0
code=$(curl -s -o /dev/null -w '%{http_code}' "$N/jobs/$CB/results")
check "campaign DELETE: results 410" test "$code" = 410
echo "== campaign: synchronous execution"
jq '.members.synthetic.count = 1' "$T/camp.json" > "$T/camp-one.json"
jq -c '{inputs: .}' "$T/camp-one.json" > "$T/bodies/camp-one"
"$CLI" campaign "$T/camp-one.json" -j 2 -o "$T/camp-one-cli.json" 2>/dev/null
code=$(curl -s -m 300 -o "$T/camp-one-d.json" -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
  --data-binary @"$T/bodies/camp-one" "$N/processes/campaign/execution")
check "campaign sync: 200 with the campaign result once every member flew" test "$code" = 200
check "campaign sync: the result equals flexascent campaign" \
  cmp -s <(camp_norm "$T/camp-one-d.json") <(camp_norm "$T/camp-one-cli.json")
stop_daemon "$PID_N"
check "campaign: daemon N stops on SIGTERM (exit 0)" test "$STOP_RC" = 0
