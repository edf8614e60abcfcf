/* Job spec JSON (docs/spec.md) -> fa_spec, reporting every problem with its JSON path.
 *
 * One pass over the document does three things per member: validate it (type, range, shape;
 * every problem is an issue, parsing continues), store it in the fa_spec (degrees -> radians),
 * and add it -- or its default -- to the "spec as run" echo, built in schema order so the echo
 * (and its hash) does not depend on the order of the input's members.  Large arrays are echoed
 * by reference to the input tree, which lives until the echo is printed.
 */
#include "internal.h"

#include <math.h>
#include <stdalign.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Structure defaults that fa_spec_init cannot hold (it has no vehicle); docs/spec.md. */
#define API_DEFAULT_BEAM_MODES 3     /* structure.modes when a structure is given */
#define API_DEFAULT_SLOSH_DAMPING 0.05 /* tank slosh damping ratio */
#define API_MAX_STATIONS 64
#define API_MAX_MODES 8
#define API_MAX_TABLE 10000000       /* any other table: a sanity bound on memory */
#define API_MAX_SAMPLES 1e6          /* t_final / output_interval */
#define API_ARRAY_ISSUES 10          /* problems listed per array before "and N more" */

/* ---------------------------------------------------------------------------------------- */
/* The job: an fa_spec and everything it borrows                                             */
/* ---------------------------------------------------------------------------------------- */
typedef struct blk {
    struct blk *next;
    void *mem;
} blk;

struct api_job {
    fa_spec spec;
    fa_modes_given modes;
    blk *blocks;
    char *spec_json;
    char hash[65];
};

static void *job_adopt(api_job *j, void *mem)
{
    if (!mem) return NULL;
    blk *b = malloc(sizeof *b);
    if (!b) { free(mem); return NULL; }
    b->mem = mem;
    b->next = j->blocks;
    j->blocks = b;
    return mem;
}

static void *job_calloc(api_job *j, size_t n, size_t size)
{
    return job_adopt(j, calloc(n ? n : 1, size));
}

void api_job_free(api_job **pp)
{
    if (!pp || !*pp) return;
    api_job *j = *pp;
    for (blk *b = j->blocks, *nx; b; b = nx) {
        nx = b->next;
        free(b->mem);
        free(b);
    }
    free(j->spec_json);
    free(j);
    *pp = NULL;
}

const fa_spec *api_job_spec(const api_job *job) { return job ? &job->spec : NULL; }
const char *api_job_spec_json(const api_job *job) { return job ? job->spec_json : NULL; }
const char *api_job_spec_hash(const api_job *job) { return job ? job->hash : NULL; }

/* ---------------------------------------------------------------------------------------- */
/* Parse context: the current JSON path, the issue list, the vehicle length for stations      */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    api_job *job;
    api_issues *is;
    size_t n_issues; /* issues added by this parse */
    int capped;
    int oom;
    char path[512];
    size_t plen;
    fa_units units;
    double length; /* NaN until vehicle.length is known valid (station checks skipped) */
} P;

enum { OPT = 0, REQ = 1 };

static void issue(P *p, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void issue(P *p, const char *fmt, ...)
{
    if (p->n_issues >= API_MAX_ISSUES) {
        if (!p->capped)
            api_issues_add(p->is, "", "too many problems; only the first %d are listed",
                           API_MAX_ISSUES);
        p->capped = 1;
        return;
    }
    p->n_issues++;
    va_list ap;
    va_start(ap, fmt);
    api_issues_vadd(p->is, p->path, fmt, ap);
    va_end(ap);
}

static void issue_at(P *p, const char *path, const char *msg)
{
    char save[sizeof p->path];
    memcpy(save, p->path, sizeof save);
    size_t plen = p->plen;
    snprintf(p->path, sizeof p->path, "%s", path);
    issue(p, "%s", msg);
    memcpy(p->path, save, sizeof save);
    p->plen = plen;
}

static size_t push(P *p, const char *key)
{
    size_t old = p->plen;
    int k = snprintf(p->path + old, sizeof p->path - old, old ? ".%s" : "%s", key);
    if (k > 0) p->plen = old + (size_t)k < sizeof p->path ? old + (size_t)k : sizeof p->path - 1;
    return old;
}

static size_t pushi(P *p, size_t i)
{
    size_t old = p->plen;
    int k = snprintf(p->path + old, sizeof p->path - old, "[%zu]", i);
    if (k > 0) p->plen = old + (size_t)k < sizeof p->path ? old + (size_t)k : sizeof p->path - 1;
    return old;
}

static void pop(P *p, size_t old)
{
    p->plen = old;
    p->path[old] = 0;
}

static void *palloc(P *p, size_t n, size_t size)
{
    void *m = job_calloc(p->job, n, size);
    if (!m) p->oom = 1;
    return m;
}

static const char *tname(const cJSON *it)
{
    if (!it) return "nothing";
    switch (it->type & 0xFF) {
    case cJSON_False: case cJSON_True: return "a boolean";
    case cJSON_NULL: return "null";
    case cJSON_Number: return "a number";
    case cJSON_String: return "a string";
    case cJSON_Array: return "an array";
    case cJSON_Object: return "an object";
    default: return "an invalid value";
    }
}

static const cJSON *get(const cJSON *o, const char *key)
{
    return o ? cJSON_GetObjectItemCaseSensitive(o, key) : NULL;
}

static size_t count(const cJSON *arr)
{
    size_t n = 0;
    for (const cJSON *c = arr ? arr->child : NULL; c; c = c->next) n++;
    return n;
}

/* ---- echo ------------------------------------------------------------------------------- */
static void eadd(P *p, cJSON *e, const char *key, cJSON *item)
{
    if (!e) { cJSON_Delete(item); return; }
    if (!item || !cJSON_AddItemToObject(e, key, item)) {
        cJSON_Delete(item);
        p->oom = 1;
    }
}

static void eref(P *p, cJSON *e, const char *key, const cJSON *item)
{
    if (e && !cJSON_AddItemReferenceToObject(e, key, (cJSON *)item)) p->oom = 1;
}

static cJSON *eobj(P *p, cJSON *e, const char *key)
{
    if (!e) return NULL;
    cJSON *o = cJSON_AddObjectToObject(e, key);
    if (!o) p->oom = 1;
    return o;
}

static cJSON *earr(P *p, cJSON *e, const char *key)
{
    if (!e) return NULL;
    cJSON *o = cJSON_AddArrayToObject(e, key);
    if (!o) p->oom = 1;
    return o;
}

static cJSON *eobj_in_array(P *p, cJSON *arr)
{
    if (!arr) return NULL;
    cJSON *o = cJSON_CreateObject();
    if (!o || !cJSON_AddItemToArray(arr, o)) {
        cJSON_Delete(o);
        p->oom = 1;
        return NULL;
    }
    return o;
}

static void enum_(P *p, cJSON *e, const char *key, double v) { eadd(p, e, key, cJSON_CreateNumber(v)); }

/* A default held in engine units (e.g. radians) shown in JSON units (degrees): the shortest
 * decimal that converts back to exactly the engine's value, so 8 deg echoes as 8. */
static double unscale(double v, double scale)
{
    if (scale == 1.0) return v;
    double d = v / scale;
    char buf[40];
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, d);
        double t = strtod(buf, NULL);
        if (t * scale == v) return t;
    }
    return d;
}

/* ---- rules ------------------------------------------------------------------------------ */
typedef struct {
    double lo, hi;
    char lo_in, hi_in; /* bounds included */
    char station;      /* 0 <= x <= vehicle length */
} rule;

