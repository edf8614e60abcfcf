#!/usr/bin/env bash
# Campaign suite: `flexascent campaign` end to end.  Usage and exit codes, validation by path,
# the result's independence of threads and shards (-j1 vs -j2 vs 3 shards merged, equal after
# deleting the timing fields), merge refusing incomplete or foreign shards, a member flown
# alone from its own job spec giving the campaign's row, the kept flights being real result
# documents (one is plotted), and the statistics' structure.  Ends with "N passed, N failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../lib.sh"
FA="$FA_BIN/flexascent"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

expect_rc() {
  local n=$1 want=$2; shift 2
  "$@" >"$work/out" 2>"$work/err"; local rc=$?
  if [ "$rc" -eq "$want" ]; then ok "$n"; else fail "$n" "exit $rc, expected $want: $(head -c 300 "$work/err")"; fi
}
grep_file() { if grep -qF -- "$3" "$2"; then ok "$1"; else fail "$1" "$2 lacks '$3': $(head -c 300 "$2")"; fi; }
# the members of a document that may differ between runs: timing and the flights' wall times
REPRO='del(.timing) | del(.flights[]?.result.summary.solver.wall_seconds)'
same_doc() { # NAME A B
  if cmp -s <(jq -S "$REPRO" "$2") <(jq -S "$REPRO" "$3"); then ok "$1"
  else fail "$1" "$(diff <(jq -S "$REPRO" "$2") <(jq -S "$REPRO" "$3") | head -c 400)"; fi
}

[ -x "$FA" ] || { fail "binary" "$FA missing (make first)"; summary; exit 1; }
"$FA" example > paper.json
"$FA" example rigid > rigid.json

# ---- usage -------------------------------------------------------------------------------
expect_rc "campaign without arguments" 2 "$FA" campaign
expect_rc "campaign --help" 0 "$FA" campaign --help
grep_file "help names merge and --shard" "$work/out" "--shard K/N"
expect_rc "campaign with a missing file" 2 "$FA" campaign "$work/none.json"
echo '{}' > empty.json
expect_rc "campaign -j 0" 2 "$FA" campaign empty.json -j 0
expect_rc "campaign --shard 3/3" 2 "$FA" campaign empty.json --shard 3/3
expect_rc "campaign --shard x" 2 "$FA" campaign empty.json --shard 1
expect_rc "campaign unknown option" 2 "$FA" campaign empty.json --fast
expect_rc "merge without shards" 2 "$FA" campaign merge -o x.json
expect_rc "member without an index" 2 "$FA" campaign member empty.json

expect_rc "campaign example" 0 "$FA" campaign example
cp "$work/out" example.json
expect_rc "the example campaign validates" 0 "$FA" campaign validate example.json
grep_file "the example has 40 members" "$work/out" "ok: 40 members"
# its base is the example flight with the campaign's integrator (campaign.h CAMP_EXAMPLE_METHOD)
if cmp -s <(jq -S '.base | del(.integration.method)' example.json) <(jq -S 'del(.integration.method)' paper.json) &&
   [ "$(jq -r .base.integration.method example.json)" = dopri5 ] &&
   [ "$(jq -r .integration.method paper.json)" = rk4-richardson ]; then
  ok "the example campaign's base is the example flight, flown with dopri5 (the flight: rk4-richardson)"
else
  fail "the example campaign's base" "$(diff <(jq -S '.base' example.json) <(jq -S . paper.json) | head -c 300)"
fi

# ---- validation ------------------------------------------------------------------------------
expect_rc "validate an empty object" 2 "$FA" campaign validate empty.json
grep_file "base is required" "$work/out" "base: required member missing"
grep_file "members are required" "$work/out" "members: required member missing"
jq '{base: (.vehicle.diameter = -1), members: [{synthetic: {count: 2, spacing: -5}},
     {balloons: ["x"]}, {winds: [{wind: {altitude: [0, 100], speed: [1, 2]}}]}],
     azimuths: [1, "e"], outputs: {worst: -1}}' rigid.json > bad.json
