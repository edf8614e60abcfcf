/* The engine's rules on a spec, each written once: every range and cross-field rule of every
 * member (geometry, masses, tanks, slosh, structure, given modes, propulsion, aerodynamics,
 * control, trajectory, wind, integration, outputs), each problem reported with its fa_spec
 * member and index ("tanks[2].radius", "stiffness.y[4]", "modes_given.damping[1][0]") and the
 * value as the spec holds it: in the spec's own units, which are the user's (the api converts
 * nothing but degrees, and the angles here are quoted back in degrees). */
#include "flexascent.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

typedef struct {
    fa_problem_fn fn;
    void *ud;
    int n;
    double length; /* NaN until the length is valid: station rules then check >= 0 only */
} chk;

typedef struct {
    char s[96];
} fname;

static fname fld(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static fname fld(const char *fmt, ...)
{
    fname f;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f.s, sizeof f.s, fmt, ap);
    va_end(ap);
    return f;
}

/* ---- one number ----------------------------------------------------------------------- */
typedef enum { ANY, POS, NONNEG, FRAC, DAMP, STATION } rule;

static int ok_rule(const chk *c, rule r, double v)
{
    if (!isfinite(v)) return 0;
    switch (r) {
    case POS: return v > 0;
    case NONNEG: return v >= 0;
    case FRAC: return v >= 0 && v <= 1;
    case DAMP: return v >= 0 && v < 1;
    case STATION: return v >= 0 && (isnan(c->length) || v <= c->length);
    default: return 1;
    }
}

static void say_rule(chk *c, const char *field, rule r, double v)
{
    if (!isfinite(v)) fa_problem(c->fn, c->ud, &c->n, field, "must be finite, got %g", v);
    else if (r == POS) fa_problem(c->fn, c->ud, &c->n, field, "must be > 0, got %g", v);
    else if (r == NONNEG) fa_problem(c->fn, c->ud, &c->n, field, "must be >= 0, got %g", v);
    else if (r == FRAC) fa_problem(c->fn, c->ud, &c->n, field, "must be in [0, 1], got %g", v);
    else if (r == DAMP) fa_problem(c->fn, c->ud, &c->n, field, "must be in [0, 1), got %g", v);
    else if (isnan(c->length))
        fa_problem(c->fn, c->ud, &c->n, field, "must be on the vehicle (station >= 0), got %g", v);
    else
        fa_problem(c->fn, c->ud, &c->n, field,
                   "must be on the vehicle (0 <= station <= %g), got %g", c->length, v);
}

/* v under rule r; 1 when it holds (else the problem is reported). */
static int num(chk *c, const char *field, rule r, double v)
{
    if (ok_rule(c, r, v)) return 1;
    say_rule(c, field, r, v);
    return 0;
}

/* ---- arrays and tables ---------------------------------------------------------------- */
/* n values v[i * stride] named "<name>[i]" (or "<name>[row][i]" when row >= 0): each under r,
 * strictly increasing when incr.  At most FA_ARRAY_PROBLEMS are listed, then a count. */
static int array(chk *c, const char *name, long row, const double *v, size_t n, size_t stride,
                 rule r, int incr)
{
    size_t bad = 0;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * stride];
        int ok = ok_rule(c, r, x);
        int inc = !incr || i == 0 || !isfinite(v[(i - 1) * stride]) || x > v[(i - 1) * stride];
        if (ok && inc) continue;
        if (bad++ >= FA_ARRAY_PROBLEMS) continue;
        fname f = row >= 0 ? fld("%s[%ld][%zu]", name, row, i) : fld("%s[%zu]", name, i);
        if (!ok) say_rule(c, f.s, r, x);
        else
            fa_problem(c->fn, c->ud, &c->n, f.s,
                       "must be strictly increasing: %g follows %g at index %zu", x,
                       v[(i - 1) * stride], i - 1);
    }
    if (bad > FA_ARRAY_PROBLEMS)
        fa_problem(c->fn, c->ud, &c->n, name, "%zu more problems in this array are not listed",
                   bad - FA_ARRAY_PROBLEMS);
    return bad == 0;
}

/* Table name (fields "<name>.x[i]", "<name>.y[i]"): x strictly increasing under rx, y under
 * ry; req: at least one point. */