static const rule R_ANY = {-INFINITY, INFINITY, 0, 0, 0};
static const rule R_POS = {0, INFINITY, 0, 0, 0};
static const rule R_NONNEG = {0, INFINITY, 1, 0, 0};
static const rule R_FRAC = {0, 1, 1, 1, 0};
static const rule R_DAMP = {0, 1, 1, 0, 0};
static const rule R_STATION = {0, 0, 1, 1, 1};

static int rule_ok(const P *p, rule r, double v)
{
    if (r.station) {
        return v >= 0 && (!isfinite(p->length) || v <= p->length); /* length bad: >= 0 only */
    }
    if (r.lo_in ? !(v >= r.lo) : !(v > r.lo)) return 0;
    if (r.hi_in ? !(v <= r.hi) : !(v < r.hi)) return 0;
    return 1;
}

static void rule_issue(P *p, rule r, double v)
{
    if (r.station && isfinite(p->length))
        issue(p, "must be on the vehicle (0 <= station <= %g), got %g", p->length, v);
    else if (r.station)
        issue(p, "must be on the vehicle (station >= 0), got %g", v);
    else if (isinf(r.hi))
        issue(p, "must be %s %g, got %g", r.lo_in ? ">=" : ">", r.lo, v);
    else if (isinf(r.lo))
        issue(p, "must be %s %g, got %g", r.hi_in ? "<=" : "<", r.hi, v);
    else
        issue(p, "must be in %c%g, %g%c, got %g", r.lo_in ? '[' : '(', r.lo, r.hi,
              r.hi_in ? ']' : ')', v);
}

/* A number at the current path. */
static int num_val(P *p, const cJSON *it, rule r, double *out)
{
    if (!cJSON_IsNumber(it)) {
        issue(p, "must be a number, got %s", tname(it));
        return 0;
    }
    double v = it->valuedouble;
    if (!isfinite(v)) {
        issue(p, "must be a finite number");
        return 0;
    }
    if (!rule_ok(p, r, v)) {
        rule_issue(p, r, v);
        return 0;
    }
    *out = v;
    return 1;
}

/* ---- members ---------------------------------------------------------------------------- */

/* Unknown and duplicate members of object o (at the current path). */
static void check_keys(P *p, const cJSON *o, const char *const keys[])
{
    for (const cJSON *c = o->child; c && !p->capped; c = c->next) {
        const char *k = c->string ? c->string : "";
        int known = 0;
        for (size_t i = 0; keys[i]; i++)
            if (strcmp(keys[i], k) == 0) { known = 1; break; }
        size_t m = push(p, k);
        if (!known)
            issue(p, "unknown member \"%s\"", k);
        else if (get(o, k) != c)
            issue(p, "duplicate member \"%s\"", k);
        pop(p, m);
    }
}

/* Number member: stores value * scale (engine units) in *out; echoes the JSON value or the
 * default (def is in engine units).  Returns 1 when *out was set. */
static int num_member(P *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                      rule r, double scale, double *out)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    double v;
    if (!it) {
        if (req) issue(p, "required member missing");
        else {
            *out = def;
            enum_(p, e, key, unscale(def, scale));
            ok = 1;
        }
    } else if (num_val(p, it, r, &v)) {
        *out = v * scale;
        enum_(p, e, key, v);
        ok = 1;
    }
    pop(p, m);
    return ok;
}

/* Integer member in [lo, hi]. */
static int int_member(P *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                      double lo, double hi, double *out)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    double v;
    if (!it) {
        if (req) issue(p, "required member missing");
        else {
            *out = def;
            enum_(p, e, key, def);
            ok = 1;
        }
    } else if (num_val(p, it, R_ANY, &v)) {
        if (v != floor(v))
            issue(p, "must be an integer, got %g", v);
        else if (v < lo || v > hi)
            issue(p, "must be in [%.0f, %.0f], got %.0f", lo, hi, v);
        else {
            *out = v;
            enum_(p, e, key, v);
            ok = 1;
        }
    }
    pop(p, m);
    return ok;
}

static int bool_member(P *p, const cJSON *o, cJSON *e, const char *key, int def, int *out)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    if (!it) {
        *out = def;
        ok = 1;
    } else if (!cJSON_IsBool(it)) {
        issue(p, "must be true or false, got %s", tname(it));
    } else {
        *out = cJSON_IsTrue(it);
        ok = 1;
    }
    if (ok) eadd(p, e, key, cJSON_CreateBool(*out));
    pop(p, m);
    return ok;
}

static int str_member(P *p, const cJSON *o, cJSON *e, const char *key, const char *def,
                      char *buf, size_t cap)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    if (!it) {
        snprintf(buf, cap, "%s", def);
        ok = 1;
    } else if (!cJSON_IsString(it) || !it->valuestring) {
        issue(p, "must be a string, got %s", tname(it));
    } else if (strlen(it->valuestring) >= cap) {
        issue(p, "must be at most %zu characters, got %zu", cap - 1, strlen(it->valuestring));
    } else {
        snprintf(buf, cap, "%s", it->valuestring);
        ok = 1;
    }
    if (ok) eadd(p, e, key, cJSON_CreateString(buf));
    pop(p, m);
    return ok;
}

/* String enum: *out = index into names (NULL-terminated).  def < 0: required. */
static int enum_val(P *p, const cJSON *it, const char *const names[], int *out)
{
    if (cJSON_IsString(it) && it->valuestring)
        for (int i = 0; names[i]; i++)
            if (strcmp(names[i], it->valuestring) == 0) { *out = i; return 1; }
    char list[200] = "";
    size_t k = 0;
    for (int i = 0; names[i] && k < sizeof list; i++)
        k += (size_t)snprintf(list + k, sizeof list - k, "%s\"%s\"", i ? ", " : "", names[i]);
    if (cJSON_IsString(it))
        issue(p, "must be one of %s, got \"%.60s\"", list, it->valuestring);
    else
        issue(p, "must be one of %s, got %s", list, tname(it));
    return 0;
}

static int enum_member(P *p, const cJSON *o, cJSON *e, const char *key,
                       const char *const names[], int def, int *out)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    if (!it) {
        if (def < 0) issue(p, "required member missing");
        else { *out = def; ok = 1; }
    } else {
        ok = enum_val(p, it, names, out);
    }
    if (ok) eadd(p, e, key, cJSON_CreateString(names[*out]));
    pop(p, m);
    return ok;
}

/* Object member: returns it (path left pushed at key; caller pops *mark) or NULL. */
static const cJSON *obj_member(P *p, const cJSON *o, const char *key, int req,
                               const char *const keys[], size_t *mark)
{
    *mark = push(p, key);
    const cJSON *it = get(o, key);
    if (!it) {
        if (req) issue(p, "required member missing");
        return NULL;
    }
    if (!cJSON_IsObject(it)) {
        issue(p, "must be an object, got %s", tname(it));
        return NULL;
    }
    if (keys) check_keys(p, it, keys);
    return it;
}

/* Array member: returns it (path left pushed; caller pops *mark) or NULL; *n its length. */
static const cJSON *arr_member(P *p, const cJSON *o, const char *key, int req, size_t minlen,
                               size_t maxlen, size_t *n, size_t *mark)
{
    *mark = push(p, key);
    *n = 0;
    const cJSON *it = get(o, key);
    if (!it) {
        if (req) issue(p, "required member missing");
        return NULL;
    }
    if (!cJSON_IsArray(it)) {
        issue(p, "must be an array, got %s", tname(it));
        return NULL;
    }
    size_t c = count(it);
    if (c < minlen) {
        issue(p, "needs at least %zu entr%s, got %zu", minlen, minlen == 1 ? "y" : "ies", c);
        return NULL;
    }
    if (c > maxlen) {
        issue(p, "at most %zu entries, got %zu", maxlen, c);
        return NULL;
    }
    *n = c;
    return it;
}

