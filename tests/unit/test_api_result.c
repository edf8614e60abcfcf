/* Result document writer and reader on a small fa_result built here: structure of the JSON,
 * value-for-value round trip through api_result_parse (including awkward doubles and a
 * non-finite last sample), CSV header/stride, selection errors, and the spec echo. */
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
#include "api/result_vars.h"
#include "tests/unit/testutil.h"

enum { NOUT = 5, NM = 2, NS = 1, NST = 2, NENV = 3, NT = 2 };

static double *zeros(size_t n) { return fa_calloc(NULL, n ? n : 1, sizeof(double)); }

/* Values that stress round-trip printing. */
static double awkward(size_t i)
{
    static const double v[] = {0.1, 1.0 / 3.0, -2.5e-300, 5e-324, 1.7976931348623157e308,
                               123456789.123456789, -0.0, 1e21, 2.0 / 3.0, 9007199254740993.0};
    return v[i % (sizeof v / sizeof v[0])] * (1.0 + (double)(i / 10));
}

static fa_result *make_result(int failed)
{
    fa_result *r = fa_calloc(NULL, 1, sizeof *r);
    r->alloc = fa_alloc_default();
    r->units = FA_UNITS_US;
    r->n_out = r->cap_out = NOUT;
    r->n_modes = NM;
    r->n_slosh = NS;
    r->n_stations = NST;
    size_t k = 0;
    for (int i = 0; i < FA_H_COUNT; i++) {
        r->hist[i] = zeros(NOUT);
        for (size_t j = 0; j < NOUT; j++) r->hist[i][j] = awkward(k++);
    }
    for (size_t j = 0; j < NOUT; j++) r->hist[FA_H_T][j] = 0.1 * (double)j;
    double **arr[] = {&r->mode_q, &r->mode_qdot, &r->slosh, &r->slosh_station, &r->bending,
                      &r->shear, &r->bending_md};
    size_t comps[] = {NM, NM, NS, NS, NST, NST, NST};
    for (size_t a = 0; a < sizeof comps / sizeof comps[0]; a++) {
        *arr[a] = zeros(comps[a] * NOUT);
        for (size_t j = 0; j < comps[a] * NOUT; j++) (*arr[a])[j] = awkward(k++);
    }
    r->closure_moment = zeros(NOUT);
    r->closure_shear = zeros(NOUT);
    /* every other history of the document (the yaw plane, the resultants, axial and line
       loads, margins) */
    for (size_t i = 0; i < api_n_vars; i++) {
        double **slot = api_var_slot(r, &api_vars[i]);
        if (*slot) continue;
        size_t nc = api_var_is_array(&api_vars[i]) ? api_var_components(r, &api_vars[i]) : 1;
        *slot = zeros(nc * NOUT);
        for (size_t j = 0; j < nc * NOUT; j++) (*slot)[j] = awkward(k++);
    }
    r->slosh_names = fa_calloc(NULL, NS, sizeof *r->slosh_names);
    strcpy(r->slosh_names[0], "lox \"main\"");
    r->stations = zeros(NST);
    r->stations[0] = 27;
    r->stations[1] = 60.5;
    r->peaks = fa_calloc(NULL, NST, sizeof *r->peaks);
    for (size_t i = 0; i < NST; i++)
        r->peaks[i] = (fa_station_peak){r->stations[i], 1e6 + (double)i, -2e6, 0.3, 0.4};
    fa_station_peak **more[3] = {&r->peaks_yaw, &r->peaks_res, &r->peaks_axial};
    for (int j = 0; j < 3; j++) {
        *more[j] = fa_calloc(NULL, NST, sizeof **more[j]);
        for (size_t i = 0; i < NST; i++)
            (*more[j])[i] = (fa_station_peak){r->stations[i], awkward(k++), -awkward(k++), 0.2,
                                              0.1 * (double)j};
    }
    /* a NO-GO verdict: one station margin negative, the other unloaded */
    r->margins = fa_calloc(NULL, NST, sizeof *r->margins);
    r->margins[0] = (fa_margin){27, -0.25, 0.3, FA_PLANE_YAW, FA_CRIT_LINE_TENSION, 1500.5, 1e3};
    r->margins[1] = (fa_margin){60.5, INFINITY, 0.0, FA_PLANE_PITCH, FA_CRIT_BENDING, 0, 5e6};
    r->verdict.assessed = 1;
    r->verdict.factor_of_safety = 1.25;
    r->verdict.window_t0 = 0.1;
    r->verdict.window_t1 = 0.4;
    r->verdict.controlling = r->margins[0];
    r->verdict.n_violations = 1;
    r->verdict.violations = fa_calloc(NULL, 1, sizeof *r->verdict.violations);
    r->verdict.violations[0] = (fa_violation){FA_CRIT_LINE_TENSION, 27, 20, 30, FA_PLANE_YAW,
                                              0.3, 1500.5, 1e3, -0.25};
    r->verdict.max_gimbal = (fa_peak){4.9, 0.3, 1.5, 30000};
    r->verdict.gimbal_allowable = 8;
    r->verdict.saturation_time = NAN;
    r->verdict.saturation_plane = -1;
    if (!failed) {
        r->rigid_peaks = fa_calloc(NULL, NST, sizeof *r->rigid_peaks);
        for (size_t i = 0; i < NST; i++)
            r->rigid_peaks[i] = (fa_station_peak){r->stations[i], 0.9e6, -1.5e6, 0.2, 0.3};
        r->rigid_max_q = (fa_peak){850.5, 71.7, 1.6, 36000};
    }
    r->n_env = NENV;
    r->env_station = zeros(NENV);
    r->env_max = zeros(NENV);
    r->env_min = zeros(NENV);
    r->env_at_maxq = zeros(NENV);
    for (size_t s = 0; s < NENV; s++) {
        r->env_station[s] = 90.0 * (double)s;
        r->env_max[s] = awkward(k++);
        r->env_min[s] = -awkward(k++);
        r->env_at_maxq[s] = awkward(k++);
    }
    r->bend_dist = zeros(NOUT * NENV);
    for (size_t j = 0; j < NOUT * NENV; j++) r->bend_dist[j] = awkward(k++);
    r->n_mode_times = NT;
    r->modes = fa_calloc(NULL, NT * NM, sizeof *r->modes);
    for (size_t j = 0; j < NT; j++)
        for (size_t i = 0; i < NM; i++)
            r->modes[j * NM + i] = (fa_mode_point){10.0 * (double)j, 2.0 + (double)i + 0.01 * (double)j,
                                                   0.01, 1000.0 / 3.0};
    r->n_shape_stations = NENV;
    r->shape_stations = zeros(NENV);
    r->shapes = zeros(NT * NM * NENV);
    for (size_t s = 0; s < NENV; s++) r->shape_stations[s] = 90.0 * (double)s;
    for (size_t j = 0; j < NT * NM * NENV; j++) r->shapes[j] = awkward(k++);
    r->length = 180;
    r->diameter = 21.4;
    r->nose_length = 30;
    r->gimbal_station = 10;
    r->max_q = (fa_peak){857.25, 71.8, 1.61, 36242.5};
    r->max_alpha = (fa_peak){-9.88, 74.3, 1.614, 39252.4};
    r->max_gimbal = (fa_peak){4.9, 74.4, 1.617, 39374.4};
    r->max_mode_q[0] = 0.15;
    r->max_mode_q[1] = 0.007;
    r->max_slosh[0] = 1.7;
    r->method = "dopri5";
    r->stats.steps = 11988;
    r->stats.rejected_steps = 12;
    r->stats.rhs_evaluations = 155889;
    r->wall_seconds = 0.125;
    r->status = failed ? FA_ESTEP_MIN : FA_REACHED_END;
    if (failed) {
        snprintf(r->reason, sizeof r->reason, "step size fell below dt_min at t = 0.4 s");
        r->hist[FA_H_ALPHA][NOUT - 1] = NAN;
        r->hist[FA_H_Q][NOUT - 1] = INFINITY;
        r->mode_q[1 * NOUT + NOUT - 1] = NAN;
    }
    r->n_warnings = 1;
    strcpy(r->warnings[0].path, "wind.altitude");
    strcpy(r->warnings[0].message, "flight went above the top of the wind table");
    return r;
}

