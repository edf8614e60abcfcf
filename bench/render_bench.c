/* Render benchmark: flies the built-in example, then times
 *   - cold: a new thread creates its render context and renders one 1200x800 figure;
 *   - warm: each figure rendered again with a warm context (median of repeated renders).
 * Prints figures, no assertions.  Goals: warm < 50 ms, cold < 300 ms. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/api.h"
#include "render/render.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

typedef struct {
    const fa_result *r;
    const char *fig;
    double create_ms, first_ms;
    size_t bytes;
    int rc;
} cold_job;

static void *cold_main(void *arg)
{
    cold_job *j = arg;
    fa_error e = {0};
    render_ctx *ctx = NULL;
    double t0 = now();
    j->rc = render_ctx_create(&ctx, &e);
    double t1 = now();
    if (j->rc == FA_OK) {
        render_params p;
        render_params_init(&p);
        unsigned char *png = NULL;
        j->rc = render_figure_png(ctx, j->r, j->fig, &p, &png, &j->bytes, &e);
        free(png);
    }
    double t2 = now();
    j->create_ms = 1e3 * (t1 - t0);
    j->first_ms = 1e3 * (t2 - t1);
    if (j->rc != FA_OK) fprintf(stderr, "cold %s: %s: %s\n", j->fig, e.path, e.message);
    render_ctx_free(&ctx);
    return NULL;
}

int main(void)
{
    render_global_init();
    char *spec = api_example_spec(NULL);
    api_issues is;
    api_issues_init(&is);
    api_job *job = NULL;
    if (!spec || api_job_parse(spec, strlen(spec), &job, &is) != FA_OK) {
        fprintf(stderr, "render_bench: the example spec does not parse\n");
        return 1;
    }
    fa_result *r = NULL;
    fa_error e = {0};
    int rc = fa_flight_run(api_job_spec(job), NULL, &r, &e);
    if (!r || rc < 0) {
        fprintf(stderr, "render_bench: the example does not fly: %s\n", r ? r->reason : e.message);
        return 1;
    }
    printf("render_bench: example flown, %zu samples, %zu modes, %zu slosh, %zu stations\n",
           r->n_out, r->n_modes, r->n_slosh, r->n_stations);
    const char *lp = getenv("LP_NUM_THREADS");
    printf("LP_NUM_THREADS=%s (render caps it to 1 when unset)\n", lp ? lp : "(unset)");

    /* cold: first render in a brand-new thread (context creation + shader compile + glyphs) */
    for (int i = 0; i < 3; i++) {
        const char *figs[3] = {"trajectory", "deformed", "bending"};
        cold_job j = {r, figs[i], 0, 0, 0, 0};
        pthread_t th;
        double t0 = now();
        pthread_create(&th, NULL, cold_main, &j);
        pthread_join(th, NULL);
        double tot = 1e3 * (now() - t0);
        printf("cold  %-17s 1200x800: %7.1f ms total (context %5.1f ms, first render %6.1f ms)%s\n",
               figs[i], tot, j.create_ms, j.first_ms, j.rc ? "  FAILED" : "");
    }

    /* warm */
    render_ctx *ctx = NULL;
    if (render_ctx_create(&ctx, &e) != FA_OK) {
        fprintf(stderr, "render_bench: %s\n", e.message);
        return 1;
    }
    render_params p;
    render_params_init(&p);
    enum { REPS = 15 };
    double worst = 0;
    for (int i = 0; render_figure_names[i]; i++) {
        double t[REPS];
        size_t bytes = 0;
        unsigned char *png = NULL;
        render_figure_png(ctx, r, render_figure_names[i], &p, &png, &bytes, &e); /* warm-up */
        free(png);
        for (int k = 0; k < REPS; k++) {
            png = NULL;
            double t0 = now();
            render_figure_png(ctx, r, render_figure_names[i], &p, &png, &bytes, &e);
            t[k] = 1e3 * (now() - t0);
            free(png);
        }
        qsort(t, REPS, sizeof t[0], cmp);
        if (t[REPS / 2] > worst) worst = t[REPS / 2];
        printf("warm  %-17s 1200x800: median %6.1f ms  min %6.1f  max %6.1f  (%zu B PNG)\n",
               render_figure_names[i], t[REPS / 2], t[0], t[REPS - 1], bytes);
    }
    printf("warm worst median %.1f ms (goal < 50 ms)\n", worst);
    render_ctx_free(&ctx);
    fa_result_free(&r);
    api_job_free(&job);
    api_issues_free(&is);
    free(spec);
    return 0;
}
