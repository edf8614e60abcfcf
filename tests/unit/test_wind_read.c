/* libfawind readers on the fixtures of tests/fixtures/wind (written by make_fixtures.py, each
 * reproducing the quirks of WINDS.md §2): detection, selection of one sounding by date and
 * hour or index, iteration with filters, the QC report (every dropped level with its line and
 * a reason quoting the file's own units), unit and height conversions against values worked
 * out here from the fixture rows, csv compatibility with api/wind_csv.c, and robustness on
 * every truncation of every fixture. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/internal.h"
#include "tests/unit/testutil.h"
#include "wind/wind.h"

#define FIX "tests/fixtures/wind/"
#define KT (1852.0 / 3600.0)
#define R_EARTH 6356766.0

static char *slurp(const char *name, size_t *len)
{
    FILE *f = fopen(name, "rb");
    if (!f) fail_msg("cannot open %s (run from the repository root)", name);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    b[n] = 0;
    *len = (size_t)n;
    return b;
}

/* 1-based line of the k-th (1-based) line containing needle. */
static size_t line_of(const char *text, const char *needle, int k)
{
    size_t line = 1;
    const char *p = text;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char buf[512];
        memcpy(buf, p, n < sizeof buf ? n : sizeof buf - 1);
        buf[n < sizeof buf ? n : sizeof buf - 1] = 0;
        if (strstr(buf, needle) && --k == 0) return line;
        if (!e) break;
        p = e + 1;
        line++;
    }
    fail_msg("'%s' not found", needle);
    return 0;
}

static double geo(double h) { return R_EARTH * h / (R_EARTH - h); }

/* The drop at line, asserting it exists with reason r and a message containing want. */
static void expect_drop(const wind_profile *p, size_t line, wind_drop_reason r, const char *want)
{
    for (size_t i = 0; i < p->qc.n_dropped; i++) {
        const wind_drop *d = &p->qc.dropped[i];
        if (d->line != line) continue;
        char msg[256];
        wind_drop_message(p, d, msg, sizeof msg);
        if (d->reason != r)
            fail_msg("line %zu: reason %s, expected %s (%s)", line, wind_drop_code(d->reason),
                     wind_drop_code(r), msg);
        if (want && !strstr(msg, want)) fail_msg("line %zu: \"%s\" lacks \"%s\"", line, msg, want);
        return;
    }
    fail_msg("no drop at line %zu", line);
}

static void expect_used(const wind_profile *p, size_t line, double alt, double speed, double dir)
{
    for (size_t i = 0; i < p->n; i++)
        if (p->line[i] == line) {
            /* the conversions are one or two floating operations: 1e-9 relative */
            assert_close(p->alt[i], alt, 1e-9 * fabs(alt) + 1e-12);
            assert_close(p->speed[i], speed, 1e-9 * speed + 1e-12);
            double s = sin(dir * M_PI / 180), c = cos(dir * M_PI / 180);
            assert_close(p->u[i], -speed * s, 1e-9 * speed + 1e-12);
            assert_close(p->v[i], -speed * c, 1e-9 * speed + 1e-12);
            return;
        }
    fail_msg("line %zu is not a used level", line);
}

/* The profile of the fixture, asserting status want. */
static wind_profile *read_fixture(const char *name, const wind_read_opts *o, int want, char **text)
{
    size_t len;
    char *t = slurp(name, &len);
    wind_profile *p = NULL;
    wind_error err = {0};
    int rc = wind_read(t, len, o, &p, &err);
    if (rc != want) fail_msg("%s: status %d (%s), expected %d", name, rc, err.message, want);
    if (text) *text = t;
    else free(t);
    return p;
}

static void select_date(wind_read_opts *o, int y, int m, int d, int h)
{
    o->year = y;
    o->month = m;
    o->day = d;
    o->hour = h;
}

static void check_sorted(const wind_profile *p)
{
    wind_error err;
    assert_int_equal(wind_profile_check(p, &err), WIND_OK);
    for (size_t i = 1; i < p->qc.n_dropped; i++)
        assert_true(p->qc.dropped[i].line > p->qc.dropped[i - 1].line);
    assert_int_equal(p->n, p->qc.levels_used);
    assert_int_equal(p->qc.levels_read, p->qc.levels_used + p->qc.dropped_total);
}

/* ---------------------------------------------------------------------------------------- */

