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
    REQUIRE(s->actuator_tau > 0, "actuator_tau", "must be > 0");
    REQUIRE(s->actuator_omega > 0, "actuator_omega", "must be > 0");
    REQUIRE(s->actuator_zeta >= 0, "actuator_zeta", "must be >= 0");
    REQUIRE(s->delta_max > 0, "delta_max", "must be > 0");
    REQUIRE(s->filter_den[0] > 0 && s->filter_den[1] >= 0, "filter_den",
            "denominator d0 must be > 0 and d1 >= 0 (stable filter)");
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
    l->n_modes = n_modes;
    l->n_slosh = n_slosh;
    l->q = FA_Y_ELASTIC;
    l->qdot = l->q + n_modes;
    l->zeta = l->qdot + n_modes;
    l->zetadot = l->zeta + n_slosh;
    l->xf1 = l->zetadot + n_slosh;
    l->xf2 = l->xf1 + 1;
    l->xi = l->xf2 + 1;
    l->delta = l->xi + 1;
    l->deltadot = l->delta + 1;
    l->deltaddot = l->deltadot + 1;
    l->dim = l->deltaddot + 1;
}
