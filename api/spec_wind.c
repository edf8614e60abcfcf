/* Spec section `wind`: altitude tables (headwind, or speed + direction), or a file's text read
 * by libfawind (wind/wind.h): `sounding` (any format it reads) or `csv`.  Speed
 * and direction give both components (WINDS.md §1): the headwind W cos(dir - A) and the
 * crosswind W sin(dir - A), positive blowing from the right of the flight toward its left,
 * which the yaw plane flies; a headwind alone has no crosswind. */
#include "spec_sections.h"

#include "wind/wind.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
static double head_of(double speed, double dir_rad, double az_rad)
{
    return speed * cos(dir_rad - az_rad);
}

static double cross_of(double speed, double dir_rad, double az_rad)
{
    return speed * sin(dir_rad - az_rad);
}

/* The crosswind of n levels of speed and direction (radians) into job memory. */
static double *crosswind(aps_ctx *p, const double *speed, const double *dir_rad, double az,
                         size_t n)
{
    double *c = aps_alloc(p, n, sizeof *c);
    for (size_t i = 0; c && i < n; i++) c[i] = cross_of(speed[i], dir_rad[i], az);
    return c;
}

/* ---- wind.sounding (and wind.csv): a file's text read by libfawind (docs/wind.md) ---- */

static const char *const format_names[] = {"auto", "csv", "uwyo", "esc", "sharppy", "igra", NULL};
static const char *const heights_names[] = {"msl", "agl", NULL};
static const char *const above_names[] = {"hold", "refuse", "extend", NULL};

/* Spec length units per m and speed units per m/s (the spec's unit system). */
static double per_m(fa_units u) { return u == FA_UNITS_US ? 1.0 / WIND_FT : 1.0; }

static void kv_len(api_sb *b, const char *k, double v, double f)
{
    api_sb_printf(b, ",\"%s\":", k);
    api_sb_num(b, isfinite(v) ? v * f : NAN);
}

static void kv_peak(api_sb *b, const char *k, wind_peak pk, double fv, double fa)
{
    api_sb_printf(b, ",\"%s\":{\"value\":", k);
    api_sb_num(b, isfinite(pk.value) ? pk.value * fv : NAN);
    api_sb_puts(b, ",\"altitude\":");
    api_sb_num(b, isfinite(pk.alt) ? pk.alt * fa : NAN);
    api_sb_putc(b, '}');
}

