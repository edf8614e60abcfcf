/* Campaigns: validation by JSON path, a member flies exactly the job spec it reports, seeds
 * depend on (campaign seed, source seed, item) only, and the document does not depend on
 * threads or shards (and reads back to the same bytes).  The rigid example keeps each member
 * at ~10 ms. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <cmocka.h>

#include "campaign/internal.h"
#include "testutil.h"

/* {"base": <example NAME>, REST} as text (malloc'd). */
static char *campaign_text(const char *example, const char *rest)
{
    char *base = api_example_spec(example);
    assert_non_null(base);
    size_t n = strlen(base) + strlen(rest) + 64;
    char *t = malloc(n);
    assert_non_null(t);
    snprintf(t, n, "{\"base\": %s, %s}", base, rest);
    free(base);
    return t;
}

static camp_campaign *parse_ok(const char *example, const char *rest)
{
    char *t = campaign_text(example, rest);
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    int rc = camp_parse(t, strlen(t), &c, &is);
    if (rc != FA_OK)
        fail_msg("campaign does not parse: %s: %s", is.n ? is.items[0].path : "",
                 is.n ? is.items[0].message : "");
    api_issues_free(&is);
    free(t);
    return c;
}

static int has_issue(const api_issues *is, const char *path, const char *words)
{
    for (size_t i = 0; i < is->n; i++)
        if (strcmp(is->items[i].path, path) == 0 && (!words || strstr(is->items[i].message, words)))
            return 1;
    return 0;
}

#define DIRECTIONAL_WIND                                                                    \
    "{\"altitude\": [0, 20000, 40000, 80000], \"speed\": [10, 120, 180, 40], "             \
    "\"direction\": [250, 265, 280, 270]}"

/* Every bad field is reported with its path, the base's under "base.". */
static void validation_paths(void **st)
{
    (void)st;
    char *base = api_example_spec("rigid");
    /* break the base: vehicle.length negative */
    char *p = strstr(base, "\"length\":");
    assert_non_null(p);
    memcpy(p, "\"length\":-", 10);
    const char *rest =
        "\"members\": [{\"synthetic\": {\"count\": 0, \"model\": \"gauss\", \"poe\": 0.5}},"
        " {\"balloons\": []},"
        " {\"winds\": [{\"name\": \"w\", \"wind\": {\"altitude\": [0, 10, 5], \"speed\": [1, -2, 3],"
        "   \"direction\": [0, 0, 0]}}, {\"wind\": {\"altitude\": [0, 1], \"speed\": [1, 1],"
        "   \"direction\": [0, 0], \"flight_azimuth\": 90}}]},"
        " {\"winds\": [{\"wind\": {\"altitude\": [0, 1000], \"headwind\": [1, 2]}}]}],"
        " \"azimuths\": [90, 180, 90], \"seed\": -1,"
        " \"outputs\": {\"worst\": 1000, \"bootstrap\": 1.5, \"extra\": 1}, \"colour\": 1";
    size_t n = strlen(base) + strlen(rest) + 32;
    char *t = malloc(n);
    snprintf(t, n, "{\"base\": %s, %s}", base, rest);
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    assert_int_equal(camp_parse(t, strlen(t), &c, &is), FA_ESPEC);
    assert_null(c);
    assert_true(has_issue(&is, "base.vehicle.length", NULL));
    assert_true(has_issue(&is, "members[0].synthetic.count", "must be in [1"));
    assert_true(has_issue(&is, "members[0].synthetic.model", "dryden"));
    assert_true(has_issue(&is, "members[0].synthetic.poe", "must be in ["));
    assert_true(has_issue(&is, "members[1].balloons", "unknown member kind"));
    assert_true(has_issue(&is, "members[2].winds[0].wind.altitude[2]", "strictly increasing"));
    assert_true(has_issue(&is, "members[2].winds[0].wind.speed[1]", ">= 0"));
    assert_true(has_issue(&is, "members[2].winds[1].wind.flight_azimuth", "azimuths"));

    assert_true(has_issue(&is, "azimuths[2]", "duplicate"));
    assert_true(has_issue(&is, "seed", "must be in"));
    assert_true(has_issue(&is, "outputs.worst", "must be in"));
    assert_true(has_issue(&is, "outputs.bootstrap", "integer"));
    assert_true(has_issue(&is, "outputs.extra", "unknown member"));
    assert_true(has_issue(&is, "colour", "unknown member"));
    api_issues_free(&is);
    free(t);
    free(base);

    /* a headwind table cannot be flown at several azimuths; a flight index must exist */
    char *t2 = campaign_text("rigid",
                             "\"members\": {\"winds\": [{\"wind\": {\"altitude\": [0, 1000], "
                             "\"headwind\": [1, 2]}}]}, \"azimuths\": [0, 90], "
                             "\"outputs\": {\"flights\": [2]}");
    api_issues_init(&is);
    assert_int_equal(camp_parse(t2, strlen(t2), &c, &is), FA_ESPEC);
    assert_true(has_issue(&is, "members.winds[0]", "no direction"));
    assert_true(has_issue(&is, "outputs.flights[0]", "member index 0..1"));
    api_issues_free(&is);
    free(t2);

    /* a sounding text is read by the job spec's reader: its problem at the member's path */
    t2 = campaign_text("rigid", "\"members\": {\"winds\": [{\"wind\": {\"sounding\": "
                                "\"%TITLE%\\n BNA 140728/0000\\n%RAW%\\n 1000, x\\n%END%\\n\"}}]}");
    api_issues_init(&is);
    assert_int_equal(camp_parse(t2, strlen(t2), &c, &is), FA_ESPEC);
    int snd = 0;
    for (size_t i = 0; i < is.n; i++)
        snd |= strncmp(is.items[i].path, "members.winds[0].wind.sounding", 30) == 0;
    if (!snd) fail_msg("no issue at the sounding: %s: %s", is.n ? is.items[0].path : "",
                       is.n ? is.items[0].message : "");
    api_issues_free(&is);
    free(t2);

    /* not JSON: one issue naming the place */
    api_issues_init(&is);
    assert_int_equal(camp_parse("{\"base\": ", 9, &c, &is), FA_ESPEC);
    assert_true(is.n >= 1);
    api_issues_free(&is);
}

