/* The spec's wind read from a file (wind.sounding, wind.csv through libfawind): both
 * components with the signs of WINDS.md §1 from a UWyo HTML page, ESC missing markers never
 * flown, IGRA selection by date and hour, bad members reported at their JSON paths, the echo
 * keeping the text once, and a profile ending below the flight: the warning with altitude and
 * time, result.wind_qc saying when the flight left it, and "above_top": "refuse". */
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
#include "api/spec_job.h"
#include "tests/unit/testutil.h"

#define FIX "tests/fixtures/wind/"
#define KT (1852.0 / 3600.0)
#define R_EARTH 6356766.0 /* WINDS.md §1 */

static char *slurp(const char *name)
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
    return b;
}

/* The example spec in units with its wind replaced by the JSON object wind (cJSON, taken). */
static char *spec_with(const char *units, cJSON *wind)
{
    char *s = api_example_spec(NULL);
    cJSON *t = cJSON_Parse(s);
    free(s);
    assert_non_null(t);
    cJSON_ReplaceItemInObject(t, "units", cJSON_CreateString(units));
    cJSON_ReplaceItemInObject(t, "wind", wind);
    char *out = cJSON_PrintUnformatted(t);
    cJSON_Delete(t);
    return out;
}

/* {"sounding": text of fixture file, extra members from the JSON object text extra}. */
static cJSON *sounding(const char *file, const char *extra)
{
    cJSON *w = extra ? cJSON_Parse(extra) : cJSON_CreateObject();
    assert_non_null(w);
    char *text = slurp(file);
    cJSON_AddStringToObject(w, "sounding", text);
    free(text);
    return w;
}

static api_job *parse_ok(char *text)
{
    api_job *job = NULL;
    api_issues is;
    api_issues_init(&is);
    int rc = api_job_parse(text, strlen(text), &job, &is);
    if (rc != FA_OK)
        fail_msg("does not parse: %s: %s", is.n ? is.items[0].path : "",
                 is.n ? is.items[0].message : "");
    api_issues_free(&is);
    free(text);
    return job;
}

/* Parsing fails with an issue at path whose message holds needle. */
static void parse_bad(char *text, const char *path, const char *needle)
{
    api_job *job = NULL;
    api_issues is;
    api_issues_init(&is);
    int rc = api_job_parse(text, strlen(text), &job, &is);
    free(text);
    assert_int_equal(rc, FA_ESPEC);
    assert_null(job);
    int found = 0;
    for (size_t i = 0; i < is.n; i++)
        if (!strcmp(is.items[i].path, path) && strstr(is.items[i].message, needle)) found = 1;
    if (!found) {
        for (size_t i = 0; i < is.n; i++)
            print_message("  %s: %s\n", is.items[i].path, is.items[i].message);
        fail_msg("no issue at %s with \"%s\"", path, needle);
    }
    api_issues_free(&is);
}

static size_t count(const char *hay, const char *needle)
{
    size_t n = 0;
    for (const char *p = strstr(hay, needle); p; p = strstr(p + 1, needle)) n++;
    return n;
}

static void test_uwyo_both_components(void **state)
{
    (void)state;
    /* flying north (azimuth 0) through the first wind row of the 22 May page: 357 m
       geopotential, from 170 deg at 12 kt.  A wind from just east of south blows along the
       flight (a tailwind: headwind W cos(170) < 0) and from its right (east of a northbound
       flight: crosswind W sin(170) > 0), WINDS.md §1 */
    api_job *job = parse_ok(spec_with("SI", sounding(FIX "uwyo_oun.html",
        "{\"flight_azimuth\": 0, \"select\": {\"date\": \"2011-05-22\", \"hour\": 12}}")));
    const fa_spec *s = api_job_spec(job);
    assert_int_equal(s->wind.n, 29); /* 32 rows, 2 without wind, 1 out of order */
    assert_int_equal(s->crosswind.n, 29);
    double z = R_EARTH * 357 / (R_EARTH - 357);
    /* 1e-9: only the rounding of the geopotential conversion and of the knot factor */
    assert_close(s->wind.x[0], z, 1e-9);
    assert_close(s->wind.y[0], 12 * KT * cos(170 * M_PI / 180), 1e-9);
    assert_close(s->crosswind.y[0], 12 * KT * sin(170 * M_PI / 180), 1e-9);
    assert_true(s->wind.y[0] < 0 && s->crosswind.y[0] > 0);
    /* the second row, from 180 at 20 kt: all tailwind, no crosswind (to 1e-9 m/s) */
    assert_close(s->wind.y[1], -20 * KT, 1e-9);
    assert_close(s->crosswind.y[1], 0, 1e-9);
    /* the echo keeps the page once, by reference (not twice, not copied per member) */
    assert_int_equal(count(api_job_spec_json(job), "University of Wyoming - Radiosonde"), 1);
    api_job_free(&job);

    /* the same page in a US spec: ft and ft/s */
    job = parse_ok(spec_with("US", sounding(FIX "uwyo_oun.html",
        "{\"flight_azimuth\": 0, \"select\": {\"date\": \"2011-05-22\", \"hour\": 12}}")));
    assert_close(api_job_spec(job)->wind.x[0], z / 0.3048, 1e-8);
    assert_close(api_job_spec(job)->crosswind.y[0], 12 * KT * sin(170 * M_PI / 180) / 0.3048,
                 1e-9);
    api_job_free(&job);
}