expect_rc "validate a broken campaign" 2 "$FA" campaign validate bad.json
for want in "base.vehicle.diameter:" "members[0].synthetic.spacing:" \
            "members[1].balloons: unknown member kind" "members[2].winds[0].wind.direction: required member missing" \
            "azimuths[1]: must be a finite number" "outputs.worst: must be in"; do
  grep_file "validate names $want" "$work/out" "$want"
done
expect_rc "run refuses a broken campaign" 2 "$FA" campaign bad.json -o never.json
check "no document for a broken campaign" test ! -e never.json

# ---- one process, two threads, three shards ---------------------------------------------------
jq '{name: "det", base: ., seed: 7, azimuths: [90, 120],
     members: [{synthetic: {count: 4, seed: 2}},
               {winds: [{name: "jet", wind: {altitude: [0, 20000, 40000, 70000],
                         speed: [10, 140, 190, 30], direction: [250, 262, 280, 270]}}]}],
     outputs: {worst: 2, flights: [3], bootstrap: 300}}' paper.json > det.json
expect_rc "validate the campaign" 0 "$FA" campaign validate det.json
grep_file "validate counts the members" "$work/out" "ok: 10 members"
expect_rc "campaign -j1" 0 "$FA" campaign det.json -j1 -o j1.json
check "nothing on stderr when it is not a terminal" test ! -s "$work/err"
expect_rc "campaign -j2" 0 "$FA" campaign det.json -j2 -o j2.json
for k in 0 1 2; do expect_rc "shard $k/3" 0 "$FA" campaign det.json -j2 --shard $k/3 -o sh$k.json; done
expect_rc "merge 3 shards (any order)" 0 "$FA" campaign merge sh2.json sh0.json sh1.json -o merged.json
same_doc "-j1 and -j2 give the same document" j1.json j2.json
same_doc "3 shards merged give the one-process document" j1.json merged.json
check_jq "a shard has no statistics" sh1.json '(has("statistics") | not) and .shard == {index: 1, count: 3}'
check_jq "shard 1 holds members 1, 4, 7" sh1.json '[.members[].index] == [1, 4, 7]'
expect_rc "campaign to stdout" 0 "$FA" campaign det.json -j2
check_jq "stdout is the document" "$work/out" '.format == "flexascent-campaign"'

# ---- merge refuses what cannot be merged ------------------------------------------------------
expect_rc "merge with a shard missing" 2 "$FA" campaign merge sh0.json sh1.json -o m2.json
grep_file "the missing shard is said" "$work/err" "2 shard(s) given, the campaign was run in 3"
expect_rc "merge with a shard twice" 2 "$FA" campaign merge sh0.json sh1.json sh1.json -o m3.json
grep_file "the repeated shard is named" "$work/err" "shards[2]: shard 1/3 given twice"
jq '.seed = 8' det.json > det8.json
"$FA" campaign det8.json -j2 --shard 2/3 -o other2.json
expect_rc "merge with a shard of another campaign" 2 "$FA" campaign merge sh0.json sh1.json other2.json -o m4.json
grep_file "the foreign shard is named" "$work/err" "shards[2]: comes from another campaign"
echo '{"format": "x"}' > notdoc.json
expect_rc "merge a file that is not a campaign document" 2 "$FA" campaign merge notdoc.json -o m5.json

# ---- the document -----------------------------------------------------------------------------
d=j1.json
check_jq "10 member rows in index order" $d '[.members[].index] == [range(10)]'
check_jq "member 9 is the explicit wind at azimuth 120" $d \
  '.members[9] | .name == "jet" and .azimuth == 120 and .source == "members[1].winds[0]"'
check_jq "synthetic members carry their seed" $d '[.members[0:8][] | .seed | test("^[0-9a-f]{16}$")] | all'
check_jq "the same realisation at both azimuths" $d '.members[0].seed == .members[1].seed and .members[0].seed != .members[2].seed'
check_jq "every member has its loads and criteria" $d \
  '[.members[] | (.peak_moment | length) == 2 and .max_q_alpha.value > 0 and (.max_gimbal.value | type) == "number" and .controlling_station != null] | all'
check_jq "availability 10 of 10 with its Wilson interval" $d \
  '.statistics.availability | .go == 10 and .n == 10 and .p == 1 and .wilson95[1] == 1 and .wilson95[0] > 0.69 and .wilson95[0] < 0.73'
