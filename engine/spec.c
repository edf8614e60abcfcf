/* Spec defaults (one place) and the engine's own guard on a spec (one place). */
#include "flexascent.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void fa_spec_init(fa_spec *s)
{
    memset(s, 0, sizeof *s);
    s->units = FA_UNITS_US;
    s->n_elements = 90;
    s->modal_damping = 0.01;
    s->gimbaled_fraction = 1.0;
    /* default 2nd-order low-pass filter: 2 pi 1.2 rad/s, zeta 0.6 (MODEL.md §7.4, RV-1) */
    double wf = 2.0 * FA_PI * 1.2;
    s->filter_num[0] = wf * wf;
    s->filter_den[0] = wf * wf;
    s->filter_den[1] = 2.0 * 0.6 * wf;
    s->actuator_tau = 0.05;
    s->actuator_omega = 50.0;
    s->actuator_zeta = 0.6;
    s->delta_max = 8.0 * FA_DEG;
    s->control_on = 1;
    s->vertical_rise_time = 15.0;
    s->pitch_kind = FA_PITCH_ZERO_LIFT;
    s->kick_angle = 3.5 * FA_DEG;
    s->kick_duration = 10.0;
    s->equations = FA_EQ_BASELINE;
    s->aero_pitch_damping = 1;
    s->thrust_follower = 1;
    s->tail_wags_dog = 1;
    s->slosh_couple = 1;
    s->gravity_on = 1;
    s->aero_on = 1;
    s->thrust_on = 1;
    s->method = "rk4-richardson";
    fa_ode_opts_init(&s->ode);
    s->ode.dt_max = 0.05;
    s->ode.max_steps = 10000000UL;
    s->t_final = 100.0;
    s->output_interval = 0.1;
    s->envelope = 1;
    s->compare_rigid = 1;
    s->axial_share[FA_AXIAL_NOSE] = 1.0; /* LOADS.md §2: all of it on the nose (a choice) */
    s->allowables.factor_of_safety = FA_DEFAULT_FACTOR_OF_SAFETY;
}

void fa_spec_autopilot(const fa_spec *s, int plane, fa_autopilot *out)
{
    if (plane == FA_PLANE_YAW && s->yaw_control_given) {
        *out = s->yaw_control;
        return;
    }
    memset(out, 0, sizeof *out);
    out->gain_a = s->gain_a;
    out->gain_r = s->gain_r;
    out->gain_i = s->gain_i;
    memcpy(out->filter_num, s->filter_num, sizeof out->filter_num);
    memcpy(out->filter_den, s->filter_den, sizeof out->filter_den);
    out->actuator_tau = s->actuator_tau;
    out->actuator_omega = s->actuator_omega;
    out->actuator_zeta = s->actuator_zeta;
    out->delta_max = s->delta_max;
    out->delta_rate_max = s->delta_rate_max;
}

int fa_spec_flies_yaw(const fa_spec *s, size_t n_modes, size_t n_slosh)
{
    if (s->pitch_only) return 0;
    if (s->crosswind.n > 0) return 1;
    fa_layout l;
    fa_layout_init_planes(&l, n_modes, n_slosh, 2);
    return s->initial_state && s->initial_state_len == l.dim;
}

static int table_ok(const fa_table *t, const char *path, fa_error *err)
{
    if (t->n == 0) return FA_OK;
    if (!t->x || !t->y) {
        fa_error_set(err, FA_ESPEC, path, "table has no data");
        return FA_ESPEC;
    }
    for (size_t i = 0; i < t->n; i++) {
        if (!isfinite(t->x[i]) || !isfinite(t->y[i])) {
            fa_error_set(err, FA_ESPEC, path, "non-finite value at index %zu", i);
            return FA_ESPEC;
        }
        if (i > 0 && !(t->x[i] > t->x[i - 1])) {
            fa_error_set(err, FA_ESPEC, path,
                         "abscissa must be strictly increasing: index %zu (%g) after %g", i,
                         t->x[i], t->x[i - 1]);
            return FA_ESPEC;
        }
    }
    return FA_OK;
}