static int same(double a, double b)
{
    if (isnan(a) || isinf(a)) return isnan(b); /* non-finite -> null -> NaN */
    return memcmp(&a, &b, sizeof a) == 0 || (a == 0 && b == 0 && signbit(a) == signbit(b));
}

static void assert_same_array(const double *a, const double *b, size_t n, const char *what)
{
    for (size_t i = 0; i < n; i++)
        if (!same(a[i], b[i])) fail_msg("%s[%zu]: wrote %.17g, read %.17g", what, i, a[i], b[i]);
}

static cJSON *jget(const cJSON *o, const char *path)
{
    char key[64];
    const char *p = path;
    const cJSON *cur = o;
    while (*p && cur) {
        size_t n = strcspn(p, ".");
        memcpy(key, p, n);
        key[n] = 0;
        cur = cJSON_GetObjectItemCaseSensitive(cur, key);
        p += n + (p[n] == '.');
    }
    return (cJSON *)cur;
}

static void test_json_structure(void **state)
{
    (void)state;
    fa_result *r = make_result(1);
    char *doc = api_result_json(NULL, r);
    assert_non_null(doc);
    cJSON *t = cJSON_Parse(doc);
    assert_non_null(t);
    assert_string_equal(jget(t, "summary.status")->valuestring, "failed");
    assert_non_null(strstr(jget(t, "summary.reason")->valuestring, "dt_min"));
    assert_true(jget(t, "summary.max_q.value")->valuedouble == 857.25);
    assert_non_null(jget(t, "summary.max_q.mach"));
    assert_non_null(jget(t, "summary.max_q.altitude"));
    assert_non_null(jget(t, "summary.max_alpha.time"));
    assert_non_null(jget(t, "summary.max_gimbal.value"));
    assert_int_equal(cJSON_GetArraySize(jget(t, "summary.stations")), NST);
    assert_non_null(cJSON_GetObjectItem(cJSON_GetArrayItem(jget(t, "summary.stations"), 1),
                                        "time_of_min"));
    assert_string_equal(jget(t, "summary.solver.method")->valuestring, "dopri5");
    assert_int_equal((int)jget(t, "summary.solver.rhs_evaluations")->valuedouble, 155889);
    assert_true(jget(t, "summary.solver.wall_seconds")->valuedouble == 0.125);
    /* every history has a unit, every unit a history; all the same length */
    cJSON *h = jget(t, "histories"), *u = jget(t, "units");
    assert_int_equal(cJSON_GetArraySize(h), (int)api_n_vars);
    assert_int_equal(cJSON_GetArraySize(u), (int)api_n_vars);
    for (cJSON *c = h->child; c; c = c->next) {
        assert_non_null(cJSON_GetObjectItemCaseSensitive(u, c->string));
        const api_var *v = api_var_find(c->string, strlen(c->string));
        assert_non_null(v);
        if (api_var_is_array(v))
            for (cJSON *e = c->child; e; e = e->next) assert_int_equal(cJSON_GetArraySize(e), NOUT);
        else
            assert_int_equal(cJSON_GetArraySize(c), NOUT);
    }
    assert_int_equal(cJSON_GetArraySize(jget(t, "histories.mode_q")), NM);
    assert_int_equal(cJSON_GetArraySize(jget(t, "histories.slosh")), NS);
    assert_int_equal(cJSON_GetArraySize(jget(t, "histories.bending_moment")), NST);
    assert_string_equal(jget(t, "units.theta")->valuestring, "deg");
    assert_string_equal(jget(t, "units.dynamic_pressure")->valuestring, "lbf/ft^2");
    assert_string_equal(jget(t, "units.bending_moment")->valuestring, "lbf*ft");
    /* non-finite samples are null */
    assert_true(cJSON_IsNull(cJSON_GetArrayItem(jget(t, "histories.alpha"), NOUT - 1)));
    assert_true(cJSON_IsNull(cJSON_GetArrayItem(jget(t, "histories.dynamic_pressure"), NOUT - 1)));
    /* modes per table time, per mode */
    assert_int_equal(cJSON_GetArraySize(jget(t, "modes.time")), NT);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetArrayItem(jget(t, "modes.frequency"), 1)), NM);
    assert_int_equal(cJSON_GetArraySize(jget(t, "modes.shapes")), NT);
    assert_int_equal(cJSON_GetArraySize(jget(t, "envelope.station")), NENV);
    assert_int_equal(cJSON_GetArraySize(jget(t, "envelope.at_max_q")), NENV);
    assert_int_equal(cJSON_GetArraySize(jget(t, "envelope.distribution")), NOUT);
    assert_string_equal(cJSON_GetArrayItem(jget(t, "layout.slosh_names"), 0)->valuestring,
                        "lox \"main\"");
    cJSON *w = cJSON_GetArrayItem(jget(t, "warnings"), 0);
    assert_string_equal(cJSON_GetObjectItem(w, "path")->valuestring, "wind.altitude");
    assert_null(jget(t, "spec")); /* no job */
    cJSON_Delete(t);
    free(doc);
    fa_result_free(&r);

    r = make_result(0);
    doc = api_result_json(NULL, r);
    t = cJSON_Parse(doc);
    assert_string_equal(jget(t, "summary.status")->valuestring, "successful");
    assert_null(jget(t, "summary.reason"));
    cJSON_Delete(t);
    free(doc);
    r->status = FA_CANCELLED;
    doc = api_result_json(NULL, r);
    t = cJSON_Parse(doc);
    assert_string_equal(jget(t, "summary.status")->valuestring, "cancelled");
    cJSON_Delete(t);
    free(doc);
    fa_result_free(&r);
}