static void test_esc_markers_never_flown(void **state)
{
    (void)state;
    api_job *job = parse_ok(spec_with("SI", sounding(FIX "esc_two.cls",
        "{\"format\": \"esc\", \"flight_azimuth\": 45, \"select\": {\"date\": \"2011-05-22\", "
        "\"hour\": 12}}")));
    const fa_spec *s = api_job_spec(job);
    /* the fixture's 9999 Ucmp/Vcmp with 999.0 speed and direction, and its 99999 altitude:
       dropped, never flown; the fixture's winds are all under 30 m/s */
    assert_int_equal(s->wind.n, 318);
    for (size_t i = 0; i < s->wind.n; i++) {
        assert_true(fabs(s->wind.y[i]) < 30 && fabs(s->crosswind.y[i]) < 30);
        assert_true(s->wind.x[i] < 20000);
    }
    api_job_free(&job);
}

static void test_igra_select(void **state)
{
    (void)state;
    /* four soundings: the one of 22 May 00Z, by date and hour */
    api_job *job = parse_ok(spec_with("SI", sounding(FIX "igra_usm00072357.txt",
        "{\"flight_azimuth\": 90, \"select\": {\"date\": \"2011-05-22\", \"hour\": 0}}")));
    assert_int_equal(api_job_spec(job)->wind.n, 13);
    api_job_free(&job);
    /* 12Z of the same day is another sounding */
    job = parse_ok(spec_with("SI", sounding(FIX "igra_usm00072357.txt",
        "{\"flight_azimuth\": 90, \"select\": {\"date\": \"2011-05-22\", \"hour\": 12}}")));
    assert_true(api_job_spec(job)->wind.n >= 2);
    api_job_free(&job);
    parse_bad(spec_with("SI", sounding(FIX "igra_usm00072357.txt", "{\"flight_azimuth\": 90}")),
              "wind.sounding", "4 soundings");
    parse_bad(spec_with("SI", sounding(FIX "igra_usm00072357.txt",
        "{\"flight_azimuth\": 90, \"select\": {\"date\": \"1999-01-01\"}}")),
              "wind.sounding", "no sounding");
}