static int table(chk *c, const char *name, const fa_table *t, int req, rule rx, rule ry)
{
    if (t->n == 0 || !t->x || !t->y) {
        if (req) fa_problem(c->fn, c->ud, &c->n, name, "required: a table of at least 1 point");
        return !req;
    }
    int ok = array(c, fld("%s.x", name).s, -1, t->x, t->n, 1, rx, 1);
    ok &= array(c, fld("%s.y", name).s, -1, t->y, t->n, 1, ry, 0);
    return ok;
}

static int count(chk *c, const char *field, size_t n, size_t hi)
{
    if (n <= hi) return 1;
    fa_problem(c->fn, c->ud, &c->n, field, "at most %zu entries, got %zu", hi, n);
    return 0;
}

/* ---- sections ------------------------------------------------------------------------- */
static void check_geometry(chk *c, const fa_spec *s)
{
    if (num(c, "length", POS, s->length)) c->length = s->length;
    num(c, "diameter", POS, s->diameter);
    if (!(s->ref_area >= 0 && isfinite(s->ref_area)))
        fa_problem(c->fn, c->ud, &c->n, "ref_area", "must be >= 0 (0: pi diameter^2 / 4), got %g",
                   s->ref_area);
    if (num(c, "nose_length", POS, s->nose_length) && !isnan(c->length) &&
        !(s->nose_length < c->length))
        fa_problem(c->fn, c->ud, &c->n, "nose_length", "must be < length (%g), got %g",
                   c->length, s->nose_length);
    if (s->n_table_times == 0 || !s->table_times) {
        fa_problem(c->fn, c->ud, &c->n, "table_times", "needs at least 1 time");
    } else {
        array(c, "table_times", -1, s->table_times, s->n_table_times, 1, NONNEG, 1);
        if (s->table_times[0] > 0)
            fa_problem(c->fn, c->ud, &c->n, "table_times[0]",
                       "must be 0 (the tables start at lift-off), got %g", s->table_times[0]);
    }
}

static void check_masses(chk *c, const fa_spec *s)
{
    if (s->n_segments == 0 || !s->segments)
        fa_problem(c->fn, c->ud, &c->n, "segments", "needs at least one mass segment");
    for (size_t i = 0; i < s->n_segments && s->segments; i++) {
        const fa_mass_segment *g = &s->segments[i];
        int ok0 = num(c, fld("segments[%zu].x0", i).s, STATION, g->x0);
        int ok1 = num(c, fld("segments[%zu].x1", i).s, STATION, g->x1);
        num(c, fld("segments[%zu].mass", i).s, NONNEG, g->mass);
        if (ok0 && ok1 && !(g->x1 > g->x0))
            fa_problem(c->fn, c->ud, &c->n, fld("segments[%zu].x1", i).s,
                       "must be > the segment's start (%g), got %g", g->x0, g->x1);
    }
    for (size_t i = 0; i < s->n_points && s->points; i++) {
        num(c, fld("points[%zu].x", i).s, STATION, s->points[i].x);
        num(c, fld("points[%zu].mass", i).s, POS, s->points[i].mass);
        num(c, fld("points[%zu].inertia", i).s, NONNEG, s->points[i].inertia);
    }
}

