/* The engine names the fields of its problems and warnings in its own terms (fa_spec
 * members: "ode.rtol", "tanks[1]", "wind.x"); this table is where they meet the JSON schema
 * (docs/spec.md). */
#include "internal.h"
#include "spec_job.h"

#include <stdio.h>
#include <string.h>

/* fa_spec member -> JSON path.  "[]" stands for an index, carried over in order ("tanks[2].mass0"
 * -> "vehicle.tanks[2].propellant_mass"); what follows the longest listed member is kept
 * ("stiffness.y[4]" -> "vehicle.structure.stiffness.EI[4]").  A member not listed keeps its name
 * (the engine's fields are all listed; a JSON path passes through unchanged, so mapping twice is
 * harmless). */
static const struct {
    const char *field, *path;
} paths[] = {
    {"length", "vehicle.length"},
    {"diameter", "vehicle.diameter"},
    {"ref_area", "vehicle.reference_area"},
    {"nose_length", "vehicle.nose_length"},
    {"table_times", "vehicle.table_times"},
    {"segments", "vehicle.segments"},
    {"segments[].x0", "vehicle.segments[].from"},
    {"segments[].x1", "vehicle.segments[].to"},
    {"points", "vehicle.point_masses"},
    {"points[].x", "vehicle.point_masses[].station"},
    {"tanks", "vehicle.tanks"},
    {"tanks[].x_bottom", "vehicle.tanks[].bottom"},
    {"tanks[].mass0", "vehicle.tanks[].propellant_mass"},
    {"tanks[].ullage_pressure.x", "vehicle.tanks[].ullage_pressure.time"},
    {"tanks[].ullage_pressure.y", "vehicle.tanks[].ullage_pressure.value"},
    {"slosh_given", "vehicle.slosh"},
    {"slosh_given[].mass.x", "vehicle.slosh[].time"},
    {"slosh_given[].mass.y", "vehicle.slosh[].mass"},
    {"slosh_given[].station.y", "vehicle.slosh[].station"},
    {"slosh_given[].frequency_hz", "vehicle.slosh[].frequency"},
    {"slosh_given[].frequency_hz.y", "vehicle.slosh[].frequency"},
    {"slosh_given[].damping.y", "vehicle.slosh[].damping"},
    {"stiffness", "vehicle.structure.stiffness"},
    {"stiffness.x", "vehicle.structure.stiffness.station"},
    {"stiffness.y", "vehicle.structure.stiffness.EI"},
    {"n_elements", "vehicle.structure.elements"},
    {"n_modes", "vehicle.structure.modes"},
    {"modal_damping", "vehicle.structure.damping"},
    {"modes_given", "vehicle.modes"},
    {"modes_given.n_modes", "vehicle.modes.frequency[0]"},
    {"modes_given.times", "vehicle.modes.time"},
    {"modes_given.stations", "vehicle.modes.station"},
    {"modes_given.frequency_hz", "vehicle.modes.frequency"},
    {"thrust", "vehicle.propulsion.thrust"},
    {"thrust.x", "vehicle.propulsion.thrust.time"},
    {"thrust.y", "vehicle.propulsion.thrust.value"},
    {"nozzle_exit_area", "vehicle.propulsion.nozzle_exit_area"},
    {"mass_flow", "vehicle.propulsion.mass_flow"},
    {"mass_flow.x", "vehicle.propulsion.mass_flow.time"},
    {"mass_flow.y", "vehicle.propulsion.mass_flow.value"},
    {"burnout_time", "vehicle.propulsion.burnout_time"},
    {"gimbal_station", "vehicle.propulsion.gimbal_station"},
    {"gimbaled_fraction", "vehicle.propulsion.gimbaled_fraction"},
    {"engine_mass", "vehicle.propulsion.engine_mass"},
    {"engine_cg_offset", "vehicle.propulsion.engine_cg_offset"},
    {"engine_inertia", "vehicle.propulsion.engine_inertia"},
    {"aero", "vehicle.aerodynamics.normal"},
    {"aero[].cn_alpha.x", "vehicle.aerodynamics.normal[].cn_alpha.mach"},
    {"aero[].cn_alpha.y", "vehicle.aerodynamics.normal[].cn_alpha.value"},
    {"axial_coeff", "vehicle.aerodynamics.axial"},
    {"axial_share", "vehicle.aerodynamics.axial_distribution"},
    {"axial_share[0]", "vehicle.aerodynamics.axial_distribution.nose"},
    {"axial_share[1]", "vehicle.aerodynamics.axial_distribution.body"},
    {"axial_share[2]", "vehicle.aerodynamics.axial_distribution.base"},
    {"axial_coeff.x", "vehicle.aerodynamics.axial.mach"},
    {"axial_coeff.y", "vehicle.aerodynamics.axial.ca"},
    {"control_on", "control.enabled"},
    {"gain_a", "control.gain_attitude"},
    {"gain_a.x", "control.gain_attitude.time"},
    {"gain_a.y", "control.gain_attitude.value"},
    {"gain_r", "control.gain_rate"},
    {"gain_r.x", "control.gain_rate.time"},
    {"gain_r.y", "control.gain_rate.value"},
    {"gain_i", "control.gain_integral"},
    {"gain_i.x", "control.gain_integral.time"},
    {"gain_i.y", "control.gain_integral.value"},
    {"filter_num", "control.filter.numerator"},
    {"filter_den", "control.filter.denominator"},
    {"actuator_tau", "control.actuator.tau"},
    {"actuator_omega", "control.actuator.omega"},
    {"actuator_zeta", "control.actuator.damping"},
    {"delta_max", "control.delta_max"},
    {"delta_rate_max", "control.delta_rate_max"},
    {"sensor_attitude_station", "control.attitude_sensor_station"},
    {"sensor_rate_station", "control.rate_sensor_station"},
    {"command_rate_feedforward", "control.command_rate_feedforward"},
    {"yaw_control", "control.yaw"},
    {"yaw_control.gain_a", "control.yaw.gain_attitude"},
    {"yaw_control.gain_a.x", "control.yaw.gain_attitude.time"},
    {"yaw_control.gain_a.y", "control.yaw.gain_attitude.value"},
    {"yaw_control.gain_r", "control.yaw.gain_rate"},
    {"yaw_control.gain_r.x", "control.yaw.gain_rate.time"},
    {"yaw_control.gain_r.y", "control.yaw.gain_rate.value"},
    {"yaw_control.gain_i", "control.yaw.gain_integral"},
    {"yaw_control.gain_i.x", "control.yaw.gain_integral.time"},
    {"yaw_control.gain_i.y", "control.yaw.gain_integral.value"},
    {"yaw_control.filter_num", "control.yaw.filter.numerator"},
    {"yaw_control.filter_den", "control.yaw.filter.denominator"},
    {"yaw_control.actuator_tau", "control.yaw.actuator.tau"},
    {"yaw_control.actuator_omega", "control.yaw.actuator.omega"},
    {"yaw_control.actuator_zeta", "control.yaw.actuator.damping"},
    {"yaw_control.delta_max", "control.yaw.delta_max"},
    {"yaw_control.delta_rate_max", "control.yaw.delta_rate_max"},
    {"launch_altitude", "trajectory.launch_altitude"},
    {"vertical_rise_time", "trajectory.vertical_rise"},
    {"pitch_kind", "trajectory.pitch_program"},
    {"pitch_table", "trajectory.pitch_program"},
    {"pitch_table.x", "trajectory.pitch_program.time"},
    {"pitch_table.y", "trajectory.pitch_program.theta"},
    {"kick_angle", "trajectory.pitch_program.kick_angle"},
    {"kick_duration", "trajectory.pitch_program.kick_duration"},
    {"wind", "wind"},
    {"wind.x", "wind.altitude"},
    {"wind.y", "wind.headwind"},
    {"crosswind", "wind"},
    {"crosswind.x", "wind.altitude"},
    {"crosswind.y", "wind.speed"},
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
    {"pitch_only", "model.pitch_only"},
    {"allowables", "allowables"},
    {"allowables.factor_of_safety", "allowables.factor_of_safety"},
    {"allowables.line", "allowables.line_load"},
    {"allowables.line[].x0", "allowables.line_load[].from"},
    {"allowables.line[].x1", "allowables.line_load[].to"},
    {"allowables.moment", "allowables.bending_moment"},
    {"allowables.moment[].x0", "allowables.bending_moment[].from"},
    {"allowables.moment[].x1", "allowables.bending_moment[].to"},
    {"allowables.gimbal", "allowables.gimbal"},
    {"allowables.gimbal_rate", "allowables.gimbal_rate"},
    {"allowables.q_alpha", "allowables.q_alpha"},
    {"allowables.window", "allowables.window"},
    {"nominal_mach_table.x", "model.nominal_mach.time"},
    {"nominal_mach_table.y", "model.nominal_mach.mach"},
};