/* Member m = item x azimuths + azimuth; the member's reported spec, flown by the engine, gives
 * exactly the campaign's row (same doubles: the spec echo and the wind round-trip). */
static void member_flies_its_spec(void **st)
{
    (void)st;
    camp_campaign *c = parse_ok("rigid", "\"members\": {\"winds\": [{\"name\": \"w\", \"wind\": "
                                         DIRECTIONAL_WIND "}]}, \"azimuths\": [90, 120], "
                                         "\"outputs\": {\"worst\": 0, \"bootstrap\": 0}");
    assert_int_equal(camp_member_count(c), 2);
    camp_run_opts o;
    camp_run_opts_init(&o);
    camp_doc *d = NULL;
    fa_error err;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_OK);
    for (size_t m = 0; m < 2; m++) {
        char *spec = camp_member_spec_json(c, m);
        assert_non_null(spec);
        api_issues is;
        api_issues_init(&is);
        api_job *job = NULL;
        assert_int_equal(api_job_parse(spec, strlen(spec), &job, &is), FA_OK);
        fa_result *r = NULL;
        int rcf = fa_flight_run(api_job_spec(job), NULL, &r, &err);
        assert_true(rcf == FA_OK || rcf == FA_REACHED_END);
        assert_true(d->rows[m].azimuth == (m ? 120 : 90));
        assert_int_equal(r->n_planes, 2); /* the crosswind flies the yaw plane */
        for (size_t s = 0; s < d->n_st; s++) /* the resultant peak, bit for bit */
            assert_true(d->peak[m * d->n_st + s] == r->peaks_res[s].max);
        assert_true(d->rows[m].max_gimbal == r->max_gimbal_total.value);
        assert_true(d->rows[m].max_qalpha == fabs(r->max_q_alpha.value));
        /* headwind = speed cos(direction - azimuth): at 40000 ft, 180 cos(280 - az) */
        const fa_spec *sp = api_job_spec(job);
        assert_close(sp->wind.y[2], 180 * cos((280.0 - (m ? 120 : 90)) * FA_DEG), 1e-12);
        assert_close(sp->crosswind.y[2], 180 * sin((280.0 - (m ? 120 : 90)) * FA_DEG), 1e-12);
        fa_result_free(&r);
        api_job_free(&job);
        free(spec);
    }
    camp_doc_free(&d);
    camp_free(&c);
}