static void test_detect(void **state)
{
    (void)state;
    static const struct {
        const char *file;
        wind_format f;
    } cases[] = {{FIX "uwyo_oun.txt", WIND_FORMAT_UWYO},      {FIX "uwyo_oun.html", WIND_FORMAT_UWYO},
                 {FIX "esc_two.cls", WIND_FORMAT_ESC},        {FIX "spc_bna.txt", WIND_FORMAT_SHARPPY},
                 {FIX "igra_usm00072357.txt", WIND_FORMAT_IGRA}, {FIX "spreadsheet.csv", WIND_FORMAT_CSV},
                 {FIX "components.csv", WIND_FORMAT_CSV}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        size_t len;
        char *t = slurp(cases[i].file, &len);
        if (wind_detect(t, len) != cases[i].f)
            fail_msg("%s detected as %s", cases[i].file, wind_format_name(wind_detect(t, len)));
        free(t);
    }
    /* a csv comment line is not an IGRA header */
    const char *c = "# wind from the 12Z balloon\naltitude_m,speed_mps,direction_deg\n0,1,0\n";
    assert_int_equal(wind_detect(c, strlen(c)), WIND_FORMAT_CSV);
    assert_int_equal(wind_detect("", 0), WIND_FORMAT_CSV);
    wind_format f;
    wind_error err;
    assert_int_equal(wind_format_parse("CLASS", &f, &err), WIND_OK);
    assert_int_equal(f, WIND_FORMAT_ESC);
    assert_int_equal(wind_format_parse("grib", &f, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "grib"));
}

/* UWyo plain: the below-ground row and a row without wind dropped as missing; 21330 m after
 * 21336 m dropped with both heights in metres; heights geopotential -> geometric; knots. */
static void test_uwyo_plain(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    char *t;
    wind_profile *p = read_fixture(FIX "uwyo_oun.txt", &o, WIND_OK, &t);
    check_sorted(p);
    assert_int_equal(p->format, WIND_FORMAT_UWYO);
    assert_int_equal(p->qc.levels_read, 32);
    assert_int_equal(p->qc.levels_used, 29);
    expect_drop(p, line_of(t, " 1000.0    104", 1), WIND_DROP_MISSING, "DRCT/SKNT blank");
    expect_drop(p, line_of(t, "  800.0   2016", 1), WIND_DROP_MISSING, "DRCT/SKNT blank");
    char want[96];
    snprintf(want, sizeof want, "21330 m follows 21336 m (line %zu)", line_of(t, "  21336", 1));
    expect_drop(p, line_of(t, "  21330", 1), WIND_DROP_ORDER, want);
    /* 300 hPa: 9500 gpm, 255 deg, 95 kt */
    expect_used(p, line_of(t, "  300.0   9500", 1), geo(9500), 95 * KT, 255);
    assert_close(p->alt[p->n - 1], geo(23930), 1e-6);
    assert_close(geo(9500) - 9500, 14.2, 0.05); /* the conversion matters: ~14 m at 9.5 km */
    assert_int_equal(p->station_elevation_source, WIND_ELEV_SURFACE);
    assert_close(p->station_elevation, 357, 0);
    assert_int_equal(p->year, 2011);
    assert_int_equal(p->month, 5);
    assert_int_equal(p->day, 22);
    assert_int_equal(p->hour, 12);
    assert_string_equal(p->station, "72357 OUN Norman");
    assert_string_equal(p->speed_unit, "kt");
    /* gaps above 1 km between used levels (worked out from the rows, geometric) */
    static const double gb[8] = {1493, 8430, 14060, 15220, 16600, 18000, 19250, 21790};
    static const double gt[8] = {2560, 9500, 15220, 16600, 18000, 19250, 20680, 23930};
    assert_int_equal(p->qc.n_gaps, 8);
    for (int i = 0; i < 8; i++) {
        assert_close(p->qc.gaps[i].bottom, geo(gb[i]), 1e-6);
        assert_close(p->qc.gaps[i].top, geo(gt[i]), 1e-6);
    }
    /* across a gap the wind is linear in (u, v) */
    size_t i = 0;
    while (p->alt[i] < geo(16600) - 1) i++;
    double u, v, zm = 0.5 * (p->alt[i] + p->alt[i + 1]);
    wind_profile_eval(p, zm, NULL, &u, &v);
    assert_close(u, 0.5 * (p->u[i] + p->u[i + 1]), 1e-12);
    assert_close(v, 0.5 * (p->v[i] + p->v[i + 1]), 1e-12);
    wind_profile_free(&p);
    assert_null(p);
    free(t);
}

/* UWyo HTML with two soundings: ambiguity names both; selection by hour or date; the station
 * block gives the elevation, latitude and longitude. */
