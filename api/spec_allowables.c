/* Spec section `allowables` (LOADS.md §3-5): the factor of safety, line-load and
 * bending-moment allowables per station range, the controllability limits and the assessment
 * window.  Every member is optional, but the section needs one; values are in the spec's
 * units (line loads force per length, moments force times length, the gimbal in degrees). */
#include "spec_sections.h"

#include <string.h>

/* The station range {from, to} of one allowable at the current path (their rules are the
 * engine's: on the vehicle, from < to). */
static void station_range(aps_ctx *p, const cJSON *c, cJSON *ec, double *x0, double *x1)
{
    aps_num_member(p, c, ec, "from", REQ, 0, R_ANY, 1, x0);
    aps_num_member(p, c, ec, "to", REQ, 0, R_ANY, 1, x1);
}

static void parse_line(aps_ctx *p, const cJSON *o, cJSON *eo, fa_allowables *a)
{
    static const char *const keys[] = {"from", "to", "compression", "tension", NULL};
    size_t n, m;
    const cJSON *arr = aps_arr_member(p, o, "line_load", OPT, 1, API_MAX_TABLE, &n, &m);
    if (arr) {
        cJSON *ea = aps_echo_arr(p, eo, "line_load");
        fa_line_allowable *g = aps_alloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = arr->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be an object {from, to, compression, tension}, got %s",
                          aps_tname(c));
            } else {
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                fa_line_allowable *l = &g[i];
                station_range(p, c, ec, &l->x0, &l->x1);
                /* absent: 0 (none of that kind; the engine wants one of the two) */
                if (aps_get(c, "compression"))
                    aps_num_member(p, c, ec, "compression", REQ, 0, R_ANY, 1, &l->compression);
                if (aps_get(c, "tension"))
                    aps_num_member(p, c, ec, "tension", REQ, 0, R_ANY, 1, &l->tension);
            }
            aps_pop(p, mi);
        }
        a->line = g;
        a->n_line = g ? n : 0;
    }
    aps_pop(p, m);
}

static void parse_moment(aps_ctx *p, const cJSON *o, cJSON *eo, fa_allowables *a)
{
    static const char *const keys[] = {"from", "to", "value", NULL};
    size_t n, m;
    const cJSON *arr = aps_arr_member(p, o, "bending_moment", OPT, 1, API_MAX_TABLE, &n, &m);
    if (arr) {
        cJSON *ea = aps_echo_arr(p, eo, "bending_moment");
        fa_moment_allowable *g = aps_alloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = arr->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be an object {from, to, value}, got %s", aps_tname(c));
            } else {
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                station_range(p, c, ec, &g[i].x0, &g[i].x1);
                aps_num_member(p, c, ec, "value", REQ, 0, R_ANY, 1, &g[i].value);
            }
            aps_pop(p, mi);
        }
        a->moment = g;
        a->n_moment = g ? n : 0;
    }
    aps_pop(p, m);
}

/* window: {"time": [t0, t1]} or {"mach": [m0, m1]}, both ends included. */
static void parse_window(aps_ctx *p, const cJSON *o, cJSON *eo, fa_allowables *a)
{
    static const char *const keys[] = {"time", "mach", NULL};
    size_t m;
    const cJSON *w = aps_obj_member(p, o, "window", OPT, keys, &m);
    if (w) {
        int ft = aps_get(w, "time") != NULL, fm = aps_get(w, "mach") != NULL;
        if (ft + fm != 1) {
            aps_issue(p, "give one of \"time\": [from, to] (s) or \"mach\": [from, to]");
        } else {
            cJSON *ew = aps_echo_obj(p, eo, "window");
            const char *k = ft ? "time" : "mach";
            double *v = NULL;
            size_t n = 0;
            if (aps_num_array_member(p, w, ew, k, REQ, 2, 2, R_ANY, 1, &v, &n)) {
                a->window = ft ? FA_WINDOW_TIME : FA_WINDOW_MACH;
                a->window_lo = v[0];
                a->window_hi = v[1];
            }
        }
    }
    aps_pop(p, m);
}

void aps_parse_allowables(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"factor_of_safety", "line_load", "bending_moment",
                                       "gimbal", "gimbal_rate", "q_alpha", "window", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, root, "allowables", OPT, keys, &m);
    if (o) {
        fa_allowables *a = &s->allowables;
        a->given = 1;
        if (!o->child) aps_issue(p, "needs at least one member (e.g. \"line_load\")");
        cJSON *eo = aps_echo_obj(p, echo, "allowables");
        aps_num_member(p, o, eo, "factor_of_safety", OPT, a->factor_of_safety, R_ANY, 1,
                       &a->factor_of_safety);
        parse_line(p, o, eo, a);
        parse_moment(p, o, eo, a);
        /* controllability limits; absent: the gimbal's is the command limit delta_max, the
           rate's the actuator's rate limit, q alpha none (not echoed) */
        /* 0 is the engine's "not given": a given limit must be > 0 (the parser's rule) */
        if (aps_get(o, "gimbal"))
            aps_num_member(p, o, eo, "gimbal", REQ, 0, R_POS, FA_DEG, &a->gimbal);
        if (aps_get(o, "gimbal_rate"))
            aps_num_member(p, o, eo, "gimbal_rate", REQ, 0, R_POS, FA_DEG, &a->gimbal_rate);
        if (aps_get(o, "q_alpha"))
            aps_num_member(p, o, eo, "q_alpha", REQ, 0, R_POS, 1, &a->q_alpha);
        parse_window(p, o, eo, a);
    }
    aps_pop(p, m);
}
