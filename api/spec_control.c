/* Spec section `control`: gains, filter, actuator, limits, sensors. */
#include "spec_sections.h"

#include <string.h>
/* Filter: {frequency, damping} or {numerator: [n0,n1,n2], denominator: [d0,d1]}. */
static void filter_from_freq(double f, double zeta, double num[3], double den[2])
{
    double w = 2.0 * FA_PI * f;
    num[0] = w * w;
    num[1] = num[2] = 0;
    den[0] = w * w;
    den[1] = 2.0 * zeta * w;
}

static void echo_filter_default(aps_ctx *p, cJSON *e, const fa_spec *s)
{
    /* show the default as frequency/damping when that form reproduces it exactly */
    if (s->filter_num[1] == 0 && s->filter_num[2] == 0 && s->filter_num[0] == s->filter_den[0] &&
        s->filter_den[0] > 0) {
        double w = sqrt(s->filter_den[0]);
        double f = aps_unscale(w, 2.0 * FA_PI), z = aps_unscale(s->filter_den[1] / 2.0, w);
        double num[3], den[2];
        filter_from_freq(f, z, num, den);
        if (num[0] == s->filter_num[0] && den[0] == s->filter_den[0] &&
            den[1] == s->filter_den[1]) {
            cJSON *o = aps_echo_obj(p, e, "filter");
            aps_echo_num(p, o, "frequency", f);
            aps_echo_num(p, o, "damping", z);
            return;
        }
    }
    cJSON *o = aps_echo_obj(p, e, "filter");
    double nd[3] = {s->filter_num[0], s->filter_num[1], s->filter_num[2]};
    aps_echo_add(p, o, "numerator", cJSON_CreateDoubleArray(nd, 3));
    aps_echo_add(p, o, "denominator", cJSON_CreateDoubleArray(s->filter_den, 2));
}

static void parse_filter(aps_ctx *p, const cJSON *c, cJSON *ec, fa_spec *s)
{
    static const char *const keys[] = {"frequency", "damping", "numerator", "denominator", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, c, "filter", OPT, keys, &m);
    if (!aps_get(c, "filter")) echo_filter_default(p, ec, s);
    if (o) {
        cJSON *eo = aps_echo_obj(p, ec, "filter");
        int fz = aps_get(o, "frequency") || aps_get(o, "damping");
        int nd = aps_get(o, "numerator") || aps_get(o, "denominator");
        if (fz && nd) {
            aps_issue(p,
                      "give either frequency and damping or numerator and denominator, not both");
        } else if (!fz && !nd) {
            aps_issue(p, "needs frequency and damping, or numerator and denominator");
        } else if (fz) {
            double f = 0, z = 0;
            int ok = aps_num_member(p, o, eo, "frequency", REQ, 0, R_POS, 1, &f);
            ok &= aps_num_member(p, o, eo, "damping", REQ, 0, R_POS, 1, &z);
            if (ok) filter_from_freq(f, z, s->filter_num, s->filter_den);
        } else {
            double *num = NULL, *den = NULL;
            size_t nn = 0, nd2 = 0;
            int ok = aps_num_array_member(p, o, eo, "numerator", REQ, 3, 3, R_ANY, 1, &num, &nn);
            ok &= aps_num_array_member(p, o, eo, "denominator", REQ, 2, 2, R_ANY, 1, &den, &nd2);
            if (ok) {
                memcpy(s->filter_num, num, 3 * sizeof *num);
                memcpy(s->filter_den, den, 2 * sizeof *den);
            }
        }
    }
    aps_pop(p, m);
}

void aps_parse_control(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"enabled", "gain_attitude", "gain_rate", "gain_integral",
                                       "filter", "actuator", "delta_max", "delta_rate_max",
                                       "attitude_sensor_station", "rate_sensor_station",
                                       "command_rate_feedforward", NULL};
    static const char *const akeys[] = {"tau", "omega", "damping", NULL};
    size_t m;
    const cJSON *c = aps_obj_member(p, root, "control", REQ, keys, &m);
    if (c) {
        cJSON *ec = aps_echo_obj(p, echo, "control");
        aps_bool_member(p, c, ec, "enabled", s->control_on, &s->control_on);
        aps_sched_member(p, c, ec, "gain_attitude", REQ, 0, "time", "value", R_ANY, R_ANY,
                         &s->gain_a);
        aps_sched_member(p, c, ec, "gain_rate", REQ, 0, "time", "value", R_ANY, R_ANY,
                         &s->gain_r);
        aps_sched_member(p, c, ec, "gain_integral", OPT, 0, "time", "value", R_ANY, R_ANY,
                         &s->gain_i);
        parse_filter(p, c, ec, s);
        size_t ma;
        const cJSON *a = aps_obj_member(p, c, "actuator", OPT, akeys, &ma);
        cJSON *ea = aps_echo_obj(p, ec, "actuator");
        aps_num_member(p, a, ea, "tau", OPT, s->actuator_tau, R_ANY, 1, &s->actuator_tau);
        aps_num_member(p, a, ea, "omega", OPT, s->actuator_omega, R_ANY, 1, &s->actuator_omega);
        aps_num_member(p, a, ea, "damping", OPT, s->actuator_zeta, R_ANY, 1, &s->actuator_zeta);
        aps_pop(p, ma);
        aps_num_member(p, c, ec, "delta_max", OPT, s->delta_max, R_ANY, FA_DEG, &s->delta_max);
        aps_num_member(p, c, ec, "delta_rate_max", OPT, s->delta_rate_max, R_ANY, FA_DEG,
                       &s->delta_rate_max);
        aps_num_member(p, c, ec, "attitude_sensor_station", REQ, 0, R_ANY, 1,
                       &s->sensor_attitude_station);
        aps_num_member(p, c, ec, "rate_sensor_station", REQ, 0, R_ANY, 1,
                       &s->sensor_rate_station);
        aps_bool_member(p, c, ec, "command_rate_feedforward", s->command_rate_feedforward,
                        &s->command_rate_feedforward);
    }
    aps_pop(p, m);
}

