/* Engine benchmark (figures, not assertions): flies the built-in example, rigid (issue 2)
 * and flexible (issue 3), per integrator, and prints wall time per flight, steps, RHS
 * evaluations, ns per RHS evaluation (measured by itself on a mid-flight state), the
 * eigen-solve time per table time, and a work-precision table against a 1e-11 reference.
 * Per flight: the median wall time and the least CPU time of the repetitions (the steadier
 * figure on a loaded machine); for both planes, what a campaign saves by flying one prepared
 * vehicle (fa_vehicle) instead of rebuilding the model per flight.
 *   build/bench/engine_bench [--quick]                                                    */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "api/api.h"
#include "engine/flexascent.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of this process: what a flight costs with other processes on the cores (a
 * loaded machine stretches the wall clock, much less this). */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct {
    double qmax, h_end, mb[2], wall, cpu;
    fa_ode_stats st;
} outcome;

static int fly(const fa_spec *s, outcome *o)
{
    fa_result *r = NULL;
    fa_error err;
    double t0 = now(), c0 = cpu_now();
    int rc = fa_flight_run(s, NULL, &r, &err);
    o->wall = now() - t0;
    o->cpu = cpu_now() - c0;
    if (rc != FA_REACHED_END) {
        fprintf(stderr, "flight failed: %d %s %s\n", rc, err.message, r ? r->reason : "");
        fa_result_free(&r);
        return -1;
    }
    o->qmax = r->max_q.value;
    o->h_end = r->hist[FA_H_ALTITUDE][r->n_out - 1];
    for (size_t i = 0; i < 2 && i < r->n_stations; i++)
        o->mb[i] = fmax(fabs(r->peaks[i].max), fabs(r->peaks[i].min));
    o->st = r->stats;
    fa_result_free(&r);
    return 0;
}

/* ns per RHS evaluation on the state of the flight at t_mid, table time moving (no cache
 * hits: the worst case), and with the stage-time cache hit (same t). */
static void rhs_cost(const fa_spec *s, double t_mid, double *ns_moving, double *ns_same)
{
    fa_spec sp = *s;
    sp.t_final = t_mid;
    sp.compare_rigid = 0;
    fa_system *sys = NULL;
    fa_error err;
    if (fa_system_create(&sp, NULL, &sys, &err)) return;
    const fa_ode_system *ode = fa_system_ode(sys);
    const fa_layout *lay = fa_system_layout(sys);
    double y[64] = {0}, dy[64];
    y[FA_Y_H] = 36000;
    y[FA_Y_VX] = 1600;
    y[FA_Y_VY] = -50;
    y[FA_Y_THETA] = 0.95;
    for (size_t i = 0; i < lay->n_modes; i++) y[lay->q + i] = 0.05 / (double)(i + 1);
    int n = 200000;
    double t0 = now();
    for (int k = 0; k < n; k++) ode->rhs(t_mid + 1e-6 * k, y, dy, ode->params);
    *ns_moving = (now() - t0) / n * 1e9;
    t0 = now();
    for (int k = 0; k < n; k++) ode->rhs(t_mid, y, dy, ode->params);
    *ns_same = (now() - t0) / n * 1e9;
    fa_system_free(&sys);
}

static void eigen_cost(const fa_spec *s)
{
    fa_spec sp = *s;
    sp.compare_rigid = 0;
    sp.pitch_kind = FA_PITCH_TABLE; /* model only: skip the pitch reference */
    static double zx[1] = {0}, zy[1] = {1.5};
    sp.pitch_table = (fa_table){1, zx, zy};
    /* every table time (a flight computes only those it reaches): the longest flight a spec
       may ask for, with output samples few enough for FA_MAX_SAMPLES (the spec is checked) */
    sp.t_final = FA_MAX_T_FINAL;
    sp.output_interval = FA_MAX_T_FINAL / 1000;
    fa_system *sys = NULL;
    fa_error err;
    sp.n_modes = 0;
    if (fa_system_create(&sp, NULL, &sys, &err)) {
        fprintf(stderr, "model build failed: %s: %s\n", err.path, err.message);
        return;
    }
    fa_system_free(&sys);
    double t0 = cpu_now();
    for (int k = 0; k < 20; k++) {
        fa_system_create(&sp, NULL, &sys, &err);
        fa_system_free(&sys);
    }
    double rigid = (cpu_now() - t0) / 20;
    sp.n_modes = s->n_modes;
    t0 = cpu_now();
    for (int k = 0; k < 20; k++) {
        fa_system_create(&sp, NULL, &sys, &err);
        fa_system_free(&sys);
    }
    double flex = (cpu_now() - t0) / 20;
    printf("  model build (CPU): %.2f ms rigid, %.2f ms with %zu modes at %zu table times -> "
           "eigen-solve %.3f ms per table time\n",
           rigid * 1e3, flex * 1e3, s->n_modes, s->n_table_times,
           (flex - rigid) / (double)s->n_table_times * 1e3);
}

