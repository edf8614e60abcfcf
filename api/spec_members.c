/* The spec parser's context (JSON path, issues), the spec-as-run echo, and the member readers
 * (numbers, integers, booleans, strings, enums, objects, arrays, tables, schedules, N-d arrays)
 * that every section uses. */
#include "spec_members.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void aps_issue(aps_ctx *p, const char *fmt, ...)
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

void aps_issue_at(aps_ctx *p, const char *path, const char *msg)
{
    char save[sizeof p->path];
    memcpy(save, p->path, sizeof save);
    size_t plen = p->plen;
    snprintf(p->path, sizeof p->path, "%s", path);
    aps_issue(p, "%s", msg);
    memcpy(p->path, save, sizeof save);
    p->plen = plen;
}

/* a and b name the same member, or one is inside the other ("x", "x.y", "x[2]") */
static int related(const char *a, const char *b)
{
    size_t n = 0;
    while (a[n] && a[n] == b[n]) n++;
    if (!a[n] && !b[n]) return 1;
    if (!a[n]) return b[n] == '.' || b[n] == '[';
    if (!b[n]) return a[n] == '.' || a[n] == '[';
    return 0;
}

/* The engine names an aerodynamic component's stations x0, x1; the JSON names them by kind. */
static const char *aero_field(const fa_spec *s, const char *field, char *buf, size_t cap)
{
    size_t i;
    int k = 0;
    char m[4] = "";
    if (sscanf(field, "aero[%zu].%3[x01]%n", &i, m, &k) != 2 || field[k] || i >= s->n_aero ||
        (strcmp(m, "x0") != 0 && strcmp(m, "x1") != 0))
        return field;
    static const char *const names[3][2] = {{"length", "tip"}, {"x0", "start"}, {"from", "to"}};
    int kind = s->aero[i].kind == FA_AERO_NOSE_LINEAR ? 0
               : s->aero[i].kind == FA_AERO_EXP_DECAY ? 1 : 2;
    snprintf(buf, cap, "aero[%zu].%s", i, names[kind][strcmp(m, "x1") == 0]);
    return buf;
}

void aps_engine_problem(void *ud, const char *field, const char *message)
{
    aps_ctx *p = ud;
    char path[sizeof p->is->items[0].path], f[96];
    api_spec_path(aero_field(&p->job->spec, field, f, sizeof f), path, sizeof path);
    for (size_t i = 0; i < p->is->n; i++)
        if (related(p->is->items[i].path, path)) return;
    aps_issue_at(p, path, message);
}

size_t aps_push(aps_ctx *p, const char *key)
{
    size_t old = p->plen;
    int k = snprintf(p->path + old, sizeof p->path - old, old ? ".%s" : "%s", key);
    if (k > 0) p->plen = old + (size_t)k < sizeof p->path ? old + (size_t)k : sizeof p->path - 1;
    return old;
}

size_t aps_pushi(aps_ctx *p, size_t i)
{
    size_t old = p->plen;
    int k = snprintf(p->path + old, sizeof p->path - old, "[%zu]", i);
    if (k > 0) p->plen = old + (size_t)k < sizeof p->path ? old + (size_t)k : sizeof p->path - 1;
    return old;
}

void aps_pop(aps_ctx *p, size_t old)
{
    p->plen = old;
    p->path[old] = 0;
}

void *aps_alloc(aps_ctx *p, size_t n, size_t size)
{
    void *m = aps_job_adopt(p->job, calloc(n ? n : 1, size));
    if (!m) p->oom = 1;
    return m;
}

const char *aps_tname(const cJSON *it)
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

const cJSON *aps_get(const cJSON *o, const char *key)
{
    return o ? cJSON_GetObjectItemCaseSensitive(o, key) : NULL;
}

size_t aps_count(const cJSON *arr)
{
    size_t n = 0;
    for (const cJSON *c = arr ? arr->child : NULL; c; c = c->next) n++;
    return n;
}

