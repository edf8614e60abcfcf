/* Spreadsheet csv: a header row naming the columns (any case, units by suffix, bracket or a
 * units row), then one row per level.  Accepts what api/wind_csv.c accepts (altitude with
 * headwind or speed + direction, suffixes _ft _m _fps _mps _kt _deg, '#' comments, blank
 * lines, CRLF, spaces around cells) plus a UTF-8 BOM, semicolon or tab separators (with
 * decimal commas), quoted cells, u/v component columns, aliases, bracketed units
 * ("altitude [ft]"), ignored extra columns; and refuses what is not a decimal number
 * (hex 0x10, inf, nan) by dropping the row with its line and reason. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { K_ALT, K_HEAD, K_SPEED, K_DIR, K_U, K_V, K_N };

static const char *const kname[K_N] = {"altitude", "headwind", "speed", "direction", "u", "v"};

static const struct {
    const char *name;
    int k;
} aliases[] = {{"altitude", K_ALT},  {"alt", K_ALT},           {"height", K_ALT},
               {"headwind", K_HEAD}, {"speed", K_SPEED},       {"wspd", K_SPEED},
               {"spd", K_SPEED},     {"wind_speed", K_SPEED},  {"windspeed", K_SPEED},
               {"direction", K_DIR}, {"dir", K_DIR},           {"wdir", K_DIR},
               {"drct", K_DIR},      {"wind_direction", K_DIR}, {"u", K_U},
               {"ucmp", K_U},        {"v", K_V},               {"vcmp", K_V}};

enum { DIM_LENGTH, DIM_SPEED, DIM_ANGLE };

static int dim_of(int k) { return k == K_ALT ? DIM_LENGTH : k == K_DIR ? DIM_ANGLE : DIM_SPEED; }

static const struct {
    const char *name;
    int dim;
    double f;           /* SI per unit */
    const char *canon;  /* how messages name it */
} units[] = {
    {"ft", DIM_LENGTH, WIND_FT, "ft"},         {"feet", DIM_LENGTH, WIND_FT, "ft"},
    {"m", DIM_LENGTH, 1.0, "m"},               {"meters", DIM_LENGTH, 1.0, "m"},
    {"metres", DIM_LENGTH, 1.0, "m"},          {"km", DIM_LENGTH, 1000.0, "km"},
    {"fps", DIM_SPEED, WIND_FT, "ft/s"},       {"ft/s", DIM_SPEED, WIND_FT, "ft/s"},
    {"mps", DIM_SPEED, 1.0, "m/s"},            {"m/s", DIM_SPEED, 1.0, "m/s"},
    {"kt", DIM_SPEED, WIND_KT, "kt"},          {"kts", DIM_SPEED, WIND_KT, "kt"},
    {"kn", DIM_SPEED, WIND_KT, "kt"},          {"knot", DIM_SPEED, WIND_KT, "kt"},
    {"knots", DIM_SPEED, WIND_KT, "kt"},       {"km/h", DIM_SPEED, 1.0 / 3.6, "km/h"},
    {"kmh", DIM_SPEED, 1.0 / 3.6, "km/h"},     {"kph", DIM_SPEED, 1.0 / 3.6, "km/h"},
    {"deg", DIM_ANGLE, 1.0, "deg"},            {"degree", DIM_ANGLE, 1.0, "deg"},
    {"degrees", DIM_ANGLE, 1.0, "deg"},        {"\xC2\xB0", DIM_ANGLE, 1.0, "deg"}};

#define NUNITS (sizeof units / sizeof *units)
#define MAX_COLS 64

/* Unit index for [b, e) of dimension dim, or -1. */
static int find_unit(const char *b, const char *e, int dim)
{
    for (size_t i = 0; i < NUNITS; i++)
        if (units[i].dim == dim && wl_ieq(b, e, units[i].name)) return (int)i;
    return -1;
}

static int find_alias(const char *b, const char *e)
{
    for (size_t i = 0; i < sizeof aliases / sizeof *aliases; i++)
        if (wl_ieq(b, e, aliases[i].name)) return aliases[i].k;
    return -1;
}

typedef struct {
    const char *b, *e;
    int quoted;
} cell;

/* Splits [b, e) at delim into cells (trimmed; double quotes removed).  Returns the count,
 * which may exceed max (only max are stored). */
