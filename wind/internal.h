/* libfawind internals shared by the readers: line cursor, number parsing, the level builder
 * that applies the quality control, and the per-format scan/parse table. */
#ifndef FLEXASCENT_WIND_INTERNAL_H
#define FLEXASCENT_WIND_INTERNAL_H

#include "wind/wind.h"

#include <stddef.h>

#define WIND_PI 3.14159265358979323846
#define WIND_DEG (WIND_PI / 180.0)

/* ---- text (wind/text.c) ---------------------------------------------------------------- */

/* One line [b, e) without its '\n' and a trailing '\r'; no = 1-based line number. */
typedef struct {
    const char *b, *e;
    size_t no;
} wl_line;

/* Cursor over [p, end): next line starts at p, it is line number no. */
typedef struct {
    const char *p, *end;
    size_t no;
} wl_cursor;

void wl_cursor_init(wl_cursor *c, const char *b, const char *e, size_t first_no);
/* Next line into *l; 0 at the end. */
int wl_next(wl_cursor *c, wl_line *l);
/* Lines in [b, e) (a last line without '\n' counts). */
size_t wl_count_lines(const char *b, const char *e);

const char *wl_skip_space(const char *b, const char *e);
const char *wl_trim_end(const char *b, const char *e);
int wl_blank(const char *b, const char *e);
/* Next whitespace-separated token of [*p, e) into [*tb, *te); advances *p.  0 if none. */
int wl_token(const char **p, const char *e, const char **tb, const char **te);
/* [b, e) starts with prefix (case-sensitive / ASCII case-insensitive). */
int wl_starts(const char *b, const char *e, const char *prefix);
int wl_istarts(const char *b, const char *e, const char *prefix);
/* First occurrence of needle in [b, e), or NULL (case-sensitive / case-insensitive). */
const char *wl_find(const char *b, const char *e, const char *needle);
const char *wl_ifind(const char *b, const char *e, const char *needle);
/* [b, e) equals s ignoring ASCII case. */
int wl_ieq(const char *b, const char *e, const char *s);
/* Line with only '-' (at least 10) and spaces. */
int wl_dashes(const char *b, const char *e);

/* Decimal number filling [b, e) after trimming spaces: [+-]digits[.digits][(e|E)[+-]digits]
 * (".5" and "5." too).  Refuses hex, inf, nan, overflow and any other text.  1 ok, 0 not. */
int wl_number(const char *b, const char *e, double *out);
/* Integer filling [b, e) after trimming spaces, [+-]digits.  1 ok, 0 not (blank: 0). */
int wl_int(const char *b, const char *e, long *out);
/* Copies [b, e) into a NUL-terminated buffer of size n (truncating). */
void wl_copy(char *dst, size_t n, const char *b, const char *e);

