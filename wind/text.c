/* Text helpers for the readers: lines over a buffer that need not be NUL-terminated, tokens,
 * and a strict, fast decimal number parser (the 10^6-level bench spends its time here). */
#include "wind/internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wl_cursor_init(wl_cursor *c, const char *b, const char *e, size_t first_no)
{
    c->p = b;
    c->end = e;
    c->no = first_no;
}

int wl_next(wl_cursor *c, wl_line *l)
{
    if (c->p >= c->end) return 0;
    const char *nl = memchr(c->p, '\n', (size_t)(c->end - c->p));
    l->b = c->p;
    l->e = nl ? nl : c->end;
    l->no = c->no++;
    c->p = nl ? nl + 1 : c->end;
    if (l->e > l->b && l->e[-1] == '\r') l->e--;
    return 1;
}

size_t wl_count_lines(const char *b, const char *e)
{
    size_t n = 0;
    while (b < e) {
        const char *nl = memchr(b, '\n', (size_t)(e - b));
        n++;
        if (!nl) break;
        b = nl + 1;
    }
    return n;
}

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
static int is_digit(char c) { return c >= '0' && c <= '9'; }
static char lower(char c) { return c >= 'A' && c <= 'Z' ? (char)(c - 'A' + 'a') : c; }

const char *wl_skip_space(const char *b, const char *e)
{
    while (b < e && is_space(*b)) b++;
    return b;
}

const char *wl_trim_end(const char *b, const char *e)
{
    while (e > b && is_space(e[-1])) e--;
    return e;
}

int wl_blank(const char *b, const char *e) { return wl_skip_space(b, e) == e; }

int wl_token(const char **p, const char *e, const char **tb, const char **te)
{
    const char *s = wl_skip_space(*p, e);
    if (s == e) {
        *p = e;
        return 0;
    }
    const char *t = s;
    while (t < e && !is_space(*t)) t++;
    *tb = s;
    *te = t;
    *p = t;
    return 1;
}

int wl_starts(const char *b, const char *e, const char *prefix)
{
    size_t n = strlen(prefix);
    return (size_t)(e - b) >= n && memcmp(b, prefix, n) == 0;
}

int wl_istarts(const char *b, const char *e, const char *prefix)
{
    size_t n = strlen(prefix);
    if ((size_t)(e - b) < n) return 0;
    for (size_t i = 0; i < n; i++)
        if (lower(b[i]) != lower(prefix[i])) return 0;
    return 1;
}

const char *wl_find(const char *b, const char *e, const char *needle)
{
    size_t n = strlen(needle);
    if (n == 0) return b;
    for (const char *p = b; p + n <= e; p++) {
        p = memchr(p, needle[0], (size_t)(e - p));
        if (!p || p + n > e) return NULL;
        if (memcmp(p, needle, n) == 0) return p;
    }
    return NULL;
}

const char *wl_ifind(const char *b, const char *e, const char *needle)
{
    size_t n = strlen(needle);
    for (const char *p = b; p + n <= e; p++)
        if (wl_istarts(p, e, needle)) return p;
    return NULL;
}

int wl_ieq(const char *b, const char *e, const char *s)
{
    return (size_t)(e - b) == strlen(s) && wl_istarts(b, e, s);
}

int wl_dashes(const char *b, const char *e)
{
    size_t d = 0;
    for (const char *p = b; p < e; p++) {
        if (*p == '-') d++;
        else if (!is_space(*p)) return 0;
    }
    return d >= 10;
}

void wl_copy(char *dst, size_t n, const char *b, const char *e)
{
    size_t k = (size_t)(e - b);
    if (n == 0) return;
    if (k >= n) k = n - 1;
    memcpy(dst, b, k);
    dst[k] = 0;
}

/* Powers of ten exactly representable as doubles. */
static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

#define MANT_EXACT ((uint64_t)1 << 53) /* integers below it are exact doubles */

int wl_number(const char *b, const char *e, double *out)
{
    b = wl_skip_space(b, e);
    e = wl_trim_end(b, e);
    const char *p = b;
    int neg = 0;
    if (p < e && (*p == '+' || *p == '-')) neg = *p++ == '-';
    uint64_t m = 0;
    int exp10 = 0, digits = 0, exact = 1;
    for (; p < e && is_digit(*p); p++, digits++) {
        if (m < (MANT_EXACT - 10) / 10) m = m * 10 + (uint64_t)(*p - '0');
        else {
            exp10++;
            if (*p != '0') exact = 0;
        }
    }
    if (p < e && *p == '.') {
        for (p++; p < e && is_digit(*p); p++, digits++) {
            if (m < (MANT_EXACT - 10) / 10) {
                m = m * 10 + (uint64_t)(*p - '0');
                exp10--;
            } else if (*p != '0') exact = 0;
        }
    }
    if (digits == 0) return 0;
    if (p < e && (*p == 'e' || *p == 'E')) {
        p++;
        int eneg = 0, ed = 0;
        long ev = 0;
        if (p < e && (*p == '+' || *p == '-')) eneg = *p++ == '-';
        for (; p < e && is_digit(*p); p++, ed++)
            if (ev < 100000) ev = ev * 10 + (*p - '0');
        if (ed == 0) return 0;
        exp10 += (int)(eneg ? -ev : ev);
    }
    if (p != e) return 0;
    double v;
    if (exact && exp10 >= -22 && exp10 <= 22) {
        /* both operands exact: one correctly rounded operation, as strtod */
        v = exp10 < 0 ? (double)m / pow10_exact[-exp10] : (double)m * pow10_exact[exp10];
    } else {
        char tmp[128];
        if ((size_t)(e - b) >= sizeof tmp) return 0;
        memcpy(tmp, b, (size_t)(e - b));
        tmp[e - b] = 0;
        v = fabs(strtod(tmp, NULL));
    }
    if (!isfinite(v)) return 0;
    *out = neg ? -v : v;
    return 1;
}

int wl_int(const char *b, const char *e, long *out)
{
    b = wl_skip_space(b, e);
    e = wl_trim_end(b, e);
    const char *p = b;
    int neg = 0;
    if (p < e && (*p == '+' || *p == '-')) neg = *p++ == '-';
    if (p == e) return 0;
    long v = 0;
    for (; p < e; p++) {
        if (!is_digit(*p) || v > 100000000L) return 0;
        v = v * 10 + (*p - '0');
    }
    *out = neg ? -v : v;
    return 1;
}

void wl_set_error(wind_error *err, int status, size_t line, const char *fmt, ...)
{
    if (!err) return;
    err->status = status;
    err->line = line;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}

int wl_month(const char *b, const char *e)
{
    static const char *const names[12] = {"jan", "feb", "mar", "apr", "may", "jun",
                                          "jul", "aug", "sep", "oct", "nov", "dec"};
    for (int i = 0; i < 12; i++)
        if (wl_istarts(b, e, names[i])) return i + 1;
    return 0;
}

wl_sounding *wl_push_sounding(wl_sounding **list, size_t *n, size_t *cap)
{
    if (*n == *cap) {
        size_t nc = *cap ? *cap * 2 : 8;
        wl_sounding *p = realloc(*list, nc * sizeof *p);
        if (!p) return NULL;
        *list = p;
        *cap = nc;
    }
    wl_sounding *s = &(*list)[(*n)++];
    wl_sounding_clear(s);
    return s;
}

void wl_sounding_clear(wl_sounding *s)
{
    memset(s, 0, sizeof *s);
    s->year = s->month = s->day = s->hour = s->minute = -1;
    s->elevation = s->latitude = s->longitude = NAN;
}