/* ---- echo ------------------------------------------------------------------------------- */
void aps_echo_add(aps_ctx *p, cJSON *e, const char *key, cJSON *item)
{
    if (!e) { cJSON_Delete(item); return; }
    if (!item || !cJSON_AddItemToObject(e, key, item)) {
        cJSON_Delete(item);
        p->oom = 1;
    }
}

void aps_echo_ref(aps_ctx *p, cJSON *e, const char *key, const cJSON *item)
{
    if (e && !cJSON_AddItemReferenceToObject(e, key, (cJSON *)item)) p->oom = 1;
}

cJSON *aps_echo_obj(aps_ctx *p, cJSON *e, const char *key)
{
    if (!e) return NULL;
    cJSON *o = cJSON_AddObjectToObject(e, key);
    if (!o) p->oom = 1;
    return o;
}

cJSON *aps_echo_arr(aps_ctx *p, cJSON *e, const char *key)
{
    if (!e) return NULL;
    cJSON *o = cJSON_AddArrayToObject(e, key);
    if (!o) p->oom = 1;
    return o;
}

cJSON *aps_echo_obj_in_array(aps_ctx *p, cJSON *arr)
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

void aps_echo_num(aps_ctx *p, cJSON *e, const char *key, double v)
{
    aps_echo_add(p, e, key, cJSON_CreateNumber(v));
}

/* A default held in engine units (e.g. radians) shown in JSON units (degrees): the shortest
 * decimal that converts back to exactly the engine's value, so 8 deg echoes as 8. */
double aps_unscale(double v, double scale)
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
static int rule_ok(aps_rule r, double v)
{
    return r.lo_in ? v >= r.lo : v > r.lo;
}

static void rule_issue(aps_ctx *p, aps_rule r, double v)
{
    aps_issue(p, "must be %s %g, got %g", r.lo_in ? ">=" : ">", r.lo, v);
}

/* A number at the current path. */
int aps_num_val(aps_ctx *p, const cJSON *it, aps_rule r, double *out)
{
    if (!cJSON_IsNumber(it)) {
        aps_issue(p, "must be a number, got %s", aps_tname(it));
        return 0;
    }
    double v = it->valuedouble;
    if (!isfinite(v)) {
        aps_issue(p, "must be a finite number");
        return 0;
    }
    if (!rule_ok(r, v)) {
        rule_issue(p, r, v);
        return 0;
    }
    *out = v;
    return 1;
}

/* ---- members ---------------------------------------------------------------------------- */

/* Unknown and duplicate members of object o (at the current path). */
void aps_check_keys(aps_ctx *p, const cJSON *o, const char *const keys[])
{
    for (const cJSON *c = o->child; c && !p->capped; c = c->next) {
        const char *k = c->string ? c->string : "";
        int known = 0;
        for (size_t i = 0; keys[i]; i++)
            if (strcmp(keys[i], k) == 0) { known = 1; break; }
        size_t m = aps_push(p, k);
        if (!known)
            aps_issue(p, "unknown member \"%s\"", k);
        else if (aps_get(o, k) != c)
            aps_issue(p, "duplicate member \"%s\"", k);
        aps_pop(p, m);
    }
}

/* Number member: stores value * scale (engine units) in *out; echoes the JSON value or the
 * default (def is in engine units).  Returns 1 when *out was set. */
int aps_num_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                   aps_rule r, double scale, double *out)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    double v;
    if (!it) {
        if (req) aps_issue(p, "required member missing");
        else {
            *out = def;
            aps_echo_num(p, e, key, aps_unscale(def, scale));
            ok = 1;
        }
    } else if (aps_num_val(p, it, r, &v)) {
        *out = v * scale;
        aps_echo_num(p, e, key, v);
        ok = 1;
    }
    aps_pop(p, m);
    return ok;
}

/* Integer member in [lo, hi] (hi >= 1e15: no upper bound; the bounds make it representable,
 * the engine holds the ranges). */
