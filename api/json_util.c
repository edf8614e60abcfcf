/* String buffer, round-trip number formatting and a compact printer for cJSON trees (the
 * writing half of api's JSON; reading: json_parse.c). */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void api_sb_init(api_sb *b)
{
    b->p = NULL;
    b->n = b->cap = 0;
    b->oom = 0;
}

void api_sb_free(api_sb *b)
{
    free(b->p);
    api_sb_init(b);
}

char *api_sb_take(api_sb *b)
{
    char *p = NULL;
    if (!b->oom) {
        if (!b->p) api_sb_reserve(b, 1);
        p = b->oom ? NULL : b->p;
    }
    if (!p) free(b->p);
    api_sb_init(b);
    return p;
}

int api_sb_reserve(api_sb *b, size_t extra)
{
    if (b->oom) return -1;
    if (b->n + extra + 1 <= b->cap) return 0;
    size_t cap = b->cap ? b->cap : 256;
    while (cap < b->n + extra + 1) {
        if (cap > (size_t)-1 / 2) { b->oom = 1; return -1; }
        cap *= 2;
    }
    char *p = realloc(b->p, cap);
    if (!p) { b->oom = 1; return -1; }
    b->p = p;
    b->cap = cap;
    return 0;
}

void api_sb_putn(api_sb *b, const char *s, size_t n)
{
    if (api_sb_reserve(b, n)) return;
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = 0;
}

void api_sb_puts(api_sb *b, const char *s) { api_sb_putn(b, s, strlen(s)); }

void api_sb_putc(api_sb *b, char c)
{
    if (api_sb_reserve(b, 1)) return;
    b->p[b->n++] = c;
    b->p[b->n] = 0;
}

void api_sb_printf(api_sb *b, const char *fmt, ...)
{
    char tmp[256];
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (k < 0) return;
    if ((size_t)k < sizeof tmp) { api_sb_putn(b, tmp, (size_t)k); return; }
    if (api_sb_reserve(b, (size_t)k)) return;
    va_start(ap, fmt);
    vsnprintf(b->p + b->n, (size_t)k + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)k;
}

int api_fmt_num(char *buf, size_t cap, double v)
{
    if (!isfinite(v)) return snprintf(buf, cap, "null");
    if (v == 0) return snprintf(buf, cap, signbit(v) ? "-0" : "0");
    /* integers below 2^53 print exactly without an exponent */
    if (fabs(v) < 9007199254740992.0 && v == floor(v)) return snprintf(buf, cap, "%.0f", v);
    int k = 0;
    for (int prec = 15; prec <= 17; prec++) {
        k = snprintf(buf, cap, "%.*g", prec, v);
        if (prec == 17 || strtod(buf, NULL) == v) break;
    }
    return k;
}

void api_sb_num_exact(api_sb *b, double v)
{
    char tmp[40];
    int k = isfinite(v) ? snprintf(tmp, sizeof tmp, "%.17g", v) : snprintf(tmp, sizeof tmp, "null");
    api_sb_putn(b, tmp, (size_t)k);
}

void api_sb_num(api_sb *b, double v)
{
    char tmp[40];
    int k = api_fmt_num(tmp, sizeof tmp, v);
    api_sb_putn(b, tmp, (size_t)k);
}

void api_sb_str(api_sb *b, const char *s)
{
    static const char hex[] = "0123456789abcdef";
    api_sb_putc(b, '"');
    const char *run = s;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c >= 0x20 && c != '"' && c != '\\') continue;
        api_sb_putn(b, run, (size_t)(s - run));
        run = s + 1;
        switch (c) {
        case '"': api_sb_puts(b, "\\\""); break;
        case '\\': api_sb_puts(b, "\\\\"); break;
        case '\n': api_sb_puts(b, "\\n"); break;
        case '\r': api_sb_puts(b, "\\r"); break;
        case '\t': api_sb_puts(b, "\\t"); break;
        case '\b': api_sb_puts(b, "\\b"); break;
        case '\f': api_sb_puts(b, "\\f"); break;
        default: {
            char u[7] = {'\\', 'u', '0', '0', hex[c >> 4], hex[c & 15], 0};
            api_sb_puts(b, u);
        }
        }
    }
    api_sb_putn(b, run, (size_t)(s - run));
    api_sb_putc(b, '"');
}

void api_sb_cjson(api_sb *b, const cJSON *it)
{
    if (!it) { api_sb_puts(b, "null"); return; }
    switch (it->type & 0xFF) {
    case cJSON_False: api_sb_puts(b, "false"); break;
    case cJSON_True: api_sb_puts(b, "true"); break;
    case cJSON_NULL: api_sb_puts(b, "null"); break;
    case cJSON_Number: api_sb_num(b, it->valuedouble); break;
    case cJSON_String: api_sb_str(b, it->valuestring ? it->valuestring : ""); break;
    case cJSON_Raw: api_sb_puts(b, it->valuestring ? it->valuestring : "null"); break;
    case cJSON_Array:
        api_sb_putc(b, '[');
        for (const cJSON *c = it->child; c; c = c->next) {
            if (c != it->child) api_sb_putc(b, ',');
            api_sb_cjson(b, c);
        }
        api_sb_putc(b, ']');
        break;
    case cJSON_Object:
        api_sb_putc(b, '{');
        for (const cJSON *c = it->child; c; c = c->next) {
            if (c != it->child) api_sb_putc(b, ',');
            api_sb_str(b, c->string ? c->string : "");
            api_sb_putc(b, ':');
            api_sb_cjson(b, c);
        }
        api_sb_putc(b, '}');
        break;
    default: api_sb_puts(b, "null");
    }
}

const char *api_units_name(fa_units u) { return u == FA_UNITS_SI ? "SI" : "US"; }