/* Numbers of array arr (path at the array) into a new job array (values * scale).
 * incr: the values must be strictly increasing. */
static int num_array_val(P *p, const cJSON *arr, rule r, double scale, int incr, double **out,
                         size_t n)
{
    double *x = palloc(p, n, sizeof *x);
    if (!x) return 0;
    size_t i = 0, bad = 0;
    int have_prev = 0;
    double prev = 0;
    for (const cJSON *c = arr->child; c; c = c->next, i++) {
        if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble) || !rule_ok(p, r, c->valuedouble) ||
            (incr && have_prev && !(c->valuedouble > prev))) {
            if (bad++ < API_ARRAY_ISSUES) {
                size_t m = pushi(p, i);
                double v;
                if (num_val(p, c, r, &v))
                    issue(p, "must be strictly increasing: %g follows %g at index %zu", v, prev,
                          i - 1);
                pop(p, m);
            }
            if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble)) have_prev = 0;
            else { prev = c->valuedouble; have_prev = 1; }
            continue;
        }
        prev = c->valuedouble;
        have_prev = 1;
        x[i] = c->valuedouble * scale;
    }
    if (bad > API_ARRAY_ISSUES)
        issue(p, "%zu more problems in this array are not listed", bad - API_ARRAY_ISSUES);
    *out = x;
    return bad == 0;
}

static int num_array_member(P *p, const cJSON *o, cJSON *e, const char *key, int req,
                            size_t minlen, size_t maxlen, rule r, double scale, int incr,
                            double **out, size_t *n)
{
    size_t m;
    const cJSON *a = arr_member(p, o, key, req, minlen, maxlen, n, &m);
    int ok = 0;
    if (a) {
        ok = num_array_val(p, a, r, scale, incr, out, *n);
        if (ok) eref(p, e, key, a);
    } else if (!get(o, key) && !req) {
        *out = NULL;
        *n = 0;
        ok = 1;
        eadd(p, e, key, cJSON_CreateArray());
    }
    pop(p, m);
    return ok;
}

/* Length mismatch of a parallel array (path at the object holding them). */
static int same_len(P *p, const char *key, size_t n, const char *ref, size_t nref)
{
    if (n == nref) return 1;
    size_t m = push(p, key);
    issue(p, "has %zu values but %s has %zu (parallel arrays must have the same length)", n,
          ref, nref);
    pop(p, m);
    return 0;
}

/* Table object {xk: [...], yk: [...]}: x strictly increasing. */
static int table_member(P *p, const cJSON *o, cJSON *e, const char *key, int req,
                        const char *xk, const char *yk, size_t minlen, size_t maxlen, rule rx,
                        rule ry, double sx, double sy, fa_table *out)
{
    const char *keys[] = {xk, yk, NULL};
    size_t m;
    const cJSON *t = obj_member(p, o, key, req, keys, &m);
    int ok = 0;
    if (t) {
        cJSON *et = eobj(p, e, key);
        double *x = NULL, *y = NULL;
        size_t nx = 0, ny = 0;
        int okx = num_array_member(p, t, et, xk, REQ, minlen, maxlen, rx, sx, 1, &x, &nx);
        int oky = num_array_member(p, t, et, yk, REQ, minlen, maxlen, ry, sy, 0, &y, &ny);
        if (okx && oky && same_len(p, yk, ny, xk, nx)) {
            out->n = nx;
            out->x = x;
            out->y = y;
            ok = 1;
        }
    }
    pop(p, m);
    return ok;
}

static int const_table(P *p, double v, fa_table *out)
{
    double *x = palloc(p, 2, sizeof *x);
    if (!x) return 0;
    x[0] = 0;
    x[1] = v;
    out->n = 1;
    out->x = x;
    out->y = x + 1;
    return 1;
}

/* Schedule: a number or {xk: [...], yk: [...]}; def (engine units) when absent and !req. */
static int sched_member(P *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                        const char *xk, const char *yk, rule rx, rule ry, fa_sched *out)
{
    const cJSON *it = get(o, key);
    if (it && cJSON_IsObject(it))
        return table_member(p, o, e, key, REQ, xk, yk, 1, API_MAX_TABLE, rx, ry, 1, 1, out);
    double v = def;
    if (it && !cJSON_IsNumber(it)) {
        size_t m = push(p, key);
        issue(p, "must be a number or {\"%s\": [...], \"%s\": [...]}, got %s", xk, yk,
              tname(it));
        pop(p, m);
        return 0;
    }
    if (!num_member(p, o, e, key, req, def, ry, 1, &v)) return 0;
    return const_table(p, v, out);
}

/* N-d array of numbers with known dims (row-major into out; names for messages). */
static int nd_val(P *p, const cJSON *it, int depth, int nd, const size_t dims[],
                  const char *const names[], rule r, double *out, size_t *pos, size_t *bad)
{
    if (depth == nd) {
        double v;
        if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble) || !rule_ok(p, r, it->valuedouble)) {
            if ((*bad)++ < API_ARRAY_ISSUES) num_val(p, it, r, &v);
            (*pos)++;
            return 0;
        }
        out[(*pos)++] = it->valuedouble;
        return 1;
    }
    size_t stride = 1;
    for (int k = depth + 1; k < nd; k++) stride *= dims[k];
    if (!cJSON_IsArray(it) || count(it) != dims[depth]) {
        if ((*bad)++ < API_ARRAY_ISSUES) {
            if (!cJSON_IsArray(it))
                issue(p, "must be an array (one entry per %s), got %s", names[depth], tname(it));
            else
                issue(p, "has %zu entries, expected %zu (one per %s)", count(it), dims[depth],
                      names[depth]);
        }
        *pos += dims[depth] * stride;
        return 0;
    }
    int ok = 1;
    size_t i = 0;
    for (const cJSON *c = it->child; c; c = c->next, i++) {
        size_t m = pushi(p, i);
        ok &= nd_val(p, c, depth + 1, nd, dims, names, r, out, pos, bad);
        pop(p, m);
    }
    return ok;
}

static int nd_member(P *p, const cJSON *o, cJSON *e, const char *key, int nd,
                     const size_t dims[], const char *const names[], rule r, double **out)
{
    size_t m = push(p, key);
    const cJSON *it = get(o, key);
    int ok = 0;
    if (!it) {
        issue(p, "required member missing");
    } else {
        size_t total = 1, pos = 0, bad = 0;
        for (int k = 0; k < nd; k++) total *= dims[k];
        double *x = palloc(p, total, sizeof *x);
        if (x) {
            ok = nd_val(p, it, 0, nd, dims, names, r, x, &pos, &bad);
            if (bad > API_ARRAY_ISSUES)
                issue(p, "%zu more problems in this array are not listed", bad - API_ARRAY_ISSUES);
            *out = x;
            if (ok) eref(p, e, key, it);
        }
    }
    pop(p, m);
    return ok;
}

/* ---------------------------------------------------------------------------------------- */
/* Sections                                                                                  */
/* ---------------------------------------------------------------------------------------- */

