/* Spec defaults (one place), the autopilot of each plane, and the state layout; the rules on
 * a spec: spec_check.c. */
#include "flexascent.h"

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