static void check_tanks(chk *c, const fa_spec *s)
{
    if (count(c, "tanks", s->n_tanks, FA_MAX_SLOSH) &&
        count(c, "slosh_given", s->n_slosh_given, FA_MAX_SLOSH)) {
        size_t ns = s->n_slosh_given;
        for (size_t i = 0; i < s->n_tanks && s->tanks; i++) ns += s->tanks[i].slosh ? 1 : 0;
        if (ns > FA_MAX_SLOSH)
            fa_problem(c->fn, c->ud, &c->n, "tanks",
                       "%zu slosh masses (sloshing tanks and given slosh masses), at most %d", ns,
                       FA_MAX_SLOSH);
    }
    double frac = 0;
    int frac_ok = 1;
    for (size_t i = 0; i < s->n_tanks && s->tanks; i++) {
        const fa_tank *k = &s->tanks[i];
        int ok = num(c, fld("tanks[%zu].x_bottom", i).s, STATION, k->x_bottom);
        ok &= num(c, fld("tanks[%zu].radius", i).s, POS, k->radius);
        ok &= num(c, fld("tanks[%zu].density", i).s, POS, k->density);
        ok &= num(c, fld("tanks[%zu].mass0", i).s, NONNEG, k->mass0);
        frac_ok &= num(c, fld("tanks[%zu].flow_fraction", i).s, FRAC, k->flow_fraction);
        num(c, fld("tanks[%zu].slosh_damping", i).s, DAMP, k->slosh_damping);
        frac += k->flow_fraction;
        double h = k->mass0 / (k->density * FA_PI * k->radius * k->radius);
        if (ok && !isnan(c->length) && k->x_bottom + h > c->length)
            fa_problem(c->fn, c->ud, &c->n, "tanks",
                       "tank %zu: liquid column (%g) from the bottom at %g runs past the nose "
                       "(length %g)", i, h, k->x_bottom, c->length);
    }
    if (frac_ok && frac > 1.0 + 1e-12) /* 1e-12: fractions such as 0.7 + 0.3 in binary */
        fa_problem(c->fn, c->ud, &c->n, "tanks",
                   "the tanks' flow_fraction values sum to %g, must be <= 1", frac);
    for (size_t i = 0; i < s->n_slosh_given && s->slosh_given; i++) {
        const fa_slosh_given *g = &s->slosh_given[i];
        table(c, fld("slosh_given[%zu].mass", i).s, &g->mass, 1, ANY, POS);
        /* the four tables share the time abscissa: its rule is reported once, with mass */
        const fa_table *t[3] = {&g->station, &g->frequency_hz, &g->damping};
        static const char *const nm[3] = {"station", "frequency_hz", "damping"};
        static const rule ry[3] = {STATION, POS, DAMP};
        for (int j = 0; j < 3; j++) {
            if (t[j]->n && t[j]->y)
                array(c, fld("slosh_given[%zu].%s.y", i, nm[j]).s, -1, t[j]->y, t[j]->n, 1,
                      ry[j], 0);
            else
                fa_problem(c->fn, c->ud, &c->n, fld("slosh_given[%zu].%s", i, nm[j]).s,
                           "required: a table of at least 1 point");
        }
    }
}

static void check_modes_given(chk *c, const fa_modes_given *g)
{
    size_t nm = g->n_modes, nt = g->n_times, ns = g->n_stations;
    if (nm < 1 || nm > FA_MAX_MODES) {
        fa_problem(c->fn, c->ud, &c->n, "modes_given.n_modes", "needs 1 to %d modes, got %zu",
                   FA_MAX_MODES, nm);
        return;
    }
    if (nt < 1 || !g->times) {
        fa_problem(c->fn, c->ud, &c->n, "modes_given.times", "needs at least 1 time");
        return;
    }
    if (ns < 2 || !g->stations) {
        fa_problem(c->fn, c->ud, &c->n, "modes_given.stations", "needs at least 2 stations");
        return;
    }
    array(c, "modes_given.times", -1, g->times, nt, 1, ANY, 1);
    array(c, "modes_given.stations", -1, g->stations, ns, 1, STATION, 1);
    static const char *const nm3[3] = {"modes_given.frequency_hz", "modes_given.damping",
                                       "modes_given.generalized_mass"};
    const double *v3[3] = {g->frequency_hz, g->damping, g->generalized_mass};
    static const rule r3[3] = {POS, DAMP, POS};
    for (int k = 0; k < 3; k++)
        for (size_t j = 0; j < nt && v3[k]; j++)
            array(c, nm3[k], (long)j, v3[k] + j * nm, nm, 1, r3[k], 0);
}

static void check_structure(chk *c, const fa_spec *s)
{
    if (s->stiffness.n) table(c, "stiffness", &s->stiffness, 1, STATION, POS);
    else if (s->n_modes > 0 && !s->modes_given)
        fa_problem(c->fn, c->ud, &c->n, "stiffness",
                   "required member missing (needed to compute %zu bending mode%s; or give "
                   "the modes, or 0 modes)", s->n_modes, s->n_modes == 1 ? "" : "s");
    if (s->n_elements < FA_MIN_ELEMENTS || s->n_elements > FA_MAX_ELEMENTS)
        fa_problem(c->fn, c->ud, &c->n, "n_elements", "must be in [%d, %d], got %zu",
                   FA_MIN_ELEMENTS, FA_MAX_ELEMENTS, s->n_elements);
    size_t hi = s->modes_given ? s->modes_given->n_modes : FA_MAX_MODES;
    if (s->n_modes > hi)
        fa_problem(c->fn, c->ud, &c->n, "n_modes", "must be in [0, %zu]%s, got %zu", hi,
                   s->modes_given ? " (the number of given modes)" : "", s->n_modes);
    num(c, "modal_damping", DAMP, s->modal_damping);
    if (s->modes_given) check_modes_given(c, s->modes_given);
}

