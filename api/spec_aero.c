/* Spec section `vehicle.aerodynamics`: axial coefficient table and normal-force components. */
#include "spec_sections.h"


void aps_parse_aero(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"axial", "normal", NULL};
    static const char *const kinds[] = {"nose", "afterbody", "band", NULL};
    static const char *const kn[] = {"kind", "tip", "length", "cn_alpha", NULL};
    static const char *const ka[] = {"kind", "start", "decay_length", "cn_alpha", NULL};
    static const char *const kb[] = {"kind", "from", "to", "cn_alpha", NULL};
    static const char *const *const kk[] = {kn, ka, kb};
    static const fa_aero_kind kind_of[] = {FA_AERO_NOSE_LINEAR, FA_AERO_EXP_DECAY,
                                           FA_AERO_UNIFORM};
    size_t m;
    const cJSON *o = aps_obj_member(p, v, "aerodynamics", REQ, keys, &m);
    if (o) {
        cJSON *eo = aps_echo_obj(p, ev, "aerodynamics");
        aps_table_member(p, o, eo, "axial", REQ, "mach", "ca", 1, API_MAX_TABLE, R_ANY, R_ANY, 1, 1,
                         &s->axial_coeff);
        size_t n, ma;
        const cJSON *a = aps_arr_member(p, o, "normal", REQ, 1, API_MAX_TABLE, &n, &ma);
        if (a) {
            cJSON *ea = aps_echo_arr(p, eo, "normal");
            fa_aero_component *g = aps_alloc(p, n, sizeof *g);
            size_t i = 0;
            for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
                size_t mi = aps_pushi(p, i);
                fa_aero_component *k = &g[i];
                int kind;
                if (!cJSON_IsObject(c)) {
                    aps_issue(p, "must be a component object, got %s", aps_tname(c));
                } else {
                    cJSON *ec = aps_echo_obj_in_array(p, ea);
                    if (aps_enum_member(p, c, ec, "kind", kinds, -1, &kind)) {
                        aps_check_keys(p, c, kk[kind]);
                        k->kind = kind_of[kind];
                        /* the stations as the engine holds them (its rules: x0, x1) */
                        if (kind == 0) {
                            double tip = 0, len = 0;
                            aps_num_member(p, c, ec, "tip", REQ, 0, R_ANY, 1, &tip);
                            aps_num_member(p, c, ec, "length", REQ, 0, R_ANY, 1, &len);
                            k->x1 = tip;
                            k->x0 = tip - len;
                        } else if (kind == 1) {
                            aps_num_member(p, c, ec, "start", REQ, 0, R_ANY, 1, &k->x1);
                            aps_num_member(p, c, ec, "decay_length", REQ, 0, R_ANY, 1,
                                           &k->decay_length);
                        } else {
                            aps_num_member(p, c, ec, "from", REQ, 0, R_ANY, 1, &k->x0);
                            aps_num_member(p, c, ec, "to", REQ, 0, R_ANY, 1, &k->x1);
                        }
                        aps_sched_member(p, c, ec, "cn_alpha", REQ, 0, "mach", "value", R_ANY,
                                         R_ANY, &k->cn_alpha);
                    }
                }
                aps_pop(p, mi);
            }
            s->aero = g;
            s->n_aero = n;
        }
        aps_pop(p, ma);
    }
    aps_pop(p, m);
}

