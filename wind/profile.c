/* The profile object: lifetime, interpolation (linear in u and v), headwind/crosswind,
 * messages about dropped levels, coverage of a flight, extension, statistics. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *wind_strerror(int status)
{
    switch (status) {
#define WIND_X_MSG(name, value, msg)                                                          \
    case name:                                                                                 \
        return msg;
        WIND_STATUS_LIST(WIND_X_MSG)
#undef WIND_X_MSG
    }
    return "unknown status";
}

static const char *const drop_codes[WIND_DROP_COUNT] = {
#define WIND_X_CODE(name, code, msg) code,
    WIND_DROP_LIST(WIND_X_CODE)
#undef WIND_X_CODE
};
static const char *const drop_phrases[WIND_DROP_COUNT] = {
#define WIND_X_PHRASE(name, code, msg) msg,
    WIND_DROP_LIST(WIND_X_PHRASE)
#undef WIND_X_PHRASE
};

const char *wind_drop_code(wind_drop_reason r)
{
    return (unsigned)r < WIND_DROP_COUNT ? drop_codes[r] : "unknown";
}

const char *wind_drop_phrase(wind_drop_reason r)
{
    return (unsigned)r < WIND_DROP_COUNT ? drop_phrases[r] : "unknown";
}

static const char *const format_names[] = {"auto", "csv", "uwyo", "esc", "sharppy", "igra",
                                           "synthetic"};

const char *wind_format_name(wind_format f)
{
    return (unsigned)f < sizeof format_names / sizeof *format_names ? format_names[f] : "unknown";
}

int wind_format_parse(const char *name, wind_format *out, wind_error *err)
{
    static const struct {
        const char *name;
        wind_format f;
    } alias[] = {{"auto", WIND_FORMAT_AUTO},   {"csv", WIND_FORMAT_CSV},
                 {"uwyo", WIND_FORMAT_UWYO},   {"wyoming", WIND_FORMAT_UWYO},
                 {"esc", WIND_FORMAT_ESC},     {"class", WIND_FORMAT_ESC},
                 {"cls", WIND_FORMAT_ESC},     {"sharppy", WIND_FORMAT_SHARPPY},
                 {"spc", WIND_FORMAT_SHARPPY}, {"igra", WIND_FORMAT_IGRA}};
    if (name)
        for (size_t i = 0; i < sizeof alias / sizeof *alias; i++)
            if (wl_ieq(name, name + strlen(name), alias[i].name)) {
                *out = alias[i].f;
                return WIND_OK;
            }
    wl_set_error(err, WIND_EINVAL, 0,
                 "format: unknown format \"%s\" (auto, csv, uwyo, esc, sharppy or igra)",
                 name ? name : "");
    return WIND_EINVAL;
}

const char *wind_above_name(wind_above_policy p)
{
    return p == WIND_ABOVE_REFUSE ? "refuse" : p == WIND_ABOVE_EXTEND ? "extend" : "hold";
}

double wl_direction(double u, double v)
{
    if (u == 0 && v == 0) return 0.0;
    double d = atan2(-u, -v) / WIND_DEG;
    if (d < 0) d += 360.0;
    if (d >= 360.0) d -= 360.0;
    return d;
}

void wl_qc_free(wind_qc *q)
{
    free(q->dropped);
    free(q->gaps);
    free(q->notes);
    memset(q, 0, sizeof *q);
}

int wl_profile_alloc(wind_profile *p, size_t n)
{
    size_t k = n ? n : 1;
    double **arr[5] = {&p->alt, &p->u, &p->v, &p->speed, &p->direction};
    for (int i = 0; i < 5; i++) {
        double *x = realloc(*arr[i], k * sizeof(double));
        if (!x) return WIND_ENOMEM;
        *arr[i] = x;
    }
    size_t *l = realloc(p->line, k * sizeof *l);
    if (!l) return WIND_ENOMEM;
    p->line = l;
    return WIND_OK;
}

int wind_profile_new(size_t n, wind_profile **out, wind_error *err)
{
    *out = NULL;
    if (n > WIND_MAX_LEVELS) {
        wl_set_error(err, WIND_EINVAL, 0, "%zu levels, at most %d", n, WIND_MAX_LEVELS);
        return WIND_EINVAL;
    }
    wind_profile *p = calloc(1, sizeof *p);
    if (!p || wl_profile_alloc(p, n) != WIND_OK) goto fail;
    size_t k = n ? n : 1;
    memset(p->alt, 0, k * sizeof(double));
    memset(p->u, 0, k * sizeof(double));
    memset(p->v, 0, k * sizeof(double));
    memset(p->speed, 0, k * sizeof(double));
    memset(p->direction, 0, k * sizeof(double));
    memset(p->line, 0, k * sizeof(size_t));
    p->n = n;
    p->format = WIND_FORMAT_SYNTHETIC;
    p->heights = WIND_HEIGHTS_MSL;
    strcpy(p->height_unit, "m");
    strcpy(p->speed_unit, "m/s");
    p->station_elevation = p->latitude = p->longitude = p->extended_from = NAN;
    p->year = p->month = p->day = p->hour = p->minute = -1;
    p->qc.levels_read = p->qc.levels_used = n;
    p->qc.gap_threshold = WIND_GAP_THRESHOLD;
    *out = p;
    return WIND_OK;
fail:
    wind_profile_free(&p);
    wl_set_error(err, WIND_ENOMEM, 0, "out of memory for %zu levels", n);
    return WIND_ENOMEM;
}

void wind_profile_update_polar(wind_profile *p)
{
    for (size_t i = 0; i < p->n; i++) {
        p->speed[i] = hypot(p->u[i], p->v[i]);
        p->direction[i] = wl_direction(p->u[i], p->v[i]);
    }
}

int wind_profile_check(const wind_profile *p, wind_error *err)
{
    if (!p || p->n < 2) {
        wl_set_error(err, WIND_EINVAL, 0, "a profile needs at least 2 levels, got %zu",
                     p ? p->n : 0);
        return WIND_EINVAL;
    }
    for (size_t i = 0; i < p->n; i++) {
        if (!isfinite(p->alt[i]) || !isfinite(p->u[i]) || !isfinite(p->v[i])) {
            wl_set_error(err, WIND_EINVAL, p->line[i], "level %zu: not finite", i);
            return WIND_EINVAL;
        }
        if (i > 0 && !(p->alt[i] > p->alt[i - 1])) {
            wl_set_error(err, WIND_EINVAL, p->line[i],
                         "level %zu: altitude %g m does not exceed %g m", i, p->alt[i],
                         p->alt[i - 1]);
            return WIND_EINVAL;
        }
    }
    return WIND_OK;
}

void wl_copy_meta(wind_profile *dst, const wind_profile *src)
{
    dst->in_plane_only = src->in_plane_only;
    dst->format = src->format;
    dst->geopotential = src->geopotential;
    dst->heights = src->heights;
    memcpy(dst->height_unit, src->height_unit, sizeof dst->height_unit);
    memcpy(dst->speed_unit, src->speed_unit, sizeof dst->speed_unit);
    dst->station_elevation = src->station_elevation;
    dst->station_elevation_source = src->station_elevation_source;
    dst->latitude = src->latitude;
    dst->longitude = src->longitude;
    WL_COPY_DATE(dst, src);
    memcpy(dst->station, src->station, sizeof dst->station);
    dst->first_line = src->first_line;
    memcpy(dst->extended_with, src->extended_with, sizeof dst->extended_with);
    dst->extended_from = src->extended_from;
}

int wl_qc_copy(wind_qc *dst, const wind_qc *src)
{
    *dst = *src;
    dst->dropped = NULL;
    dst->gaps = NULL;
    dst->notes = NULL;
    if (src->n_dropped && !(dst->dropped = malloc(src->n_dropped * sizeof *dst->dropped)))
        goto fail;
    if (src->n_gaps && !(dst->gaps = malloc(src->n_gaps * sizeof *dst->gaps))) goto fail;
    if (src->n_notes && !(dst->notes = malloc(src->n_notes * sizeof *dst->notes))) goto fail;
    if (src->n_dropped) memcpy(dst->dropped, src->dropped, src->n_dropped * sizeof *dst->dropped);
    if (src->n_gaps) memcpy(dst->gaps, src->gaps, src->n_gaps * sizeof *dst->gaps);
    if (src->n_notes) memcpy(dst->notes, src->notes, src->n_notes * sizeof *dst->notes);
    return WIND_OK;
fail:
    wl_qc_free(dst);
    return WIND_ENOMEM;
}

int wind_profile_copy(const wind_profile *p, wind_profile **out, wind_error *err)
{
    int rc = wind_profile_new(p->n, out, err);
    if (rc) return rc;
    wind_profile *q = *out;
    wl_copy_meta(q, p);
    size_t k = p->n * sizeof(double);
    if (p->n) {
        memcpy(q->alt, p->alt, k);
        memcpy(q->u, p->u, k);
        memcpy(q->v, p->v, k);
        memcpy(q->speed, p->speed, k);
        memcpy(q->direction, p->direction, k);
        memcpy(q->line, p->line, p->n * sizeof(size_t));
    }
    if (wl_qc_copy(&q->qc, &p->qc) != WIND_OK) {
        wind_profile_free(out);
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory copying a profile");
        return WIND_ENOMEM;
    }
    return WIND_OK;
}

void wind_profile_free(wind_profile **pp)
{
    if (!pp || !*pp) return;
    wind_profile *p = *pp;
    free(p->alt);
    free(p->u);
    free(p->v);
    free(p->speed);
    free(p->direction);
    free(p->line);
    wl_qc_free(&p->qc);
    free(p);
    *pp = NULL;
}

/* i with x[i] <= z < x[i+1], clamped to [0, n-2]; *hint is tried first. */
static size_t bracket(const double *x, size_t n, double z, size_t *hint)
{
    size_t h = hint ? *hint : 0;
    if (h > n - 2) h = n - 2;
    if (x[h] <= z && z < x[h + 1]) return h;
    if (z >= x[h + 1] && h + 2 < n && z < x[h + 2]) {
        if (hint) *hint = h + 1;
        return h + 1;
    }
    size_t lo = 0, hi = n - 1; /* x[lo] <= z < x[hi] once clamped */
    if (z < x[0]) lo = 0;
    else if (z >= x[n - 1]) lo = n - 2;
    else
        while (hi - lo > 1) {
            size_t mid = lo + (hi - lo) / 2;
            if (x[mid] <= z) lo = mid;
            else hi = mid;
        }
    if (hint) *hint = lo;
    return lo;
}