static void test_round_trip(void **state)
{
    (void)state;
    fa_result *a = make_result(1);
    char *doc = api_result_json(NULL, a);
    fa_result *b = NULL;
    api_issues is;
    api_issues_init(&is);
    int rc = api_result_parse(doc, strlen(doc), &b, NULL, &is);
    for (size_t i = 0; i < is.n; i++) print_message("%s: %s\n", is.items[i].path, is.items[i].message);
    assert_int_equal(rc, FA_OK);
    assert_int_equal(b->n_out, NOUT);
    assert_int_equal(b->cap_out, NOUT);
    assert_int_equal(b->n_modes, NM);
    assert_int_equal(b->n_slosh, NS);
    assert_int_equal(b->n_stations, NST);
    assert_int_equal(b->status, a->status);
    assert_string_equal(b->reason, a->reason);
    assert_int_equal(b->units, a->units);
    for (int i = 0; i < FA_H_COUNT; i++) assert_same_array(a->hist[i], b->hist[i], NOUT, fa_hist_name(i));
    assert_same_array(a->mode_q, b->mode_q, NM * NOUT, "mode_q");
    assert_same_array(a->mode_qdot, b->mode_qdot, NM * NOUT, "mode_qdot");
    assert_same_array(a->slosh, b->slosh, NS * NOUT, "slosh");
    assert_same_array(a->slosh_station, b->slosh_station, NS * NOUT, "slosh_station");
    assert_same_array(a->bending, b->bending, NST * NOUT, "bending");
    assert_same_array(a->shear, b->shear, NST * NOUT, "shear");
    assert_same_array(a->bending_md, b->bending_md, NST * NOUT, "bending_md");
    assert_same_array(a->stations, b->stations, NST, "stations");
    assert_same_array(a->env_station, b->env_station, NENV, "env_station");
    assert_same_array(a->env_max, b->env_max, NENV, "env_max");
    assert_same_array(a->env_min, b->env_min, NENV, "env_min");
    assert_same_array(a->env_at_maxq, b->env_at_maxq, NENV, "env_at_maxq");
    assert_same_array(a->bend_dist, b->bend_dist, NOUT * NENV, "bend_dist");
    assert_same_array(a->shape_stations, b->shape_stations, NENV, "shape_stations");
    assert_same_array(a->shapes, b->shapes, NT * NM * NENV, "shapes");
    assert_int_equal(b->n_mode_times, NT);
    for (size_t j = 0; j < NT * NM; j++) {
        assert_true(same(a->modes[j].time, b->modes[j].time));
        assert_true(same(a->modes[j].frequency_hz, b->modes[j].frequency_hz));
        assert_true(same(a->modes[j].damping, b->modes[j].damping));
        assert_true(same(a->modes[j].generalized_mass, b->modes[j].generalized_mass));
    }
    for (size_t i = 0; i < NST; i++) {
        assert_true(same(a->peaks[i].max, b->peaks[i].max));
        assert_true(same(a->peaks[i].time_of_min, b->peaks[i].time_of_min));
    }
    assert_true(same(a->max_q.altitude, b->max_q.altitude));
    assert_true((a->rigid_peaks == NULL) == (b->rigid_peaks == NULL));
    assert_true(same(a->max_gimbal.value, b->max_gimbal.value));
    assert_true(same(a->max_mode_q[1], b->max_mode_q[1]));
    assert_string_equal(b->slosh_names[0], a->slosh_names[0]);
    assert_string_equal(b->method, "dopri5");
    assert_int_equal(b->stats.steps, a->stats.steps);
    assert_true(b->wall_seconds == a->wall_seconds);
    assert_true(b->length == 180 && b->gimbal_station == 10);
    assert_int_equal(b->n_warnings, 1);
    assert_string_equal(b->warnings[0].message, a->warnings[0].message);
    /* writing the read-back result gives the same document */
    char *doc2 = api_result_json(NULL, b);
    assert_string_equal(doc, doc2);
    free(doc2);
    free(doc);
    fa_result_free(&a);
    fa_result_free(&b);
    api_issues_free(&is);
}