/* The members of result.wind_qc known before the flight (no braces; docs/results.md). */
static char *qc_members(const wind_profile *w, double az, double held_below, int above,
                        fa_units u)
{
    const wind_qc *q = &w->qc;
    double f = per_m(u);
    api_sb b;
    api_sb_init(&b);
    api_sb_printf(&b, "\"format\":\"%s\",\"levels_read\":%zu,\"levels_used\":%zu,\"dropped\":[",
                  wind_format_name(w->format), q->levels_read, q->levels_used);
    for (size_t i = 0; i < q->n_dropped; i++) {
        char m[320];
        wind_drop_message(w, &q->dropped[i], m, sizeof m);
        api_sb_printf(&b, "%s{\"line\":%zu,\"code\":\"%s\",\"reason\":", i ? "," : "",
                      q->dropped[i].line, wind_drop_code(q->dropped[i].reason));
        api_sb_str(&b, m);
        api_sb_putc(&b, '}');
    }
    api_sb_printf(&b, "],\"dropped_total\":%zu,\"dropped_truncated\":%s,\"gaps\":[",
                  q->dropped_total, q->dropped_total > q->n_dropped ? "true" : "false");
    for (size_t i = 0; i < q->n_gaps; i++) {
        api_sb_printf(&b, "%s{\"bottom\":", i ? "," : "");
        api_sb_num(&b, q->gaps[i].bottom * f);
        api_sb_puts(&b, ",\"top\":");
        api_sb_num(&b, q->gaps[i].top * f);
        api_sb_printf(&b, ",\"line_bottom\":%zu,\"line_top\":%zu}", q->gaps[i].line_bottom,
                      q->gaps[i].line_top);
    }
    api_sb_puts(&b, "],\"notes\":[");
    for (size_t i = 0; i < q->n_notes; i++) {
        api_sb_printf(&b, "%s{\"line\":%zu,\"text\":", i ? "," : "", q->notes[i].line);
        api_sb_str(&b, q->notes[i].text);
        api_sb_putc(&b, '}');
    }
    api_sb_putc(&b, ']');
    kv_len(&b, "bottom", w->alt[0], f);
    kv_len(&b, "top", w->alt[w->n - 1], f);
    kv_len(&b, "station_elevation", w->station_elevation, f);
    api_sb_printf(&b, ",\"heights\":\"%s\",\"geopotential\":%s,\"file_units\":{\"height\":",
                  heights_names[w->heights], w->geopotential ? "true" : "false");
    api_sb_str(&b, w->height_unit);
    api_sb_puts(&b, ",\"speed\":");
    api_sb_str(&b, w->speed_unit);
    api_sb_puts(&b, "},\"station\":");
    api_sb_str(&b, w->station);
    if (w->year > 0)
        api_sb_printf(&b, ",\"time\":\"%04d-%02d-%02dT%02d:%02dZ\"", w->year, w->month, w->day,
                      w->hour < 0 ? 0 : w->hour, w->minute < 0 ? 0 : w->minute);
    else
        api_sb_puts(&b, ",\"time\":null");
    api_sb_puts(&b, ",\"flight_azimuth\":");
    api_sb_num(&b, w->in_plane_only ? NAN : az);
    api_sb_printf(&b, ",\"in_plane_only\":%s", w->in_plane_only ? "true" : "false");
    kv_len(&b, "held_below", held_below, 1.0);
    api_sb_printf(&b, ",\"above_top\":\"%s\",\"extended_with\":", above_names[above]);
    if (w->extended_with[0]) api_sb_str(&b, w->extended_with);
    else api_sb_puts(&b, "null");
    kv_len(&b, "extended_from", w->extended_from, f);
    return api_sb_take(&b);
}

/* The members of result.summary.wind from wind_profile_stats (spec units). */
static char *stats_members(const wind_profile *w, double az, fa_units u)
{
    wind_stats st;
    if (wind_profile_stats(w, w->in_plane_only ? 0 : az, &st, NULL) != WIND_OK) return NULL;
    double f = per_m(u);
    api_sb b;
    api_sb_init(&b);
    api_sb_puts(&b, "\"source\":\"profile\"");
    kv_peak(&b, "peak_speed", st.speed, f, f);
    kv_peak(&b, "peak_headwind", st.headwind, f, f);
    kv_peak(&b, "peak_tailwind", st.tailwind, f, f);
    kv_peak(&b, "peak_crosswind", st.crosswind, f, f);
    kv_peak(&b, "shear_1km", st.shear_1km, f, f);
    kv_peak(&b, "shear_100m", st.shear_100m, f, f);
    kv_peak(&b, "headwind_shear_1km", st.head_shear_1km, f, f);
    kv_peak(&b, "headwind_shear_100m", st.head_shear_100m, f, f);
    return api_sb_take(&b);
}

/* wind.select {"date": "YYYY-MM-DD", "hour": HH} into o. */
static void parse_select(aps_ctx *p, const cJSON *w, cJSON *ew, wind_read_opts *o)
{
    static const char *const keys[] = {"date", "hour", "index", NULL};
    size_t m;
    const cJSON *sel = aps_obj_member(p, w, "select", OPT, keys, &m);
    if (sel) {
        cJSON *es = aps_echo_obj(p, ew, "select");
        char date[16];
        if (aps_get(sel, "date") && aps_str_member(p, sel, es, "date", "", date, sizeof date)) {
            int y, mo, d;
            char end;
            if (sscanf(date, "%4d-%2d-%2d%c", &y, &mo, &d, &end) != 3 || mo < 1 || mo > 12 ||
                d < 1 || d > 31) {
                size_t md = aps_push(p, "date");
                aps_issue(p, "must be a date YYYY-MM-DD, got \"%s\"", date);
                aps_pop(p, md);
            } else {
                o->year = y;
                o->month = mo;
                o->day = d;
            }
        }
        double h;
        if (aps_get(sel, "hour") && aps_int_member(p, sel, es, "hour", REQ, 0, 0, 23, &h))
            o->hour = (int)h;
        double ix;
        if (aps_get(sel, "index") &&
            aps_int_member(p, sel, es, "index", REQ, 1, 1, (double)WIND_MAX_LEVELS, &ix))
            o->index = (size_t)ix;
    }
    aps_pop(p, m);
}

