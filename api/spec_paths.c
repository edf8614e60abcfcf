/* The engine names the fields of its problems and warnings in its own terms (fa_spec
 * members: "ode.rtol", "tanks[1]", "wind.x"); this table is where they meet the JSON schema
 * (docs/spec.md). */
#include "internal.h"

#include <stdio.h>
#include <string.h>

/* fa_spec member -> JSON path.  A member not listed keeps its name (the engine's fields are
 * all listed; a JSON path passes through unchanged, so mapping twice is harmless). */
static const struct {
    const char *field, *path;
} paths[] = {
    {"length", "vehicle.length"},
    {"diameter", "vehicle.diameter"},
    {"ref_area", "vehicle.reference_area"},
    {"nose_length", "vehicle.nose_length"},
    {"table_times", "vehicle.table_times"},
    {"segments", "vehicle.segments"},
    {"points", "vehicle.point_masses"},
    {"tanks", "vehicle.tanks"},
    {"slosh_given", "vehicle.slosh"},
    {"stiffness", "vehicle.structure.stiffness"},
    {"stiffness.x", "vehicle.structure.stiffness.station"},
    {"stiffness.y", "vehicle.structure.stiffness.EI"},
    {"n_elements", "vehicle.structure.elements"},
    {"n_modes", "vehicle.structure.modes"},
    {"modal_damping", "vehicle.structure.damping"},
    {"modes_given", "vehicle.modes"},
    {"thrust", "vehicle.propulsion.thrust"},
    {"nozzle_exit_area", "vehicle.propulsion.nozzle_exit_area"},
    {"mass_flow", "vehicle.propulsion.mass_flow"},
    {"burnout_time", "vehicle.propulsion.burnout_time"},
    {"gimbal_station", "vehicle.propulsion.gimbal_station"},
    {"gimbaled_fraction", "vehicle.propulsion.gimbaled_fraction"},
    {"engine_mass", "vehicle.propulsion.engine_mass"},
    {"engine_cg_offset", "vehicle.propulsion.engine_cg_offset"},
    {"engine_inertia", "vehicle.propulsion.engine_inertia"},
    {"aero", "vehicle.aerodynamics.normal"},
    {"axial_coeff", "vehicle.aerodynamics.axial"},
    {"control_on", "control.enabled"},
    {"gain_a", "control.gain_attitude"},
    {"gain_r", "control.gain_rate"},
    {"gain_i", "control.gain_integral"},
    {"filter_num", "control.filter"},
    {"filter_den", "control.filter"},
    {"actuator_tau", "control.actuator.tau"},
    {"actuator_omega", "control.actuator.omega"},
    {"actuator_zeta", "control.actuator.damping"},
    {"delta_max", "control.delta_max"},
    {"delta_rate_max", "control.delta_rate_max"},
    {"sensor_attitude_station", "control.attitude_sensor_station"},
    {"sensor_rate_station", "control.rate_sensor_station"},
    {"command_rate_feedforward", "control.command_rate_feedforward"},
    {"launch_altitude", "trajectory.launch_altitude"},
    {"vertical_rise_time", "trajectory.vertical_rise"},
    {"pitch_kind", "trajectory.pitch_program"},
    {"pitch_table", "trajectory.pitch_program"},
    {"kick_angle", "trajectory.pitch_program.kick_angle"},
    {"kick_duration", "trajectory.pitch_program.kick_duration"},
    {"wind", "wind"},
    {"wind.x", "wind.altitude"},
    {"wind.y", "wind.headwind"},
    {"method", "integration.method"},
    {"ode.rtol", "integration.rtol"},
    {"ode.atol", "integration.atol"},
    {"ode.dt_initial", "integration.dt_initial"},
    {"ode.dt_min", "integration.dt_min"},
    {"ode.dt_max", "integration.dt_max"},
    {"ode.max_steps", "integration.max_steps"},
    {"t_final", "integration.t_final"},
    {"output_interval", "integration.output_interval"},
    {"stations", "outputs.stations"},
    {"envelope", "outputs.envelope"},
    {"compare_rigid", "outputs.compare_rigid"},
    {"equations", "model.equations"},
    {"nominal_mach_table", "model.nominal_mach"},
};

const char *api_spec_path(const char *field, char *buf, size_t cap)
{
    if (!buf || !cap) return "";
    if (!field) field = "";
    /* the longest listed member that field starts with, ending at '.', '[' or the end */
    size_t best = 0, blen = 0;
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++) {
        size_t n = strlen(paths[i].field);
        if (n > blen && strncmp(field, paths[i].field, n) == 0 &&
            (field[n] == 0 || field[n] == '.' || field[n] == '[')) {
            best = i;
            blen = n;
        }
    }
    if (blen) snprintf(buf, cap, "%s%s", paths[best].path, field + blen);
    else snprintf(buf, cap, "%s", field);
    return buf;
}

int api_job_run(const api_job *job, const fa_run_opts *opts, fa_result **out, fa_error *err)
{
    fa_error local;
    if (!err) err = &local;
    if (out) *out = NULL;
    if (!job || !out) {
        fa_error_set(err, FA_EINVAL, "", "no job or no result pointer");
        return FA_EINVAL;
    }
    int rc = fa_flight_run(api_job_spec(job), opts, out, err);
    char path[sizeof err->path];
    api_spec_path(err->path, path, sizeof path);
    memcpy(err->path, path, sizeof path);
    return rc;
}