static void test_round_trip_rigid(void **state)
{
    (void)state;
    fa_result *a = make_result(0);
    char *doc = api_result_json(NULL, a);
    fa_result *b = NULL;
    assert_int_equal(api_result_parse(doc, strlen(doc), &b, NULL, NULL), FA_OK);
    assert_non_null(b->rigid_peaks);
    for (size_t i = 0; i < NST; i++) {
        assert_true(same(a->rigid_peaks[i].max, b->rigid_peaks[i].max));
        assert_true(same(a->rigid_peaks[i].time_of_min, b->rigid_peaks[i].time_of_min));
    }
    assert_true(same(a->rigid_max_q.value, b->rigid_max_q.value));
    char *doc2 = api_result_json(NULL, b);
    assert_string_equal(doc, doc2);
    cJSON *t = cJSON_Parse(doc);
    assert_int_equal(cJSON_GetArraySize(jget(t, "summary.rigid_comparison.peak_ratio")), NST);
    cJSON_Delete(t);
    free(doc);
    free(doc2);
    fa_result_free(&a);
    fa_result_free(&b);
}

static void test_round_trip_with_spec(void **state)
{
    (void)state;
    char *spec = api_example_spec(NULL);
    api_job *job = NULL;
    api_issues is;
    api_issues_init(&is);
    assert_int_equal(api_job_parse(spec, strlen(spec), &job, &is), FA_OK);
    fa_result *r = make_result(0);
    char *doc = api_result_json(job, r);
    cJSON *t = cJSON_Parse(doc);
    assert_string_equal(jget(t, "spec_hash")->valuestring, api_job_spec_hash(job));
    assert_true(cJSON_IsObject(jget(t, "spec")));
    cJSON_Delete(t);
    fa_result *b = NULL;
    api_job *job2 = NULL;
    assert_int_equal(api_result_parse(doc, strlen(doc), &b, &job2, &is), FA_OK);
    assert_non_null(job2);
    assert_string_equal(api_job_spec_hash(job2), api_job_spec_hash(job));
    api_job_free(&job);
    api_job_free(&job2);
    fa_result_free(&r);
    fa_result_free(&b);
    free(doc);
    free(spec);
}

