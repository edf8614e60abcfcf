/* api internals shared between the spec parser, the result writer/reader and the tests.
 * Not part of the public API (api/api.h). */
#ifndef FA_API_INTERNAL_H
#define FA_API_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cjson/cJSON.h>

#include "api.h"

/* ---- growable string buffer ------------------------------------------------------------ */
typedef struct {
    char *p;     /* NUL-terminated when non-NULL; owned (free()) */
    size_t n, cap;
    int oom;     /* set on the first failed allocation; later writes are dropped */
} api_sb;

void api_sb_init(api_sb *b);
void api_sb_free(api_sb *b);
/* Hand the text to the caller (malloc'd, free()); NULL on no memory.  Resets b. */
char *api_sb_take(api_sb *b);
int api_sb_reserve(api_sb *b, size_t extra);
void api_sb_putn(api_sb *b, const char *s, size_t n);
void api_sb_puts(api_sb *b, const char *s);
void api_sb_putc(api_sb *b, char c);
void api_sb_printf(api_sb *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* JSON number, shortest text that reads back to exactly v; non-finite -> null. */
void api_sb_num(api_sb *b, double v);
/* 17 significant digits (exact, one printf: 4x faster than the shortest form); null when not
 * finite.  For the long number arrays of results, which machines read. */
void api_sb_num_exact(api_sb *b, double v);
/* JSON string literal with escapes. */
void api_sb_str(api_sb *b, const char *s);
/* Compact JSON of a cJSON tree (numbers through api_sb_num, so they round-trip). */
void api_sb_cjson(api_sb *b, const cJSON *item);

/* Shortest "%.15g".."%.17g" text that strtod reads back exactly (buf >= 32 bytes).
 * Returns the length; writes "null" for non-finite values. */
int api_fmt_num(char *buf, size_t cap, double v);

/* ---- issues ---------------------------------------------------------------------------- */
void api_issues_vadd(api_issues *is, const char *path, const char *fmt, va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 0)))
#endif
    ;

/* ---- SHA-256 (FIPS 180-4) -------------------------------------------------------------- */
typedef struct {
    uint32_t h[8];
    uint64_t len;      /* bytes hashed so far */
    unsigned char buf[64];
    size_t nbuf;
} api_sha256;

void api_sha256_init(api_sha256 *c);
void api_sha256_update(api_sha256 *c, const void *data, size_t n);
void api_sha256_final(api_sha256 *c, unsigned char out[32]);
/* Hex digest of data (hex: 65 bytes, NUL-terminated). */
void api_sha256_hex(const void *data, size_t n, char hex[65]);

/* ---- JSON parsing ---------------------------------------------------------------------- */
/* Parse len bytes of JSON text (need not be NUL-terminated).  On a syntax error returns NULL
 * and adds an issue at path "" naming the line and column.  Thread-safe (no cJSON_GetErrorPtr). */
cJSON *api_json_parse(const char *text, size_t len, api_issues *issues);

/* Unit system names ("US", "SI"). */
const char *api_units_name(fa_units u);

/* The strict wind csv reader the spec used before libfawind: no longer on the spec's path
 * (wind.csv is read by libfawind, api/spec_wind.c); kept as the independent reference the
 * csv tests compare the library against (tests/unit/test_wind_read.c, test_api_spec.c).
 * Wind CSV text -> columns converted to the spec's units, direction in degrees.  *head is set when the csv has a headwind column, else *speed and *dir.  Arrays are
 * malloc'd (free(); NULL when absent).  Problems are added at `path` (e.g. "wind.csv") with the
 * line number in the message.  Returns FA_OK, FA_ESPEC or FA_ENOMEM. */
int api_wind_csv(const char *text, fa_units units, const char *path, api_issues *issues,
                 size_t *n, double **alt, double **head, double **speed, double **dir);

#define API_MAX_WIND_LEVELS 1000000
#define API_MAX_ISSUES 500 /* a spec with more problems reports the first ones and says so */

#endif