static void parse_segments(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"from", "to", "mass", NULL};
    size_t n, m;
    const cJSON *a = arr_member(p, v, "segments", REQ, 1, API_MAX_TABLE, &n, &m);
    if (a) {
        fa_mass_segment *g = palloc(p, n, sizeof *g);
        cJSON *ea = earr(p, ev, "segments");
        size_t i = 0;
        int ok = g != NULL;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = pushi(p, i);
            if (!cJSON_IsObject(c)) {
                issue(p, "must be an object {\"from\", \"to\", \"mass\"}, got %s", tname(c));
                ok = 0;
            } else {
                check_keys(p, c, keys);
                cJSON *ec = eobj_in_array(p, ea);
                int okf = num_member(p, c, ec, "from", REQ, 0, R_STATION, 1, &g[i].x0);
                int okt = num_member(p, c, ec, "to", REQ, 0, R_STATION, 1, &g[i].x1);
                ok &= okf & okt & num_member(p, c, ec, "mass", REQ, 0, R_NONNEG, 1, &g[i].mass);
                if (okf && okt && !(g[i].x1 > g[i].x0)) {
                    size_t mt = push(p, "to");
                    issue(p, "must be > from (%g), got %g", g[i].x0, g[i].x1);
                    pop(p, mt);
                }
            }
            pop(p, mi);
        }
        if (ok) {
            s->segments = g;
            s->n_segments = n;
        }
    }
    pop(p, m);
}

static void parse_points(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"station", "mass", "inertia", NULL};
    size_t n, m;
    const cJSON *a = arr_member(p, v, "point_masses", OPT, 0, API_MAX_TABLE, &n, &m);
    cJSON *ea = earr(p, ev, "point_masses");
    if (a && n) {
        fa_point_mass *g = palloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = pushi(p, i);
            if (!cJSON_IsObject(c)) {
                issue(p, "must be an object {\"station\", \"mass\", \"inertia\"}, got %s",
                      tname(c));
            } else {
                check_keys(p, c, keys);
                cJSON *ec = eobj_in_array(p, ea);
                num_member(p, c, ec, "station", REQ, 0, R_STATION, 1, &g[i].x);
                num_member(p, c, ec, "mass", REQ, 0, R_POS, 1, &g[i].mass);
                num_member(p, c, ec, "inertia", OPT, 0, R_NONNEG, 1, &g[i].inertia);
            }
            pop(p, mi);
        }
        s->points = g;
        s->n_points = n;
    }
    pop(p, m);
}

static void parse_tanks(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"name", "bottom", "radius", "density", "propellant_mass",
                                       "flow_fraction", "slosh", "slosh_damping", NULL};
    size_t n, m;
    const cJSON *a = arr_member(p, v, "tanks", OPT, 0, API_MAX_MODES, &n, &m);
    cJSON *ea = earr(p, ev, "tanks");
    if (a && n) {
        fa_tank *g = palloc(p, n, sizeof *g);
        size_t i = 0;
        double frac = 0;
        int frac_ok = 1;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = pushi(p, i);
            if (!cJSON_IsObject(c)) {
                issue(p, "must be a tank object, got %s", tname(c));
                frac_ok = 0;
            } else {
                fa_tank *k = &g[i];
                char def[32];
                snprintf(def, sizeof def, "tank%zu", i + 1);
                check_keys(p, c, keys);
                cJSON *ec = eobj_in_array(p, ea);
                str_member(p, c, ec, "name", def, k->name, sizeof k->name);
                num_member(p, c, ec, "bottom", REQ, 0, R_STATION, 1, &k->x_bottom);
                num_member(p, c, ec, "radius", REQ, 0, R_POS, 1, &k->radius);
                num_member(p, c, ec, "density", REQ, 0, R_POS, 1, &k->density);
                num_member(p, c, ec, "propellant_mass", REQ, 0, R_NONNEG, 1, &k->mass0);
                frac_ok &= num_member(p, c, ec, "flow_fraction", REQ, 0, R_FRAC, 1,
                                      &k->flow_fraction);
                frac += k->flow_fraction;
                bool_member(p, c, ec, "slosh", 1, &k->slosh);
                num_member(p, c, ec, "slosh_damping", OPT, API_DEFAULT_SLOSH_DAMPING, R_DAMP, 1,
                           &k->slosh_damping);
            }
            pop(p, mi);
        }
        if (frac_ok && frac > 1.0 + 1e-12) /* 1e-12: fractions such as 0.7 + 0.3 in binary */
            issue(p, "the tanks' flow_fraction values sum to %g, must be <= 1", frac);
        s->tanks = g;
        s->n_tanks = n;
    }
    pop(p, m);
}

static void parse_slosh_given(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"name", "time", "mass", "station", "frequency",
                                       "damping", NULL};
    size_t n, m;
    const cJSON *a = arr_member(p, v, "slosh", OPT, 0, API_MAX_MODES, &n, &m);
    cJSON *ea = earr(p, ev, "slosh");
    if (a && n) {
        fa_slosh_given *g = palloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = pushi(p, i);
            if (!cJSON_IsObject(c)) {
                issue(p, "must be a slosh-mass object, got %s", tname(c));
            } else {
                fa_slosh_given *k = &g[i];
                char def[32];
                snprintf(def, sizeof def, "slosh%zu", i + 1);
                check_keys(p, c, keys);
                cJSON *ec = eobj_in_array(p, ea);
                str_member(p, c, ec, "name", def, k->name, sizeof k->name);
                double *t = NULL, *y[4] = {NULL, NULL, NULL, NULL};
                size_t nt = 0, ny[4] = {0, 0, 0, 0};
                static const char *const yk[4] = {"mass", "station", "frequency", "damping"};
                const rule ry[4] = {R_POS, R_STATION, R_POS, R_DAMP};
                int ok = num_array_member(p, c, ec, "time", REQ, 1, API_MAX_TABLE, R_ANY, 1, 1,
                                          &t, &nt);
                for (int j = 0; j < 4; j++) {
                    int okj = num_array_member(p, c, ec, yk[j], REQ, 1, API_MAX_TABLE, ry[j], 1,
                                               0, &y[j], &ny[j]);
                    if (okj && ok) okj = same_len(p, yk[j], ny[j], "time", nt);
                    ok &= okj;
                }
                if (ok) {
                    fa_table *tb[4] = {&k->mass, &k->station, &k->frequency_hz, &k->damping};
                    for (int j = 0; j < 4; j++) {
                        tb[j]->n = nt;
                        tb[j]->x = t;
                        tb[j]->y = y[j];
                    }
                }
            }
            pop(p, mi);
        }
        s->slosh_given = g;
        s->n_slosh_given = n;
    }
    pop(p, m);
}

static void parse_modes_given(P *p, const cJSON *v, cJSON *ev, fa_spec *s, double *n_given)
{
    static const char *const keys[] = {"time", "station", "frequency", "damping",
                                       "generalized_mass", "shape", "slope", NULL};
    size_t m;
    *n_given = -1;
    const cJSON *o = obj_member(p, v, "modes", OPT, keys, &m);
    if (o) {
        cJSON *eo = eobj(p, ev, "modes");
        fa_modes_given *g = &p->job->modes;
        double *t = NULL, *x = NULL;
        size_t nt = 0, ns = 0;
        int ok = num_array_member(p, o, eo, "time", REQ, 1, API_MAX_TABLE, R_ANY, 1, 1, &t, &nt);
        ok &= num_array_member(p, o, eo, "station", REQ, 2, API_MAX_TABLE, R_STATION, 1, 1, &x,
                               &ns);
        /* the number of modes is the length of frequency[0] */
        const cJSON *f = get(o, "frequency");
        size_t nm = 0;
        if (f && cJSON_IsArray(f) && f->child && cJSON_IsArray(f->child)) nm = count(f->child);
        if (ok && f && cJSON_IsArray(f) && f->child && cJSON_IsArray(f->child) &&
            (nm < 1 || nm > API_MAX_MODES)) {
            size_t mf = push(p, "frequency");
            pushi(p, 0);
            issue(p, "needs 1 to %d modes, got %zu", API_MAX_MODES, nm);
            pop(p, mf);
            ok = 0;
        }
        if (ok) {
            static const char *const names[] = {"time", "mode", "station"};
            size_t d2[2] = {nt, nm}, d3[3] = {nt, nm, ns};
            double *fr = NULL, *dm = NULL, *gm = NULL, *sh = NULL, *sl = NULL;
            ok &= nd_member(p, o, eo, "frequency", 2, d2, names, R_POS, &fr);
            ok &= nd_member(p, o, eo, "damping", 2, d2, names, R_DAMP, &dm);
            ok &= nd_member(p, o, eo, "generalized_mass", 2, d2, names, R_POS, &gm);
            ok &= nd_member(p, o, eo, "shape", 3, d3, names, R_ANY, &sh);
            ok &= nd_member(p, o, eo, "slope", 3, d3, names, R_ANY, &sl);
            if (ok) {
                g->n_modes = nm;
                g->n_times = nt;
                g->n_stations = ns;
                g->times = t;
                g->stations = x;
                g->frequency_hz = fr;
                g->damping = dm;
                g->generalized_mass = gm;
                g->shape = sh;
                g->slope = sl;
                s->modes_given = g;
                *n_given = (double)nm;
            }
        }
    }
    pop(p, m);
}