static size_t split(const char *b, const char *e, char delim, cell *c, size_t max)
{
    size_t n = 0;
    const char *p = b;
    for (;;) {
        const char *s = wl_skip_space(p, e), *cb, *ce, *q;
        int quoted = 0;
        if (s < e && *s == '"') {
            quoted = 1;
            cb = s + 1;
            q = cb;
            while (q < e && !(*q == '"' && !(q + 1 < e && q[1] == '"'))) q += *q == '"' ? 2 : 1;
            ce = q < e ? q : e;
            q = ce < e ? ce + 1 : e;
            while (q < e && *q != delim) q++;
        } else {
            q = s;
            while (q < e && *q != delim) q++;
            cb = s;
            ce = wl_trim_end(s, q);
        }
        if (n < max) c[n] = (cell){cb, ce, quoted};
        n++;
        if (q >= e) break;
        p = q + 1;
    }
    return n;
}

static char choose_delim(const char *b, const char *e)
{
    int inq = 0, comma = 0, semi = 0, tab = 0;
    for (const char *p = b; p < e; p++) {
        if (*p == '"') inq = !inq;
        else if (!inq) {
            comma += *p == ',';
            semi += *p == ';';
            tab += *p == '\t';
        }
    }
    return semi ? ';' : comma ? ',' : tab ? '\t' : ',';
}

/* A cell's number: decimal comma accepted when the separator is not a comma or the cell was
 * quoted.  1 number, 0 blank, -1 unreadable. */
static int cell_number(const cell *c, char delim, double *v)
{
    if (c->b == c->e) return 0;
    if (wl_number(c->b, c->e, v)) return 1;
    if (delim != ',' || c->quoted) {
        char tmp[64];
        size_t k = (size_t)(c->e - c->b);
        const char *comma = memchr(c->b, ',', k);
        if (comma && k < sizeof tmp && !memchr(c->b, '.', k) &&
            !memchr(comma + 1, ',', (size_t)(c->e - comma - 1))) {
            memcpy(tmp, c->b, k);
            tmp[comma - c->b] = '.';
            if (wl_number(tmp, tmp + k, v)) return 1;
        }
    }
    return -1;
}

typedef struct {
    int col[K_N];      /* column index of each kind, -1 */
    int unit[K_N];     /* units[] index, -1: none stated */
    size_t ncol;
    char delim;
} layout;

/* Reads the header cells into L; WIND_OK or WIND_ESYNTAX with the rule in err. */
static int read_header(const char *b, const char *e, size_t line, layout *L, wind_profile *p,
                       wind_error *err)
{
    cell c[MAX_COLS];
    L->delim = choose_delim(b, e);
    size_t n = split(b, e, L->delim, c, MAX_COLS);
    const char *where = line ? "line" : "csv_header";
    char at[32];
    snprintf(at, sizeof at, line ? "%s %zu" : "%s", where, line);
    if (n > MAX_COLS) {
        wl_set_error(err, WIND_ESYNTAX, line, "%s: %zu columns, at most %d", at, n, MAX_COLS);
        return WIND_ESYNTAX;
    }
    L->ncol = n;
    for (int k = 0; k < K_N; k++) L->col[k] = L->unit[k] = -1;
    for (size_t j = 0; j < n; j++) {
        const char *nb = c[j].b, *ne = c[j].e, *ub = NULL, *ue = NULL;
        if (nb == ne) continue; /* an empty header cell (trailing separator) */
        const char *br = NULL;
        for (const char *q = nb; q < ne; q++)
            if (*q == '[' || *q == '(') {
                br = q;
                break;
            }
        int k;
        if (br) {
            ub = wl_skip_space(br + 1, ne);
            ue = ub;
            while (ue < ne && *ue != ']' && *ue != ')') ue++;
            ue = wl_trim_end(ub, ue);
            ne = wl_trim_end(nb, br);
            k = find_alias(nb, ne);
        } else {
            k = find_alias(nb, ne);
            const char *us = NULL;
            for (const char *q = ne; q > nb; q--)
                if (q[-1] == '_') {
                    us = q - 1;
                    break;
                }
            if (k < 0 && us) {
                k = find_alias(nb, us);
                if (k >= 0) {
                    ub = us + 1;
                    ue = ne;
                    ne = us;
                }
            }
        }
        if (k < 0) {
            int r = wl_note(p, line, "column %zu \"%.*s\" is not a wind column: ignored", j + 1,
                            (int)(c[j].e - c[j].b > 40 ? 40 : c[j].e - c[j].b), c[j].b);
            if (r) return r;
            continue;
        }
        if (L->col[k] >= 0) {
            wl_set_error(err, WIND_ESYNTAX, line, "%s, column %zu: %s given twice (columns %d and "
                         "%zu)", at, j + 1, kname[k], L->col[k] + 1, j + 1);
            return WIND_ESYNTAX;
        }
        L->col[k] = (int)j;
        if (ub) {
            int u = find_unit(ub, ue, dim_of(k));
            if (u < 0) {
                wl_set_error(err, WIND_ESYNTAX, line, "%s, column %zu: unknown unit \"%.*s\" for "
                             "%s (%s)", at, j + 1, (int)(ue - ub > 20 ? 20 : ue - ub), ub, kname[k],
                             dim_of(k) == DIM_LENGTH ? "ft, m or km"
                             : dim_of(k) == DIM_ANGLE ? "deg"
                                                      : "fps, ft/s, mps, m/s, kt or km/h");
                return WIND_ESYNTAX;
            }
            L->unit[k] = u;
        }
    }
    int has[K_N];
    for (int k = 0; k < K_N; k++) has[k] = L->col[k] >= 0;
    if (!has[K_ALT]) {
        wl_set_error(err, WIND_ESYNTAX, line, "%s: the header needs an altitude column "
                     "(altitude, alt or height, with an optional unit: altitude_ft, altitude [m])",
                     at);
        return WIND_ESYNTAX;
    }
    int sets = has[K_HEAD] + (has[K_SPEED] || has[K_DIR]) + (has[K_U] || has[K_V]);
    if (sets > 1) {
        wl_set_error(err, WIND_ESYNTAX, line, "%s: give one of headwind; speed and direction; u "
                     "and v — not several", at);
        return WIND_ESYNTAX;
    }
    if (sets == 0 || has[K_SPEED] != has[K_DIR] || has[K_U] != has[K_V]) {
        wl_set_error(err, WIND_ESYNTAX, line, "%s: the header needs a headwind column, or speed "
                     "and direction columns, or u and v columns", at);
        return WIND_ESYNTAX;
    }
    return WIND_OK;
}