/* A synthetic item's wind depends on the campaign seed, its source's seed and its index in the
 * source -- not on other sources before it, nor on the azimuth. */
static void seeds_by_source(void **st)
{
    (void)st;
    camp_campaign *a = parse_ok("rigid", "\"seed\": 11, \"members\": {\"synthetic\": "
                                         "{\"count\": 3, \"seed\": 5}}");
    camp_campaign *b = parse_ok("rigid", "\"seed\": 11, \"azimuths\": [0, 45], \"members\": "
                                         "[{\"winds\": [{\"wind\": " DIRECTIONAL_WIND "}]}, "
                                         "{\"synthetic\": {\"count\": 3, \"seed\": 5}}]");
    camp_campaign *c = parse_ok("rigid", "\"seed\": 12, \"members\": {\"synthetic\": "
                                         "{\"count\": 3, \"seed\": 5}}");
    camp_wind wa, wb, wc;
    camp_item_info ia, ib, ic;
    double az;
    assert_int_equal(camp_member_wind(a, 1, &wa, &ia, &az), FA_OK);
    assert_int_equal(camp_member_wind(b, (1 + 1) * 2 + 1, &wb, &ib, &az), FA_OK); /* item 2 */
    assert_true(az == 45);
    assert_int_equal(camp_member_wind(c, 1, &wc, &ic, &az), FA_OK);
    assert_true(ia.seed == ib.seed);
    assert_true(ia.seed != ic.seed);
    assert_string_equal(ib.source, "members[1].synthetic[1]");
    assert_string_equal(ib.name, "synthetic-1");
    assert_int_equal(wa.n, wb.n);
    assert_memory_equal(wa.u, wb.u, wa.n * sizeof *wa.u);
    assert_true(memcmp(wa.u, wc.u, wa.n * sizeof *wa.u) != 0);
    /* the base's headwind table is carried under the turbulence */
    assert_non_null(wa.head);
    camp_wind_release(&wa);
    camp_wind_release(&wb);
    camp_wind_release(&wc);
    camp_free(&a);
    camp_free(&b);
    camp_free(&c);
}

/* A synthetic member on a calm base is the wind library's turbulence for the member's seed,
 * on 0..30 km every 30 m, converted to the spec's units (US: ft, ft/s). */
static void synthetic_is_wind_library_turbulence(void **st)
{
    (void)st;
    char *base = api_example_spec("rigid");
    cJSON *root = cJSON_Parse(base);
    cJSON_DeleteItemFromObjectCaseSensitive(root, "wind");
    char *b2 = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    size_t n = strlen(b2) + 200;
    char *t = malloc(n);
    snprintf(t, n, "{\"base\": %s, \"seed\": 4, \"members\": {\"synthetic\": {\"count\": 2, "
                   "\"sigma\": 10, \"model\": \"von_karman\"}}}", b2);
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    assert_int_equal(camp_parse(t, strlen(t), &c, &is), FA_OK);
    camp_wind w;
    camp_item_info info;
    double az;
    assert_int_equal(camp_member_wind(c, 1, &w, &info, &az), FA_OK);
    wind_turb_params p;
    wind_turb_init(&p);
    p.model = WIND_TURB_VON_KARMAN;
    p.sigma = 10 * FA_FT;
    p.bottom = 0;
    p.top = 30000;
    p.step = 30;
    p.seed = info.seed;
    wind_profile *prof = NULL;
    wind_error e;
    assert_int_equal(wind_turbulence(&p, &prof, &e), WIND_OK);
    assert_int_equal(w.n, prof->n);
    for (size_t i = 0; i < w.n; i++) {
        assert_true(w.alt[i] == prof->alt[i] * (1 / FA_FT));
        if (w.u[i] != prof->u[i] * (1 / FA_FT)) fail_msg("level %zu: %.17g vs %.17g", i, w.u[i], prof->u[i] * (1 / FA_FT));
        assert_true(w.v[i] == prof->v[i] * (1 / FA_FT));
    }
    assert_true(info.seed == camp_seed_mix(camp_seed_mix(4, 0), 1));
    wind_profile_free(&prof);
    camp_wind_release(&w);
    camp_free(&c);
    api_issues_free(&is);
    free(t);
    free(b2);
    free(base);
}

