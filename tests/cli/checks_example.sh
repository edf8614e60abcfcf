# Physics checks on the built-in example, read from the CLI's result documents (sourced by
# tests/cli/run.sh, which has flown the flexible example into $res and written the rigid spec
# to rigid.json).  The bands are the paper's figures as stated in issues 2 and 3 (Figs. 5-10);
# docs/example.md says where each design number of the example comes from.

"$FA" run rigid.json -o rigid_res.json 2>"$work/err"
check "rigid example flies" test $? -eq 0
rg=rigid_res.json

# jq helpers: value of history H at the sample nearest time T; max |H| in a time window
JQ_LIB='
def at($h; $t): . as $d | ($d.histories.t | map(. - $t | fabs) | indices(min)[0]) as $i | $d.histories[$h][$i];
def win($h; $a; $b): . as $d | [range(0; $d.histories.t | length) | select($d.histories.t[.] >= $a and $d.histories.t[.] <= $b) | $d.histories[$h][.]];
def absmax: map(fabs) | max;
'
pj() { jq -e "$JQ_LIB $3" "$2" >/dev/null 2>&1 && ok "$1" || fail "$1" "false: $3 -> $(jq -c "$JQ_LIB $3" "$2" 2>&1 | head -c 200)"; }

# ---- issue 2: rigid body, the paper's Figs. 5 and 6 --------------------------------------
pj "rigid: max q 800-1000 psf"            $rg '.summary.max_q.value >= 800 and .summary.max_q.value <= 1000'
pj "rigid: max q at 68-76 s"              $rg '.summary.max_q.time >= 68 and .summary.max_q.time <= 76'
pj "rigid: Mach 1.5-1.8 at max q"         $rg '.summary.max_q.mach >= 1.5 and .summary.max_q.mach <= 1.8'
pj "rigid: 33,000-39,000 ft at max q"     $rg '.summary.max_q.altitude >= 33000 and .summary.max_q.altitude <= 39000'
pj "rigid: 55,000-65,000 ft at 90 s"      $rg 'at("altitude"; 90) >= 55000 and at("altitude"; 90) <= 65000'
pj "rigid: alpha about 7 deg early in the pitch program (15-40 s: 5.5-8.5)" \
   $rg 'win("alpha"; 15; 40) | absmax | . >= 5.5 and . <= 8.5'
pj "rigid: alpha peaks within 4-5 deg near max q (65-85 s: 3-5.5)" \
   $rg 'win("alpha"; 65; 85) | absmax | . >= 3 and . <= 5.5'
pj "rigid: gimbal maxima about 4.5 deg (3-6)" \
   $rg '.summary.max_gimbal.value | fabs | . >= 3 and . <= 6'
pj "rigid: gimbal never saturates (below the 8 deg limit)" \
   $rg '.histories.delta | absmax < 7.9'
# the gimbal follows the angle of attack: in trim delta = -(q S CNa l_a)/(T_c l_c) alpha, so
# delta is proportional to q alpha; their correlation over 30-95 s is strongly negative
pj "rigid: gimbal angle follows angle of attack (corr(delta, q alpha) < -0.9)" $rg '
  (win("alpha"; 30; 95)) as $a0 | (win("dynamic_pressure"; 30; 95)) as $q |
  [range(0; $a0 | length) | $a0[.] * $q[.]] as $a | (win("delta"; 30; 95)) as $d |
  ($a | add / length) as $ma | ($d | add / length) as $md |
  ([range(0; $a | length) | ($a[.] - $ma) * ($d[.] - $md)] | add) as $c |
  ([$a[] | (. - $ma) * (. - $ma)] | add) as $va | ([$d[] | (. - $md) * (. - $md)] | add) as $vd |
  ($c / (($va * $vd) | sqrt)) < -0.9'
pj "rigid: the attitude follows the pitch program through the wind (within 3.5 deg)" \
   $rg '[range(0; .histories.t | length) as $i | (.histories.theta[$i] - .histories.theta_command[$i]) | fabs] | max < 3.5'

# ---- issue 3: flexible, Figs. 7-10 (attitude, alpha and gimbal as in Fig. 6: below) -------------------------------------------------------
pj "flex: first-mode gimbal deflection under 0.15 ft" $res '.summary.max_mode_q[0] < 0.15'
pj "flex: first mode largest near max q (60-80 s)" \
   $res '(.histories.mode_q[0] | map(fabs)) as $q | ($q | indices(max)[0]) as $i | .histories.t[$i] >= 60 and .histories.t[$i] <= 80'
pj "flex: modes 2 and 3 an order or more below mode 1 (q2 < q1/10, q3 < q1/100)" \
   $res '.summary.max_mode_q as $m | $m[1] < $m[0] / 10 and $m[2] < $m[0] / 100'
pj "flex: f1 = 2.01 Hz at lift-off" $res '.modes.frequency[0][0] | . > 2.00 and . < 2.02'
pj "flex: f1 = 2.58 Hz at 100 s" \
   $res '(.modes.time | index(100)) as $j | .modes.frequency[$j][0] | . > 2.57 and . < 2.59'
pj "flex: the fuel (tank farthest from the c.g.) sloshes more than the LOX (x1.3)" \
   $res '.summary.max_slosh[0] > 1.3 * .summary.max_slosh[1]'