void wl_set_error(wind_error *err, int status, size_t line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Sets err to "FIELD: RULE" (printf-style rule) and returns WIND_EINVAL from the enclosing
 * function, whose error object is named err. */
#define WL_REFUSE(field, ...)                                                                 \
    do {                                                                                       \
        char rule_[200];                                                                       \
        snprintf(rule_, sizeof rule_, __VA_ARGS__);                                            \
        wl_set_error(err, WIND_EINVAL, 0, "%s: %s", field, rule_);                             \
        return WIND_EINVAL;                                                                    \
    } while (0)

/* Month number 1-12 from an English abbreviation ("May", "jan"), 0 if none. */
int wl_month(const char *b, const char *e);

/* ---- soundings and formats (wind/read.c and each reader) ------------------------------ */

/* One sounding found by a format's scan (offsets into the buffer). */
typedef struct {
    size_t begin, end;         /* the sounding's text */
    size_t first_line;         /* line number at begin */
    size_t data_begin;         /* first data record's line */
    size_t data_line;
    size_t data_end;           /* end of the data records */
    size_t columns;            /* offset of the column-name line (formats that have one) */
    size_t columns_line;
    size_t records;            /* data records (lines in the data region) */
    int year, month, day, hour, minute;
    double elevation;          /* from a header or station block, m; NaN */
    double latitude, longitude;
    char station[64];
} wl_sounding;

/* Copies the date fields year, month, day, hour, minute between any two structs having them. */
#define WL_COPY_DATE(dst, src)                                                                \
    do {                                                                                       \
        (dst)->year = (src)->year;                                                             \
        (dst)->month = (src)->month;                                                           \
        (dst)->day = (src)->day;                                                               \
        (dst)->hour = (src)->hour;                                                             \
        (dst)->minute = (src)->minute;                                                         \
    } while (0)

typedef struct wl_build wl_build;

typedef struct {
    wind_format format;
    /* Every sounding of buf into *list (malloc'd), *n its count. */
    int (*scan)(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err);
    /* The levels of sounding s into b (which already holds the profile metadata). */
    int (*parse)(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                 wind_error *err);
} wl_format_ops;

extern const wl_format_ops wl_csv_ops, wl_uwyo_ops, wl_esc_ops, wl_sharppy_ops, wl_igra_ops;

/* Appends a zeroed sounding to *list (growing it); NULL when out of memory. */
wl_sounding *wl_push_sounding(wl_sounding **list, size_t *n, size_t *cap);
void wl_sounding_clear(wl_sounding *s);

/* ---- level builder and quality control (wind/qc.c) ------------------------------------ */

enum { WL_QC_GOOD = 0, WL_QC_QUESTIONABLE = 1, WL_QC_UNCHECKED = 2 };

struct wl_build {
    wind_profile *p;            /* levels go to p's arrays (capacity cap) */
    size_t cap;
    double *h_raw;              /* each candidate's height as written */
    unsigned char *qc;          /* WL_QC_* of each candidate */
    size_t drop_cap;
    const wind_read_opts *o;
    double height_factor;       /* m per file height unit (messages about the elevation) */
};

/* Builder for profile p with room for cap levels (allocates p's arrays).  WIND_OK or
 * WIND_ENOMEM. */
int wl_build_init(wl_build *b, wind_profile *p, size_t cap, const wind_read_opts *o);
/* Frees the builder's scratch (not the profile). */
void wl_build_release(wl_build *b);
/* A data record dropped by the reader (missing value, QC flag, unreadable).  tb/te: the
 * unreadable text or NULL.  WIND_OK, WIND_ETOOMANY or WIND_ENOMEM. */
int wl_drop(wl_build *b, size_t line, wind_drop_reason r, const char *field, double value,
            double ref, const char *tb, const char *te);
/* A data record with a wind: speed (m/s) from direction dir (deg), as written speed/spd_f.
 * Direction range, sign and plausibility checked here (dropped with the file's values).
 * h_raw is the height as written, z the geometric MSL altitude (m). */
int wl_level_polar(wl_build *b, size_t line, double h_raw, double z, double speed, double dir,
                   double spd_f, int qc);
/* Same with components u, v (m/s); spd_f: m/s per file speed unit. */
int wl_level_uv(wl_build *b, size_t line, double h_raw, double z, double u, double v,
                double spd_f, int qc);
/* Same with an in-plane headwind (m/s). */
int wl_level_head(wl_build *b, size_t line, double h_raw, double z, double head, double spd_f,
                  int qc);
/* A note for the QC report (WIND_OK or WIND_ENOMEM). */
int wl_note(wind_profile *p, size_t line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Drops below-ground and out-of-order levels, compacts, finds gaps, sorts the drop list.
 * WIND_OK, WIND_ETOOFEW (fewer than 2 levels; message in err) or WIND_ENOMEM. */
int wl_finish(wl_build *b, wind_error *err);

/* z from a height as written: geopotential converted if geo, AGL shifted by elev. */
double wl_height(double h, int geo);

/* ---- profile helpers (wind/profile.c) -------------------------------------------------- */
/* Frees the QC arrays of q and zeroes it. */
void wl_qc_free(wind_qc *q);
/* Direction (deg, [0, 360)) wind blows from, for components u, v. */
double wl_direction(double u, double v);
/* Deep copy of a QC report into dst (overwritten); WIND_OK or WIND_ENOMEM (dst zeroed). */
int wl_qc_copy(wind_qc *dst, const wind_qc *src);
/* Copies metadata (not the levels nor the QC) from src to dst. */
void wl_copy_meta(wind_profile *dst, const wind_profile *src);
/* (Re)allocates p's level arrays for n levels (contents undefined); WIND_OK / WIND_ENOMEM. */
int wl_profile_alloc(wind_profile *p, size_t n);

#endif