void wind_profile_eval(const wind_profile *p, double z, size_t *hint, double *u, double *v)
{
    if (p->n == 0) {
        *u = *v = 0;
        return;
    }
    if (p->n == 1 || z <= p->alt[0]) {
        *u = p->u[0];
        *v = p->v[0];
        return;
    }
    if (z >= p->alt[p->n - 1]) {
        *u = p->u[p->n - 1];
        *v = p->v[p->n - 1];
        return;
    }
    size_t i = bracket(p->alt, p->n, z, hint);
    double t = (z - p->alt[i]) / (p->alt[i + 1] - p->alt[i]);
    *u = p->u[i] + t * (p->u[i + 1] - p->u[i]);
    *v = p->v[i] + t * (p->v[i + 1] - p->v[i]);
}

/* With u = -W sin(dir), v = -W cos(dir): headwind W cos(dir - A) = -(u sin A + v cos A);
 * crosswind W sin(dir - A) = v sin A - u cos A. */
static void plane(const wind_profile *p, double azimuth_deg, double *sa, double *ca)
{
    double a = p->in_plane_only ? 0.0 : azimuth_deg * WIND_DEG;
    *sa = sin(a);
    *ca = cos(a);
}

static double headwind(double u, double v, double sa, double ca) { return -(u * sa + v * ca); }
static double crosswind(double u, double v, double sa, double ca) { return v * sa - u * ca; }