static void bench_case(const char *title, const fa_spec *base, double t_final, int quick,
                       int precision)
{
    const char *methods[2] = {"rk4-richardson", "dopri5"};
    printf("\n== %s (to %.0f s, rtol 1e-6)\n", title, t_final);
    printf("  %-15s %10s %10s %8s %8s %10s %10s\n", "method", "ms/flight", "cpu ms min", "steps",
           "rejected", "rhs evals", "ns/rhs*");
    for (int mi = 0; mi < 2; mi++) {
        fa_spec s = *base;
        s.method = methods[mi];
        s.t_final = t_final;
        s.ode.rtol = 1e-6;
        s.compare_rigid = 0;
        int reps = quick ? 3 : 9;
        double w[16], cpu = INFINITY;
        outcome o;
        for (int k = 0; k < reps; k++) {
            if (fly(&s, &o)) return;
            w[k] = o.wall;
            cpu = fmin(cpu, o.cpu);
        }
        qsort(w, (size_t)reps, sizeof *w, cmp);
        printf("  %-15s %10.2f %10.2f %8lu %8lu %10lu %10.0f\n", methods[mi], w[reps / 2] * 1e3,
               cpu * 1e3, o.st.steps, o.st.rejected_steps, o.st.rhs_evaluations,
               w[reps / 2] / (double)o.st.rhs_evaluations * 1e9);
    }
    double nm = NAN, nsame = NAN;
    rhs_cost(base, 60.0, &nm, &nsame);
    printf("  RHS alone: %.0f ns per evaluation (table time moving), %.0f ns (same stage "
           "time, cached factor)\n  (* ns/rhs above = whole flight / evaluations: includes "
           "model build, output sampling, loads)\n",
           nm, nsame);
    if (base->n_modes && precision) eigen_cost(base);
    if (!precision) return;

    /* work-precision against a 1e-11 reference (rk4-richardson) */
    fa_spec ref = *base;
    ref.t_final = t_final;
    ref.ode.rtol = 1e-11;
    ref.ode.atol = 1e-13;
    ref.ode.dt_max = 0.01;
    ref.compare_rigid = 0;
    outcome R;
    if (fly(&ref, &R)) return;
    int nmb = base->n_stations >= 2 && base->n_modes ? 2 : 0;
    printf("  work-precision (relative error vs rtol 1e-11 reference):\n");
    printf("  %-15s %7s %8s %10s %10s%s\n", "method", "rtol", "rhs", "peak q", "final h",
           nmb ? "     Mb(st1)    Mb(st2)" : "");
    for (int mi = 0; mi < 2; mi++) {
        for (int e = 3; e <= 9; e += quick ? 3 : 1) {
            fa_spec s = *base;
            s.method = methods[mi];
            s.t_final = t_final;
            s.ode.rtol = pow(10, -e);
            s.ode.atol = 1e-2 * s.ode.rtol;
            s.compare_rigid = 0;
            outcome o;
            if (fly(&s, &o)) continue;
            printf("  %-15s %7.0e %8lu %10.2e %10.2e", methods[mi], s.ode.rtol,
                   o.st.rhs_evaluations, fabs(o.qmax - R.qmax) / R.qmax,
                   fabs(o.h_end - R.h_end) / R.h_end);
            for (int i = 0; i < nmb; i++) printf(" %10.2e", fabs(o.mb[i] - R.mb[i]) / R.mb[i]);
            printf("\n");
        }
    }
}

/* A campaign's saving: the same flight (dopri5) by fa_flight_run, which builds the model
 * each time, and through one prepared vehicle (fa_vehicle_fly), which does not; the medians
 * of reps CPU times and the vehicle's own build time. */