#define REQUIRE(cond, path, ...)                                                              \
    do {                                                                                      \
        if (!(cond)) {                                                                        \
            fa_error_set(err, FA_ESPEC, path, __VA_ARGS__);                                   \
            return FA_ESPEC;                                                                  \
        }                                                                                     \
    } while (0)

/* The axial shares must add up to 1 within this (they are typed as decimals: 0.3 + 0.6 +
 * 0.1 is 1 - 1.1e-16). */
#define AXIAL_SHARE_TOL 1e-9

/* One plane's autopilot; fields named prefix + the flat fa_spec member ("delta_max"). */
static int autopilot_ok(const fa_autopilot *a, const char *prefix, fa_error *err)
{
    char f[64];
#define AP_REQUIRE(cond, field, ...)                                                          \
    do {                                                                                      \
        snprintf(f, sizeof f, "%s%s", prefix, field);                                         \
        REQUIRE(cond, f, __VA_ARGS__);                                                        \
    } while (0)
    int rc;
    snprintf(f, sizeof f, "%sgain_a", prefix);
    if ((rc = table_ok(&a->gain_a, f, err))) return rc;
    snprintf(f, sizeof f, "%sgain_r", prefix);
    if ((rc = table_ok(&a->gain_r, f, err))) return rc;
    snprintf(f, sizeof f, "%sgain_i", prefix);
    if ((rc = table_ok(&a->gain_i, f, err))) return rc;
    AP_REQUIRE(a->actuator_tau > 0, "actuator_tau", "must be > 0");
    AP_REQUIRE(a->actuator_omega > 0, "actuator_omega", "must be > 0");
    AP_REQUIRE(a->actuator_zeta >= 0, "actuator_zeta", "must be >= 0");
    AP_REQUIRE(a->delta_max > 0, "delta_max", "must be > 0");
    AP_REQUIRE(a->delta_rate_max >= 0, "delta_rate_max", "must be >= 0");
    AP_REQUIRE(a->filter_den[0] > 0 && a->filter_den[1] >= 0, "filter_den",
               "denominator d0 must be > 0 and d1 >= 0 (stable filter)");
#undef AP_REQUIRE
    return FA_OK;
}

/* A station range of an allowable: on the vehicle, from < to. */
static int range_ok(const fa_spec *s, double x0, double x1, const char *field, size_t i,
                    fa_error *err)
{
    char f[64];
    snprintf(f, sizeof f, "%s[%zu]", field, i);
    REQUIRE(isfinite(x0) && isfinite(x1) && x0 >= 0 && x1 <= s->length && x0 < x1, f,
            "[%g, %g] must satisfy 0 <= from < to <= length (%g)", x0, x1, s->length);
    return FA_OK;
}