/* The row after the header names units ("ft,kt,deg"): applies them.  1 if it was a units
 * row, 0 if not, < 0 error. */
static int units_row(const char *b, const char *e, size_t line, layout *L, wind_error *err)
{
    cell c[MAX_COLS];
    size_t n = split(b, e, L->delim, c, MAX_COLS);
    if (n > MAX_COLS) return 0;
    int u[K_N], any = 0;
    for (int k = 0; k < K_N; k++) {
        u[k] = -1;
        if (L->col[k] < 0 || (size_t)L->col[k] >= n) continue;
        const cell *x = &c[L->col[k]];
        double v;
        if (cell_number(x, L->delim, &v) == 1) return 0;
        if (x->b == x->e) continue;
        const char *ub = x->b, *ue = x->e;
        if (ue - ub >= 2 && (*ub == '[' || *ub == '(')) {
            ub++;
            ue--;
        }
        if ((u[k] = find_unit(ub, ue, dim_of(k))) < 0) return 0;
        any = 1;
    }
    if (!any) return 0;
    for (int k = 0; k < K_N; k++) {
        if (u[k] < 0) continue;
        if (L->unit[k] >= 0 && units[L->unit[k]].f != units[u[k]].f) {
            wl_set_error(err, WIND_ESYNTAX, line, "line %zu: %s is in %s by the header and %s by "
                         "the units row", line, kname[k], units[L->unit[k]].canon,
                         units[u[k]].canon);
            return WIND_ESYNTAX;
        }
        L->unit[k] = u[k];
    }
    return 1;
}

static int skip_line(const wl_line *l)
{
    const char *s = wl_skip_space(l->b, l->e);
    return s == l->e || *s == '#';
}

static int csv_scan(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err)
{
    size_t cap = 0;
    wl_sounding *s = wl_push_sounding(list, n, &cap);
    if (!s) {
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
        return WIND_ENOMEM;
    }
    s->begin = 0;
    s->end = len;
    s->first_line = 1;
    s->records = wl_count_lines(buf, buf + len);
    return WIND_OK;
}