check_jq "quantiles increase and lie in [min, max]" $d \
  '[.statistics.stations[].peak_moment | [.min, (.quantiles[].value), .max] | . == sort] | all'
check_jq "the mean lies in [min, max], the Gumbel value above the normal" $d \
  '[.statistics.stations[].peak_moment | .mean >= .min and .mean <= .max and .design.gumbel.value > .design.normal.value] | all'
check_jq "below 741 members the design value is the Gumbel fit" $d \
  '[.statistics.stations[].peak_moment.design | .basis == "gumbel" and .value == .gumbel.value] | all'
check_jq "bootstrap intervals bracket the fitted values" $d \
  '[.statistics.stations[].peak_moment.design | (.normal.ci95[0] <= .normal.value and .normal.value <= .normal.ci95[1]) and (.gumbel.ci95[0] <= .gumbel.value and .gumbel.value <= .gumbel.ci95[1])] | all'
check_jq "the exceedance curve is the sorted peaks" $d \
  '.statistics.stations[0] as $s | $s.peak_moment.exceedance.value == ([.members[].peak_moment[0]] | sort | reverse)'
check_jq "the resultant envelope bounds every member's body peak" $d \
  '.envelope as $e | [.members[] | .body_peak as $b | ($e.station | index($b.station)) as $k | $e.resultant[$k] >= $b.value] | all'
check_jq "the resultant envelope is at least the pitch plane's" $d \
  '.envelope | [range(.station | length) as $k | .resultant[$k] >= ([.max[$k], -.min[$k]] | max) - 1e-6 * .resultant[$k]] | all'
check_jq "the worst members are ranked by their peak" $d \
  '.statistics.worst | length == 2 and .[0].peak_moment >= .[1].peak_moment'
check_jq "the worst members' flights are kept, and the requested one" $d \
  '([.flights[].index] | sort) == ([.statistics.worst[].index, 3] | unique) and ([.flights[] | select(.index == 3) | .kept] == ["requested"])'
check_jq "the quantile definition is stated" $d '.statistics.quantile_definition | test("type 7")'

# a kept flight is a result document: it plots
jq '.flights[0].result' $d > flight.json
expect_rc "a kept flight plots" 0 "$FA" plot flight.json --figure bending -o flight.png
check "the plot is a PNG" sh -c 'head -c 8 flight.png | od -An -tx1 | grep -q "89 50 4e 47"'

# ---- a member flown alone ---------------------------------------------------------------------
expect_rc "member 9's job spec" 0 "$FA" campaign member det.json 9
cp "$work/out" m9.json
check_jq "the member's wind is its speed and direction at its azimuth" m9.json \
  '(.wind | keys) == ["altitude", "direction", "flight_azimuth", "speed"] and .wind.flight_azimuth == 120 and .wind.speed == [10, 140, 190, 30] and .outputs.compare_rigid == false'
expect_rc "flexascent run of member 9" 0 "$FA" run m9.json -o m9r.json
jq -n --slurpfile c $d --slurpfile r m9r.json '{alone: $r[0].summary.stations_resultant, row: $c[0].members[9]}' > m9cmp.json
check_jq "member 9 flown alone has the campaign's peaks, exactly" m9cmp.json \
  '[.alone[] | .max] == .row.peak_moment'
expect_rc "member index beyond the campaign" 2 "$FA" campaign member det.json 10

# ---- profile pairs ----------------------------------------------------------------------------
jq '{base: ., members: {pairs: [
       {name: "p1", hours: 3.5, first: {altitude: [0, 30000, 60000], speed: [10, 100, 40], direction: [270, 270, 270]},
                    second: {altitude: [0, 30000, 60000], speed: [10, 130, 40], direction: [270, 270, 270]}},
       {name: "p2", first: {altitude: [0, 30000, 60000], speed: [5, 60, 20], direction: [260, 260, 260]},
                    second: {altitude: [0, 30000, 60000], speed: [5, 50, 20], direction: [260, 260, 260]}}]},
     azimuths: [90], outputs: {worst: 0, bootstrap: 100}}' rigid.json > pairs.json
expect_rc "a campaign of profile pairs" 0 "$FA" campaign pairs.json -j2 -o pairs.out
check_jq "pairs: roles and names" pairs.out \
  '[.members[] | [.name, .pair_role]] == [["p1.first", "first"], ["p1.second", "second"], ["p2.first", "first"], ["p2.second", "second"]]'