void wind_profile_components(const wind_profile *p, double azimuth_deg, wind_units units,
                             double *alt, double *head, double *cross)
{
    double sa, ca;
    plane(p, azimuth_deg, &sa, &ca);
    double f = units == WIND_UNITS_US ? 1.0 / WIND_FT : 1.0;
    for (size_t i = 0; i < p->n; i++) {
        if (alt) alt[i] = p->alt[i] * f;
        if (head) head[i] = headwind(p->u[i], p->v[i], sa, ca) * f;
        if (cross) cross[i] = crosswind(p->u[i], p->v[i], sa, ca) * f;
    }
}

/* ---- messages -------------------------------------------------------------------------- */

static const char *esc_flag_meaning(double code)
{
    if (code == 1) return "good";
    if (code == 2) return "maybe";
    if (code == 3) return "bad";
    if (code == 4) return "estimated";
    if (code == 9) return "missing";
    if (code == 99) return "unchecked";
    return "unknown code";
}

/* m/s per unit named by a profile's speed_unit */
static double speed_factor(const char *su)
{
    return !strcmp(su, "kt") ? WIND_KT : !strcmp(su, "ft/s") ? WIND_FT : 1.0;
}

int wind_drop_message(const wind_profile *p, const wind_drop *d, char *buf, size_t size)
{
    const char *hu = p->height_unit, *su = p->speed_unit, *f = d->field ? d->field : "value";
    int flag = f[0] == 'Q' && strlen(f) <= 3; /* an ESC QC column */
    switch (d->reason) {
    case WIND_DROP_MISSING:
        if (flag)
            return snprintf(buf, size, "missing value: QC flag %s = %.10g (%s)", f, d->value,
                            esc_flag_meaning(d->value));
        if (isnan(d->value)) return snprintf(buf, size, "missing value: %s blank", f);
        return snprintf(buf, size, "missing value: %s %.10g", f, d->value);
    case WIND_DROP_QC_BAD:
        if (flag)
            return snprintf(buf, size, "QC flag bad: %s = %.10g (%s)", f, d->value,
                            esc_flag_meaning(d->value));
        return snprintf(buf, size, "QC flag bad: %s %.10g (removed by quality assurance)", f,
                        d->value);
    case WIND_DROP_SYNTAX:
        if (!strcmp(f, "row")) return snprintf(buf, size, "unreadable row: %s", d->token);
        return snprintf(buf, size, "unreadable value: %s \"%s\" is not a number", f, d->token);
    case WIND_DROP_DIRECTION:
        return snprintf(buf, size, "direction outside 0-360: %.10g deg", d->value);
    case WIND_DROP_SPEED_NEGATIVE:
        return snprintf(buf, size, "speed negative: %.10g %s", d->value, su);
    case WIND_DROP_SPEED_BOUND:
        return snprintf(buf, size,
                        "speed above the plausibility bound: %.10g %s exceeds %.4g %s (%g m/s)",
                        d->value, su, d->ref, su, d->ref * speed_factor(su));
    case WIND_DROP_BELOW_GROUND:
        if (p->heights == WIND_HEIGHTS_AGL)
            return snprintf(buf, size, "below the station: %.10g %s above ground", d->value, hu);
        return snprintf(buf, size, "below the station: %.10g %s is under the station elevation "
                        "%.10g %s", d->value, hu, d->ref, hu);
    case WIND_DROP_ORDER:
        if (d->ref_line < d->line)
            return snprintf(buf, size, "height out of order: %.10g %s follows %.10g %s (line %zu)",
                            d->value, hu, d->ref, hu, d->ref_line);
        return snprintf(buf, size,
                        "height out of order: %.10g %s precedes %.10g %s (line %zu) and the "
                        "levels after it", d->value, hu, d->ref, hu, d->ref_line);
    case WIND_DROP_DUPLICATE:
        return snprintf(buf, size, "duplicate height: %.10g %s repeats line %zu", d->value, hu,
                        d->ref_line);
    case WIND_DROP_COUNT:
        break;
    }
    return snprintf(buf, size, "dropped");
}