static void test_uwyo_html(void **state)
{
    (void)state;
    size_t len;
    char *t = slurp(FIX "uwyo_oun.html", &len);
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_EAMBIGUOUS);
    assert_null(p);
    assert_non_null(strstr(err.message, "2011-05-22 12Z"));
    assert_non_null(strstr(err.message, "2011-05-23 00Z"));
    select_date(&o, 2011, 5, 22, 12);
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    check_sorted(p);
    assert_int_equal(p->station_elevation_source, WIND_ELEV_HEADER);
    assert_close(p->station_elevation, 357.0, 0);
    assert_close(p->latitude, 35.18, 1e-12);
    assert_close(p->longitude, -97.44, 1e-12);
    assert_int_equal(p->qc.levels_used, 29);
    char want[96];
    snprintf(want, sizeof want, "21330 m follows 21336 m (line %zu)", line_of(t, "  21336", 1));
    expect_drop(p, line_of(t, "  21330", 1), WIND_DROP_ORDER, want);
    wind_profile_free(&p);
    wind_read_opts_init(&o);
    o.hour = 0;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    assert_int_equal(p->day, 23);
    assert_int_equal(p->qc.levels_used, 29); /* the later sounding has no 21330 row */
    expect_used(p, line_of(t, "  300.0   9508", 1), geo(9508), 95 * KT, 275);
    wind_profile_free(&p);
    o.hour = 6;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_ENOTFOUND);
    assert_non_null(strstr(err.message, "2011-05-22 12Z"));
    free(t);
}

/* ESC: two concatenated soundings.  The first: QC 99 on every record, a calm surface record
 * then 8 m/s, the mandatory level 1496 m after 1502 m, a dip, the 9999/999 markers, Alt
 * 99999.0.  The second: flags 3 (bad), 2 (maybe), 9 (missing) and a 1.2 km telemetry gap. */
static void test_esc(void **state)
{
    (void)state;
    size_t len;
    char *t = slurp(FIX "esc_two.cls", &len);
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_EAMBIGUOUS);
    assert_non_null(strstr(err.message, "2 soundings"));
    o.index = 1;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    check_sorted(p);
    assert_int_equal(p->hour, 12); /* the nominal time, not the 11:00 release */
    assert_close(p->station_elevation, 3.0, 0);
    assert_int_equal(p->station_elevation_source, WIND_ELEV_HEADER);
    assert_close(p->longitude, -80.55, 1e-12);
    assert_close(p->latitude, 28.48, 1e-12);
    assert_int_equal(p->qc.n_unchecked, p->qc.levels_used); /* QC 99 on every record */
    assert_int_equal(p->qc.n_dropped, 4);
    char want[96];
    snprintf(want, sizeof want, "1496 m follows 1502 m (line %zu)", line_of(t, " 1502.0 ", 1));
    expect_drop(p, line_of(t, " 1496.0 ", 1), WIND_DROP_ORDER, want);
    snprintf(want, sizeof want, "3044.4 m follows 3049.5 m (line %zu)", line_of(t, " 3049.5 ", 1));
    expect_drop(p, line_of(t, " 3044.4 ", 1), WIND_DROP_ORDER, want);
    expect_drop(p, line_of(t, "9999.0 9999.0", 1), WIND_DROP_MISSING, "Ucmp 9999");
    expect_drop(p, line_of(t, "99999.0", 1), WIND_DROP_MISSING, "Alt 99999");
    assert_int_equal(p->qc.n_notes, 1);
    assert_non_null(strstr(p->qc.notes[0].text, "calm"));
    assert_int_equal(p->qc.notes[0].line, line_of(t, "    0.0    0.0   0.0   0.0", 1));
    assert_int_equal(p->qc.n_gaps, 0);
    /* ESC heights are geometric: Alt as written */
    assert_close(p->alt[0], 3.0, 0);
    assert_close(p->u[1], 8.0, 0);
    wind_profile_free(&p);

    wind_read_opts_init(&o);
    select_date(&o, 2011, 5, 23, 0);
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    check_sorted(p);
    size_t s2 = line_of(t, "Data Type:", 2);
    assert_int_equal(p->first_line, s2);
    expect_drop(p, line_of(t, "  503.0  1.0  1.0  1.0  3.0", 1), WIND_DROP_QC_BAD, "Qu = 3 (bad)");
    expect_drop(p, line_of(t, "  703.0  1.0  1.0  1.0  1.0  9.0", 1), WIND_DROP_MISSING,
                "Qv = 9 (missing)");
    assert_int_equal(p->qc.n_questionable, 1);
    assert_int_equal(p->qc.n_unchecked, 0);
    assert_int_equal(p->qc.n_gaps, 1);
    assert_close(p->qc.gaps[0].bottom, 978, 0);
    assert_close(p->qc.gaps[0].top, 2203, 0);
    /* 48 records without wind in the gap (1003 .. 2178 m) and the Qv = 9 one: missing */
    assert_int_equal(p->qc.dropped_by_reason[WIND_DROP_MISSING], 48 + 1);
    wind_profile_free(&p);

    /* iterate both */
    wind_reader *r = NULL;
    wind_read_opts_init(&o);
    assert_int_equal(wind_reader_open(t, len, &o, &r, &err), WIND_OK);
    assert_int_equal(wind_reader_count(r), 2);
    int k = 0;
    while (wind_reader_next(r, &p, &err) == WIND_OK) {
        k++;
        wind_profile_free(&p);
    }
    assert_int_equal(k, 2);
    assert_int_equal(wind_reader_next(r, &p, &err), WIND_END);
    wind_reader_free(&r);
    assert_null(r);
    free(t);
}