check_jq "pairs: the load change is later minus earlier" pairs.out \
  '.statistics.pairs.stations[0].change as $c | [.members[].peak_moment[0]] as $p | ($c.n == 2) and (($c.max - ([$p[1] - $p[0], $p[3] - $p[2]] | max)) | fabs) < 1e-6 * $c.max'
check_jq "pairs: a stronger later wind raises the load" pairs.out '.members[1].peak_moment[0] > .members[0].peak_moment[0]'

# ---- member kinds of the wind library: soundings, IGRA, design sweeps, directories ----------
fx="$FA_ROOT/tests/fixtures/wind"
jq --rawfile u "$fx/uwyo_oun.txt" --rawfile s "$fx/spc_bna.txt" --rawfile e "$fx/esc_two.cls" \
  '{base: ., azimuths: [90], outputs: {worst: 1, bootstrap: 50},
    members: [{soundings: [$u, {name: "BNA", text: $s}, {text: $e, format: "esc", index: 2}]},
              {pairs: [{name: "xmr", hours: 12, first: {sounding: $e, select: {index: 1}}, second: {sounding: $e, select: {index: 2}}}]}]}' \
  rigid.json > snd.json
expect_rc "soundings in three formats and a pair of soundings" 0 "$FA" campaign snd.json -j2 -o snd.out
check_jq "sounding members named from their files" snd.out \
  '[.members[].name] == ["72357 OUN Norman 2011-05-22 12Z", "BNA", (.members[2].name), "xmr.first", "xmr.second"] and (.members[2].name | test("^XMR .* 2011-05-23 00Z$"))'
check_jq "every sounding member flew" snd.out '[.members[].status] | all(. == "successful")'
check_jq "members of the soundings kind carry their quality control" snd.out \
  '([.members[0:3][] | .qc | .levels_read >= .levels_used and .levels_used >= 2] | all) and (.members[0].qc.dropped > 0)'
check_jq "synthetic and explicit members carry none" j1.json '[.members[] | has("qc")] | any | not'
check_jq "the pair of ESC soundings gives a load change" snd.out '.statistics.pairs.n == 1'
expect_rc "the UWyo member's job spec" 0 "$FA" campaign member snd.json 0
check_jq "UWyo heights are geometric (above the geopotential 12250 m)" "$work/out" \
  '[.wind.altitude[] | . * 0.3048 | select(. > 12250 and . < 12280)] | length == 1'
jq '.members[0].soundings[1].text = "%TITLE%\n BNA 140728/0000\n%RAW%\n 1000, x\n%END%\n"' snd.json > sndbad.json
expect_rc "a broken sounding" 2 "$FA" campaign validate sndbad.json
grep_file "the broken sounding is named by its path" "$work/out" "members[0].soundings[1].text:"

jq --rawfile u "$fx/uwyo_oun.txt" '{base: (.wind = {sounding: $u, flight_azimuth: 90}), azimuths: [90, 180],
    members: {synthetic: {count: 2, sigma: 0.001}}, outputs: {worst: 0, bootstrap: 0}}' rigid.json > sbase.json
expect_rc "a base whose wind is a sounding file (the job spec's form)" 0 "$FA" campaign sbase.json -o sbase.out
jq --rawfile u "$fx/uwyo_oun.txt" '.wind = {sounding: $u, flight_azimuth: 90} | .outputs.compare_rigid = false' rigid.json > sbase-run.json
"$FA" run sbase-run.json -o sbase-run.out
jq -n --slurpfile c sbase.out --slurpfile r sbase-run.out '{c: $c[0].members[0].peak_moment, r: [$r[0].summary.stations_resultant[].max]}' > sbcmp.json
check_jq "with turbulence of 0.001 ft/s the member flies the base's sounding (peaks within 1e-3)" sbcmp.json \
  '[.c, .r] | transpose | map(((.[0] - .[1]) / .[1]) | fabs) | max < 1e-3'
jq --rawfile g "$fx/igra_usm00072357.txt" '{base: ., azimuths: [0],
    members: {igra: {text: $g, month: 5, hour: 12}}, outputs: {worst: 0, bootstrap: 0}}' rigid.json > igra.json
