/* Campaign helpers: the validation context (JSON paths, typed members) and member seeds. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- validation context -------------------------------------------------------------------- */
size_t camp_push(camp_ctx *x, const char *key)
{
    size_t old = x->plen;
    int k = snprintf(x->path + old, sizeof x->path - old, old ? ".%s" : "%s", key);
    if (k > 0) x->plen = old + (size_t)k < sizeof x->path ? old + (size_t)k : sizeof x->path - 1;
    return old;
}

size_t camp_pushi(camp_ctx *x, size_t i)
{
    size_t old = x->plen;
    int k = snprintf(x->path + old, sizeof x->path - old, "[%zu]", i);
    if (k > 0) x->plen = old + (size_t)k < sizeof x->path ? old + (size_t)k : sizeof x->path - 1;
    return old;
}

void camp_pop(camp_ctx *x, size_t old)
{
    x->plen = old;
    x->path[old] = 0;
}

void camp_issue(camp_ctx *x, const char *fmt, ...)
{
    if (x->n_issues >= API_MAX_ISSUES) {
        if (x->n_issues++ == API_MAX_ISSUES)
            api_issues_add(x->is, "", "too many problems; only the first %d are listed",
                           API_MAX_ISSUES);
        return;
    }
    x->n_issues++;
    va_list ap;
    va_start(ap, fmt);
    api_issues_vadd(x->is, x->path, fmt, ap);
    va_end(ap);
}

const char *camp_tname(const cJSON *it)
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

void camp_check_keys(camp_ctx *x, const cJSON *o, const char *const keys[])
{
    for (const cJSON *c = o ? o->child : NULL; c; c = c->next) {
        int known = 0;
        for (size_t i = 0; keys[i] && !known; i++) known = strcmp(c->string, keys[i]) == 0;
        size_t m = camp_push(x, c->string);
        if (!known) camp_issue(x, "unknown member");
        else
            for (const cJSON *d = o->child; d != c; d = d->next)
                if (strcmp(d->string, c->string) == 0) {
                    camp_issue(x, "duplicate member");
                    break;
                }
        camp_pop(x, m);
    }
}

int camp_number(camp_ctx *x, const cJSON *o, const char *key, int req, double def, double lo,
                double hi, int integral, double *out)
{
    const cJSON *it = o ? cJSON_GetObjectItemCaseSensitive(o, key) : NULL;
    if (!it) {
        *out = def;
        if (!req) return 1;
        size_t m = camp_push(x, key);
        camp_issue(x, "required member missing");
        camp_pop(x, m);
        return 0;
    }
    size_t m = camp_push(x, key);
    int ok = 0;
    if (!cJSON_IsNumber(it)) camp_issue(x, "must be a number, got %s", camp_tname(it));
    else if (!isfinite(it->valuedouble)) camp_issue(x, "must be finite");
    else if (integral && it->valuedouble != floor(it->valuedouble))
        camp_issue(x, "must be an integer, got %.17g", it->valuedouble);
    else if (it->valuedouble < lo || it->valuedouble > hi)
        camp_issue(x, "must be in [%.17g, %.17g], got %.17g", lo, hi, it->valuedouble);
    else {
        *out = it->valuedouble;
        ok = 1;
    }
    camp_pop(x, m);
    return ok;
}

/* ---- seeds ------------------------------------------------------------------------------------ */
uint64_t camp_seed_mix(uint64_t a, uint64_t b)
{
    uint64_t sb = b;
    uint64_t s = a ^ wind_splitmix64(&sb);
    return wind_splitmix64(&s);
}