static void check_propulsion(chk *c, const fa_spec *s)
{
    table(c, "thrust", &s->thrust, 1, ANY, NONNEG);
    num(c, "nozzle_exit_area", NONNEG, s->nozzle_exit_area);
    table(c, "mass_flow", &s->mass_flow, 1, ANY, NONNEG);
    if (!(s->burnout_time >= 0 && isfinite(s->burnout_time)))
        fa_problem(c->fn, c->ud, &c->n, "burnout_time",
                   "must be >= 0 (0: the end of the thrust table), got %g", s->burnout_time);
    num(c, "gimbal_station", STATION, s->gimbal_station);
    num(c, "gimbaled_fraction", FRAC, s->gimbaled_fraction);
    num(c, "engine_mass", NONNEG, s->engine_mass);
    num(c, "engine_cg_offset", ANY, s->engine_cg_offset);
    num(c, "engine_inertia", NONNEG, s->engine_inertia);
}

static void check_aero(chk *c, const fa_spec *s)
{
    table(c, "axial_coeff", &s->axial_coeff, 0, NONNEG, ANY);
    count(c, "aero", s->n_aero, FA_MAX_AERO);
    for (size_t i = 0; i < s->n_aero && s->aero; i++) {
        const fa_aero_component *k = &s->aero[i];
        if (k->kind == FA_AERO_NOSE_LINEAR) {
            /* x1 the tip, x0 = x1 - the component's length: the shoulder */
            if (num(c, fld("aero[%zu].x1", i).s, STATION, k->x1) &&
                num(c, fld("aero[%zu].x0", i).s, ANY, k->x0)) {
                if (!(k->x0 < k->x1))
                    fa_problem(c->fn, c->ud, &c->n, fld("aero[%zu].x0", i).s,
                               "nose length (tip - shoulder) must be > 0, got %g",
                               k->x1 - k->x0);
                else if (!(k->x0 >= 0))
                    fa_problem(c->fn, c->ud, &c->n, fld("aero[%zu].x0", i).s,
                               "nose length must be <= the tip station (%g), got %g", k->x1,
                               k->x1 - k->x0);
            }
        } else if (k->kind == FA_AERO_EXP_DECAY) {
            num(c, fld("aero[%zu].x1", i).s, STATION, k->x1);
            num(c, fld("aero[%zu].decay_length", i).s, POS, k->decay_length);
        } else {
            int ok = num(c, fld("aero[%zu].x0", i).s, STATION, k->x0);
            ok &= num(c, fld("aero[%zu].x1", i).s, STATION, k->x1);
            if (ok && !(k->x1 > k->x0))
                fa_problem(c->fn, c->ud, &c->n, fld("aero[%zu].x1", i).s,
                           "must be > the band's start (%g), got %g", k->x0, k->x1);
        }
        table(c, fld("aero[%zu].cn_alpha", i).s, &k->cn_alpha, 1, NONNEG, ANY);
    }
}