static void test_parse_errors(void **state)
{
    (void)state;
    fa_result *r = (fa_result *)1;
    api_issues is;
    api_issues_init(&is);
    assert_int_equal(api_result_parse("{\"a\":1}", 7, &r, NULL, &is), FA_ESPEC);
    assert_null(r);
    assert_int_equal(is.n, 1);
    assert_string_equal(is.items[0].path, "histories");
    api_issues_free(&is);
    assert_int_equal(api_result_parse("{\"histories\":", 13, &r, NULL, &is), FA_ESPEC);
    api_issues_free(&is);
    const char *bad = "{\"histories\":{\"t\":[0,1],\"altitude\":[1,2,3]}}";
    assert_int_equal(api_result_parse(bad, strlen(bad), &r, NULL, &is), FA_ESPEC);
    assert_string_equal(is.items[0].path, "histories.altitude");
    api_issues_free(&is);
}

static size_t lines(const char *s)
{
    size_t n = 0;
    for (; *s; s++) n += *s == '\n';
    return n;
}

static void test_csv(void **state)
{
    (void)state;
    fa_result *r = make_result(1);
    api_issues is;
    api_issues_init(&is);
    char *csv = api_result_csv(r, NULL, 1, &is);
    assert_non_null(csv);
    assert_int_equal(lines(csv), 1 + NOUT);
    assert_memory_equal(csv, "t [s],altitude [ft],range [ft],", 31);
    assert_non_null(strstr(csv, ",mode_q[0] [ft],mode_q[1] [ft],"));
    assert_non_null(strstr(csv, ",bending_moment[1] [lbf*ft],"));
    free(csv);

    csv = api_result_csv(r, "t, mode_q,alpha", 2, &is);
    assert_non_null(csv);
    /* rows 0, 2, 4; the last alpha is NaN: an empty cell */
    const char *hdr = "t [s],alpha [deg],mode_q[0] [ft],mode_q[1] [ft]\n";
    assert_memory_equal(csv, hdr, strlen(hdr));
    assert_int_equal(lines(csv), 1 + 3);
    free(csv);
    fa_result_free(&r);
    api_issues_free(&is);
}