static void test_bad_members(void **state)
{
    (void)state;
    const char *f = FIX "spc_bna.txt";
    parse_bad(spec_with("SI", sounding(f, NULL)), "wind.flight_azimuth", "no default");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"format\": \"grib\"}")),
              "wind.format", "grib");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"above_top\": \"up\"}")),
              "wind.above_top", "up");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"heights\": \"agl\"}")),
              "wind.heights", "station_elevation");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"select\": {\"date\": "
                                          "\"May 22\"}}")), "wind.select.date", "YYYY-MM-DD");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"select\": {\"hour\": 25}}")),
              "wind.select.hour", "25");
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"altitude\": [0, 1]}")),
              "wind.altitude", "not allowed");
    /* the wrong format forced: the reader's message, at wind.sounding */
    parse_bad(spec_with("SI", sounding(f, "{\"flight_azimuth\": 0, \"format\": \"esc\"}")),
              "wind.sounding", "");
    parse_bad(spec_with("SI", cJSON_Parse("{\"sounding\": 12, \"flight_azimuth\": 0}")),
              "wind.sounding", "must be a string");
    parse_bad(spec_with("SI", cJSON_Parse("{\"altitude\": [0, 1], \"headwind\": [1, 2], "
                                          "\"format\": \"csv\"}")), "wind.format", "sounding");
    /* csv: a headwind-only csv with an azimuth; a file too short, by line */
    parse_bad(spec_with("SI", cJSON_Parse("{\"csv\": \"altitude,headwind\\n0,1\\n10,2\\n\", "
                                          "\"flight_azimuth\": 30}")),
              "wind.flight_azimuth", "headwind alone");
    parse_bad(spec_with("SI", cJSON_Parse("{\"csv\": \"altitude,u,v\\n0,1,1\\n10,0x10,2\\n\", "
                                          "\"flight_azimuth\": 30}")),
              "wind.csv", "line 3: unreadable value: u \"0x10\" is not a number");
    /* spreadsheet csv: BOM, upper case, semicolons, decimal commas, u/v */
    api_job *job = parse_ok(spec_with("SI", cJSON_Parse(
        "{\"csv\": \"\\ufeffALTITUDE [m];U;V\\n0;1,5;0\\n100;0;-2\\n\", \"flight_azimuth\": 90}")));
    const fa_spec *s = api_job_spec(job);
    assert_int_equal(s->wind.n, 2);
    /* u = 1.5 toward east, flying east: a 1.5 m/s tailwind; v = -2 (toward south) flying
       east: from the left, crosswind -2 (to an ulp) */
    assert_close(s->wind.y[0], -1.5, 1e-12);
    assert_close(s->crosswind.y[1], -2, 1e-12);
    api_job_free(&job);
}