int aps_int_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                   double lo, double hi, double *out)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    double v;
    if (!it) {
        if (req) aps_issue(p, "required member missing");
        else {
            *out = def;
            aps_echo_num(p, e, key, def);
            ok = 1;
        }
    } else if (aps_num_val(p, it, R_ANY, &v)) {
        if (v != floor(v))
            aps_issue(p, "must be an integer, got %g", v);
        else if (v < lo || v > hi) {
            if (hi >= 1e15) aps_issue(p, "must be an integer >= %.0f, got %.0f", lo, v);
            else aps_issue(p, "must be in [%.0f, %.0f], got %.0f", lo, hi, v);
        }
        else {
            *out = v;
            aps_echo_num(p, e, key, v);
            ok = 1;
        }
    }
    aps_pop(p, m);
    return ok;
}

int aps_bool_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int def, int *out)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    if (!it) {
        *out = def;
        ok = 1;
    } else if (!cJSON_IsBool(it)) {
        aps_issue(p, "must be true or false, got %s", aps_tname(it));
    } else {
        *out = cJSON_IsTrue(it);
        ok = 1;
    }
    if (ok) aps_echo_add(p, e, key, cJSON_CreateBool(*out));
    aps_pop(p, m);
    return ok;
}

int aps_str_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, const char *def,
                   char *buf, size_t cap)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    if (!it) {
        snprintf(buf, cap, "%s", def);
        ok = 1;
    } else if (!cJSON_IsString(it) || !it->valuestring) {
        aps_issue(p, "must be a string, got %s", aps_tname(it));
    } else if (strlen(it->valuestring) >= cap) {
        aps_issue(p, "must be at most %zu characters, got %zu", cap - 1, strlen(it->valuestring));
    } else {
        snprintf(buf, cap, "%s", it->valuestring);
        ok = 1;
    }
    if (ok) aps_echo_add(p, e, key, cJSON_CreateString(buf));
    aps_pop(p, m);
    return ok;
}

/* String enum: *out = index into names (NULL-terminated).  def < 0: required. */
static int enum_val(aps_ctx *p, const cJSON *it, const char *const names[], int *out)
{
    if (cJSON_IsString(it) && it->valuestring)
        for (int i = 0; names[i]; i++)
            if (strcmp(names[i], it->valuestring) == 0) { *out = i; return 1; }
    char list[200] = "";
    size_t k = 0;
    for (int i = 0; names[i] && k < sizeof list; i++)
        k += (size_t)snprintf(list + k, sizeof list - k, "%s\"%s\"", i ? ", " : "", names[i]);
    if (cJSON_IsString(it))
        aps_issue(p, "must be one of %s, got \"%.60s\"", list, it->valuestring);
    else
        aps_issue(p, "must be one of %s, got %s", list, aps_tname(it));
    return 0;
}

int aps_enum_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key,
                    const char *const names[], int def, int *out)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    if (!it) {
        if (def < 0) aps_issue(p, "required member missing");
        else { *out = def; ok = 1; }
    } else {
        ok = enum_val(p, it, names, out);
    }
    if (ok) aps_echo_add(p, e, key, cJSON_CreateString(names[*out]));
    aps_pop(p, m);
    return ok;
}

/* Object member: returns it (path left pushed at key; caller pops *mark) or NULL. */
const cJSON *aps_obj_member(aps_ctx *p, const cJSON *o, const char *key, int req,
                            const char *const keys[], size_t *mark)
{
    *mark = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    if (!it) {
        if (req) aps_issue(p, "required member missing");
        return NULL;
    }
    if (!cJSON_IsObject(it)) {
        aps_issue(p, "must be an object, got %s", aps_tname(it));
        return NULL;
    }
    if (keys) aps_check_keys(p, it, keys);
    return it;
}