static void check_control(chk *c, const fa_spec *s)
{
    table(c, "gain_a", &s->gain_a, 0, ANY, NONNEG);
    table(c, "gain_r", &s->gain_r, 0, ANY, NONNEG);
    table(c, "gain_i", &s->gain_i, 0, ANY, NONNEG);
    for (int i = 0; i < 3; i++) num(c, fld("filter_num[%d]", i).s, ANY, s->filter_num[i]);
    num(c, "filter_den[0]", POS, s->filter_den[0]);
    num(c, "filter_den[1]", POS, s->filter_den[1]); /* with d0 > 0: a stable, damped filter */
    num(c, "actuator_tau", POS, s->actuator_tau);
    num(c, "actuator_omega", POS, s->actuator_omega);
    num(c, "actuator_zeta", POS, s->actuator_zeta);
    /* angles: radians here, degrees to the user */
    if (!(s->delta_max > 0 && isfinite(s->delta_max)))
        fa_problem(c->fn, c->ud, &c->n, "delta_max", "must be > 0 deg, got %g deg",
                   s->delta_max / FA_DEG);
    if (!(s->delta_rate_max >= 0 && isfinite(s->delta_rate_max)))
        fa_problem(c->fn, c->ud, &c->n, "delta_rate_max", "must be >= 0 deg/s, got %g deg/s",
                   s->delta_rate_max / FA_DEG);
    num(c, "sensor_attitude_station", STATION, s->sensor_attitude_station);
    num(c, "sensor_rate_station", STATION, s->sensor_rate_station);
}

static void check_trajectory(chk *c, const fa_spec *s)
{
    num(c, "launch_altitude", ANY, s->launch_altitude);
    num(c, "vertical_rise_time", NONNEG, s->vertical_rise_time);
    if (s->pitch_kind == FA_PITCH_TABLE) {
        table(c, "pitch_table", &s->pitch_table, 1, ANY, ANY);
    } else {
        num(c, "kick_angle", ANY, s->kick_angle);
        num(c, "kick_duration", POS, s->kick_duration);
    }
    table(c, "wind", &s->wind, 0, ANY, ANY);
    if (s->nominal_mach) table(c, "nominal_mach_table", &s->nominal_mach_table, 1, ANY, NONNEG);
}

static void check_outputs(chk *c, const fa_spec *s)
{
    if (count(c, "stations", s->n_stations, FA_MAX_STATIONS) && s->stations)
        array(c, "stations", -1, s->stations, s->n_stations, 1, STATION, 0);
}

/* fa_problem_fn prefixing the field with "ode." (the fa_spec member holding the options). */
typedef struct {
    fa_problem_fn fn;
    void *ud;
} prefixed;

static void ode_problem(void *ud, const char *field, const char *message)
{
    const prefixed *p = ud;
    char f[64];
    snprintf(f, sizeof f, "ode.%s", field);
    p->fn(p->ud, f, message);
}

int fa_spec_check_integration(const fa_spec *s, fa_problem_fn fn, void *ud)
{
    int n = 0;
    if (!fa_stepper_lookup(s->method))
        fa_problem(fn, ud, &n, "method", "unknown method '%s'", s->method ? s->method : "");
    prefixed pre = {fn, ud};
    if (fa_ode_opts_check(&s->ode, fn ? ode_problem : NULL, &pre)) n++;
    if (!(s->t_final > 0 && isfinite(s->t_final)))
        fa_problem(fn, ud, &n, "t_final", "must be > 0, got %g", s->t_final);
    else if (!(s->output_interval > 0))
        fa_problem(fn, ud, &n, "output_interval", "must be > 0, got %g", s->output_interval);
    else if (s->output_interval > s->t_final)
        fa_problem(fn, ud, &n, "output_interval", "must be <= t_final (%g), got %g", s->t_final,
                   s->output_interval);
    else if (s->t_final / s->output_interval > FA_MAX_SAMPLES)
        fa_problem(fn, ud, &n, "output_interval",
                   "gives %.0f samples over t_final = %g, at most %d",
                   s->t_final / s->output_interval, s->t_final, FA_MAX_SAMPLES);
    return n ? FA_ESPEC : FA_OK;
}

int fa_spec_check_all(const fa_spec *s, fa_problem_fn fn, void *ud)
{
    chk c = {fn, ud, 0, NAN};
    check_geometry(&c, s);
    check_masses(&c, s);
    check_tanks(&c, s);
    check_structure(&c, s);
    check_propulsion(&c, s);
    check_aero(&c, s);
    check_control(&c, s);
    check_trajectory(&c, s);
    if (fa_spec_check_integration(s, fn, ud)) c.n++;
    check_outputs(&c, s);
    return c.n ? FA_ESPEC : FA_OK;
}

int fa_spec_check(const fa_spec *s, fa_error *err)
{
    if (err) err->status = FA_OK;
    return fa_spec_check_all(s, err ? fa_problem_keep_first : NULL, err);
}
