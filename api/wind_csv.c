/* Wind profile as CSV text: a header row naming the columns (altitude, and headwind or speed
 * + direction, each with an optional unit suffix), then one row per level.  Blank lines and
 * lines starting with '#' are skipped.  Values are converted to the spec's unit system. */
#include "internal.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define KT_MPS (1852.0 / 3600.0) /* m/s per knot (exact) */
#define CSV_ISSUES 10            /* bad cells listed before "and N more" */

enum { C_ALT, C_HEAD, C_SPEED, C_DIR, C_N };

/* A decimal number as JSON writes one, with an optional '+' and a leading or trailing '.':
 * strtod alone also takes hexadecimal ("0x10"), "inf" and "nan", which the spec does not. */
static int decimal(const char *c)
{
    if (*c == '+' || *c == '-') c++;
    int digits = 0;
    while (*c >= '0' && *c <= '9') c++, digits++;
    if (*c == '.') {
        c++;
        while (*c >= '0' && *c <= '9') c++, digits++;
    }
    if (!digits) return 0;
    if (*c == 'e' || *c == 'E') {
        c++;
        if (*c == '+' || *c == '-') c++;
        if (!(*c >= '0' && *c <= '9')) return 0;
        while (*c >= '0' && *c <= '9') c++;
    }
    return *c == '\0';
}

static const char *const col_names[C_N] = {"altitude", "headwind", "speed", "direction"};

/* Factor from the suffix's unit to the spec's unit; 0 = suffix not allowed for the column. */
static double suffix_factor(int col, const char *suf, fa_units u)
{
    int si = u == FA_UNITS_SI;
    if (!*suf) return 1.0; /* no suffix: the spec's units (degrees for direction) */
    if (col == C_ALT) {
        if (!strcmp(suf, "ft")) return si ? FA_FT : 1.0;
        if (!strcmp(suf, "m")) return si ? 1.0 : 1.0 / FA_FT;
    } else if (col == C_HEAD || col == C_SPEED) {
        if (!strcmp(suf, "fps")) return si ? FA_FT : 1.0;
        if (!strcmp(suf, "mps")) return si ? 1.0 : 1.0 / FA_FT;
        if (!strcmp(suf, "kt")) return si ? KT_MPS : KT_MPS / FA_FT;
    } else if (col == C_DIR) {
        if (!strcmp(suf, "deg")) return 1.0;
    }
    return 0;
}

/* Next line [*s, end) without the newline (and a trailing '\r'); advances *s. */
static int next_line(const char **s, const char **b, const char **e)
{
    if (!**s) return 0;
    *b = *s;
    const char *nl = strchr(*s, '\n');
    *e = nl ? nl : *s + strlen(*s);
    *s = nl ? nl + 1 : *e;
    if (*e > *b && (*e)[-1] == '\r') (*e)--;
    return 1;
}

static int blank_or_comment(const char *b, const char *e)
{
    while (b < e && isspace((unsigned char)*b)) b++;
    return b == e || *b == '#';
}

/* Split [b, e) at commas into trimmed fields (at most max). Returns the count. */
static size_t split(const char *b, const char *e, const char **fb, const char **fe, size_t max)
{
    size_t n = 0;
    for (;;) {
        const char *c = b;
        while (c < e && *c != ',') c++;
        const char *x = b, *y = c;
        while (x < y && isspace((unsigned char)*x)) x++;
        while (y > x && isspace((unsigned char)y[-1])) y--;
        if (n < max) {
            fb[n] = x;
            fe[n] = y;
        }
        n++;
        if (c == e) break;
        b = c + 1;
    }
    return n;
}

#define MAX_COLS 16