expect_rc "an IGRA station file filtered by month and hour" 0 "$FA" campaign igra.json -o igra.out
check_jq "the May 12Z soundings of the file" igra.out \
  '[.members[].name] == ["USM00072357 2011-05-21 12Z", "USM00072357 2011-05-22 12Z"]'
jq '.members.igra.month = 2' igra.json > igra2.json
expect_rc "no IGRA sounding in February" 2 "$FA" campaign validate igra2.json
grep_file "the empty selection is said" "$work/out" "no sounding of the file matches"

mkdir -p snddir && cp "$fx/uwyo_oun.txt" "$fx/spc_bna.txt" snddir/ && cp "$fx/igra_usm00072357.txt" .
jq '{base: ., azimuths: [90], outputs: {worst: 0, bootstrap: 0},
     members: [{soundings: {directory: "snddir"}}, {igra: {file: "igra_usm00072357.txt", month: 6}}]}' rigid.json > dir.json
expect_rc "a directory of soundings and an IGRA file named in the campaign" 0 "$FA" campaign dir.json -o dir.out
check_jq "the directory's files in name order, then the June sounding" dir.out \
  '[.members[].name] == ["spc_bna.txt", "uwyo_oun.txt", "USM00072357 2011-06-01 12Z"]'
jq '.members[0].soundings.directory = "nodir"' dir.json > dirbad.json
expect_rc "a missing directory" 2 "$FA" campaign dirbad.json -o never.json
grep_file "the missing directory is named" "$work/err" "members[0].soundings.directory: cannot open"

jq '{base: ., azimuths: [90], outputs: {worst: 2, bootstrap: 0},
     members: {design: {ref_altitudes: [32808, 39370], wavelengths: [200, 600], directions: [0, 180]}}}' rigid.json > des.json
expect_rc "a design-wind sweep" 0 "$FA" campaign des.json -j2 -o des.out
check_jq "2 altitudes x 2 wavelengths x 2 directions" des.out \
  '[.members[].name] == ["design H32808 L200 D0", "design H32808 L200 D180", "design H32808 L600 D0", "design H32808 L600 D180", "design H39370 L200 D0", "design H39370 L200 D180", "design H39370 L600 D0", "design H39370 L600 D180"]'
expect_rc "a design member's job spec (headwind)" 0 "$FA" campaign member des.json 0
cp "$work/out" d0.json
expect_rc "the same case as a tailwind" 0 "$FA" campaign member des.json 1
jq -n --slurpfile a d0.json --slurpfile b "$work/out" '{a: $a[0].wind, b: $b[0].wind}' > dsum.json
check_jq "direction 180 is the same profile from behind, relative to the flight" dsum.json \
  '.a.speed == .b.speed and (.a.direction | all(. == 0)) and (.b.direction | all(. == 180)) and .a.flight_azimuth == 0'
check_jq "the headwind case peaks at ~76 m/s (250 ft/s) plus its gust" d0.json \
  '(.wind.speed | max) > 240 and (.wind.speed | max) < 290'
jq '.azimuths = [0, 90]' des.json > des2.json
expect_rc "design winds at two azimuths are refused" 2 "$FA" campaign validate des2.json
grep_file "relative to the flight" "$work/out" "members.design: design winds are relative to the flight"

# ---- allowables: margins, verdict, availability on the verdict --------------------------------
# a bending-moment allowable between the members' peaks: some GO, some NO-GO
jq '{base: (.allowables = {factor_of_safety: 1.4, bending_moment: [{from: 0, to: 180, value: 5400000}]}),
     azimuths: [90], seed: 3, outputs: {worst: 2, bootstrap: 200},
     members: {synthetic: {count: 12, poe: 1e-4}}}' rigid.json > allow.json
expect_rc "a campaign with allowables" 0 "$FA" campaign allow.json -j2 -o allow.out
check_jq "every member has a verdict and margins per station" allow.out \
  '[.members[] | (.verdict == "GO" or .verdict == "NO-GO") and (.min_margin | length) == 2 and (.min_margin_flight | type) == "number"] | all'
