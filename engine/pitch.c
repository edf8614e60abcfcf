/* Pitch program: a table, or the zero-lift schedule (MODEL.md §12.3): vertical rise, a kick
 * that turns the flight path by kick_angle over kick_duration, then a gravity turn
 * (gamma' = -g cos(gamma) / V) of a no-wind point-mass run of the same vehicle (same thrust,
 * drag and mass tables) at zero angle of attack.  The command is theta_c(t) = gamma_ref(t). */
#include "internal.h"

#include <math.h>

/* Reference integration step: RK4 at 0.02 s is converged to 1e-9 rad on the example
 * (halving it changes gamma_ref by less than that), far below the attitude loop's errors. */
#define REF_DT 0.02
/* A step that would end within this fraction of a step before a switch time of the program
 * ends on it instead (the grid's round-off, 750 x 0.02 = 15 - 2e-15, must not leave a sliver
 * step; nor be stretched over the switch). */
#define REF_SNAP 1e-6

double eng_theta_command(const eng_model *m, double t, double *rate, size_t *hint)
{
    const fa_spec *s = m->spec;
    if (s->pitch_kind == FA_PITCH_TABLE) {
        if (rate) *rate = fa_table_slope(&s->pitch_table, t, hint);
        return fa_table_eval(&s->pitch_table, t, hint);
    }
    fa_table ref = {m->n_ref, m->ref_t, m->ref_gamma};
    if (rate) *rate = fa_table_slope(&ref, t, hint);
    return fa_table_eval(&ref, t, hint);
}

typedef struct {
    const eng_model *m;
    size_t ht, hth;
} ref_ctx;

/* The program's phases: vertical rise, kick, gravity turn. */
enum { PHASE_RISE = 0, PHASE_KICK = 1, PHASE_TURN = 2 };

/* point mass: y = (h, V, gamma) in the given phase of the program (each step lies in one
 * phase, so its stages all use that phase's law, the end point of a step ending on a switch
 * time included) */
static void ref_rhs(ref_ctx *c, int phase, double t, const double *y, double *dy)
{
    const eng_model *m = c->m;
    const fa_spec *s = m->spec;
    double row[ENG_ROW_MAX];
    eng_model_row(m, s->frozen ? 0.0 : t, &c->ht, row, NULL, NULL);
    double M, xcg;
    eng_row_totals(m, row, &M, &xcg, NULL);
    fa_atmos at;
    fa_atmosphere(s->frozen ? s->launch_altitude : y[0], m->units, &at);
    double V = y[1], gam = y[2];
    double rho = s->aero_on ? at.density : 0.0;
    double mach = s->nominal_mach ? fa_table_eval(&s->nominal_mach_table, t, NULL)
                                  : V / at.speed_of_sound;
    double D = 0.5 * rho * V * V * s->ref_area *
               (s->axial_coeff.n ? fa_table_eval(&s->axial_coeff, mach, NULL) : 0.0);
    double T = eng_thrust(s, t, at.pressure, &c->hth);
    double g = s->gravity_on ? m->g0 : 0.0;
    dy[0] = V * sin(gam);
    dy[1] = (T - D) / M - g * sin(gam);
    if (phase == PHASE_RISE) dy[2] = 0;
    else if (phase == PHASE_KICK) dy[2] = -s->kick_angle / s->kick_duration;
    else dy[2] = V > 0 ? -g * cos(gam) / V : 0;
    if (phase == PHASE_RISE && dy[1] < 0 && V <= 0) dy[1] = 0; /* still on the pad */
}

int eng_pitch_reference(eng_model *m, fa_error *err)
{
    const fa_spec *s = m->spec;
    size_t n = (size_t)ceil(s->t_final / REF_DT) + 6;
    m->ref_t = fa_malloc(m->alloc, n * sizeof(double));
    m->ref_gamma = fa_malloc(m->alloc, n * sizeof(double));
    if (!m->ref_t || !m->ref_gamma) {
        fa_error_set(err, FA_ENOMEM, "", "out of memory for the pitch reference");
        return FA_ENOMEM;
    }
    ref_ctx c = {m, 0, 0};
    double y[3] = {s->launch_altitude, 0.0, FA_PI / 2}, t = 0;
    double tv = s->vertical_rise_time, tk = tv + s->kick_duration;
    size_t k = 0;
    m->ref_t[k] = 0;
    m->ref_gamma[k++] = y[2];
    /* steps of REF_DT from the last switch time, t = t_seg + j REF_DT (no accumulated
       round-off), landing exactly on the program's switch times so each kink is exact */
    double t_seg = 0;
    size_t j = 0;
    while (k < n) {
        double t_next = t_seg + (double)(j + 1) * REF_DT;
        int phase = t < tv ? PHASE_RISE : t < tk ? PHASE_KICK : PHASE_TURN;
        double sw = phase == PHASE_RISE ? tv : phase == PHASE_KICK ? tk : INFINITY;
        int land = t_next >= sw - REF_SNAP * REF_DT;
        if (land) t_next = sw;
        double h = t_next - t;
        double k1[3], k2[3], k3[3], k4[3], yt[3];
        ref_rhs(&c, phase, t, y, k1);
        for (int i = 0; i < 3; i++) yt[i] = y[i] + 0.5 * h * k1[i];
        ref_rhs(&c, phase, t + 0.5 * h, yt, k2);
        for (int i = 0; i < 3; i++) yt[i] = y[i] + 0.5 * h * k2[i];
        ref_rhs(&c, phase, t + 0.5 * h, yt, k3);
        for (int i = 0; i < 3; i++) yt[i] = y[i] + h * k3[i];
        ref_rhs(&c, phase, t + h, yt, k4);
        for (int i = 0; i < 3; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        t = t_next;
        if (land) {
            t_seg = sw;
            j = 0;
        } else {
            j++;
        }
        if (!isfinite(y[2])) {
            fa_error_set(err, FA_ENONFINITE, "pitch_kind",
                         "zero-lift reference diverged at t = %g s", t);
            return FA_ENONFINITE;
        }
        if (t > m->ref_t[k - 1]) {
            m->ref_t[k] = t;
            m->ref_gamma[k++] = y[2];
        }
        if (t > s->t_final + REF_DT) break;
    }
    m->n_ref = k;
    return FA_OK;
}