static void test_csv_values(void **state)
{
    (void)state;
    fa_result *r = make_result(1);
    api_issues is;
    api_issues_init(&is);
    char *csv = api_result_csv(r, "t,alpha", 2, &is);
    assert_non_null(csv);
    char expect[512], a0[40], a2[40];
    api_fmt_num(a0, sizeof a0, r->hist[FA_H_ALPHA][0]);
    api_fmt_num(a2, sizeof a2, r->hist[FA_H_ALPHA][2]);
    snprintf(expect, sizeof expect, "t [s],alpha [deg]\n0,%s\n0.2,%s\n0.4,\n", a0, a2);
    assert_string_equal(csv, expect);
    free(csv);
    fa_result_free(&r);
    api_issues_free(&is);
}

static void test_selection(void **state)
{
    (void)state;
    fa_result *r = make_result(0);
    api_issues is;
    api_issues_init(&is);
    assert_null(api_result_csv(r, "t,bogus,altitude,zzz", 1, &is));
    assert_int_equal(is.n, 2);
    assert_non_null(strstr(is.items[0].message, "\"bogus\""));
    assert_non_null(strstr(is.items[1].message, "\"zzz\""));
    assert_string_equal(is.items[0].path, "variables");
    api_issues_free(&is);
    assert_null(api_result_json_select(NULL, r, "nope", 1, &is));
    assert_int_equal(is.n, 1);
    api_issues_free(&is);
    assert_null(api_result_csv(r, "t", 0, &is));
    assert_string_equal(is.items[0].path, "stride");
    api_issues_free(&is);

    char *doc = api_result_json_select(NULL, r, "t,altitude,bending_moment", 2, &is);
    assert_non_null(doc);
    cJSON *t = cJSON_Parse(doc);
    cJSON *h = jget(t, "histories");
    assert_int_equal(cJSON_GetArraySize(h), 3);
    assert_int_equal(cJSON_GetArraySize(jget(t, "histories.t")), 3);
    assert_true(cJSON_GetArrayItem(jget(t, "histories.t"), 2)->valuedouble == r->hist[FA_H_T][4]);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetArrayItem(jget(t, "histories.bending_moment"), 1)),
                     3);
    assert_int_equal(cJSON_GetArraySize(jget(t, "units")), 3);
    assert_int_equal(cJSON_GetArraySize(jget(t, "envelope.distribution")), 3);
    cJSON_Delete(t);
    /* a selected, decimated document still reads back */
    fa_result *b = NULL;
    assert_int_equal(api_result_parse(doc, strlen(doc), &b, NULL, &is), FA_OK);
    assert_int_equal(b->n_out, 3);
    assert_true(b->hist[FA_H_ALTITUDE][1] == r->hist[FA_H_ALTITUDE][2]);
    fa_result_free(&b);
    free(doc);
    fa_result_free(&r);
}

static void test_number_format(void **state)
{
    (void)state;
    char buf[40];
    api_fmt_num(buf, sizeof buf, 0.1);
    assert_string_equal(buf, "0.1");
    api_fmt_num(buf, sizeof buf, 8.0);
    assert_string_equal(buf, "8");
    api_fmt_num(buf, sizeof buf, -0.0);
    assert_string_equal(buf, "-0");
    api_fmt_num(buf, sizeof buf, NAN);
    assert_string_equal(buf, "null");
    /* every double reads back exactly (deterministic sample over the exponent range) */
    uint64_t s = 0x1234567u;
    for (int i = 0; i < 200000; i++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double v;
        uint64_t bits = s ^ (s >> 29);
        memcpy(&v, &bits, sizeof v);
        if (!isfinite(v)) continue;
        api_fmt_num(buf, sizeof buf, v);
        double w = strtod(buf, NULL);
        if (memcmp(&v, &w, sizeof v) != 0) fail_msg("%.17g printed as %s", v, buf);
    }
}