/* SPC/SHARPpy: -9999 markers (the below-ground row and a row without wind), the 3.3 km gap,
 * the title's station and date, knots, geopotential heights. */
static void test_sharppy(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    char *t;
    wind_profile *p = read_fixture(FIX "spc_bna.txt", &o, WIND_OK, &t);
    check_sorted(p);
    assert_int_equal(p->format, WIND_FORMAT_SHARPPY);
    assert_int_equal(p->qc.levels_read, 17);
    assert_int_equal(p->qc.levels_used, 15);
    expect_drop(p, line_of(t, "1000.00", 1), WIND_DROP_MISSING, "WDIR -9999");
    expect_drop(p, line_of(t, "900.00", 1), WIND_DROP_MISSING, "WDIR -9999");
    assert_int_equal(p->qc.n_gaps, 8);
    int found = 0;
    for (size_t i = 0; i < p->qc.n_gaps; i++)
        if (fabs(p->qc.gaps[i].bottom - geo(7000)) < 1e-6) {
            assert_close(p->qc.gaps[i].top - p->qc.gaps[i].bottom, geo(10300) - geo(7000), 1e-6);
            assert_true(p->qc.gaps[i].top - p->qc.gaps[i].bottom > 3300);
            found = 1;
        }
    assert_true(found);
    expect_used(p, line_of(t, "  10300.00", 1), geo(10300), 78 * KT, 270);
    assert_string_equal(p->station, "BNA");
    assert_int_equal(p->year, 2014);
    assert_int_equal(p->month, 7);
    assert_int_equal(p->day, 28);
    assert_int_equal(p->hour, 0);
    assert_close(p->station_elevation, 180, 0);
    assert_int_equal(p->station_elevation_source, WIND_ELEV_SURFACE);
    wind_profile_free(&p);
    free(t);
}

/* IGRA: four soundings; selection by date and hour; filters by month and hour; columns cut
 * by position ("16520B-9999" is GPH 16520, flag B, TEMP -9999); -9999 and -8888; the surface
 * record's elevation; tenths of m/s; the NUMLEV mismatch noted. */