static int allowables_ok(const fa_spec *s, fa_error *err)
{
    const fa_allowables *a = &s->allowables;
    if (!a->given) return FA_OK;
    REQUIRE(a->factor_of_safety > 0 && isfinite(a->factor_of_safety),
            "allowables.factor_of_safety", "must be > 0, got %g", a->factor_of_safety);
    int rc;
    for (size_t i = 0; i < a->n_line; i++) {
        const fa_line_allowable *l = &a->line[i];
        if ((rc = range_ok(s, l->x0, l->x1, "allowables.line", i, err))) return rc;
        REQUIRE(l->compression >= 0 && l->tension >= 0 && isfinite(l->compression) &&
                    isfinite(l->tension) && (l->compression > 0 || l->tension > 0),
                "allowables.line", "range %zu needs a compression or tension allowable > 0", i);
    }
    for (size_t i = 0; i < a->n_moment; i++) {
        const fa_moment_allowable *b = &a->moment[i];
        if ((rc = range_ok(s, b->x0, b->x1, "allowables.moment", i, err))) return rc;
        REQUIRE(b->value > 0 && isfinite(b->value), "allowables.moment",
                "range %zu: the allowable must be > 0, got %g", i, b->value);
    }
    REQUIRE(a->gimbal >= 0 && isfinite(a->gimbal), "allowables.gimbal", "must be >= 0");
    REQUIRE(a->gimbal_rate >= 0 && isfinite(a->gimbal_rate), "allowables.gimbal_rate",
            "must be >= 0");
    REQUIRE(a->q_alpha >= 0 && isfinite(a->q_alpha), "allowables.q_alpha", "must be >= 0");
    if (a->window != FA_WINDOW_FLIGHT)
        REQUIRE(isfinite(a->window_lo) && isfinite(a->window_hi) &&
                    a->window_lo < a->window_hi && a->window_lo >= 0,
                "allowables.window", "must satisfy 0 <= from < to, got [%g, %g]", a->window_lo,
                a->window_hi);
    if (a->window == FA_WINDOW_TIME)
        REQUIRE(a->window_hi <= s->t_final, "allowables.window",
                "the time window [%g, %g] s must end by t_final (%g s)", a->window_lo,
                a->window_hi, s->t_final);
    return FA_OK;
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

int fa_spec_check(const fa_spec *s, fa_error *err)
{
    int rc;
    REQUIRE(s->length > 0 && isfinite(s->length), "length", "must be > 0, got %g", s->length);
    REQUIRE(s->diameter > 0 && isfinite(s->diameter), "diameter", "must be > 0, got %g",
            s->diameter);
    REQUIRE(s->nose_length > 0 && s->nose_length < s->length, "nose_length",
            "must be in (0, length), got %g", s->nose_length);
    REQUIRE(s->n_table_times >= 1 && s->table_times, "table_times", "needs at least 1 time");
    REQUIRE(s->table_times[0] == 0.0, "table_times[0]", "must be 0, got %g", s->table_times[0]);
    for (size_t i = 1; i < s->n_table_times; i++)
        REQUIRE(s->table_times[i] > s->table_times[i - 1], "table_times",
                "must be strictly increasing at index %zu", i);
    REQUIRE(s->n_segments >= 1, "segments", "needs at least one mass segment");
    for (size_t i = 0; i < s->n_segments; i++) {
        const fa_mass_segment *g = &s->segments[i];
        REQUIRE(g->x0 >= 0 && g->x1 <= s->length && g->x0 < g->x1 && g->mass >= 0,
                "segments", "segment %zu must satisfy 0 <= from < to <= length, mass >= 0",
                i);
    }
    for (size_t i = 0; i < s->n_points; i++)
        REQUIRE(s->points[i].x >= 0 && s->points[i].x <= s->length && s->points[i].mass > 0 &&
                    s->points[i].inertia >= 0,
                "points", "point mass %zu must be on the vehicle with mass > 0", i);
    double frac = 0;
    for (size_t i = 0; i < s->n_tanks; i++) {
        const fa_tank *k = &s->tanks[i];
        REQUIRE(k->radius > 0 && k->density > 0 && k->mass0 >= 0 && k->x_bottom >= 0 &&
                    k->x_bottom < s->length && k->flow_fraction >= 0 && k->flow_fraction <= 1 &&
                    k->slosh_damping >= 0 && k->slosh_damping < 1,
                "tanks", "tank %zu has a value out of range", i);
        double h = k->mass0 / (k->density * FA_PI * k->radius * k->radius);
        REQUIRE(k->x_bottom + h <= s->length, "tanks",
                "tank %zu: liquid column (%g) runs past the nose", i, h);
        REQUIRE(k->top == 0 || (k->top >= k->x_bottom + h && k->top <= s->length), "tanks",
                "tank %zu: top %g must be above the liquid at lift-off (%g) and on the vehicle",
                i, k->top, k->x_bottom + h);
        if ((rc = table_ok(&k->ullage_pressure, "tanks", err))) return rc;
        for (size_t j = 0; j < k->ullage_pressure.n; j++)
            REQUIRE(k->ullage_pressure.y[j] >= 0, "tanks",
                    "tank %zu: ullage pressure must be >= 0, got %g", i,
                    k->ullage_pressure.y[j]);
        frac += k->flow_fraction;
    }
    REQUIRE(frac <= 1.0 + 1e-12, "tanks", "flow fractions sum to %g > 1", frac);
    if ((rc = table_ok(&s->stiffness, "stiffness", err))) return rc;
    if (s->n_modes > 0 && !s->modes_given) {
        REQUIRE(s->stiffness.n >= 1, "stiffness", "needed to compute modes");
        for (size_t i = 0; i < s->stiffness.n; i++)
            REQUIRE(s->stiffness.y[i] > 0, "stiffness.y",
                    "must be > 0 at index %zu", i);
    }
    REQUIRE(s->n_elements >= FA_MIN_ELEMENTS && s->n_elements <= FA_MAX_ELEMENTS, "n_elements",
            "must be in [%d, %d], got %zu", FA_MIN_ELEMENTS, FA_MAX_ELEMENTS, s->n_elements);
    REQUIRE(s->n_modes <= FA_MAX_MODES, "n_modes", "at most %d, got %zu", FA_MAX_MODES,
            s->n_modes);
    REQUIRE(s->thrust.n >= 1, "thrust", "required");
    if ((rc = table_ok(&s->thrust, "thrust", err))) return rc;
    REQUIRE(s->mass_flow.n >= 1, "mass_flow", "required");
    if ((rc = table_ok(&s->mass_flow, "mass_flow", err))) return rc;
    REQUIRE(s->gimbal_station >= 0 && s->gimbal_station <= s->length,
            "gimbal_station", "must be on the vehicle, got %g", s->gimbal_station);
    REQUIRE(s->gimbaled_fraction >= 0 && s->gimbaled_fraction <= 1,
            "gimbaled_fraction", "must be in [0, 1]");
    REQUIRE(s->engine_mass >= 0, "engine_mass", "must be >= 0");
    REQUIRE(s->engine_inertia >= 0, "engine_inertia", "must be >= 0");
    REQUIRE(s->n_aero <= FA_MAX_AERO, "aero", "at most %d components, got %zu", FA_MAX_AERO,
            s->n_aero);
    for (size_t i = 0; i < s->n_aero; i++)
        if ((rc = table_ok(&s->aero[i].cn_alpha, "aero", err))) return rc;
    if ((rc = table_ok(&s->axial_coeff, "axial_coeff", err))) return rc;
    for (int pl = 0; pl < FA_PLANES; pl++) {
        if (pl == FA_PLANE_YAW && !s->yaw_control_given) break;
        fa_autopilot ap;
        fa_spec_autopilot(s, pl, &ap);
        if ((rc = autopilot_ok(&ap, pl == FA_PLANE_YAW ? "yaw_control." : "", err))) return rc;
    }
    REQUIRE(s->sensor_attitude_station >= 0 && s->sensor_attitude_station <= s->length,
            "sensor_attitude_station", "must be on the vehicle");
    REQUIRE(s->sensor_rate_station >= 0 && s->sensor_rate_station <= s->length,
            "sensor_rate_station", "must be on the vehicle");
    REQUIRE(s->vertical_rise_time >= 0, "vertical_rise_time", "must be >= 0");
    if (s->pitch_kind == FA_PITCH_TABLE) {
        REQUIRE(s->pitch_table.n >= 1, "pitch_table", "table needs points");
        if ((rc = table_ok(&s->pitch_table, "pitch_table", err))) return rc;
    } else {
        REQUIRE(s->kick_duration > 0, "kick_duration", "must be > 0");
    }
    if ((rc = table_ok(&s->wind, "wind", err))) return rc;
    if ((rc = table_ok(&s->crosswind, "crosswind", err))) return rc;
    REQUIRE(!(s->crosswind.n && !s->pitch_only && s->equations == FA_EQ_FULL), "equations",
            "the full equations are the pitch plane's (MODEL.md §6.2): with a crosswind fly "
            "them pitch_only");
    double share = 0;
    for (int i = 0; i < FA_AXIAL_PARTS; i++) {
        REQUIRE(s->axial_share[i] >= 0 && s->axial_share[i] <= 1, "axial_share",
                "each share must be in [0, 1], got %g", s->axial_share[i]);
        share += s->axial_share[i];
    }
    REQUIRE(fabs(share - 1) <= AXIAL_SHARE_TOL, "axial_share", "the shares must add up to 1, "
            "got %.17g", share);
    if ((rc = allowables_ok(s, err))) return rc;
    if (err) err->status = FA_OK;
    if ((rc = fa_spec_check_integration(s, err ? fa_problem_keep_first : NULL, err))) return rc;
    REQUIRE(s->n_stations <= FA_MAX_STATIONS, "stations", "at most %d stations, got %zu",
            FA_MAX_STATIONS, s->n_stations);
    for (size_t i = 0; i < s->n_stations; i++)
        REQUIRE(s->stations[i] >= 0 && s->stations[i] <= s->length, "stations",
                "station %zu (%g) is off the vehicle", i, s->stations[i]);
    return FA_OK;
}

void fa_layout_init(fa_layout *l, size_t n_modes, size_t n_slosh)
{
    fa_layout_init_planes(l, n_modes, n_slosh, 1);
}

/* A plane's block: its rigid states at vy, th, thd, the rest in order from o; returns the
 * offset after it. */
static size_t plane_block(fa_plane_layout *p, size_t vy, size_t th, size_t thd, size_t o,
                          size_t n_modes, size_t n_slosh)
{
    p->vy = vy;
    p->th = th;
    p->thd = thd;
    p->q = o;
    p->qdot = p->q + n_modes;
    p->zeta = p->qdot + n_modes;
    p->zetadot = p->zeta + n_slosh;
    p->xf1 = p->zetadot + n_slosh;
    p->xf2 = p->xf1 + 1;
    p->xi = p->xf2 + 1;
    p->delta = p->xi + 1;
    p->deltadot = p->delta + 1;
    p->deltaddot = p->deltadot + 1;
    return p->deltaddot + 1;
}

void fa_layout_init_planes(fa_layout *l, size_t n_modes, size_t n_slosh, size_t n_planes)
{
    memset(l, 0, sizeof *l);
    l->n_modes = n_modes;
    l->n_slosh = n_slosh;
    /* the pitch plane: MODEL.md §2, its rigid states among the trajectory's */
    fa_plane_layout *p = &l->plane[FA_PLANE_PITCH];
    l->dim = plane_block(p, FA_Y_VY, FA_Y_THETA, FA_Y_THETADOT, FA_Y_ELASTIC, n_modes, n_slosh);
    l->q = p->q;
    l->qdot = p->qdot;
    l->zeta = p->zeta;
    l->zetadot = p->zetadot;
    l->xf1 = p->xf1;
    l->xf2 = p->xf2;
    l->xi = p->xi;
    l->delta = p->delta;
    l->deltadot = p->deltadot;
    l->deltaddot = p->deltaddot;
    l->pitch_dim = l->dim;
    l->n_planes = 1;
    if (n_planes >= 2) {
        size_t o = l->dim;
        l->dim = plane_block(&l->plane[FA_PLANE_YAW], o, o + 1, o + 2, o + 3, n_modes, n_slosh);
        l->n_planes = 2;
    }
}

const char *fa_plane_name(int plane)
{
    return plane == FA_PLANE_PITCH ? "pitch" : plane == FA_PLANE_YAW ? "yaw" : "";
}