pj "flex: slosh persists, lightly damped (>= 10 local extrema of the fuel slosh in 80-100 s)" \
   $res '[range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 80) | .histories.slosh[0][$i]] as $m | [range(1; ($m | length) - 1) as $i | select(($m[$i] - $m[$i-1]) * ($m[$i+1] - $m[$i]) < 0)] | length >= 10'
pj "flex: no slosh instability (last 10 s below half the peak)" \
   $res '.summary.max_slosh[0] as $p | [range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 90) | .histories.slosh[0][$i] | fabs] | max < 0.5 * $p'
# attitude, angle of attack and gimbal as in Fig. 6: the same bands as the rigid flight
pj "flex: alpha about 7 deg early (15-40 s: 5.5-8.5)" $res 'win("alpha"; 15; 40) | absmax | . >= 5.5 and . <= 8.5'
pj "flex: alpha within 4-5 deg near max q (65-85 s: 3-5.5)" $res 'win("alpha"; 65; 85) | absmax | . >= 3 and . <= 5.5'
pj "flex: gimbal maxima about 4.5 deg (3-6), no saturation" \
   $res '(.summary.max_gimbal.value | fabs | . >= 3 and . <= 6) and (.histories.delta | absmax < 7.9)'
# slight high-frequency content in the gimbal angle: the rms of delta minus its 1-s running
# mean is larger with bending and slosh than in the rigid flight, and still small (< 0.5 deg)
hf() { jq "$JQ_LIB"' .histories.delta as $d | [range(5; ($d | length) - 5) as $i |
  ($d[$i] - ([$d[$i-5:$i+6][]] | add / 11))] | map(. * .) | (add / length) | sqrt' "$1"; }
hf_f=$(hf $res); hf_r=$(hf $rg)
check "flex: slight high-frequency content in the gimbal angle ($hf_f vs rigid $hf_r deg rms)" \
  python3 -c "import sys; f, r = $hf_f, $hf_r; sys.exit(0 if f > r and f < 0.5 else 1)"
pj "flex: bending moment at L/3 larger than at 0.15 L" \
   $res '.summary.stations[1] as $b | .summary.stations[0] as $a | ([$b.max, -$b.min] | max) > ([$a.max, -$a.min] | max)'
pj "flex: oscillations in the bending moment between 40 and 70 s (>= 6 local extrema)" \
   $res 'win("t"; 40; 70) as $t | [range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 40 and .histories.t[$i] <= 70) | .histories.bending_moment[1][$i]] as $m | [range(1; ($m | length) - 1) as $i | select(($m[$i] - $m[$i-1]) * ($m[$i+1] - $m[$i]) < 0)] | length >= 6'
pj "flex: large bending-moment reversal at about 75 s (sign change 72-80 s)" \
   $res '(at("bending_moment"; 72)) as $x | .histories.bending_moment[1] as $m | (.histories.t | indices(72.0)[0]) as $i0 | (.histories.t | indices(80.0)[0]) as $i1 | ([$m[$i0:$i1+1][] | . > 0] | unique | length) == 2'
pj "flex: the reversal is large (swing > 1.5x the peak within 68-82 s)" \
   $res '[range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 68 and .histories.t[$i] <= 82) | .histories.bending_moment[1][$i]] as $m | (($m | max) - ($m | min)) > 1.5 * ([$m | max, -($m | min)] | max)'
pj "flex: the bending-moment peaks lie near the reversal (68-80 s)" \
   $res '.summary.stations[1] | (.time_of_max >= 68 and .time_of_max <= 80) and (.time_of_min >= 68 and .time_of_min <= 80)'
pj "flex: elastic response raises the peak by a small percentage over the rigid flight (0-15 %)" \
   $res '.summary.rigid_comparison.peak_ratio | all(. > 1.0 and . < 1.15)'
# loads close: shear and moment at the aft end vanish (all loads summed) to 5e-4 of the peak.
# Only the time interpolation of modal products (aero integrals of phi_i phi_j) differs from
# the nodal load sum; it peaks with the elastic rates in the wind steps (1.4e-4 measured at
# 65.5 s); MODEL.md §8.4 quotes 7e-4 for its reference.  Shear: per 10 ft of arm.
pj "flex: aft-end closure of bending moment and shear" \
   $res '(.summary.stations | map([.max, -.min] | max) | max) as $p | (.histories.closure_moment | absmax) < 5e-4 * $p and (.histories.closure_shear | absmax) < 5e-4 * $p / 10'

# past burnout (150 s) the liquid is not settled: the tank slosh analogues stop, the
# coordinates are held and the result says so
jq '.integration.t_final = 200 | .outputs.compare_rigid = false' ex.json > coast.json
"$FA" run coast.json -o coast_res.json 2>"$work/err"
check "coast past burnout flies" test $? -eq 0
check_jq "coast: a warning names the tanks and the time" coast_res.json \
  '[.warnings[] | select(.path == "vehicle.tanks" and (.message | test("150")))] | length == 1'
check_jq "coast: slosh coordinates held after burnout" coast_res.json \
  '[range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 151) | .histories.slosh[][$i]] as $z | ($z | length) > 0 and ([range(0; .histories.t | length) as $i | select(.histories.t[$i] >= 151) | [.histories.slosh[0][$i], .histories.slosh[1][$i]]] | unique | length) == 1'