static void test_profile_below_flight(void **state)
{
    (void)state;
    /* a csv ending at 3 km (9842.52 ft) in the example (a US spec): it climbs far above it */
#define CSV3K "{\"csv\": \"altitude_m,speed_mps,direction_deg\\n0,5,270\\n3000,20,270\\n\"," \
              " \"flight_azimuth\": 90"
    api_job *job = parse_ok(spec_with("US", cJSON_Parse(CSV3K "}")));
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(api_job_run(job, NULL, &r, &err), FA_REACHED_END);
    char *doc = api_result_json(job, r);
    cJSON *d = cJSON_Parse(doc);
    assert_non_null(d);
    /* the warning names the member given, the top and when the flight passed it */
    const cJSON *ws = cJSON_GetObjectItem(d, "warnings"), *it;
    int found = 0;
    cJSON_ArrayForEach(it, ws) {
        const char *m = cJSON_GetObjectItem(it, "message")->valuestring;
        if (strstr(m, "above the top of the wind table (9842.52 ft) at t = ")) {
            assert_string_equal(cJSON_GetObjectItem(it, "path")->valuestring, "wind.csv");
            found = 1;
        }
    }
    assert_true(found);
    const cJSON *qc = cJSON_GetObjectItem(d, "wind_qc");
    assert_non_null(qc);
    assert_string_equal(cJSON_GetObjectItem(qc, "above_top")->valuestring, "hold");
    assert_int_equal(cJSON_GetObjectItem(qc, "levels_used")->valueint, 2);
    const cJSON *left = cJSON_GetObjectItem(qc, "left_table");
    double t = cJSON_GetObjectItem(left, "time")->valuedouble;
    double h = cJSON_GetObjectItem(left, "altitude")->valuedouble;
    /* the first sample above 3000 m: the one before it is not */
    size_t k = 0;
    double top = 3000 / 0.3048;
    while (r->hist[FA_H_T][k] < t) k++;
    assert_true(r->hist[FA_H_ALTITUDE][k] == h && h > top);
    assert_true(k > 0 && r->hist[FA_H_ALTITUDE][k - 1] <= top);
    /* summary.wind: the profile's peak speed and the largest headwind flown (a tailwind
       of the held 20 m/s above the top, to the table's rounding) */
    const cJSON *sw = cJSON_GetObjectItem(cJSON_GetObjectItem(d, "summary"), "wind");
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sw, "peak_speed"), "value")->valuedouble,
                 20 / 0.3048, 1e-9);
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sw, "headwind_flown"), "value")
                     ->valuedouble, -20 / 0.3048, 1e-9);
    cJSON_Delete(d);
    free(doc);
    fa_result_free(&r);
    api_job_free(&job);

    /* extend: the NASA design profile (docs/wind.md, its defaults: to 30 km) above the
       measured top, so the tables reach 30 km and the measured levels are kept */
    job = parse_ok(spec_with("US", cJSON_Parse(CSV3K ", \"above_top\": \"extend\"}")));
    const fa_spec *sx = api_job_spec(job);
    assert_close(sx->wind.x[0], 0, 0);
    assert_close(sx->wind.x[1], 3000 / 0.3048, 1e-9);
    assert_close(sx->wind.x[sx->wind.n - 1], 30000 / 0.3048, 1e-6);
    assert_true(sx->wind.n > 100);
    assert_non_null(strstr(job->wind_qc_json, "\"extended_with\":\"nasa\""));
    api_job_free(&job);

    /* refuse: flown to the end (the top wind held, as with hold) and NO-GO: one wind_table
       violation at the first sample above the top, its altitude against the top; assessed
       although the spec has no allowables; the profile's gap (0 to 3 km) carried for the
       wind figure */
    job = parse_ok(spec_with("US", cJSON_Parse(CSV3K ", \"above_top\": \"refuse\"}")));
    memset(&err, 0, sizeof err);
    assert_int_equal(api_job_run(job, NULL, &r, &err), FA_REACHED_END);
    assert_non_null(r);
    assert_true(r->verdict.assessed);
    assert_false(r->verdict.go);
    assert_int_equal(r->verdict.n_violations, 1);
    const fa_violation *x = &r->verdict.violations[0];
    assert_int_equal(x->criterion, FA_CRIT_WIND_TABLE);
    k = 0;
    while (!(r->hist[FA_H_ALTITUDE][k] > top)) k++;
    assert_true(x->time == r->hist[FA_H_T][k] && x->applied == r->hist[FA_H_ALTITUDE][k]);
    assert_close(x->allowable, top, 1e-9);
    assert_int_equal(r->n_wind_gaps, 1);
    assert_close(r->wind_gaps[0][0], 0, 0);
    assert_close(r->wind_gaps[0][1], top, 1e-9);
    doc = api_result_json(job, r);
    assert_non_null(strstr(doc, "\"refused\":true"));
    free(doc);
    fa_result_free(&r);
    api_job_free(&job);
}

/* summary.wind of a table wind: a linear headwind 10 -> 50 ft/s over 0 -> 10000 ft changes
 * by 40 ft/s per 10000 ft, so over a 1 km (1/0.3048 kft) layer by 4/0.3048 ft/s, anywhere. */
static void test_table_stats(void **state)
{
    (void)state;
    api_job *job = parse_ok(spec_with("US", cJSON_Parse("{\"altitude\": [0, 10000], "
                                                       "\"headwind\": [10, 50]}")));
    fa_result *r = NULL;
    assert_true(api_job_run(job, NULL, &r, NULL) >= 0);
    char *doc = api_result_json(job, r);
    cJSON *d = cJSON_Parse(doc);
    const cJSON *sw = cJSON_GetObjectItem(cJSON_GetObjectItem(d, "summary"), "wind");
    /* 1e-9: the ft <-> m round trip of the table */
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sw, "shear_1km"), "value")->valuedouble,
                 4 / 0.3048, 1e-9);
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sw, "peak_headwind"), "altitude")
                     ->valuedouble, 10000, 1e-9);
    assert_close(cJSON_GetObjectItem(cJSON_GetObjectItem(sw, "peak_crosswind"), "value")
                     ->valuedouble, 0, 0);
    /* no file: no wind_qc */
    assert_null(cJSON_GetObjectItem(d, "wind_qc"));
    cJSON_Delete(d);
    free(doc);
    fa_result_free(&r);
    api_job_free(&job);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uwyo_both_components),
        cmocka_unit_test(test_esc_markers_never_flown),
        cmocka_unit_test(test_igra_select),
        cmocka_unit_test(test_bad_members),
        cmocka_unit_test(test_profile_below_flight),
        cmocka_unit_test(test_table_stats),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