static void test_igra(void **state)
{
    (void)state;
    size_t len;
    char *t = slurp(FIX "igra_usm00072357.txt", &len);
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_EAMBIGUOUS);
    assert_non_null(strstr(err.message, "4 soundings"));
    assert_non_null(strstr(err.message, "2011-06-01 12Z"));
    select_date(&o, 2011, 5, 22, 12);
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    check_sorted(p);
    size_t h3 = line_of(t, "#USM00072357 2011 05 22 12", 1);
    assert_int_equal(p->first_line, h3);
    assert_string_equal(p->station, "USM00072357");
    assert_close(p->latitude, 35.2, 1e-12);
    assert_close(p->longitude, -97.44, 1e-12);
    assert_int_equal(p->minute, 3);
    assert_int_equal(p->qc.levels_read, 16);
    assert_int_equal(p->qc.levels_used, 13);
    expect_drop(p, h3 + 1, WIND_DROP_MISSING, "WDIR -9999");      /* below ground, no wind */
    expect_drop(p, h3 + 8, WIND_DROP_MISSING, "GPH -9999");       /* wind level, no height */
    expect_drop(p, h3 + 10, WIND_DROP_QC_BAD, "WDIR -8888");      /* removed by QA */
    assert_close(p->station_elevation, 357, 0);
    assert_int_equal(p->station_elevation_source, WIND_ELEV_SURFACE);
    /* "10  3101  10000 16520B-9999 -9999 -9999   280   231": GPH 16520, 280 deg, 23.1 m/s */
    expect_used(p, h3 + 15, geo(16520), 23.1, 280);
    expect_used(p, h3 + 2, geo(357), 6.2, 180);
    assert_int_equal(p->qc.n_unchecked, 1); /* the level with a blank ZFLAG */
    assert_int_equal(p->qc.n_notes, 1);
    assert_non_null(strstr(p->qc.notes[0].text, "NUMLEV 17"));
    wind_profile_free(&p);

    /* campaigns: May at 12Z is two soundings; June one */
    wind_read_opts_init(&o);
    o.month = 5;
    o.hour = 12;
    wind_reader *r = NULL;
    assert_int_equal(wind_reader_open(t, len, &o, &r, &err), WIND_OK);
    assert_int_equal(wind_reader_count(r), 2);
    int days[2], k = 0;
    while (wind_reader_next(r, &p, &err) == WIND_OK) {
        days[k++] = p->day;
        assert_int_equal(p->qc.levels_used, 13);
        wind_profile_free(&p);
    }
    assert_int_equal(k, 2);
    assert_int_equal(days[0], 21);
    assert_int_equal(days[1], 22);
    wind_reader_free(&r);
    wind_sounding_info *list = NULL;
    size_t n = 0;
    o.month = 6;
    o.hour = -1;
    assert_int_equal(wind_list(t, len, &o, &list, &n, &err), WIND_OK);
    assert_int_equal(n, 1);
    assert_int_equal(list[0].index, 4);
    assert_int_equal(list[0].records, 16);
    wind_list_free(&list);
    free(t);

    /* HOUR 99: the hour comes from RELTIME */
    const char *h99 = "#USM00072357 2011 05 21 99 1130    2 ncdc6210 ncdc6210  352000  -974400\n"
                      "21     0  96500B  357B  234B  690    60   170    62\n"
                      "10   106  92500   752B  202B-9999    62   190   144\n";
    wind_read_opts_init(&o);
    o.hour = 11;
    assert_int_equal(wind_read(h99, strlen(h99), &o, &p, &err), WIND_OK);
    assert_int_equal(p->minute, 30);
    wind_profile_free(&p);
}

/* csv as spreadsheets write it: BOM, case, semicolons and decimal commas, bracketed units,
 * CRLF, comments, an ignored extra column. */
static void test_csv_spreadsheet(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = read_fixture(FIX "spreadsheet.csv", &o, WIND_OK, NULL);
    check_sorted(p);
    assert_int_equal(p->n, 5);
    assert_string_equal(p->height_unit, "ft");
    assert_string_equal(p->speed_unit, "kt");
    expect_used(p, 4, 0, 5.5 * KT, 90);
    expect_used(p, 5, 1000 * 0.3048, 10 * KT, 95.5);
    expect_used(p, 6, 5000 * 0.3048, 25.25 * KT, 180);
    assert_int_equal(p->qc.n_notes, 1);
    assert_non_null(strstr(p->qc.notes[0].text, "\"Temp\""));
    wind_profile_free(&p);
}

/* u/v columns; hex, nan and blank cells dropped with their reasons. */
static void test_csv_components(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = read_fixture(FIX "components.csv", &o, WIND_OK, NULL);
    check_sorted(p);
    assert_int_equal(p->n, 4);
    expect_drop(p, 4, WIND_DROP_SYNTAX, "u \"0x10\" is not a number");
    expect_drop(p, 5, WIND_DROP_SYNTAX, "u \"nan\"");
    expect_drop(p, 6, WIND_DROP_MISSING, "u blank");
    assert_close(p->u[2], 12.5, 0);
    assert_close(p->v[2], -3, 0);
    assert_close(p->speed[2], hypot(12.5, 3), 1e-12);
    /* from u = 12.5 (toward east), v = -3 (toward south): from the west-north-west */
    assert_close(p->direction[2], atan2(-12.5, 3) * 180 / M_PI + 360, 1e-9);
    wind_profile_free(&p);
}

/* The api's headwind csv: in-plane only (the azimuth is ignored); a duplicate altitude. */
static void test_csv_headwind(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = read_fixture(FIX "headwind.csv", &o, WIND_OK, NULL);
    assert_true(p->in_plane_only);
    assert_int_equal(p->n, 4);
    expect_drop(p, 4, WIND_DROP_DUPLICATE, "10000 ft repeats line 3");
    double head[4], cross[4], alt[4];
    wind_profile_components(p, 123.0, WIND_UNITS_US, alt, head, cross);
    static const double want[4] = {10, 60, 150, 20};
    for (int i = 0; i < 4; i++) {
        assert_close(head[i], want[i], 1e-9);
        assert_close(cross[i], 0, 1e-12);
    }
    assert_close(alt[2], 30000, 1e-9);
    wind_profile_free(&p);
}