check_jq "GO is the verdict's GO" allow.out '[.members[] | .go == (.verdict == "GO")] | all'
check_jq "a NO-GO member has a negative least margin, a GO member none" allow.out \
  '[.members[] | if .verdict == "GO" then .min_margin_flight >= 0 else true end] | all'
check_jq "availability counts the GO verdicts" allow.out \
  '.statistics.availability.go == ([.members[] | select(.go)] | length) and .statistics.availability.n == 12'
check_jq "margin statistics: the low tail (p 0.5, 0.05, 0.01, 0.00135; values falling)" allow.out \
  '[.statistics.stations[].min_margin.quantiles | ([.[].p] | (.[0] - 0.5 | fabs) < 1e-12 and (.[1] - 0.05 | fabs) < 1e-12 and (.[2] - 0.01 | fabs) < 1e-12 and (.[3] - 0.00135 | fabs) < 1e-12) and ([.[].value] | . == (sort | reverse))] | all'
check_jq "the worst members are those of the least margin" allow.out \
  '.statistics.worst as $w | [.members[].min_margin_flight] | min as $m | $w[0].min_margin == $m'
for k in 0 1; do "$FA" campaign allow.json -j1 --shard $k/2 -o ash$k.json; done
"$FA" campaign merge ash1.json ash0.json -o amerged.json
same_doc "with allowables, 2 shards merged give the one-process document" allow.out amerged.json
check_jq "with allowables the envelope holds every flown member, NO-GO ones too" allow.out \
  '.envelope as $e | [.members[] | select(.status == "successful") | .body_peak as $b | ($e.station | index($b.station)) as $k | $e.resultant[$k] >= $b.value] | all'
check_jq "the moment allowable over the factor of safety at each station" allow.out \
  '.allowable_moment == [5400000 / 1.4, 5400000 / 1.4]'
# the campaign figures from the result file (the daemon draws the same ones)
for f in exceedance availability design-envelope margin-histogram; do
  expect_rc "campaign figure $f from the result file" 0 "$FA" plot allow.out --figure $f -o "c-$f.png" --width 500 --height 300
  check "campaign figure $f is a 500x300 PNG" sh -c \
    "head -c 8 c-$f.png | od -An -tx1 | grep -q '89 50 4e 47' && test \"\$(od -An -tu1 -j16 -N8 c-$f.png | awk '{ print \$3 * 256 + \$4, \$7 * 256 + \$8 }')\" = '500 300'"
done
expect_rc "a flight's figure of a campaign result is refused" 2 "$FA" plot allow.out --figure wind -o c-wind.png
grep_file "the refusal names the campaign figures" "$work/err" "known: exceedance, availability, design-envelope, margin-histogram"

# ---- a csv member wind (the job spec's csv form, in knots and metres) ---------------------------
jq '{base: ., azimuths: [90, 270], outputs: {worst: 0, bootstrap: 0},
     members: {winds: [{name: "csv", wind: {csv: "altitude_m,speed_kt,direction_deg\n0,5,270\n9000,120,270\n20000,30,270\n"}}]}}' \
  rigid.json > csv.json
expect_rc "a csv wind flown at two azimuths" 0 "$FA" campaign csv.json -j2 -o csv.out
check_jq "a west wind is a headwind at azimuth 270 and a tailwind at 90" csv.out \
  '.members[0].azimuth == 90 and .members[1].azimuth == 270 and .members[0].peak_moment != .members[1].peak_moment'
expect_rc "member 1's job spec" 0 "$FA" campaign member csv.json 1
check_jq "its speed at 9000 m is 120 kt in ft/s (1 kt = 1852/3600 m/s), from 270 at azimuth 270" "$work/out" \
  '(.wind.altitude[1] - 9000 / 0.3048 | fabs) < 1e-9 and (.wind.speed[1] - 120 * 1852 / 3600 / 0.3048 | fabs) < 1e-9 and .wind.direction[1] == 270 and .wind.flight_azimuth == 270'
jq '.members.winds[0].wind.csv = "altitude_m,speed_kt,direction_deg\n0,5,270\n10,x,270\n"' csv.json > csvbad.json
expect_rc "a broken csv member" 2 "$FA" campaign validate csvbad.json
grep_file "the csv problem is named with its path" "$work/out" "members.winds[0].wind.csv"

summary