/* Array member: returns it (path left pushed; caller pops *mark) or NULL; *n its length. */
const cJSON *aps_arr_member(aps_ctx *p, const cJSON *o, const char *key, int req, size_t minlen,
                            size_t maxlen, size_t *n, size_t *mark)
{
    *mark = aps_push(p, key);
    *n = 0;
    const cJSON *it = aps_get(o, key);
    if (!it) {
        if (req) aps_issue(p, "required member missing");
        return NULL;
    }
    if (!cJSON_IsArray(it)) {
        aps_issue(p, "must be an array, got %s", aps_tname(it));
        return NULL;
    }
    size_t c = aps_count(it);
    if (c < minlen) {
        aps_issue(p, "needs at least %zu entr%s, got %zu", minlen, minlen == 1 ? "y" : "ies", c);
        return NULL;
    }
    if (c > maxlen) {
        aps_issue(p, "at most %zu entries, got %zu", maxlen, c);
        return NULL;
    }
    *n = c;
    return it;
}

/* Numbers of array arr (path at the array) into a new job array (values * scale). */
static int num_array_val(aps_ctx *p, const cJSON *arr, aps_rule r, double scale, double **out,
                         size_t n)
{
    double *x = aps_alloc(p, n, sizeof *x);
    if (!x) return 0;
    size_t i = 0, bad = 0;
    for (const cJSON *c = arr->child; c; c = c->next, i++) {
        if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble) || !rule_ok(r, c->valuedouble)) {
            if (bad++ < FA_ARRAY_PROBLEMS) {
                size_t m = aps_pushi(p, i);
                double v;
                aps_num_val(p, c, r, &v);
                aps_pop(p, m);
            }
            continue;
        }
        x[i] = c->valuedouble * scale;
    }
    if (bad > FA_ARRAY_PROBLEMS)
        aps_issue(p, "%zu more problems in this array are not listed", bad - FA_ARRAY_PROBLEMS);
    *out = x;
    return bad == 0;
}

int aps_num_array_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req,
                         size_t minlen, size_t maxlen, aps_rule r, double scale, double **out,
                         size_t *n)
{
    size_t m;
    const cJSON *a = aps_arr_member(p, o, key, req, minlen, maxlen, n, &m);
    int ok = 0;
    if (a) {
        ok = num_array_val(p, a, r, scale, out, *n);
        if (ok) aps_echo_ref(p, e, key, a);
    } else if (!aps_get(o, key) && !req) {
        *out = NULL;
        *n = 0;
        ok = 1;
        aps_echo_add(p, e, key, cJSON_CreateArray());
    }
    aps_pop(p, m);
    return ok;
}

/* Length mismatch of a parallel array (path at the object holding them). */
int aps_same_len(aps_ctx *p, const char *key, size_t n, const char *ref, size_t nref)
{
    if (n == nref) return 1;
    size_t m = aps_push(p, key);
    aps_issue(p, "has %zu values but %s has %zu (parallel arrays must have the same length)", n,
              ref, nref);
    aps_pop(p, m);
    return 0;
}

/* Table object {xk: [...], yk: [...]} of parallel arrays. */
int aps_table_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req,
                     const char *xk, const char *yk, size_t minlen, size_t maxlen, aps_rule rx,
                     aps_rule ry, double sx, double sy, fa_table *out)
{
    const char *keys[] = {xk, yk, NULL};
    size_t m;
    const cJSON *t = aps_obj_member(p, o, key, req, keys, &m);
    int ok = 0;
    if (t) {
        cJSON *et = aps_echo_obj(p, e, key);
        double *x = NULL, *y = NULL;
        size_t nx = 0, ny = 0;
        int okx = aps_num_array_member(p, t, et, xk, REQ, minlen, maxlen, rx, sx, &x, &nx);
        int oky = aps_num_array_member(p, t, et, yk, REQ, minlen, maxlen, ry, sy, &y, &ny);
        if (okx && oky && aps_same_len(p, yk, ny, xk, nx)) {
            out->n = nx;
            out->x = x;
            out->y = y;
            ok = 1;
        }
    }
    aps_pop(p, m);
    return ok;
}