static int csv_parse(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                     wind_error *err)
{
    (void)s;
    wind_profile *p = b->p;
    const wind_read_opts *o = b->o;
    const char *start = buf, *end = buf + len;
    if (len >= 3 && memcmp(buf, "\xEF\xBB\xBF", 3) == 0) start += 3;
    wl_cursor cur;
    wl_line l;
    wl_cursor_init(&cur, start, end, 1);
    layout L;
    int found = 0, rc;
    while (wl_next(&cur, &l))
        if (!skip_line(&l)) {
            found = 1;
            break;
        }
    if (!found) {
        wl_set_error(err, WIND_ESYNTAX, 0, "empty: the csv needs a header row and at least 2 levels");
        return WIND_ESYNTAX;
    }
    /* a headerless file: the first cell is a number */
    cell first;
    split(l.b, l.e, choose_delim(l.b, l.e), &first, 1);
    double dummy;
    int headerless = cell_number(&first, ';', &dummy) == 1;
    if (headerless && !o->csv_header) {
        wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: the csv has no header row (its first "
                     "cell is a number): name the columns, e.g. altitude_m,speed_mps,direction_deg",
                     l.no);
        return WIND_ESYNTAX;
    }
    if (headerless) {
        rc = read_header(o->csv_header, o->csv_header + strlen(o->csv_header), 0, &L, p, err);
        wl_cursor_init(&cur, l.b, end, l.no); /* the first line is data */
    } else rc = read_header(l.b, l.e, l.no, &L, p, err);
    if (rc) return rc;

    /* the units row, if any */
    wl_cursor save = cur;
    while (wl_next(&cur, &l))
        if (!skip_line(&l)) {
            int r = units_row(l.b, l.e, l.no, &L, err);
            if (r < 0) return r;
            if (r == 0) cur = save;
            break;
        }

    double f[K_N];
    for (int k = 0; k < K_N; k++) {
        int u = L.unit[k];
        f[k] = u >= 0 ? units[u].f
               : dim_of(k) == DIM_ANGLE || o->csv_units == WIND_UNITS_SI ? 1.0 : WIND_FT;
    }
    int ka = K_ALT, ks = L.col[K_HEAD] >= 0 ? K_HEAD : L.col[K_SPEED] >= 0 ? K_SPEED : K_U;
    const char *si_len = "m", *us_len = "ft", *si_spd = "m/s", *us_spd = "ft/s";
    const char *hu = L.unit[ka] >= 0 ? units[L.unit[ka]].canon
                                     : o->csv_units == WIND_UNITS_SI ? si_len : us_len;
    const char *su = L.unit[ks] >= 0 ? units[L.unit[ks]].canon
                                     : o->csv_units == WIND_UNITS_SI ? si_spd : us_spd;
    wl_copy(p->height_unit, sizeof p->height_unit, hu, hu + strlen(hu));
    wl_copy(p->speed_unit, sizeof p->speed_unit, su, su + strlen(su));
    b->height_factor = f[K_ALT];
    p->in_plane_only = ks == K_HEAD;
    double base = o->heights == WIND_HEIGHTS_AGL ? o->station_elevation : 0.0;

    size_t need = 0; /* cells a row must have: up to the last used column */
    for (int k = 0; k < K_N; k++)
        if (L.col[k] >= 0 && (size_t)L.col[k] + 1 > need) need = (size_t)L.col[k] + 1;

    cell c[MAX_COLS + 1];
    while (wl_next(&cur, &l)) {
        if (skip_line(&l)) continue;
        size_t nf = split(l.b, l.e, L.delim, c, MAX_COLS + 1);
        int extra = 0;
        for (size_t j = L.ncol; j < nf && j <= MAX_COLS; j++)
            if (c[j].b != c[j].e) extra = 1;
        if (nf < need || extra || nf > MAX_COLS) {
            char t[64];
            snprintf(t, sizeof t, "%zu values, %zu columns", nf, L.ncol);
            rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, "row", NAN, 0, t, t + strlen(t));
            if (rc) return rc;
            continue;
        }
        double v[K_N];
        int bad = 0;
        for (int k = 0; k < K_N && !bad; k++) {
            if (L.col[k] < 0) continue;
            const cell *x = &c[L.col[k]];
            int r = cell_number(x, L.delim, &v[k]);
            if (r == 0) rc = wl_drop(b, l.no, WIND_DROP_MISSING, kname[k], NAN, 0, NULL, NULL);
            else if (r < 0) rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, kname[k], NAN, 0, x->b, x->e);
            if (r != 1) bad = 1;
            if (bad && rc) return rc;
        }
        if (bad) continue;
        double h = v[K_ALT], z = h * f[K_ALT] + base;
        if (ks == K_HEAD) rc = wl_level_head(b, l.no, h, z, v[K_HEAD] * f[K_HEAD], f[K_HEAD], WL_QC_GOOD);
        else if (ks == K_SPEED)
            rc = wl_level_polar(b, l.no, h, z, v[K_SPEED] * f[K_SPEED], v[K_DIR], f[K_SPEED],
                                WL_QC_GOOD);
        else rc = wl_level_uv(b, l.no, h, z, v[K_U] * f[K_U], v[K_V] * f[K_V], f[K_U], WL_QC_GOOD);
        if (rc) return rc;
    }
    return WIND_OK;
}

const wl_format_ops wl_csv_ops = {WIND_FORMAT_CSV, csv_scan, csv_parse};