/* A units row; direction 450, a negative speed and 200 m/s dropped in m/s and degrees. */
static void test_csv_units_row(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = read_fixture(FIX "units_row.csv", &o, WIND_OK, NULL);
    assert_int_equal(p->n, 2);
    expect_drop(p, 4, WIND_DROP_DIRECTION, "450 deg");
    expect_drop(p, 5, WIND_DROP_SPEED_NEGATIVE, "-3 m/s");
    expect_drop(p, 6, WIND_DROP_SPEED_BOUND, "200 m/s exceeds 150 m/s");
    wind_profile_free(&p);
    /* knots: the bound is quoted in knots */
    const char *k = "altitude_ft,speed_kt,direction_deg\n0,10,0\n100,999,0\n200,20,0\n";
    wind_error err;
    assert_int_equal(wind_read(k, strlen(k), &o, &p, &err), WIND_OK);
    expect_drop(p, 3, WIND_DROP_SPEED_BOUND, "999 kt exceeds 291.6 kt (150 m/s)");
    wind_profile_free(&p);
}

static void test_csv_headerless(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    size_t len;
    char *t = slurp(FIX "headerless.csv", &len);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_ESYNTAX);
    assert_int_equal(err.line, 1);
    assert_non_null(strstr(err.message, "no header"));
    o.csv_header = "altitude_m,speed_mps,direction_deg";
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, 3);
    expect_used(p, 1, 0, 2, 180);
    wind_profile_free(&p);
    free(t);
}

/* Header errors name line, column and rule. */
static void test_csv_header_errors(void **state)
{
    (void)state;
    static const struct {
        const char *text, *want;
    } cases[] = {
        {"altitude_mi,headwind\n0,1\n5,2\n", "unknown unit \"mi\" for altitude"},
        {"speed,direction\n1,2\n", "needs an altitude column"},
        {"altitude,headwind,speed,direction\n0,1,2,3\n", "not several"},
        {"altitude,speed\n0,1\n", "needs a headwind column"},
        {"altitude,u,u\n0,1,2\n", "u given twice"},
        {"", "empty"},
        {"\n# only a comment\n", "empty"},
    };
    wind_read_opts o;
    wind_read_opts_init(&o);
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        wind_profile *p = NULL;
        wind_error err = {0};
        int rc = wind_read(cases[i].text, strlen(cases[i].text), &o, &p, &err);
        if (rc != WIND_ESYNTAX || !strstr(err.message, cases[i].want))
            fail_msg("case %zu: %d \"%s\", expected ESYNTAX \"%s\"", i, rc, err.message,
                     cases[i].want);
        assert_null(p);
    }
}

/* Everything api/wind_csv.c accepts reads to the same levels (converted to SI), except hex,
 * which strtod accepts and this reader refuses. */
static void test_csv_compatible_with_api(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        fa_units u;
    } cases[] = {
        {"altitude_ft,speed_kt,direction_deg\n0,10,90\n50000,40,270\n", FA_UNITS_US},
        {"altitude,headwind\n0,1\n5,2\n", FA_UNITS_US},
        {"altitude,headwind\n0,1\n5,2\n", FA_UNITS_SI},
        {"# comment\n\n altitude_m , speed_mps , direction_deg \r\n0 , 1.5 , 0\r\n\r\n# x\n"
         "10,2e1,359.5\r\n1e3,+3,.5\n",
         FA_UNITS_US},
        {"altitude_m,headwind_fps\n-10,-3\n0,4.\n7,5\n", FA_UNITS_SI},
        {"direction,altitude_ft,speed_mps\n10,0,1\n20,100,2\n", FA_UNITS_SI},
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        api_issues is;
        api_issues_init(&is);
        size_t n;
        double *a, *h, *s, *d;
        int rc = api_wind_csv(cases[c].text, cases[c].u, "wind.csv", &is, &n, &a, &h, &s, &d);
        if (rc != FA_OK) fail_msg("case %zu: the api refuses it: %s", c, is.n ? is.items[0].message : "");
        api_issues_free(&is);
        wind_read_opts o;
        wind_read_opts_init(&o);
        o.csv_units = cases[c].u == FA_UNITS_US ? WIND_UNITS_US : WIND_UNITS_SI;
        o.format = WIND_FORMAT_CSV;
        wind_profile *p = NULL;
        wind_error err;
        assert_int_equal(wind_read(cases[c].text, strlen(cases[c].text), &o, &p, &err), WIND_OK);
        assert_int_equal(p->n, n);
        double f = cases[c].u == FA_UNITS_US ? 0.3048 : 1.0; /* api values in the spec's units */
        for (size_t i = 0; i < n; i++) {
            assert_close(p->alt[i], a[i] * f, 1e-9 * fabs(a[i] * f) + 1e-12);
            if (h) {
                assert_true(p->in_plane_only);
                assert_close(-p->v[i], h[i] * f, 1e-12 * fabs(h[i] * f) + 1e-12);
            } else {
                assert_close(p->speed[i], s[i] * f, 1e-12 * s[i] * f + 1e-12);
                assert_close(p->direction[i], fmod(d[i], 360), 1e-12);
            }
        }
        free(a);
        free(h);
        free(s);
        free(d);
        wind_profile_free(&p);
    }
    /* hex: strtod reads 0x10 as 16; this reader refuses it */
    const char *hex = "altitude,headwind\n0,0x10\n5,2\n7,3\n";
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(hex, strlen(hex), &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, 2);
    expect_drop(p, 2, WIND_DROP_SYNTAX, "\"0x10\"");
    wind_profile_free(&p);
    /* inf and an overflow are not numbers either */
    const char *inf = "altitude,headwind\n0,inf\n5,1e999\n6,1\n7,2\n";
    assert_int_equal(wind_read(inf, strlen(inf), &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, 2);
    assert_int_equal(p->qc.dropped_by_reason[WIND_DROP_SYNTAX], 2);
    wind_profile_free(&p);
}

