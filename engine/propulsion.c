/* Propulsion (MODEL.md §5.3): thrust at time and ambient pressure, propellant consumed. */
#include "internal.h"

#include <math.h>

/* Thrust ends at burnout_time, or at the thrust table's last time when none is given. */
static double burnout(const fa_spec *s)
{
    return s->burnout_time > 0 ? s->burnout_time : s->thrust.x[s->thrust.n - 1];
}

double eng_thrust(const fa_spec *s, double t, double pressure, size_t *hint)
{
    if (!s->thrust_on) return 0;
    double tb = burnout(s);
    if (t > tb) return 0;
    double T = fa_table_eval(&s->thrust, t, hint);
    if (s->nozzle_exit_area > 0) T -= pressure * s->nozzle_exit_area;
    return T > 0 ? T : 0;
}

double eng_propellant_used(const fa_spec *s, double t)
{
    double tb = burnout(s);
    if (t > tb) t = tb;
    if (t <= 0) return 0;
    if (s->mass_flow.n == 1) return s->mass_flow.y[0] * t;
    /* held value before the first point */
    double pre = s->mass_flow.x[0] > 0 ? s->mass_flow.y[0] * fmin(t, s->mass_flow.x[0]) : 0;
    return pre + fa_table_integral(&s->mass_flow, t);
}