/* The text before "timing" (the only part that may differ). */
static char *reproducible(const camp_doc *d)
{
    char *j = camp_doc_json(d);
    assert_non_null(j);
    char *t = strstr(j, ",\"timing\":");
    assert_non_null(t);
    *t = 0;
    /* the kept flights carry their own wall time: each value becomes 0 */
    char *o = j;
    for (const char *q = j; *q;) {
        if (strncmp(q, "\"wall_seconds\":", 15) == 0) {
            memmove(o, q, 15);
            o += 15;
            *o++ = '0';
            q += 15;
            while (*q && *q != ',' && *q != '}') q++;
        } else {
            *o++ = *q++;
        }
    }
    *o = 0;
    return j;
}

/* 1 thread, 3 threads, 3 shards merged: the same document; it reads back to the same bytes. */
static void threads_and_shards(void **st)
{
    (void)st;
    camp_campaign *c = parse_ok(
        "rigid", "\"name\": \"t\", \"seed\": 3, \"azimuths\": [80, 100], \"members\": "
                 "[{\"synthetic\": {\"count\": 3}}, {\"pairs\": [{\"first\": " DIRECTIONAL_WIND
                 ", \"second\": " DIRECTIONAL_WIND "}]}], "
                 "\"outputs\": {\"worst\": 2, \"flights\": [3], \"bootstrap\": 200}");
    assert_int_equal(camp_member_count(c), 10);
    camp_run_opts o;
    camp_run_opts_init(&o);
    fa_error err;
    camp_doc *d1 = NULL, *d3 = NULL, *sh[3] = {NULL, NULL, NULL}, *m = NULL;
    assert_int_equal(camp_run(c, &o, &d1, &err), FA_OK);
    o.threads = 3;
    assert_int_equal(camp_run(c, &o, &d3, &err), FA_OK);
    o.threads = 2;
    o.shard_count = 3;
    for (unsigned k = 0; k < 3; k++) {
        o.shard_index = k;
        assert_int_equal(camp_run(c, &o, &sh[k], &err), FA_OK);
    }
    api_issues is;
    api_issues_init(&is);
    /* shards through their text, as the CLI merges them */
    camp_doc *rd[3];
    for (int k = 0; k < 3; k++) {
        char *j = camp_doc_json(sh[k]);
        assert_int_equal(camp_doc_parse(j, strlen(j), &rd[k], &is), FA_OK);
        free(j);
    }
    const camp_doc *order[3] = {rd[2], rd[0], rd[1]};
    assert_int_equal(camp_merge(order, 3, &m, &is), FA_OK);
    char *a = reproducible(d1), *b = reproducible(d3), *cm = reproducible(m);
    assert_string_equal(a, b);
    assert_string_equal(a, cm);
    assert_non_null(strstr(a, "\"statistics\":"));
    char *s0 = reproducible(sh[0]);
    assert_null(strstr(s0, "\"statistics\":")); /* a shard alone has none */
    free(s0);
    /* the flights kept: the 2 worst and member 3 */
    assert_true(d1->n_flights >= 2 && d1->n_flights <= 3);
    int has3 = 0;
    for (size_t i = 0; i < d1->n_flights; i++) has3 |= d1->flights[i].index == 3;
    assert_true(has3);
    /* pairs: the two profiles are the same wind, so every load change is exactly 0 */
    assert_non_null(strstr(a, "\"pairs\":{\"n\":2"));
    assert_non_null(strstr(a, "\"change\":{\"n\":2,\"mean\":0,\"sd\":0,"));
    /* round trip */
    char *full = camp_doc_json(d1);
    camp_doc *back = NULL;
    assert_int_equal(camp_doc_parse(full, strlen(full), &back, &is), FA_OK);
    char *again = camp_doc_json(back);
    assert_string_equal(full, again);

    /* merge refuses a missing shard and a repeated one, naming them */
    const camp_doc *two[2] = {rd[0], rd[1]};
    camp_doc *bad = NULL;
    assert_int_equal(camp_merge(two, 2, &bad, &is), FA_ESPEC);
    assert_true(has_issue(&is, "", "2 shard(s) given, the campaign was run in 3"));
    const camp_doc *rep[3] = {rd[0], rd[1], rd[1]};
    assert_int_equal(camp_merge(rep, 3, &bad, &is), FA_ESPEC);
    assert_true(has_issue(&is, "shards[2]", "given twice"));
    api_issues_free(&is);
    free(full);
    free(again);
    free(a);
    free(b);
    free(cm);
    camp_doc_free(&back);
    for (int k = 0; k < 3; k++) {
        camp_doc_free(&sh[k]);
        camp_doc_free(&rd[k]);
    }
    camp_doc_free(&m);
    camp_doc_free(&d1);
    camp_doc_free(&d3);
    camp_free(&c);
}