/* Reads wind.<member> (the path is at wind) with libfawind into headwind and crosswind
 * tables (spec units, job memory).  has_az: flight_azimuth was given and read into az.
 * Returns 1 with *alt, *head, *cross and *n set. */
static int parse_file(aps_ctx *p, const cJSON *w, cJSON *ew, fa_spec *s, const char *member,
                      int has_az, double az, double **alt, double **head, double **cross,
                      size_t *n)
{
    wind_read_opts o;
    wind_read_opts_init(&o);
    int csv = !strcmp(member, "csv"), ok = 1, fmt = csv ? WIND_FORMAT_CSV : 0, hts = 0;
    int above = WIND_ABOVE_HOLD;
    o.csv_units = p->units == FA_UNITS_US ? WIND_UNITS_US : WIND_UNITS_SI;
    if (!csv) ok &= aps_enum_member(p, w, ew, "format", format_names, 0, &fmt);
    ok &= aps_enum_member(p, w, ew, "heights", heights_names, 0, &hts);
    ok &= aps_enum_member(p, w, ew, "above_top", above_names, 0, &above);
    if (aps_get(w, "station_elevation")) {
        double se;
        if (aps_num_member(p, w, ew, "station_elevation", REQ, 0, R_ANY, 1, &se))
            o.station_elevation = se / per_m(p->units);
        else ok = 0;
    }
    size_t n0 = p->n_issues;
    parse_select(p, w, ew, &o);
    ok &= p->n_issues == n0;
    o.format = (wind_format)fmt;
    o.heights = (wind_heights)hts;
    if (o.heights == WIND_HEIGHTS_AGL && !isfinite(o.station_elevation)) {
        size_t mh = aps_push(p, "heights");
        aps_issue(p, "\"agl\" needs \"station_elevation\" (the heights are above the station)");
        aps_pop(p, mh);
        ok = 0;
    }
    size_t mc = aps_push(p, member);
    const cJSON *c = aps_get(w, member);
    if (!cJSON_IsString(c) || !c->valuestring) {
        aps_issue(p, "must be a string (%s), got %s",
                  csv ? "CSV text with a header row" : "the sounding file's text", aps_tname(c));
        aps_pop(p, mc);
        return 0;
    }
    aps_echo_ref(p, ew, member, c);
    if (!ok) {
        aps_pop(p, mc);
        return 0;
    }
    wind_profile *wp = NULL, *ext = NULL, *nasa = NULL;
    wind_error err = {0};
    int rc = wind_read(c->valuestring, strlen(c->valuestring), &o, &wp, &err);
    int done = 0;
    if (rc == WIND_ENOMEM) {
        p->oom = 1;
    } else if (rc == WIND_ETOOFEW && wp) {
        api_sb b;
        api_sb_init(&b);
        for (size_t i = 0; i < wp->qc.n_dropped && i < 5; i++) {
            char m[320];
            wind_drop_message(wp, &wp->qc.dropped[i], m, sizeof m);
            api_sb_printf(&b, "%sline %zu: %s", i ? "; " : "", wp->qc.dropped[i].line, m);
        }
        if (wp->qc.dropped_total > 5) api_sb_printf(&b, "; and %zu more", wp->qc.dropped_total - 5);
        aps_issue(p, "fewer than 2 usable levels (%zu read, %zu used)%s%s", wp->qc.levels_read,
                  wp->qc.levels_used, b.p ? ": " : "", b.p ? b.p : "");
        api_sb_free(&b);
    } else if (rc != WIND_OK) {
        if (err.line && !strstr(err.message, "line"))
            aps_issue(p, "line %zu: %s", err.line, err.message);
        else
            aps_issue(p, "%s", err.message[0] ? err.message : wind_strerror(rc));
    } else if (wp->in_plane_only && has_az >= 0 && aps_get(w, "flight_azimuth")) {
        aps_pop(p, mc);
        size_t ma = aps_push(p, "flight_azimuth");
        aps_issue(p, "not used: the csv gives the headwind alone, which is already in-plane");
        aps_pop(p, ma);
        aps_push(p, member);
    } else if (!wp->in_plane_only && has_az <= 0) {
        if (has_az < 0) {
            aps_pop(p, mc);
            size_t ma = aps_push(p, "flight_azimuth");
            aps_issue(p, "required member missing (the %s gives speed and direction: the "
                      "components depend on the flight's azimuth, which has no default)",
                      csv ? "csv" : "sounding");
            aps_pop(p, ma);
            aps_push(p, member);
        }
    } else {
        if (above == WIND_ABOVE_EXTEND) {
            wind_nasa_params np;
            wind_nasa_init(&np);
            if (np.top <= wp->alt[wp->n - 1]) np.top = wp->alt[wp->n - 1] + 10000.0;
            rc = wind_nasa_profile(&np, &nasa, &err);
            if (rc == WIND_OK) rc = wind_profile_extend(wp, nasa, "nasa", &ext, &err);
            if (rc == WIND_OK) { /* ext carries a copy of base's QC */
                wind_profile_free(&wp);
                wp = ext;
                ext = NULL;
            } else {
                aps_issue(p, "extending above the top: %s", err.message);
            }
        }
        if (rc == WIND_OK) {
            size_t k = wp->n;
            double *a = aps_alloc(p, k, sizeof *a), *h = aps_alloc(p, k, sizeof *h);
            double *x = wp->in_plane_only ? NULL : aps_alloc(p, k, sizeof *x);
            if (a && h && (x || wp->in_plane_only)) {
                wind_profile_components(wp, wp->in_plane_only ? 0 : az,
                                        p->units == FA_UNITS_US ? WIND_UNITS_US : WIND_UNITS_SI,
                                        a, h, x);
                double held = (a[0] - s->launch_altitude);
                api_job *j = p->job;
                snprintf(j->wind_src, sizeof j->wind_src, "wind.%s", member);
                free(j->wind_qc_json);
                free(j->wind_stats_json);
                j->wind_qc_json = qc_members(wp, az, held > 0 ? held : 0, above, p->units);
                j->wind_stats_json = stats_members(wp, az, p->units);
                j->wind_bottom = a[0];
                j->wind_top = a[k - 1];
                j->wind_above = above;
                /* refuse: a flight leaving the profile is flown on (the top wind held) and is
                 * NO-GO, a wind_table violation wherever it leaves (docs/spec.md) */
                s->allowables.wind_cover_flight = above == WIND_ABOVE_REFUSE;
                j->n_wind_gaps = 0;
                for (size_t g = 0; g < wp->qc.n_gaps && g < FA_WIND_GAPS_MAX; g++) {
                    j->wind_gaps[g][0] = wp->qc.gaps[g].bottom * per_m(p->units);
                    j->wind_gaps[g][1] = wp->qc.gaps[g].top * per_m(p->units);
                    j->n_wind_gaps++;
                }
                if (!j->wind_qc_json) p->oom = 1;
                *alt = a;
                *head = h;
                *cross = x;
                *n = k;
                done = 1;
            }
        }
    }
    wind_profile_free(&ext);
    wind_profile_free(&nasa);
    wind_profile_free(&wp);
    aps_pop(p, mc);
    return done;
}