/* ---- coverage and extension ------------------------------------------------------------ */

int wind_coverage_check(const wind_profile *p, const wind_coverage_opts *o, wind_coverage *c,
                        wind_error *err)
{
    memset(c, 0, sizeof *c);
    if (!p || p->n < 1 || !isfinite(o->launch_altitude) || !isfinite(o->max_altitude) ||
        o->max_altitude < o->launch_altitude) {
        wl_set_error(err, WIND_EINVAL, 0, "coverage: needs a profile and finite launch_altitude "
                     "<= max_altitude");
        return WIND_EINVAL;
    }
    if (o->above == WIND_ABOVE_EXTEND && !(o->extension && o->extension[0])) {
        wl_set_error(err, WIND_EINVAL, 0, "coverage: extend needs the extension's name");
        return WIND_EINVAL;
    }
    c->bottom = p->alt[0];
    c->top = p->alt[p->n - 1];
    c->launch_altitude = o->launch_altitude;
    c->max_altitude = o->max_altitude;
    c->held_below = fmax(0.0, c->bottom - o->launch_altitude);
    c->above_top = fmax(0.0, o->max_altitude - c->top);
    c->above = o->above;
    if (o->above == WIND_ABOVE_EXTEND) wl_copy(c->extension, sizeof c->extension, o->extension,
                                               o->extension + strlen(o->extension));
    size_t off = 0;
    if (c->held_below > 0)
        off += (size_t)snprintf(c->message, sizeof c->message,
                                "the profile starts at %.1f m, %.1f m above the launch altitude "
                                "%.1f m: its lowest wind is held below it", c->bottom,
                                c->held_below, o->launch_altitude);
    if (c->above_top > 0 && off < sizeof c->message) {
        const char *what = o->above == WIND_ABOVE_REFUSE ? "the flight is refused"
                           : o->above == WIND_ABOVE_EXTEND ? "extended with "
                                                           : "its top wind is held above it";
        off += (size_t)snprintf(c->message + off, sizeof c->message - off,
                                "%sthe profile ends at %.1f m, %.1f m below the flight's highest "
                                "altitude %.1f m: %s%s", off ? "; " : "", c->top, c->above_top,
                                o->max_altitude, what, o->above == WIND_ABOVE_EXTEND ? c->extension : "");
    }
    if (c->above_top > 0 && o->above == WIND_ABOVE_REFUSE) {
        c->refused = 1;
        wl_set_error(err, WIND_EREFUSED, 0, "%s", c->message);
        return WIND_EREFUSED;
    }
    return WIND_OK;
}

