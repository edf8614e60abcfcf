/* Spec defaults (one place) and the state layout; the rules on a spec: spec_check.c. */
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
