# The example converted to SI units flies the same flight (sourced by tests/cli/run.sh after
# the example's result $res exists).  Every dimensional member is converted with exact
# factors; peaks must agree with the US flight within 2e-4 relative (the tolerances act on
# states in m instead of ft, so the step sequence differs slightly: the flight itself agrees
# to ~1e-6), and a unit slip anywhere (parser, atmosphere, g0, stiffness, inertia) is a
# factor of 0.3048, 14.59, 4.448 or their products.

FT=0.3048; SLUG=14.59390293720636; LBF=4.4482216152605
jq --argjson ft $FT --argjson sl $SLUG --argjson lb $LBF '
  def L: . * $ft; def M: . * $sl; def F: . * $lb;
  .units = "SI"
  | .vehicle.length |= L | .vehicle.diameter |= L | .vehicle.nose_length |= L
  | .vehicle.segments |= map(.from |= L | .to |= L | .mass |= M)
  | .vehicle.point_masses |= map(.station |= L | .mass |= M | .inertia |= (M * $ft * $ft))
  | .vehicle.tanks |= map(.bottom |= L | .radius |= L | .density |= (M / ($ft * $ft * $ft)) | .propellant_mass |= M)
  | .vehicle.structure.stiffness.station |= map(L) | .vehicle.structure.stiffness.EI |= map(F * $ft * $ft)
  | .vehicle.propulsion.thrust.value |= map(F) | .vehicle.propulsion.nozzle_exit_area |= (. * $ft * $ft)
  | .vehicle.propulsion.mass_flow |= M | .vehicle.propulsion.gimbal_station |= L
  | .vehicle.propulsion.engine_mass |= M | .vehicle.propulsion.engine_cg_offset |= L
  | .vehicle.propulsion.engine_inertia |= (M * $ft * $ft)
  | .vehicle.aerodynamics.normal |= map(
      (if has("tip") then .tip |= L else . end) | (if has("length") then .length |= L else . end)
      | (if has("start") then .start |= L else . end) | (if has("decay_length") then .decay_length |= L else . end)
      | (if has("from") then .from |= L else . end) | (if has("to") then .to |= L else . end))
  | .control.attitude_sensor_station |= L | .control.rate_sensor_station |= L
  | .trajectory.launch_altitude |= L
  | .wind.altitude |= map(L) | .wind.headwind |= map(L)
  | .outputs.stations |= map(L)
  | .integration.atol |= (. * $ft)
' ex.json > ex_si.json
expect_rc "validate the example in SI" 0 "$FA" validate ex_si.json
expect_rc "run the example in SI" 0 "$FA" run ex_si.json -o res_si.json
si_close() { # NAME JQ_US JQ_SI FACTOR [TOL]: US value * FACTOR == SI value within TOL (2e-4)
  local a b tol=${5:-2e-4}
  a=$(jq "$2" "$res"); b=$(jq "$3" res_si.json)
  check "SI: $1 ($a x $4 vs $b)" python3 -c "import sys; a, b, f = $a, $b, $4; sys.exit(0 if abs(a * f - b) <= $tol * abs(a * f) else 1)"
}
check_jq "SI: units say SI" res_si.json '.unit_system == "SI" and (.units.altitude == "m") and (.units.dynamic_pressure | test("Pa|N"))'
si_close "max q" '.summary.max_q.value' '.summary.max_q.value' "$LBF / ($FT * $FT)"
si_close "time of max q" '.summary.max_q.time' '.summary.max_q.time' 1
si_close "altitude at max q" '.summary.max_q.altitude' '.summary.max_q.altitude' $FT
si_close "Mach at max q" '.summary.max_q.mach' '.summary.max_q.mach' 1
si_close "max gimbal" '.summary.max_gimbal.value' '.summary.max_gimbal.value' 1
# the beam eigenproblem does not involve the integrator: the same to round-off (5e-11 seen)
si_close "first-mode frequency at lift-off" '.modes.frequency[0][0]' '.modes.frequency[0][0]' 1 1e-9
si_close "third-mode frequency at 100 s" '.modes.frequency[10][2]' '.modes.frequency[10][2]' 1 1e-9
si_close "first-mode generalized mass" '.modes.generalized_mass[0][0]' '.modes.generalized_mass[0][0]' $SLUG 1e-9
si_close "first-mode deflection" '.summary.max_mode_q[0]' '.summary.max_mode_q[0]' $FT
si_close "fuel slosh" '.summary.max_slosh[0]' '.summary.max_slosh[0]' $FT
si_close "peak bending moment at L/3" '.summary.stations[1].min' '.summary.stations[1].min' "$LBF * $FT"
si_close "mass at 50 s" '.histories.mass[500]' '.histories.mass[500]' $SLUG