int wind_profile_extend(const wind_profile *base, const wind_profile *ext, const char *name,
                        wind_profile **out, wind_error *err)
{
    *out = NULL;
    if (!base || base->n < 1 || !ext) {
        wl_set_error(err, WIND_EINVAL, 0, "extend: needs two profiles");
        return WIND_EINVAL;
    }
    double top = base->alt[base->n - 1];
    size_t k = 0;
    while (k < ext->n && !(ext->alt[k] > top)) k++;
    if (k == ext->n) {
        wl_set_error(err, WIND_EINVAL, 0, "extend: the extension%s%s ends at %.1f m, not above "
                     "the profile's top %.1f m", name ? " " : "", name ? name : "",
                     ext->n ? ext->alt[ext->n - 1] : NAN, top);
        return WIND_EINVAL;
    }
    size_t n = base->n + (ext->n - k);
    int rc = wind_profile_new(n, out, err);
    if (rc) return rc;
    wind_profile *p = *out;
    wl_copy_meta(p, base);
    for (size_t i = 0; i < n; i++) {
        const wind_profile *s = i < base->n ? base : ext;
        size_t j = i < base->n ? i : k + (i - base->n);
        p->alt[i] = s->alt[j];
        p->u[i] = s->u[j];
        p->v[i] = s->v[j];
        p->speed[i] = s->speed[j];
        p->direction[i] = s->direction[j];
        p->line[i] = i < base->n ? s->line[j] : 0;
    }
    if (ext->in_plane_only != base->in_plane_only) {
        wind_profile_free(out);
        wl_set_error(err, WIND_EINVAL, 0, "extend: a headwind-only profile extends only another");
        return WIND_EINVAL;
    }
    if (wl_qc_copy(&p->qc, &base->qc) != WIND_OK) {
        wind_profile_free(out);
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory extending a profile");
        return WIND_ENOMEM;
    }
    wl_copy(p->extended_with, sizeof p->extended_with, name ? name : "",
            name ? name + strlen(name) : "");
    p->extended_from = top;
    return WIND_OK;
}