static void test_hist_names(void **state)
{
    (void)state;
    assert_string_equal(fa_hist_name(FA_H_T), "t");
    assert_string_equal(fa_hist_name(FA_H_Q), "dynamic_pressure");
    assert_null(fa_hist_name(FA_H_COUNT));
    assert_null(fa_hist_name(-1));
    assert_string_equal(fa_hist_unit_class(FA_H_THETA), "deg");
    assert_string_equal(fa_unit_label("F/L2", FA_UNITS_US), "lbf/ft^2");
    assert_string_equal(fa_unit_label("F/L2", FA_UNITS_SI), "N/m^2");
    assert_string_equal(fa_unit_label("M/L3", FA_UNITS_SI), "kg/m^3");
    assert_string_equal(fa_unit_label("L/s", FA_UNITS_US), "ft/s");
    assert_string_equal(fa_unit_label("weird", FA_UNITS_US), "weird");
    for (int i = 0; i < FA_H_COUNT; i++) {
        const char *c = fa_hist_unit_class(i);
        assert_non_null(c);
        /* every class in the list has a label of its own (not echoed back) or is "1"/"s"/"deg" */
        const char *l = fa_unit_label(c, FA_UNITS_SI);
        if (strcmp(l, c) == 0)
            assert_true(!strcmp(c, "1") || !strcmp(c, "s") || !strcmp(c, "deg") ||
                        !strcmp(c, "deg/s"));
    }
}


/* A real flight (the example, shortened): document -> fa_result -> the same document. */
static void test_real_flight_round_trip(void **state)
{
    (void)state;
    char *spec = api_example_spec(NULL);
    cJSON *t = cJSON_Parse(spec);
    cJSON_ReplaceItemInObjectCaseSensitive(cJSON_GetObjectItem(t, "integration"), "t_final",
                                           cJSON_CreateNumber(8));
    char *text = cJSON_PrintUnformatted(t);
    cJSON_Delete(t);
    api_job *job = NULL;
    api_issues is;
    api_issues_init(&is);
    assert_int_equal(api_job_parse(text, strlen(text), &job, &is), FA_OK);
    fa_result *r = NULL;
    fa_error err;
    int rc = fa_flight_run(api_job_spec(job), NULL, &r, &err);
    assert_int_equal(rc, FA_REACHED_END);
    assert_non_null(r);
    r->wall_seconds = 0.5;
    char *doc = api_result_json(job, r);
    fa_result *b = NULL;
    api_job *job2 = NULL;
    assert_int_equal(api_result_parse(doc, strlen(doc), &b, &job2, &is), FA_OK);
    char *doc2 = api_result_json(job2, b);
    assert_string_equal(doc, doc2);
    for (int i = 0; i < FA_H_COUNT; i++)
        assert_same_array(r->hist[i], b->hist[i], r->n_out, fa_hist_name(i));
    for (size_t i = 0; i < r->n_modes; i++)
        assert_same_array(r->mode_q + i * r->cap_out, b->mode_q + i * b->cap_out, r->n_out,
                          "mode_q");
    for (size_t i = 0; i < r->n_stations; i++)
        assert_same_array(r->bending + i * r->cap_out, b->bending + i * b->cap_out, r->n_out,
                          "bending");
    /* units: every history in the example's system */
    cJSON *d = cJSON_Parse(doc);
    assert_string_equal(jget(d, "units.altitude")->valuestring, "ft");
    assert_string_equal(jget(d, "unit_system")->valuestring, "US");
    cJSON_Delete(d);
    free(doc);
    free(doc2);
    free(text);
    free(spec);
    fa_result_free(&r);
    fa_result_free(&b);
    api_job_free(&job);
    api_job_free(&job2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_json_structure),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_round_trip_rigid),
        cmocka_unit_test(test_round_trip_with_spec),
        cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_csv),
        cmocka_unit_test(test_csv_values),
        cmocka_unit_test(test_selection),
        cmocka_unit_test(test_number_format),
        cmocka_unit_test(test_hist_names),
        cmocka_unit_test(test_real_flight_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