static void parse_structure(P *p, const cJSON *v, cJSON *ev, fa_spec *s, double n_given)
{
    static const char *const keys[] = {"stiffness", "elements", "modes", "damping", NULL};
    size_t m;
    const cJSON *o = obj_member(p, v, "structure", OPT, keys, &m);
    int present = get(v, "structure") != NULL;
    cJSON *eo = eobj(p, ev, "structure");
    double d;
    const cJSON *st = o ? get(o, "stiffness") : NULL;
    if (st)
        table_member(p, o, eo, "stiffness", REQ, "station", "EI", 1, API_MAX_TABLE, R_STATION,
                     R_POS, 1, 1, &s->stiffness);
    if (int_member(p, o, eo, "elements", OPT, (double)s->n_elements, 4, 2000, &d))
        s->n_elements = (size_t)d;
    /* modes: given modes -> all of them (or the first structure.modes); beam -> 3; no
     * structure and no given modes -> rigid */
    double def_modes = n_given >= 0 ? n_given : present ? API_DEFAULT_BEAM_MODES : 0;
    double hi = n_given >= 0 ? n_given : API_MAX_MODES;
    if (int_member(p, o, eo, "modes", OPT, def_modes, 0, hi, &d)) s->n_modes = (size_t)d;
    num_member(p, o, eo, "damping", OPT, s->modal_damping, R_DAMP, 1, &s->modal_damping);
    if (o && !st && s->n_modes > 0 && n_given < 0 && !get(v, "modes")) {
        size_t ms = push(p, "stiffness");
        issue(p, "required member missing (needed to compute %zu bending mode%s; or give "
                 "vehicle.modes, or structure.modes = 0)", s->n_modes, s->n_modes == 1 ? "" : "s");
        pop(p, ms);
    }
    pop(p, m);
}

static void parse_propulsion(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"thrust", "nozzle_exit_area", "mass_flow",
                                       "burnout_time", "gimbal_station", "gimbaled_fraction",
                                       "engine_mass", "engine_cg_offset", "engine_inertia", NULL};
    size_t m;
    const cJSON *o = obj_member(p, v, "propulsion", REQ, keys, &m);
    if (o) {
        cJSON *eo = eobj(p, ev, "propulsion");
        int okt = table_member(p, o, eo, "thrust", REQ, "time", "value", 1, API_MAX_TABLE, R_ANY,
                               R_NONNEG, 1, 1, &s->thrust);
        num_member(p, o, eo, "nozzle_exit_area", OPT, s->nozzle_exit_area, R_NONNEG, 1,
                   &s->nozzle_exit_area);
        sched_member(p, o, eo, "mass_flow", REQ, 0, "time", "value", R_ANY, R_NONNEG,
                     &s->mass_flow);
        double end = okt ? s->thrust.x[s->thrust.n - 1] : 0;
        if (okt || get(o, "burnout_time"))
            num_member(p, o, eo, "burnout_time", OPT, end, R_POS, 1, &s->burnout_time);
        num_member(p, o, eo, "gimbal_station", REQ, 0, R_STATION, 1, &s->gimbal_station);
        num_member(p, o, eo, "gimbaled_fraction", OPT, s->gimbaled_fraction, R_FRAC, 1,
                   &s->gimbaled_fraction);
        num_member(p, o, eo, "engine_mass", OPT, s->engine_mass, R_NONNEG, 1, &s->engine_mass);
        num_member(p, o, eo, "engine_cg_offset", OPT, s->engine_cg_offset, R_ANY, 1,
                   &s->engine_cg_offset);
        num_member(p, o, eo, "engine_inertia", OPT, s->engine_inertia, R_NONNEG, 1,
                   &s->engine_inertia);
    }
    pop(p, m);
}

static void parse_aero(P *p, const cJSON *v, cJSON *ev, fa_spec *s)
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
    const cJSON *o = obj_member(p, v, "aerodynamics", REQ, keys, &m);
    if (o) {
        cJSON *eo = eobj(p, ev, "aerodynamics");
        table_member(p, o, eo, "axial", REQ, "mach", "ca", 1, API_MAX_TABLE, R_NONNEG, R_ANY, 1,
                     1, &s->axial_coeff);
        size_t n, ma;
        const cJSON *a = arr_member(p, o, "normal", REQ, 1, 64, &n, &ma);
        if (a) {
            cJSON *ea = earr(p, eo, "normal");
            fa_aero_component *g = palloc(p, n, sizeof *g);
            size_t i = 0;
            for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
                size_t mi = pushi(p, i);
                fa_aero_component *k = &g[i];
                int kind;
                if (!cJSON_IsObject(c)) {
                    issue(p, "must be a component object, got %s", tname(c));
                } else {
                    cJSON *ec = eobj_in_array(p, ea);
                    if (enum_member(p, c, ec, "kind", kinds, -1, &kind)) {
                        check_keys(p, c, kk[kind]);
                        k->kind = kind_of[kind];
                        if (kind == 0) {
                            double tip = 0, len = 0;
                            int ok = num_member(p, c, ec, "tip", REQ, 0, R_STATION, 1, &tip);
                            ok &= num_member(p, c, ec, "length", REQ, 0, R_POS, 1, &len);
                            if (ok && len > tip) {
                                size_t ml = push(p, "length");
                                issue(p, "must be <= tip (%g), got %g", tip, len);
                                pop(p, ml);
                            }
                            k->x1 = tip;
                            k->x0 = tip - len;
                        } else if (kind == 1) {
                            num_member(p, c, ec, "start", REQ, 0, R_STATION, 1, &k->x1);
                            num_member(p, c, ec, "decay_length", REQ, 0, R_POS, 1,
                                       &k->decay_length);
                        } else {
                            int ok = num_member(p, c, ec, "from", REQ, 0, R_STATION, 1, &k->x0);
                            ok &= num_member(p, c, ec, "to", REQ, 0, R_STATION, 1, &k->x1);
                            if (ok && !(k->x1 > k->x0)) {
                                size_t mt = push(p, "to");
                                issue(p, "must be > from (%g), got %g", k->x0, k->x1);
                                pop(p, mt);
                            }
                        }
                        sched_member(p, c, ec, "cn_alpha", REQ, 0, "mach", "value", R_NONNEG,
                                     R_ANY, &k->cn_alpha);
                    }
                }
                pop(p, mi);
            }
            s->aero = g;
            s->n_aero = n;
        }
        pop(p, ma);
    }
    pop(p, m);
}

