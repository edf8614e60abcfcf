/* Spec section `wind`: altitude tables (headwind, or speed + direction) or csv text. */
#include "spec_sections.h"

#include <stdlib.h>
static double head_of(double speed, double dir_rad, double az_rad)
{
    return speed * cos(dir_rad - az_rad);
}

void aps_parse_wind(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"altitude", "headwind", "speed", "direction",
                                       "flight_azimuth", "csv", NULL};
    size_t m;
    const cJSON *w = aps_obj_member(p, root, "wind", OPT, keys, &m);
    if (!w) {
        /* absent: calm (not echoed; docs/spec.md) */
        aps_pop(p, m);
        return;
    }
    cJSON *ew = aps_echo_obj(p, echo, "wind");
    int f_csv = aps_get(w, "csv") != NULL;
    int f_head = aps_get(w, "headwind") != NULL;
    int f_speed = aps_get(w, "speed") != NULL || aps_get(w, "direction") != NULL;
    if (f_csv + f_head + f_speed != 1) {
        if (f_csv + f_head + f_speed == 0)
            aps_issue(p,
                      "needs \"altitude\" with \"headwind\" or with \"speed\" and \"direction\", "
                      "or \"csv\"");
        else
            aps_issue(p, "give one form only: \"headwind\", \"speed\" + \"direction\", or \"csv\"");
        aps_pop(p, m);
        return;
    }
    double az = 0;
    int have_az = 0;
    if (f_head && aps_get(w, "flight_azimuth")) {
        size_t ma = aps_push(p, "flight_azimuth");
        aps_issue(p, "used only with speed and direction (headwind is already in-plane)");
        aps_pop(p, ma);
    } else if (aps_get(w, "flight_azimuth") || f_speed) {
        have_az = aps_num_member(p, w, ew, "flight_azimuth", f_speed ? REQ : OPT, 0, R_ANY, FA_DEG,
                                 &az);
    }
    double *alt = NULL, *head = NULL;
    size_t n = 0;
    if (f_csv) {
        if (aps_get(w, "altitude")) {
            size_t ma = aps_push(p, "altitude");
            aps_issue(p, "not allowed with \"csv\" (the altitudes are a csv column)");
            aps_pop(p, ma);
        }
        size_t mc = aps_push(p, "csv");
        const cJSON *c = aps_get(w, "csv");
        if (!cJSON_IsString(c) || !c->valuestring) {
            aps_issue(p, "must be a string (CSV text with a header row), got %s", aps_tname(c));
        } else {
            double *a = NULL, *hd = NULL, *sp = NULL, *dir = NULL;
            size_t nn = 0;
            api_issues sub;
            api_issues_init(&sub);
            int rc = api_wind_csv(c->valuestring, p->units, p->path, &sub, &nn, &a, &hd, &sp,
                                  &dir);
            for (size_t i = 0; i < sub.n; i++)
                aps_issue_at(p, sub.items[i].path, sub.items[i].message);
            api_issues_free(&sub);
            if (rc == FA_OK && !hd && !aps_get(w, "flight_azimuth")) {
                aps_pop(p, mc);
                size_t ma = aps_push(p, "flight_azimuth");
                aps_issue(p, "required member missing (the csv gives speed and direction)");
                aps_pop(p, ma);
                aps_push(p, "csv");
                rc = FA_ESPEC;
            } else if (rc == FA_OK && !hd && !have_az) {
                rc = FA_ESPEC;
            }
            if (rc == FA_ENOMEM) p->oom = 1;
            if (rc == FA_OK) {
                if (!hd) {
                    hd = sp;
                    sp = NULL;
                    for (size_t i = 0; i < nn; i++) hd[i] = head_of(hd[i], dir[i] * FA_DEG, az);
                }
                alt = aps_job_adopt(p->job, a);
                head = aps_job_adopt(p->job, hd);
                a = hd = NULL;
                if (!alt || !head) p->oom = 1;
                n = nn;
                aps_echo_ref(p, ew, "csv", c);
            }
            free(a);
            free(hd);
            free(sp);
            free(dir);
        }
        aps_pop(p, mc);
    } else {
        size_t na = 0, nh = 0;
        int ok = aps_num_array_member(p, w, ew, "altitude", REQ, 2, API_MAX_WIND_LEVELS, R_ANY, 1,
                                      &alt, &na);
        if (f_head) {
            ok &= aps_num_array_member(p, w, ew, "headwind", REQ, 2, API_MAX_WIND_LEVELS, R_ANY, 1,
                                       &head, &nh);
            if (ok) ok = aps_same_len(p, "headwind", nh, "altitude", na);
        } else {
            double *sp = NULL, *dir = NULL;
            size_t ns = 0, nd = 0;
            /* speed >= 0: the parser's rule (the engine sees only the headwind) */
            int oks = aps_num_array_member(p, w, ew, "speed", REQ, 2, API_MAX_WIND_LEVELS, R_NONNEG,
                                           1, &sp, &ns);
            int okd = aps_num_array_member(p, w, ew, "direction", REQ, 2, API_MAX_WIND_LEVELS,
                                           R_ANY, FA_DEG, &dir, &nd);
            if (ok && oks) oks = aps_same_len(p, "speed", ns, "altitude", na);
            if (ok && okd) okd = aps_same_len(p, "direction", nd, "altitude", na);
            ok &= oks & okd & have_az;
            if (ok) {
                head = sp; /* derived in place: speed array becomes the headwind */
                for (size_t i = 0; i < na; i++) head[i] = head_of(sp[i], dir[i], az);
            }
        }
        if (!ok) alt = head = NULL;
        n = na;
    }
    if (alt && head) {
        s->wind.n = n;
        s->wind.x = alt;
        s->wind.y = head;
    }
    aps_pop(p, m);
}