/* ---- statistics ------------------------------------------------------------------------ */

/* Largest vector and headwind shear over layers of thickness d: the shear is piecewise
 * linear in the layer's bottom h between the points where h or h + d meets a level, and a
 * norm of a linear function is largest at an end, so those points are all the candidates. */
static void shear(const wind_profile *p, double d, double sa, double ca, wind_peak *vec,
                  wind_peak *head)
{
    vec->value = head->value = vec->alt = head->alt = NAN;
    size_t n = p->n;
    double lo = p->alt[0], hi = p->alt[n - 1] - d;
    if (hi < lo) return;
    vec->value = -1;
    head->value = 0;
    double best_h = -1;
    size_t i = 0, j = 0, h1 = 0, h2 = 0;
    for (;;) {
        /* next candidate: the smaller of alt[i] and alt[j] - d */
        while (i < n && p->alt[i] < lo) i++;
        while (j < n && p->alt[j] - d < lo) j++;
        double z;
        if (i < n && (j >= n || p->alt[i] <= p->alt[j] - d)) z = p->alt[i++];
        else if (j < n) z = p->alt[j++] - d;
        else break;
        if (z > hi) break;
        double u0, v0, u1, v1;
        wind_profile_eval(p, z, &h1, &u0, &v0);
        wind_profile_eval(p, z + d, &h2, &u1, &v1);
        double dv = hypot(u1 - u0, v1 - v0);
        double dh = headwind(u1, v1, sa, ca) - headwind(u0, v0, sa, ca);
        if (dv > vec->value) {
            vec->value = dv;
            vec->alt = z;
        }
        if (fabs(dh) > best_h) {
            best_h = fabs(dh);
            head->value = dh;
            head->alt = z;
        }
    }
}

int wind_profile_stats(const wind_profile *p, double azimuth_deg, wind_stats *s, wind_error *err)
{
    memset(s, 0, sizeof *s);
    if (!p || p->n < 2) {
        wl_set_error(err, WIND_EINVAL, 0, "statistics need at least 2 levels");
        return WIND_EINVAL;
    }
    double sa, ca;
    plane(p, azimuth_deg, &sa, &ca);
    s->speed.value = -1;
    s->headwind.value = -INFINITY;
    s->tailwind.value = INFINITY;
    double best_cross = -1;
    for (size_t i = 0; i < p->n; i++) {
        double w = hypot(p->u[i], p->v[i]);
        double h = headwind(p->u[i], p->v[i], sa, ca);
        double c = crosswind(p->u[i], p->v[i], sa, ca);
        if (w > s->speed.value) s->speed = (wind_peak){w, p->alt[i]};
        if (h > s->headwind.value) s->headwind = (wind_peak){h, p->alt[i]};
        if (h < s->tailwind.value) s->tailwind = (wind_peak){h, p->alt[i]};
        if (fabs(c) > best_cross) {
            best_cross = fabs(c);
            s->crosswind = (wind_peak){c, p->alt[i]};
        }
    }
    shear(p, 1000.0, sa, ca, &s->shear_1km, &s->head_shear_1km);
    shear(p, 100.0, sa, ca, &s->shear_100m, &s->head_shear_100m);
    return WIND_OK;
}