static void parse_vehicle(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"length", "diameter", "reference_area", "nose_length",
                                       "table_times", "segments", "point_masses", "tanks",
                                       "slosh", "structure", "modes", "propulsion",
                                       "aerodynamics", NULL};
    size_t m;
    const cJSON *v = obj_member(p, root, "vehicle", REQ, keys, &m);
    if (v) {
        cJSON *ev = eobj(p, echo, "vehicle");
        if (num_member(p, v, ev, "length", REQ, 0, R_POS, 1, &s->length)) p->length = s->length;
        int okd = num_member(p, v, ev, "diameter", REQ, 0, R_POS, 1, &s->diameter);
        if (okd || get(v, "reference_area"))
            num_member(p, v, ev, "reference_area", OPT, FA_PI * s->diameter * s->diameter / 4,
                       R_POS, 1, &s->ref_area);
        double nl;
        if (num_member(p, v, ev, "nose_length", REQ, 0, R_POS, 1, &nl)) {
            s->nose_length = nl;
            if (isfinite(p->length) && !(nl < p->length)) {
                size_t mn = push(p, "nose_length");
                issue(p, "must be < length (%g), got %g", p->length, nl);
                pop(p, mn);
            }
        }
        double *tt = NULL;
        size_t nt = 0;
        if (num_array_member(p, v, ev, "table_times", REQ, 1, API_MAX_TABLE, R_NONNEG, 1, 1, &tt,
                             &nt)) {
            s->table_times = tt;
            s->n_table_times = nt;
            if (tt[0] != 0) {
                size_t mt = push(p, "table_times");
                pushi(p, 0);
                issue(p, "must be 0 (the tables start at lift-off), got %g", tt[0]);
                pop(p, mt);
            }
        }
        parse_segments(p, v, ev, s);
        parse_points(p, v, ev, s);
        parse_tanks(p, v, ev, s);
        parse_slosh_given(p, v, ev, s);
        double n_given;
        parse_modes_given(p, v, ev, s, &n_given);
        parse_structure(p, v, ev, s, n_given);
        parse_propulsion(p, v, ev, s);
        parse_aero(p, v, ev, s);
    }
    pop(p, m);
}

/* Filter: {frequency, damping} or {numerator: [n0,n1,n2], denominator: [d0,d1]}. */
static void filter_from_freq(double f, double zeta, double num[3], double den[2])
{
    double w = 2.0 * FA_PI * f;
    num[0] = w * w;
    num[1] = num[2] = 0;
    den[0] = w * w;
    den[1] = 2.0 * zeta * w;
}

static void echo_filter_default(P *p, cJSON *e, const fa_spec *s)
{
    /* show the default as frequency/damping when that form reproduces it exactly */
    if (s->filter_num[1] == 0 && s->filter_num[2] == 0 && s->filter_num[0] == s->filter_den[0] &&
        s->filter_den[0] > 0) {
        double w = sqrt(s->filter_den[0]);
        double f = unscale(w, 2.0 * FA_PI), z = unscale(s->filter_den[1] / 2.0, w);
        double num[3], den[2];
        filter_from_freq(f, z, num, den);
        if (num[0] == s->filter_num[0] && den[0] == s->filter_den[0] &&
            den[1] == s->filter_den[1]) {
            cJSON *o = eobj(p, e, "filter");
            enum_(p, o, "frequency", f);
            enum_(p, o, "damping", z);
            return;
        }
    }
    cJSON *o = eobj(p, e, "filter");
    double nd[3] = {s->filter_num[0], s->filter_num[1], s->filter_num[2]};
    eadd(p, o, "numerator", cJSON_CreateDoubleArray(nd, 3));
    eadd(p, o, "denominator", cJSON_CreateDoubleArray(s->filter_den, 2));
}

static void parse_filter(P *p, const cJSON *c, cJSON *ec, fa_spec *s)
{
    static const char *const keys[] = {"frequency", "damping", "numerator", "denominator", NULL};
    size_t m;
    const cJSON *o = obj_member(p, c, "filter", OPT, keys, &m);
    if (!get(c, "filter")) echo_filter_default(p, ec, s);
    if (o) {
        cJSON *eo = eobj(p, ec, "filter");
        int fz = get(o, "frequency") || get(o, "damping");
        int nd = get(o, "numerator") || get(o, "denominator");
        if (fz && nd) {
            issue(p, "give either frequency and damping or numerator and denominator, not both");
        } else if (!fz && !nd) {
            issue(p, "needs frequency and damping, or numerator and denominator");
        } else if (fz) {
            double f = 0, z = 0;
            int ok = num_member(p, o, eo, "frequency", REQ, 0, R_POS, 1, &f);
            ok &= num_member(p, o, eo, "damping", REQ, 0, R_POS, 1, &z);
            if (ok) filter_from_freq(f, z, s->filter_num, s->filter_den);
        } else {
            double *num = NULL, *den = NULL;
            size_t nn = 0, nd2 = 0;
            int ok = num_array_member(p, o, eo, "numerator", REQ, 3, 3, R_ANY, 1, 0, &num, &nn);
            ok &= num_array_member(p, o, eo, "denominator", REQ, 2, 2, R_POS, 1, 0, &den, &nd2);
            if (ok) {
                memcpy(s->filter_num, num, 3 * sizeof *num);
                memcpy(s->filter_den, den, 2 * sizeof *den);
            }
        }
    }
    pop(p, m);
}

static void parse_control(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"enabled", "gain_attitude", "gain_rate", "gain_integral",
                                       "filter", "actuator", "delta_max", "delta_rate_max",
                                       "attitude_sensor_station", "rate_sensor_station",
                                       "command_rate_feedforward", NULL};
    static const char *const akeys[] = {"tau", "omega", "damping", NULL};
    size_t m;
    const cJSON *c = obj_member(p, root, "control", REQ, keys, &m);
    if (c) {
        cJSON *ec = eobj(p, echo, "control");
        bool_member(p, c, ec, "enabled", s->control_on, &s->control_on);
        sched_member(p, c, ec, "gain_attitude", REQ, 0, "time", "value", R_ANY, R_NONNEG,
                     &s->gain_a);
        sched_member(p, c, ec, "gain_rate", REQ, 0, "time", "value", R_ANY, R_NONNEG,
                     &s->gain_r);
        sched_member(p, c, ec, "gain_integral", OPT, 0, "time", "value", R_ANY, R_NONNEG,
                     &s->gain_i);
        parse_filter(p, c, ec, s);
        size_t ma;
        const cJSON *a = obj_member(p, c, "actuator", OPT, akeys, &ma);
        cJSON *ea = eobj(p, ec, "actuator");
        num_member(p, a, ea, "tau", OPT, s->actuator_tau, R_POS, 1, &s->actuator_tau);
        num_member(p, a, ea, "omega", OPT, s->actuator_omega, R_POS, 1, &s->actuator_omega);
        num_member(p, a, ea, "damping", OPT, s->actuator_zeta, R_POS, 1, &s->actuator_zeta);
        pop(p, ma);
        num_member(p, c, ec, "delta_max", OPT, s->delta_max, R_POS, FA_DEG, &s->delta_max);
        num_member(p, c, ec, "delta_rate_max", OPT, s->delta_rate_max, R_NONNEG, FA_DEG,
                   &s->delta_rate_max);
        num_member(p, c, ec, "attitude_sensor_station", REQ, 0, R_STATION, 1,
                   &s->sensor_attitude_station);
        num_member(p, c, ec, "rate_sensor_station", REQ, 0, R_STATION, 1,
                   &s->sensor_rate_station);
        bool_member(p, c, ec, "command_rate_feedforward", s->command_rate_feedforward,
                    &s->command_rate_feedforward);
    }
    pop(p, m);
}