int api_wind_csv(const char *text, fa_units units, const char *path, api_issues *is,
                 size_t *n_out, double **alt, double **head, double **speed, double **dir)
{
    *n_out = 0;
    *alt = *head = *speed = *dir = NULL;
    const char *s = text, *b, *e;
    size_t line = 0, bad = 0;
    /* header */
    int found = 0;
    while (next_line(&s, &b, &e)) {
        line++;
        if (!blank_or_comment(b, e)) { found = 1; break; }
    }
    if (!found) {
        api_issues_add(is, path, "empty: needs a header row and at least 2 levels");
        return FA_ESPEC;
    }
    const char *fb[MAX_COLS], *fe[MAX_COLS];
    size_t ncol = split(b, e, fb, fe, MAX_COLS);
    if (ncol > MAX_COLS) {
        api_issues_add(is, path, "line %zu: %zu columns, at most %d", line, ncol, MAX_COLS);
        return FA_ESPEC;
    }
    int which[MAX_COLS];
    double factor[MAX_COLS];
    int have[C_N] = {0, 0, 0, 0};
    int ok = 1;
    for (size_t j = 0; j < ncol; j++) {
        char name[64];
        size_t len = (size_t)(fe[j] - fb[j]);
        if (len >= sizeof name) len = sizeof name - 1;
        memcpy(name, fb[j], len);
        name[len] = 0;
        which[j] = -1;
        for (int c = 0; c < C_N; c++) {
            size_t cl = strlen(col_names[c]);
            if (strncmp(name, col_names[c], cl) == 0 && (name[cl] == 0 || name[cl] == '_')) {
                const char *suf = name[cl] ? name + cl + 1 : "";
                double f = suffix_factor(c, suf, units);
                if (f == 0) {
                    api_issues_add(is, path, "line %zu, column %zu: unknown unit suffix \"_%s\" "
                                   "for %s (%s)", line, j + 1, suf, col_names[c],
                                   c == C_ALT ? "_ft or _m" : c == C_DIR ? "_deg"
                                                                        : "_fps, _mps or _kt");
                    ok = 0;
                } else if (have[c]) {
                    api_issues_add(is, path, "line %zu, column %zu: %s given twice", line, j + 1,
                                   col_names[c]);
                    ok = 0;
                }
                which[j] = c;
                factor[j] = f;
                have[c] = 1;
                break;
            }
        }
        if (which[j] < 0) {
            api_issues_add(is, path, "line %zu, column %zu: unknown column \"%s\" (expected "
                           "altitude, headwind, speed, direction, with an optional unit suffix "
                           "_ft, _m, _fps, _mps, _kt, _deg)", line, j + 1, name);
            ok = 0;
        }
    }
    if (!have[C_ALT]) {
        api_issues_add(is, path, "line %zu: the header needs an altitude column", line);
        ok = 0;
    }
    if (have[C_HEAD] && (have[C_SPEED] || have[C_DIR])) {
        api_issues_add(is, path, "line %zu: give headwind or speed + direction, not both", line);
        ok = 0;
    } else if (!have[C_HEAD] && !(have[C_SPEED] && have[C_DIR])) {
        api_issues_add(is, path, "line %zu: the header needs a headwind column, or speed and "
                       "direction columns", line);
        ok = 0;
    }
    if (!ok) return FA_ESPEC;

    /* count the data rows for one allocation */
    size_t cap = 0;
    for (const char *q = s, *qb, *qe; next_line(&q, &qb, &qe);)
        if (!blank_or_comment(qb, qe)) cap++;
    if (cap > API_MAX_WIND_LEVELS) {
        api_issues_add(is, path, "%zu levels, at most %d", cap, API_MAX_WIND_LEVELS);
        return FA_ESPEC;
    }
    if (cap < 2) {
        api_issues_add(is, path, "needs at least 2 levels, got %zu", cap);
        return FA_ESPEC;
    }
    double *col[C_N] = {NULL, NULL, NULL, NULL};
    for (int c = 0; c < C_N; c++)
        if (have[c] && !(col[c] = malloc(cap * sizeof(double)))) {
            for (int k = 0; k < C_N; k++) free(col[k]);
            return FA_ENOMEM;
        }
    size_t n = 0;
    while (next_line(&s, &b, &e)) {
        line++;
        if (blank_or_comment(b, e)) continue;
        const char *rb[MAX_COLS], *re[MAX_COLS];
        size_t nf = split(b, e, rb, re, MAX_COLS);
        if (nf != ncol) {
            if (bad++ < CSV_ISSUES)
                api_issues_add(is, path, "line %zu: %zu values, the header has %zu columns", line,
                               nf, ncol);
            for (int c = 0; c < C_N; c++)
                if (col[c]) col[c][n] = NAN;
            n++;
            continue;
        }
        for (size_t j = 0; j < ncol; j++) {
            char cell[64];
            size_t len = (size_t)(re[j] - rb[j]);
            char *endp = NULL;
            double v = NAN;
            if (len > 0 && len < sizeof cell) {
                memcpy(cell, rb[j], len);
                cell[len] = 0;
                if (decimal(cell)) {
                    v = strtod(cell, &endp);
                    if (*endp) v = NAN;
                }
            }
            if (!isfinite(v)) {
                col[which[j]][n] = NAN;
                if (bad++ < CSV_ISSUES)
                    api_issues_add(is, path, "line %zu, column %zu (%s): not a finite decimal "
                                   "number: \"%.*s\"", line, j + 1, col_names[which[j]],
                                   (int)(len > 30 ? 30 : len), rb[j]);
                continue;
            }
            v *= factor[j];
            int c = which[j];
            if (c == C_SPEED && v < 0) {
                if (bad++ < CSV_ISSUES)
                    api_issues_add(is, path, "line %zu, column %zu (speed): must be >= 0, got %g",
                                   line, j + 1, v);
            }
            if (c == C_ALT && n > 0 && isfinite(col[C_ALT][n - 1]) && !(v > col[C_ALT][n - 1])) {
                if (bad++ < CSV_ISSUES)
                    api_issues_add(is, path, "line %zu: altitudes must be strictly increasing: "
                                   "%g follows %g", line, v, col[C_ALT][n - 1]);
            }
            col[c][n] = v;
        }
        n++;
    }
    if (bad > CSV_ISSUES)
        api_issues_add(is, path, "%zu more problems in the csv are not listed", bad - CSV_ISSUES);
    if (bad) {
        for (int k = 0; k < C_N; k++) free(col[k]);
        return FA_ESPEC;
    }
    *n_out = n;
    *alt = col[C_ALT];
    *head = col[C_HEAD];
    *speed = col[C_SPEED];
    *dir = col[C_DIR];
    return FA_OK;
}