/* Failed flights are rows, not errors: availability 0 of n, no loads statistics. */
static void failed_members(void **st)
{
    (void)st;
    char *base = api_example_spec("rigid");
    cJSON *root = cJSON_Parse(base);
    assert_non_null(root);
    cJSON *integ = cJSON_GetObjectItemCaseSensitive(root, "integration");
    assert_non_null(integ);
    cJSON_AddNumberToObject(integ, "max_steps", 50);
    char *b2 = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    size_t n = strlen(b2) + 200;
    char *t = malloc(n);
    snprintf(t, n, "{\"base\": %s, \"members\": {\"synthetic\": {\"count\": 3}}}", b2);
    free(b2);
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    assert_int_equal(camp_parse(t, strlen(t), &c, &is), FA_OK);
    camp_run_opts o;
    camp_run_opts_init(&o);
    o.threads = 2;
    camp_doc *d = NULL;
    fa_error err;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_OK);
    for (size_t r = 0; r < 3; r++) {
        assert_int_equal(d->rows[r].status, FA_EMAX_STEPS);
        assert_false(d->rows[r].go);
        assert_non_null(d->rows[r].reason);
    }
    assert_int_equal(d->n_flights, 0); /* failed flights are not ranked among the worst */
    char *j = camp_doc_json(d);
    assert_non_null(strstr(j, "\"availability\":{\"go\":0,\"n\":3,\"p\":0,\"wilson95\":[0,"));
    assert_non_null(strstr(j, "\"failed_members\":[0,1,2]"));
    assert_non_null(strstr(j, "\"peak_moment\":{\"n\":0}"));
    free(j);
    camp_doc_free(&d);
    camp_free(&c);
    api_issues_free(&is);
    free(t);
    free(base);
}

/* Options are checked and named; a raised cancel flag stops the run without a document. */
static void run_options_and_cancel(void **st)
{
    (void)st;
    camp_campaign *c = parse_ok("rigid", "\"members\": {\"synthetic\": {\"count\": 4}}");
    camp_run_opts o;
    camp_run_opts_init(&o);
    camp_doc *d = NULL;
    fa_error err;
    memset(&err, 0, sizeof err);
    o.threads = 0;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_EINVAL);
    assert_string_equal(err.path, "threads");
    o.threads = 1;
    o.shard_index = 3;
    o.shard_count = 3;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_EINVAL);
    assert_string_equal(err.path, "shard");
    assert_null(d);
    o.shard_index = 0;
    o.shard_count = 1;
    atomic_int stop;
    atomic_init(&stop, 1);
    o.cancel = &stop;
    o.threads = 2;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_CANCELLED);
    assert_null(d);
    /* a shard beyond the members flies nothing and is still a document */
    o.cancel = NULL;
    o.shard_index = 5;
    o.shard_count = 6;
    assert_int_equal(camp_run(c, &o, &d, &err), FA_OK);
    assert_int_equal(camp_doc_rows(d), 0);
    assert_int_equal(camp_doc_members(d), 4);
    camp_doc_free(&d);
    camp_free(&c);
}

/* Members reported one by one (camp_run_opts.member_done), the daemon's way to keep them. */
typedef struct {
    char *doc[16];
    size_t calls;
} pieces;