static void parse_trajectory(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"launch_altitude", "vertical_rise", "pitch_program", NULL};
    static const char *const kinds[] = {"zero_lift", "table", NULL};
    static const char *const kz[] = {"kind", "kick_angle", "kick_duration", NULL};
    static const char *const kt[] = {"kind", "time", "theta", NULL};
    size_t m;
    const cJSON *t = obj_member(p, root, "trajectory", REQ, keys, &m);
    if (t) {
        cJSON *et = eobj(p, echo, "trajectory");
        num_member(p, t, et, "launch_altitude", OPT, s->launch_altitude, R_ANY, 1,
                   &s->launch_altitude);
        num_member(p, t, et, "vertical_rise", OPT, s->vertical_rise_time, R_NONNEG, 1,
                   &s->vertical_rise_time);
        size_t mp;
        const cJSON *pp = obj_member(p, t, "pitch_program", OPT, NULL, &mp);
        if (pp || !get(t, "pitch_program")) {
            cJSON *ep = eobj(p, et, "pitch_program");
            int kind = s->pitch_kind == FA_PITCH_TABLE ? 1 : 0;
            if (enum_member(p, pp, ep, "kind", kinds, kind, &kind)) {
                if (pp) check_keys(p, pp, kind ? kt : kz);
                if (kind == 0) {
                    s->pitch_kind = FA_PITCH_ZERO_LIFT;
                    num_member(p, pp, ep, "kick_angle", OPT, s->kick_angle, R_ANY, FA_DEG,
                               &s->kick_angle);
                    num_member(p, pp, ep, "kick_duration", OPT, s->kick_duration, R_POS, 1,
                               &s->kick_duration);
                } else {
                    s->pitch_kind = FA_PITCH_TABLE;
                    double *x = NULL, *y = NULL;
                    size_t nx = 0, ny = 0;
                    int ok = num_array_member(p, pp, ep, "time", REQ, 1, API_MAX_TABLE, R_ANY, 1,
                                              1, &x, &nx);
                    ok &= num_array_member(p, pp, ep, "theta", REQ, 1, API_MAX_TABLE, R_ANY,
                                           FA_DEG, 0, &y, &ny);
                    if (ok && same_len(p, "theta", ny, "time", nx)) {
                        s->pitch_table.n = nx;
                        s->pitch_table.x = x;
                        s->pitch_table.y = y;
                    }
                }
            }
        }
        pop(p, mp);
    }
    pop(p, m);
}

static double head_of(double speed, double dir_rad, double az_rad)
{
    return speed * cos(dir_rad - az_rad);
}

static void parse_wind(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"altitude", "headwind", "speed", "direction",
                                       "flight_azimuth", "csv", NULL};
    size_t m;
    const cJSON *w = obj_member(p, root, "wind", OPT, keys, &m);
    if (!w) {
        /* absent: calm (not echoed; docs/spec.md) */
        pop(p, m);
        return;
    }
    cJSON *ew = eobj(p, echo, "wind");
    int f_csv = get(w, "csv") != NULL;
    int f_head = get(w, "headwind") != NULL;
    int f_speed = get(w, "speed") != NULL || get(w, "direction") != NULL;
    if (f_csv + f_head + f_speed != 1) {
        if (f_csv + f_head + f_speed == 0)
            issue(p, "needs \"altitude\" with \"headwind\" or with \"speed\" and \"direction\", "
                     "or \"csv\"");
        else
            issue(p, "give one form only: \"headwind\", \"speed\" + \"direction\", or \"csv\"");
        pop(p, m);
        return;
    }
    double az = 0;
    int have_az = 0;
    if (f_head && get(w, "flight_azimuth")) {
        size_t ma = push(p, "flight_azimuth");
        issue(p, "used only with speed and direction (headwind is already in-plane)");
        pop(p, ma);
    } else if (get(w, "flight_azimuth") || f_speed) {
        have_az = num_member(p, w, ew, "flight_azimuth", f_speed ? REQ : OPT, 0, R_ANY, FA_DEG,
                             &az);
    }
    double *alt = NULL, *head = NULL;
    size_t n = 0;
    if (f_csv) {
        if (get(w, "altitude")) {
            size_t ma = push(p, "altitude");
            issue(p, "not allowed with \"csv\" (the altitudes are a csv column)");
            pop(p, ma);
        }
        size_t mc = push(p, "csv");
        const cJSON *c = get(w, "csv");
        if (!cJSON_IsString(c) || !c->valuestring) {
            issue(p, "must be a string (CSV text with a header row), got %s", tname(c));
        } else {
            double *a = NULL, *hd = NULL, *sp = NULL, *dir = NULL;
            size_t nn = 0;
            api_issues sub;
            api_issues_init(&sub);
            int rc = api_wind_csv(c->valuestring, p->units, p->path, &sub, &nn, &a, &hd, &sp,
                                  &dir);
            for (size_t i = 0; i < sub.n; i++) issue_at(p, sub.items[i].path, sub.items[i].message);
            api_issues_free(&sub);
            if (rc == FA_OK && !hd && !get(w, "flight_azimuth")) {
                pop(p, mc);
                size_t ma = push(p, "flight_azimuth");
                issue(p, "required member missing (the csv gives speed and direction)");
                pop(p, ma);
                push(p, "csv");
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
                alt = job_adopt(p->job, a);
                head = job_adopt(p->job, hd);
                a = hd = NULL;
                if (!alt || !head) p->oom = 1;
                n = nn;
                eref(p, ew, "csv", c);
            }
            free(a);
            free(hd);
            free(sp);
            free(dir);
        }
        pop(p, mc);
    } else {
        size_t na = 0, nh = 0;
        int ok = num_array_member(p, w, ew, "altitude", REQ, 2, API_MAX_WIND_LEVELS, R_ANY, 1, 1,
                                  &alt, &na);
        if (f_head) {
            ok &= num_array_member(p, w, ew, "headwind", REQ, 2, API_MAX_WIND_LEVELS, R_ANY, 1, 0,
                                   &head, &nh);
            if (ok) ok = same_len(p, "headwind", nh, "altitude", na);
        } else {
            double *sp = NULL, *dir = NULL;
            size_t ns = 0, nd = 0;
            int oks = num_array_member(p, w, ew, "speed", REQ, 2, API_MAX_WIND_LEVELS, R_NONNEG, 1,
                                       0, &sp, &ns);
            int okd = num_array_member(p, w, ew, "direction", REQ, 2, API_MAX_WIND_LEVELS, R_ANY,
                                       FA_DEG, 0, &dir, &nd);
            if (ok && oks) oks = same_len(p, "speed", ns, "altitude", na);
            if (ok && okd) okd = same_len(p, "direction", nd, "altitude", na);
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
    pop(p, m);
}

static void parse_integration(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"method", "rtol", "atol", "dt_initial", "dt_min",
                                       "dt_max", "max_steps", "t_final", "output_interval",
                                       NULL};
    static const char *const methods[] = {"rk4-richardson", "dopri5", "rk4", NULL};
    static const rule R_RTOL = {0, 0.1, 0, 1, 0};
    size_t m;
    const cJSON *o = obj_member(p, root, "integration", OPT, keys, &m);
    cJSON *eo = eobj(p, echo, "integration");
    int meth = 0;
    for (int i = 0; methods[i]; i++)
        if (s->method && strcmp(s->method, methods[i]) == 0) meth = i;
    if (enum_member(p, o, eo, "method", methods, meth, &meth)) {
        s->method = methods[meth];
        s->ode.fixed_step = strcmp(methods[meth], "rk4") == 0;
    }
    fa_ode_opts *ode = &s->ode;
    num_member(p, o, eo, "rtol", OPT, ode->rtol, R_RTOL, 1, &ode->rtol);
    num_member(p, o, eo, "atol", OPT, ode->atol, R_POS, 1, &ode->atol);
    num_member(p, o, eo, "dt_initial", OPT, ode->dt_initial, R_POS, 1, &ode->dt_initial);
    int okmin = num_member(p, o, eo, "dt_min", OPT, ode->dt_min, R_POS, 1, &ode->dt_min);
    int okmax = num_member(p, o, eo, "dt_max", OPT, ode->dt_max, R_POS, 1, &ode->dt_max);
    if (okmin && okmax && ode->dt_min > ode->dt_max) {
        size_t mm = push(p, "dt_min");
        issue(p, "must be <= dt_max (%g), got %g", ode->dt_max, ode->dt_min);
        pop(p, mm);
    }
    double ms;
    if (int_member(p, o, eo, "max_steps", OPT, (double)ode->max_steps, 1, 1e15, &ms))
        ode->max_steps = (unsigned long)ms;
    int okt = num_member(p, o, eo, "t_final", OPT, s->t_final, R_POS, 1, &s->t_final);
    int oko = num_member(p, o, eo, "output_interval", OPT, s->output_interval, R_POS, 1,
                         &s->output_interval);
    if (okt && oko) {
        size_t mm = push(p, "output_interval");
        if (s->output_interval > s->t_final)
            issue(p, "must be <= t_final (%g), got %g", s->t_final, s->output_interval);
        else if (s->t_final / s->output_interval > API_MAX_SAMPLES)
            issue(p, "gives %.0f samples over t_final = %g, at most %.0f", s->t_final /
                  s->output_interval, s->t_final, API_MAX_SAMPLES);
        pop(p, mm);
    }
    pop(p, m);
}