#define MAX_IDX 4

/* Length of the part of field that pattern matches (0: none), ending at '.', '[' or the end;
 * the indices standing for "[]" into idx (as text spans). */
static size_t match(const char *pat, const char *field, const char *idx[MAX_IDX],
                    size_t idx_len[MAX_IDX], int *n_idx)
{
    const char *p = pat, *f = field;
    *n_idx = 0;
    while (*p) {
        if (p[0] == '[' && p[1] == ']') {
            if (*f != '[' || *n_idx >= MAX_IDX) return 0;
            size_t k = strspn(f + 1, "0123456789");
            if (!k || f[1 + k] != ']') return 0;
            idx[*n_idx] = f + 1;
            idx_len[(*n_idx)++] = k;
            f += k + 2;
            p += 2;
        } else if (*p++ != *f++) {
            return 0;
        }
    }
    if (*f && *f != '.' && *f != '[') return 0;
    return (size_t)(f - field);
}

const char *api_spec_path(const char *field, char *buf, size_t cap)
{
    if (!buf || !cap) return "";
    if (!field) field = "";
    /* the listed member matching the longest head of field */
    size_t best = 0, blen = 0;
    const char *idx[MAX_IDX], *bidx[MAX_IDX];
    size_t ilen[MAX_IDX], bilen[MAX_IDX];
    int ni, bni = 0;
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++) {
        size_t n = match(paths[i].field, field, idx, ilen, &ni);
        if (n > blen) {
            best = i;
            blen = n;
            bni = ni;
            memcpy(bidx, idx, sizeof idx);
            memcpy(bilen, ilen, sizeof ilen);
        }
    }
    if (!blen) {
        snprintf(buf, cap, "%s", field);
        return buf;
    }
    size_t k = 0;
    int used = 0;
    for (const char *p = paths[best].path; *p && k + 1 < cap; p++) {
        if (p[0] == '[' && p[1] == ']' && used < bni) {
            int w = snprintf(buf + k, cap - k, "[%.*s]", (int)bilen[used], bidx[used]);
            used++;
            p++;
            k = w > 0 && k + (size_t)w < cap ? k + (size_t)w : cap - 1;
        } else {
            buf[k++] = *p;
        }
    }
    buf[k] = 0;
    snprintf(buf + k, cap - k, "%s", field + blen);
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
    if (*out) { /* the profile's interpolated gaps, for the wind figure */
        (*out)->n_wind_gaps = job->n_wind_gaps;
        memcpy((*out)->wind_gaps, job->wind_gaps, sizeof job->wind_gaps);
    }
    char path[sizeof err->path];
    api_spec_path(err->path, path, sizeof path);
    memcpy(err->path, path, sizeof path);
    return rc;
}
