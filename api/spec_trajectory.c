/* Spec section `trajectory`: launch altitude, vertical rise, pitch program. */
#include "spec_sections.h"


void aps_parse_trajectory(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"launch_altitude", "vertical_rise", "pitch_program", NULL};
    static const char *const kinds[] = {"zero_lift", "table", NULL};
    static const char *const kz[] = {"kind", "kick_angle", "kick_duration", NULL};
    static const char *const kt[] = {"kind", "time", "theta", NULL};
    size_t m;
    const cJSON *t = aps_obj_member(p, root, "trajectory", REQ, keys, &m);
    if (t) {
        cJSON *et = aps_echo_obj(p, echo, "trajectory");
        aps_num_member(p, t, et, "launch_altitude", OPT, s->launch_altitude, R_ANY, 1,
                       &s->launch_altitude);
        aps_num_member(p, t, et, "vertical_rise", OPT, s->vertical_rise_time, R_ANY, 1,
                       &s->vertical_rise_time);
        size_t mp;
        const cJSON *pp = aps_obj_member(p, t, "pitch_program", OPT, NULL, &mp);
        if (pp || !aps_get(t, "pitch_program")) {
            cJSON *ep = aps_echo_obj(p, et, "pitch_program");
            int kind = s->pitch_kind == FA_PITCH_TABLE ? 1 : 0;
            if (aps_enum_member(p, pp, ep, "kind", kinds, kind, &kind)) {
                if (pp) aps_check_keys(p, pp, kind ? kt : kz);
                if (kind == 0) {
                    s->pitch_kind = FA_PITCH_ZERO_LIFT;
                    aps_num_member(p, pp, ep, "kick_angle", OPT, s->kick_angle, R_ANY, FA_DEG,
                                   &s->kick_angle);
                    aps_num_member(p, pp, ep, "kick_duration", OPT, s->kick_duration, R_ANY, 1,
                                   &s->kick_duration);
                } else {
                    s->pitch_kind = FA_PITCH_TABLE;
                    double *x = NULL, *y = NULL;
                    size_t nx = 0, ny = 0;
                    int ok = aps_num_array_member(p, pp, ep, "time", REQ, 1, API_MAX_TABLE, R_ANY,
                                                  1, &x, &nx);
                    ok &= aps_num_array_member(p, pp, ep, "theta", REQ, 1, API_MAX_TABLE, R_ANY,
                                               FA_DEG, &y, &ny);
                    if (ok && aps_same_len(p, "theta", ny, "time", nx)) {
                        s->pitch_table.n = nx;
                        s->pitch_table.x = x;
                        s->pitch_table.y = y;
                    }
                }
            }
        }
        aps_pop(p, mp);
    }
    aps_pop(p, m);
}