static int keep_piece(size_t index, const char *doc, size_t len, void *ud)
{
    pieces *p = ud;
    assert_true(index < 16);
    assert_int_equal(strlen(doc), len);
    assert_null(p->doc[index]); /* each member once */
    p->doc[index] = strdup(doc);
    p->calls++;
    return 0;
}

static camp_doc *assemble(pieces *p, size_t n)
{
    api_issues is;
    api_issues_init(&is);
    camp_doc *docs[16], *out = NULL;
    for (size_t i = 0; i < n; i++)
        assert_int_equal(camp_doc_parse(p->doc[i], strlen(p->doc[i]), &docs[i], &is), FA_OK);
    assert_int_equal(camp_assemble((const camp_doc *const *)docs, n, &out, &is), FA_OK);
    for (size_t i = 0; i < n; i++) camp_doc_free(&docs[i]);
    api_issues_free(&is);
    return out;
}

/* One-member documents assembled equal the one-process document; a run that skips the members
 * already held (a restart) flies only the others, and the assembly is again the same. */
static void members_one_by_one(void **st)
{
    (void)st;
    camp_campaign *c = parse_ok(
        "rigid", "\"name\": \"r\", \"seed\": 5, \"azimuths\": [80, 100], \"members\": "
                 "{\"synthetic\": {\"count\": 4}}, "
                 "\"outputs\": {\"worst\": 2, \"flights\": [6], \"bootstrap\": 100}");
    size_t n = camp_member_count(c);
    assert_int_equal(n, 8);
    camp_run_opts o;
    camp_run_opts_init(&o);
    fa_error err;
    camp_doc *whole = NULL, *run = NULL;
    assert_int_equal(camp_run(c, &o, &whole, &err), FA_OK);
    pieces all = {{0}, 0};
    o.threads = 3;
    o.member_done = keep_piece;
    o.member_ud = &all;
    assert_int_equal(camp_run(c, &o, &run, &err), FA_OK);
    assert_int_equal(all.calls, n);
    camp_doc_free(&run);
    camp_doc *a = assemble(&all, n);
    char *ref = reproducible(whole), *got = reproducible(a);
    assert_string_equal(ref, got);
    free(got);
    camp_doc_free(&a);
    /* resume: members 0, 3 and 5 held; the others flown and reported */
    unsigned char skip[8] = {1, 0, 0, 1, 0, 1, 0, 0};
    pieces rest = {{0}, 0};
    rest.doc[0] = strdup(all.doc[0]);
    rest.doc[3] = strdup(all.doc[3]);
    rest.doc[5] = strdup(all.doc[5]);
    o.skip = skip;
    o.member_ud = &rest;
    assert_int_equal(camp_run(c, &o, &run, &err), FA_OK);
    assert_int_equal(rest.calls, 5);        /* only the members not held flew */
    assert_int_equal(camp_doc_rows(run), 5);
    camp_doc_free(&run);
    a = assemble(&rest, n);
    got = reproducible(a);
    assert_string_equal(ref, got);
    free(got);
    camp_doc_free(&a);
    /* a member missing is refused by name */
    api_issues is;
    api_issues_init(&is);
    camp_doc *docs[7], *bad = NULL;
    for (size_t i = 0; i < 7; i++)
        assert_int_equal(camp_doc_parse(all.doc[i], strlen(all.doc[i]), &docs[i], &is), FA_OK);
    assert_int_equal(camp_assemble((const camp_doc *const *)docs, 7, &bad, &is), FA_ESPEC);
    assert_true(has_issue(&is, "", "hold 7 members, the campaign has 8"));
    for (size_t i = 0; i < 7; i++) camp_doc_free(&docs[i]);
    api_issues_free(&is);
    for (size_t i = 0; i < n; i++) {
        free(all.doc[i]);
        free(rest.doc[i]);
    }
    free(ref);
    camp_doc_free(&whole);
    camp_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(validation_paths),
        cmocka_unit_test(member_flies_its_spec),
        cmocka_unit_test(seeds_by_source),
        cmocka_unit_test(synthetic_is_wind_library_turbulence),
        cmocka_unit_test(threads_and_shards),
        cmocka_unit_test(failed_members),
        cmocka_unit_test(run_options_and_cancel),
        cmocka_unit_test(members_one_by_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