/* Heights above ground need the elevation; rows under the ground are dropped; the option
 * overrides the file's elevation, with a note when they differ. */
static void test_heights_and_elevation(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_error err;
    wind_profile *p = NULL;
    const char *agl = "altitude_m,speed_mps,direction_deg\n-5,1,0\n0,2,0\n100,3,0\n";
    o.heights = WIND_HEIGHTS_AGL;
    assert_int_equal(wind_read(agl, strlen(agl), &o, &p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "station_elevation"));
    o.station_elevation = 10;
    assert_int_equal(wind_read(agl, strlen(agl), &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, 2);
    assert_close(p->alt[0], 10, 0);
    assert_close(p->alt[1], 110, 0);
    expect_drop(p, 2, WIND_DROP_BELOW_GROUND, "-5 m above ground");
    wind_profile_free(&p);
    /* UWyo heights are MSL by the format */
    size_t len;
    char *t = slurp(FIX "uwyo_oun.txt", &len);
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "uwyo heights are above mean sea level"));
    /* MSL with a given station elevation above two levels: dropped as below the station */
    wind_read_opts_init(&o);
    o.station_elevation = 800;
    assert_int_equal(wind_read(t, len, &o, &p, &err), WIND_OK);
    expect_drop(p, line_of(t, "  950.0    515", 1), WIND_DROP_BELOW_GROUND,
                "515 m is under the station elevation 800 m");
    assert_int_equal(p->station_elevation_source, WIND_ELEV_OPTION);
    assert_int_equal(p->qc.n_notes, 1);
    assert_non_null(strstr(p->qc.notes[0].text, "file says 357 m"));
    wind_profile_free(&p);
    free(t);
    /* option ranges */
    wind_read_opts_init(&o);
    o.hour = 24;
    assert_int_equal(wind_read_opts_validate(&o, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "hour"));
    wind_read_opts_init(&o);
    o.max_speed = 0;
    assert_int_equal(wind_read_opts_validate(&o, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "max_speed"));
}