static void vehicle_cost(const fa_spec *base, int quick)
{
    fa_spec s = *base;
    s.method = "dopri5";
    s.compare_rigid = 0;
    fa_spec vs = s;
    vs.wind = vs.crosswind = (fa_table){0, NULL, NULL};
    int reps = quick ? 3 : 7;
    double full[16], shared[16], build[16];
    fa_error err;
    for (int k = 0; k < reps; k++) {
        fa_result *r = NULL;
        double c0 = cpu_now();
        int rc = fa_flight_run(&s, NULL, &r, &err);
        full[k] = cpu_now() - c0;
        fa_result_free(&r);
        fa_vehicle *v = NULL;
        c0 = cpu_now();
        if (rc != FA_REACHED_END || fa_vehicle_create(&vs, NULL, &v, &err)) return;
        build[k] = cpu_now() - c0;
        c0 = cpu_now();
        rc = fa_vehicle_fly(v, &s.wind, &s.crosswind, NULL, &r, &err);
        shared[k] = cpu_now() - c0;
        fa_result_free(&r);
        fa_vehicle_free(&v);
        if (rc != FA_REACHED_END) return;
    }
    qsort(full, (size_t)reps, sizeof *full, cmp);
    qsort(shared, (size_t)reps, sizeof *shared, cmp);
    qsort(build, (size_t)reps, sizeof *build, cmp);
    printf("  prepared vehicle (dopri5, CPU medians of %d): fa_flight_run %.1f ms; through a "
           "vehicle built once %.1f ms per flight (%.0f %% less), the vehicle itself %.1f ms\n",
           reps, full[reps / 2] * 1e3, shared[reps / 2] * 1e3,
           (1 - shared[reps / 2] / full[reps / 2]) * 100, build[reps / 2] * 1e3);
}

/* The example's spec with its wind turned 30 deg off the flight azimuth (speed = |headwind|,
 * direction 30 or 210 deg): a crosswind of half the wind, so both planes fly. */
static char *crosswind_example(void)
{
    char *txt = api_example_spec("paper");
    cJSON *t = cJSON_Parse(txt);
    free(txt);
    if (!t) return NULL;
    cJSON *w = cJSON_GetObjectItem(t, "wind");
    cJSON *alt = cJSON_GetObjectItem(w, "altitude"), *hw = cJSON_GetObjectItem(w, "headwind");
    int n = cJSON_GetArraySize(hw);
    double *sp = malloc((size_t)n * sizeof *sp), *dir = malloc((size_t)n * sizeof *dir);
    for (int i = 0; i < n && sp && dir; i++) {
        double v = cJSON_GetArrayItem(hw, i)->valuedouble;
        sp[i] = fabs(v);
        dir[i] = v >= 0 ? 30 : 210;
    }
    cJSON *nw = cJSON_CreateObject();
    cJSON_AddItemToObject(nw, "altitude", cJSON_Duplicate(alt, 1));
    cJSON_AddItemToObject(nw, "speed", cJSON_CreateDoubleArray(sp, n));
    cJSON_AddItemToObject(nw, "direction", cJSON_CreateDoubleArray(dir, n));
    cJSON_AddNumberToObject(nw, "flight_azimuth", 0);
    cJSON_ReplaceItemInObject(t, "wind", nw);
    free(sp);
    free(dir);
    char *out = cJSON_PrintUnformatted(t);
    cJSON_Delete(t);
    return out;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    const char *titles[4] = {"rigid example (issue 2)",
                             "flexible example: 3 modes, 2 slosh, loads at 2 stations + "
                             "envelope (issue 3)",
                             "flexible example, wind 30 deg off the azimuth: both planes "
                             "(issue 12)",
                             "the same, pitch_only (the pitch plane alone)"};
    double tf[4] = {90, 90, 90, 90};
    for (int c = 0; c < 4; c++) {
        char *txt = c < 2 ? api_example_spec(c ? "paper" : "rigid") : crosswind_example();
        api_issues is;
        api_issues_init(&is);
        api_job *job = NULL;
        if (!txt || api_job_parse(txt, strlen(txt), &job, &is)) {
            fprintf(stderr, "example does not parse\n");
            return 1;
        }
        free(txt);
        fa_spec s = *api_job_spec(job);
        if (c == 3) s.pitch_only = 1;
        bench_case(titles[c], &s, tf[c], quick, c < 2);
        if (c == 2) vehicle_cost(&s, quick);
        api_job_free(&job);
        api_issues_free(&is);
    }
    return 0;
}