static void parse_outputs(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"stations", "envelope", "compare_rigid", NULL};
    size_t m;
    const cJSON *o = obj_member(p, root, "outputs", OPT, keys, &m);
    cJSON *eo = eobj(p, echo, "outputs");
    double *x = NULL;
    size_t n = 0;
    if (o && get(o, "stations")) {
        if (num_array_member(p, o, eo, "stations", REQ, 0, API_MAX_STATIONS, R_STATION, 1, 0, &x,
                             &n)) {
            s->stations = x;
            s->n_stations = n;
        }
    } else {
        eadd(p, eo, "stations", s->n_stations ? cJSON_CreateDoubleArray(s->stations,
                                                                        (int)s->n_stations)
                                              : cJSON_CreateArray());
    }
    bool_member(p, o, eo, "envelope", s->envelope, &s->envelope);
    bool_member(p, o, eo, "compare_rigid", s->compare_rigid, &s->compare_rigid);
    pop(p, m);
}

static void parse_model(P *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"equations", "aero_pitch_damping", "thrust_follower",
                                       "tail_wags_dog", "slosh_couple", "gravity", "aerodynamics",
                                       "thrust", "inverse_square_gravity", "frozen",
                                       "nominal_mach", NULL};
    static const char *const eqs[] = {"baseline", "full", NULL};
    size_t m;
    const cJSON *o = obj_member(p, root, "model", OPT, keys, &m);
    cJSON *eo = eobj(p, echo, "model");
    int eq = s->equations == FA_EQ_FULL;
    if (enum_member(p, o, eo, "equations", eqs, eq, &eq))
        s->equations = eq ? FA_EQ_FULL : FA_EQ_BASELINE;
    bool_member(p, o, eo, "aero_pitch_damping", s->aero_pitch_damping, &s->aero_pitch_damping);
    bool_member(p, o, eo, "thrust_follower", s->thrust_follower, &s->thrust_follower);
    bool_member(p, o, eo, "tail_wags_dog", s->tail_wags_dog, &s->tail_wags_dog);
    bool_member(p, o, eo, "slosh_couple", s->slosh_couple, &s->slosh_couple);
    bool_member(p, o, eo, "gravity", s->gravity_on, &s->gravity_on);
    bool_member(p, o, eo, "aerodynamics", s->aero_on, &s->aero_on);
    bool_member(p, o, eo, "thrust", s->thrust_on, &s->thrust_on);
    bool_member(p, o, eo, "inverse_square_gravity", s->gravity_inverse_square,
                &s->gravity_inverse_square);
    bool_member(p, o, eo, "frozen", s->frozen, &s->frozen);
    if (o && get(o, "nominal_mach")) {
        if (table_member(p, o, eo, "nominal_mach", REQ, "time", "mach", 1, API_MAX_TABLE, R_ANY,
                         R_NONNEG, 1, 1, &s->nominal_mach_table))
            s->nominal_mach = 1;
    }
    pop(p, m);
}

/* ---------------------------------------------------------------------------------------- */

int api_job_parse(const char *json, size_t len, api_job **out, api_issues *issues)
{
    static const char *const keys[] = {"name", "units", "vehicle", "control", "trajectory",
                                       "wind", "integration", "outputs", "model", NULL};
    static const char *const units[] = {"US", "SI", NULL};
    if (out) *out = NULL;
    api_issues local;
    api_issues_init(&local);
    api_issues *is = issues ? issues : &local;
    size_t n0 = is->n;

    cJSON *root = api_json_parse(json, len, is);
    if (!root) {
        api_issues_free(&local);
        return FA_ESPEC;
    }
    api_job *job = calloc(1, sizeof *job);
    /* validation only (out == NULL): no spec-as-run echo is built */
    cJSON *echo = out ? cJSON_CreateObject() : NULL;
    if (!job || (out && !echo)) {
        free(job);
        cJSON_Delete(echo);
        cJSON_Delete(root);
        api_issues_free(&local);
        return FA_ENOMEM;
    }
    P p;
    memset(&p, 0, sizeof p);
    p.job = job;
    p.is = is;
    p.length = NAN;
    fa_spec *s = &job->spec;
    fa_spec_init(s);

    if (!cJSON_IsObject(root)) {
        issue(&p, "the job spec must be a JSON object, got %s", tname(root));
    } else {
        check_keys(&p, root, keys);
        char name[256];
        str_member(&p, root, echo, "name", "", name, sizeof name);
        int u = s->units == FA_UNITS_SI;
        if (enum_member(&p, root, echo, "units", units, u, &u))
            s->units = u ? FA_UNITS_SI : FA_UNITS_US;
        p.units = s->units;
        parse_vehicle(&p, root, echo, s);
        parse_control(&p, root, echo, s);
        parse_trajectory(&p, root, echo, s);
        parse_wind(&p, root, echo, s);
        parse_integration(&p, root, echo, s);
        parse_outputs(&p, root, echo, s);
        parse_model(&p, root, echo, s);
    }

    int rc = FA_OK;
    if (!p.oom && p.n_issues == 0 && !p.capped) {
        fa_error err;
        memset(&err, 0, sizeof err);
        if (fa_spec_check(s, &err) != FA_OK)
            api_issues_add(is, err.path, "%s", err.message[0] ? err.message
                                                              : fa_strerror(err.status));
    }
    if (p.oom) rc = FA_ENOMEM;
    else if (is->n > n0) rc = FA_ESPEC;
    if (rc == FA_OK && out) { /* out == NULL: validation only, no echo text or hash */
        api_sb b;
        api_sb_init(&b);
        api_sb_cjson(&b, echo);
        job->spec_json = api_sb_take(&b);
        if (!job->spec_json) rc = FA_ENOMEM;
        else api_sha256_hex(job->spec_json, strlen(job->spec_json), job->hash);
    }
    cJSON_Delete(echo);
    cJSON_Delete(root);
    api_issues_free(&local);
    if (rc != FA_OK) {
        api_job_free(&job);
        return rc;
    }
    if (out) *out = job;
    else api_job_free(&job);
    return FA_OK;
}