static int const_table(aps_ctx *p, double v, fa_table *out)
{
    double *x = aps_alloc(p, 2, sizeof *x);
    if (!x) return 0;
    x[0] = 0;
    x[1] = v;
    out->n = 1;
    out->x = x;
    out->y = x + 1;
    return 1;
}

/* Schedule: a number or {xk: [...], yk: [...]}; def (engine units) when absent and !req. */
int aps_sched_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                     const char *xk, const char *yk, aps_rule rx, aps_rule ry, fa_sched *out)
{
    const cJSON *it = aps_get(o, key);
    if (it && cJSON_IsObject(it))
        return aps_table_member(p, o, e, key, REQ, xk, yk, 1, API_MAX_TABLE, rx, ry, 1, 1, out);
    double v = def;
    if (it && !cJSON_IsNumber(it)) {
        size_t m = aps_push(p, key);
        aps_issue(p, "must be a number or {\"%s\": [...], \"%s\": [...]}, got %s", xk, yk,
                  aps_tname(it));
        aps_pop(p, m);
        return 0;
    }
    if (!aps_num_member(p, o, e, key, req, def, ry, 1, &v)) return 0;
    return const_table(p, v, out);
}

/* N-d array of numbers with known dims (row-major into out; names for messages). */
static int nd_val(aps_ctx *p, const cJSON *it, int depth, int nd, const size_t dims[],
                  const char *const names[], aps_rule r, double *out, size_t *pos, size_t *bad)
{
    if (depth == nd) {
        double v;
        if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble) || !rule_ok(r, it->valuedouble)) {
            if ((*bad)++ < FA_ARRAY_PROBLEMS) aps_num_val(p, it, r, &v);
            (*pos)++;
            return 0;
        }
        out[(*pos)++] = it->valuedouble;
        return 1;
    }
    size_t stride = 1;
    for (int k = depth + 1; k < nd; k++) stride *= dims[k];
    if (!cJSON_IsArray(it) || aps_count(it) != dims[depth]) {
        if ((*bad)++ < FA_ARRAY_PROBLEMS) {
            if (!cJSON_IsArray(it))
                aps_issue(p, "must be an array (one entry per %s), got %s", names[depth],
                          aps_tname(it));
            else
                aps_issue(p, "has %zu entries, expected %zu (one per %s)", aps_count(it),
                          dims[depth], names[depth]);
        }
        *pos += dims[depth] * stride;
        return 0;
    }
    int ok = 1;
    size_t i = 0;
    for (const cJSON *c = it->child; c; c = c->next, i++) {
        size_t m = aps_pushi(p, i);
        ok &= nd_val(p, c, depth + 1, nd, dims, names, r, out, pos, bad);
        aps_pop(p, m);
    }
    return ok;
}

int aps_nd_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int nd,
                  const size_t dims[], const char *const names[], aps_rule r, double **out)
{
    size_t m = aps_push(p, key);
    const cJSON *it = aps_get(o, key);
    int ok = 0;
    if (!it) {
        aps_issue(p, "required member missing");
    } else {
        size_t total = 1, pos = 0, bad = 0;
        for (int k = 0; k < nd; k++) total *= dims[k];
        double *x = aps_alloc(p, total, sizeof *x);
        if (x) {
            ok = nd_val(p, it, 0, nd, dims, names, r, x, &pos, &bad);
            if (bad > FA_ARRAY_PROBLEMS)
                aps_issue(p, "%zu more problems in this array are not listed",
                          bad - FA_ARRAY_PROBLEMS);
            *out = x;
            if (ok) aps_echo_ref(p, e, key, it);
        }
    }
    aps_pop(p, m);
    return ok;
}

/* ---------------------------------------------------------------------------------------- */
/* Sections                                                                                  */