static void test_too_few_and_too_many(void **state)
{
    (void)state;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_error err;
    wind_profile *p = NULL;
    const char *one = "altitude,headwind\n0,1\n0,2\n5,\n";
    assert_int_equal(wind_read(one, strlen(one), &o, &p, &err), WIND_ETOOFEW);
    assert_non_null(p); /* set, with the QC that says why */
    assert_int_equal(p->n, 1);
    assert_non_null(strstr(err.message, "1 usable level of 3 read"));
    assert_non_null(strstr(err.message, "duplicate height"));
    wind_profile_free(&p);
    /* WIND_MAX_LEVELS + 1 records */
    size_t n = (size_t)WIND_MAX_LEVELS + 1, cap = 32 + n * 12;
    char *big = malloc(cap);
    assert_non_null(big);
    size_t off = (size_t)snprintf(big, cap, "altitude,headwind\n");
    for (size_t i = 0; i < n; i++) off += (size_t)snprintf(big + off, cap - off, "%zu,1\n", i);
    assert_int_equal(wind_read(big, off, &o, &p, &err), WIND_ETOOMANY);
    assert_null(p);
    assert_non_null(strstr(err.message, "1000000"));
    /* exactly the limit is read */
    off -= strlen("1000000,1\n");
    assert_int_equal(wind_read(big, off, &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, WIND_MAX_LEVELS);
    wind_profile_free(&p);
    free(big);
}

/* Every prefix of every fixture (cut every 37 bytes, and a byte of garbage written at the
 * cut) reads without a crash to a valid status; an unterminated buffer is never overread
 * (ASan runs check the last part). */
/* WIND_QC_MAX_DROPPED: a file of many bad rows lists the first ones by line and counts every
 * one.  The out-of-order rows come first in the file but are found last (height pass), after
 * the missing speeds further down (value pass): the list must still be the lowest lines. */
static void test_dropped_capped(void **state)
{
    (void)state;
    enum { GOOD = 10, ORDER = 300, MISSING = 500, TAIL = 10 };
    char *t = malloc(64 + (GOOD + ORDER + MISSING + TAIL) * 32);
    assert_non_null(t);
    size_t off = (size_t)sprintf(t, "altitude_m,speed_mps,direction_deg\n"), line = 1;
    for (int i = 0; i < GOOD; i++, line++) off += (size_t)sprintf(t + off, "%d,5,270\n", i * 100);
    size_t first_order = line + 1;
    for (int i = 0; i < ORDER; i++, line++) off += (size_t)sprintf(t + off, "50,5,270\n");
    for (int i = 0; i < MISSING; i++, line++)
        off += (size_t)sprintf(t + off, "%d,,270\n", 1000 + i);
    for (int i = 0; i < TAIL; i++, line++)
        off += (size_t)sprintf(t + off, "%d,5,270\n", 2000 + i * 100);
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_read(t, off, &o, &p, &err), WIND_OK);
    assert_int_equal(p->n, GOOD + TAIL);
    assert_int_equal(p->qc.dropped_total, ORDER + MISSING);
    assert_int_equal(p->qc.dropped_by_reason[WIND_DROP_ORDER], ORDER);
    assert_int_equal(p->qc.dropped_by_reason[WIND_DROP_MISSING], MISSING);
    assert_int_equal(p->qc.n_dropped, WIND_QC_MAX_DROPPED);
    for (size_t i = 0; i < p->qc.n_dropped; i++) {
        assert_int_equal(p->qc.dropped[i].line, first_order + i);
        assert_int_equal(p->qc.dropped[i].reason, WIND_DROP_ORDER);
    }
    wind_profile *c = NULL;
    assert_int_equal(wind_profile_copy(p, &c, &err), WIND_OK);
    assert_int_equal(c->qc.dropped_total, ORDER + MISSING);
    assert_int_equal(c->qc.n_dropped, WIND_QC_MAX_DROPPED);
    wind_profile_free(&c);
    wind_profile_free(&p);
    free(t);
}

static void test_truncations(void **state)
{
    (void)state;
    static const char *const files[] = {FIX "uwyo_oun.txt", FIX "uwyo_oun.html", FIX "esc_two.cls",
                                        FIX "spc_bna.txt", FIX "igra_usm00072357.txt",
                                        FIX "spreadsheet.csv", FIX "components.csv"};
    for (size_t f = 0; f < sizeof files / sizeof *files; f++) {
        size_t len;
        char *t = slurp(files[f], &len);
        for (size_t cut = 0; cut <= len; cut += cut < 400 ? 1 : 37) {
            char *b = malloc(cut ? cut : 1);
            assert_non_null(b);
            memcpy(b, t, cut);
            if (cut > 10) b[cut / 2] = (char)(0x80 | (cut & 0x7f));
            wind_read_opts o;
            wind_read_opts_init(&o);
            o.index = 1;
            wind_profile *p = NULL;
            wind_error err;
            int rc = wind_read(b, cut, &o, &p, &err);
            assert_true(rc <= WIND_OK && rc >= WIND_EREFUSED);
            if (rc == WIND_OK) assert_int_equal(wind_profile_check(p, &err), WIND_OK);
            wind_profile_free(&p);
            free(b);
        }
        free(t);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detect),
        cmocka_unit_test(test_uwyo_plain),
        cmocka_unit_test(test_uwyo_html),
        cmocka_unit_test(test_esc),
        cmocka_unit_test(test_sharppy),
        cmocka_unit_test(test_igra),
        cmocka_unit_test(test_csv_spreadsheet),
        cmocka_unit_test(test_csv_components),
        cmocka_unit_test(test_csv_headwind),
        cmocka_unit_test(test_csv_units_row),
        cmocka_unit_test(test_csv_headerless),
        cmocka_unit_test(test_csv_header_errors),
        cmocka_unit_test(test_csv_compatible_with_api),
        cmocka_unit_test(test_heights_and_elevation),
        cmocka_unit_test(test_too_few_and_too_many),
        cmocka_unit_test(test_dropped_capped),
        cmocka_unit_test(test_truncations),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