/* summary.wind of a table wind: its profile rebuilt in the flight's frame (a wind from
 * direction - azimuth: u = -crosswind, v = -headwind, WINDS.md §1), so the statistics at
 * azimuth 0 are those of the flown components.  Skipped (summary.wind null) when the tables
 * are not a valid profile: the engine's validation reports why. */
static void table_stats(aps_ctx *p, const double *alt, const double *head, const double *cross,
                        size_t n)
{
    wind_profile *w = NULL;
    if (wind_profile_new(n, &w, NULL) != WIND_OK) {
        if (n <= WIND_MAX_LEVELS) p->oom = 1;
        return;
    }
    double f = 1.0 / per_m(p->units); /* m per spec length unit */
    for (size_t i = 0; i < n; i++) {
        w->alt[i] = alt[i] * f;
        w->u[i] = cross ? -cross[i] * f : 0.0;
        w->v[i] = -head[i] * f;
    }
    w->in_plane_only = cross == NULL;
    wind_profile_update_polar(w);
    if (wind_profile_check(w, NULL) == WIND_OK) {
        free(p->job->wind_stats_json);
        p->job->wind_stats_json = stats_members(w, 0, p->units);
    }
    wind_profile_free(&w);
}

void aps_parse_wind(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"altitude", "headwind", "speed", "direction",
                                       "flight_azimuth", "csv", "sounding", "format",
                                       "station_elevation", "heights", "above_top", "select",
                                       NULL};
    static const char *const file_only[] = {"format", "station_elevation", "heights",
                                            "above_top", "select", NULL};
    size_t m;
    const cJSON *w = aps_obj_member(p, root, "wind", OPT, keys, &m);
    if (!w) {
        /* absent: calm (not echoed; docs/spec.md) */
        aps_pop(p, m);
        return;
    }
    cJSON *ew = aps_echo_obj(p, echo, "wind");
    int f_csv = aps_get(w, "csv") != NULL;
    int f_snd = aps_get(w, "sounding") != NULL;
    int f_head = aps_get(w, "headwind") != NULL;
    int f_speed = aps_get(w, "speed") != NULL || aps_get(w, "direction") != NULL;
    int forms = f_csv + f_snd + f_head + f_speed;
    if (forms != 1) {
        if (forms == 0)
            aps_issue(p,
                      "needs \"altitude\" with \"headwind\" or with \"speed\" and \"direction\", "
                      "or \"sounding\", or \"csv\"");
        else
            aps_issue(p, "give one form only: \"headwind\", \"speed\" + \"direction\", "
                         "\"sounding\", or \"csv\"");
        aps_pop(p, m);
        return;
    }
    for (size_t i = 0; file_only[i]; i++)
        if (aps_get(w, file_only[i]) && !f_snd && !(f_csv && strcmp(file_only[i], "format"))) {
            size_t mk = aps_push(p, file_only[i]);
            aps_issue(p, "used only with \"sounding\"%s", strcmp(file_only[i], "format")
                                                              ? " or \"csv\"" : "");
            aps_pop(p, mk);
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
    double *alt = NULL, *head = NULL, *cross = NULL;
    size_t n = 0;
    if (f_csv || f_snd) {
        if (aps_get(w, "altitude")) {
            size_t ma = aps_push(p, "altitude");
            aps_issue(p, "not allowed with \"%s\" (the altitudes are the file's)",
                      f_csv ? "csv" : "sounding");
            aps_pop(p, ma);
        }
        int has = aps_get(w, "flight_azimuth") ? have_az : -1;
        if (!parse_file(p, w, ew, s, f_csv ? "csv" : "sounding", has, az / FA_DEG, &alt, &head,
                        &cross, &n))
            alt = head = cross = NULL;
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
                cross = crosswind(p, sp, dir, az, na);
                head = sp; /* derived in place: speed array becomes the headwind */
                for (size_t i = 0; i < na; i++) head[i] = head_of(sp[i], dir[i], az);
            }
        }
        if (!ok) alt = head = cross = NULL;
        n = na;
    }
    if (alt && head) {
        if (!f_csv && !f_snd) table_stats(p, alt, head, cross, n);
        s->wind.n = n;
        s->wind.x = alt;
        s->wind.y = head;
        if (cross) s->crosswind = (fa_table){n, alt, cross};
    }
    aps_pop(p, m);
}

