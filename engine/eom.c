/* Equations of motion: MODEL.md §6.3 (baseline).  One evaluation: interpolate the time
 * tables -> atmosphere and wind -> aerodynamics -> thrust, gimbal and engine inertia ->
 * mass matrix and right-hand side -> Cholesky solve -> sensors, autopilot, actuator. */
#include "internal.h"

#include <math.h>
#include <string.h>

/* Diagonal floor of a slosh mass relative to the vehicle mass (only for a drained tank). */
#define SLOSH_MASS_FLOOR 1e-12

/* Cholesky factor of the SPD matrix A (n x n row-major, lower triangle overwritten).
 * Returns 0, or -1 when A is not positive definite. */
static int cholesky_factor(double *A, size_t n)
{
    for (size_t j = 0; j < n; j++) {
        double d = A[j * n + j];
        for (size_t k = 0; k < j; k++) d -= A[j * n + k] * A[j * n + k];
        if (!(d > 0)) return -1;
        d = sqrt(d);
        A[j * n + j] = d;
        double inv = 1.0 / d;
        for (size_t i = j + 1; i < n; i++) {
            double v = A[i * n + j];
            for (size_t k = 0; k < j; k++) v -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = v * inv;
        }
    }
    return 0;
}

/* Solve L L^T x = b in place with the factor from cholesky_factor. */
static void cholesky_solve(const double *L, double *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double v = b[i];
        for (size_t k = 0; k < i; k++) v -= L[i * n + k] * b[k];
        b[i] = v / L[i * n + i];
    }
    for (size_t i = n; i-- > 0;) {
        double v = b[i];
        for (size_t k = i + 1; k < n; k++) v -= L[k * n + i] * b[k];
        b[i] = v / L[i * n + i];
    }
}

/* Mass matrix of MODEL.md §6.3 at the cached row (symmetric, row-major na x na). */
static void mass_matrix(const fa_model *m, const double *row, double M, double xcg, double I,
                        double *Mm)
{
    const fa_row_layout *rl = &m->rl;
    const size_t n = m->n_modes, ns = m->n_slosh, na = 2 + n + ns;
    const size_t iy = 0, it = 1, iq = 2, iz = 2 + n;
    memset(Mm, 0, na * na * sizeof *Mm);
    Mm[iy * na + iy] = M;
    Mm[it * na + it] = I;
    for (size_t i = 0; i < n; i++) Mm[(iq + i) * na + iq + i] = row[rl->gmass + i];
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k], xik = row[rl->sl_x + k] - xcg;
        const double *ph = row + rl->sl_phi + k * n;
        size_t r = iz + k;
        /* a drained tank has no slosh mass: keep the matrix definite, the DOF then decouples
           and stays at rest (its forcing is zero too) */
        Mm[r * na + r] = fmax(mk, SLOSH_MASS_FLOOR * M);
        Mm[r * na + iy] = Mm[iy * na + r] = mk;
        Mm[r * na + it] = Mm[it * na + r] = mk * xik;
        for (size_t i = 0; i < n; i++) {
            Mm[(iq + i) * na + iy] += mk * ph[i];
            Mm[(iq + i) * na + it] += mk * xik * ph[i];
            Mm[r * na + iq + i] = Mm[(iq + i) * na + r] = mk * ph[i];
            for (size_t j = 0; j < n; j++) Mm[(iq + i) * na + iq + j] += mk * ph[i] * ph[j];
        }
    }
    for (size_t i = 0; i < n; i++) {
        Mm[iy * na + iq + i] = Mm[(iq + i) * na + iy];
        Mm[it * na + iq + i] = Mm[(iq + i) * na + it];
    }
}

/* Full ("Lagrangian-consistent") equations, MODEL.md §6.2: the accelerations
 * [Vx', Vy', theta'', q'', zeta''] from the (3+n+m) kinetic-energy matrix, which depends on the
 * state through S_y = sum m_k y_k and the q_i.  No caching (state-dependent).  The slosh
 * stiffness uses a_x = F_x/M (the §6.3 value) to avoid an algebraic loop.
 * In: forces fx, fy, mcg, generalized Q[n], slosh k, c per tank.  Out: acc[3+n+m]. */
static int full_equations(const fa_model *m, const double *row, const double *y, double M,
                          double xcg, double inertia, double g, double fx, double fy,
                          double mcg, const double *Q, const double *kk, const double *ck,
                          double *acc)
{
    const fa_layout *L = &m->lay;
    const fa_row_layout *rl = &m->rl;
    const size_t n = m->n_modes, ns = m->n_slosh, na = 3 + n + ns;
    const size_t ix = 0, iy = 1, it = 2, iq = 3, iz = 3 + n;
    const double *q = y + L->q, *qd = y + L->qdot, *z = y + L->zeta, *zd = y + L->zetadot;
    double th = y[FA_Y_THETA], thd = y[FA_Y_THETADOT], vx = y[FA_Y_VX], vy = y[FA_Y_VY];
    double cth = cos(th), sth = sin(th), n0 = thd * vx + g * cth;
    double A[(FA_MAX_ACC + 1) * (FA_MAX_ACC + 1)];
    memset(A, 0, na * na * sizeof *A);
    double Sy = 0, Syd = 0, Syy = 0, Syyd = 0, Mqq = 0, Mqqd = 0;
    double yk[FA_MAX_SLOSH], ykd[FA_MAX_SLOSH];
    for (size_t k = 0; k < ns; k++) {
        const double *ph = row + rl->sl_phi + k * n;
        double mk = row[rl->sl_mass + k];
        yk[k] = z[k];
        ykd[k] = zd[k];
        for (size_t i = 0; i < n; i++) {
            yk[k] += ph[i] * q[i];
            ykd[k] += ph[i] * qd[i];
        }
        Sy += mk * yk[k];
        Syd += mk * ykd[k];
        Syy += mk * yk[k] * yk[k];
        Syyd += mk * yk[k] * ykd[k];
    }
    for (size_t i = 0; i < n; i++) {
        double Mi = row[rl->gmass + i];
        Mqq += Mi * q[i] * q[i];
        Mqqd += Mi * q[i] * qd[i];
    }
    A[ix * na + ix] = M;
    A[ix * na + it] = A[it * na + ix] = -Sy;
    A[iy * na + iy] = M;
    A[it * na + it] = inertia + Syy + Mqq;
    acc[ix] = fx - M * g * sth + M * thd * vy + 2 * thd * Syd;
    acc[iy] = fy - M * g * cth - M * thd * vx + thd * thd * Sy;
    acc[it] = mcg + (g * sth - thd * vy) * Sy - 2 * thd * (Syyd + Mqqd);
    for (size_t i = 0; i < n; i++) {
        double Mi = row[rl->gmass + i], om = row[rl->omega + i], zt = row[rl->zeta + i];
        A[(iq + i) * na + iq + i] = Mi;
        acc[iq + i] = Q[i] - Mi * (2 * zt * om * qd[i] + om * om * q[i]) + thd * thd * Mi * q[i];
    }
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k], xik = row[rl->sl_x + k] - xcg;
        const double *ph = row + rl->sl_phi + k * n;
        size_t r = iz + k;
        A[r * na + r] = fmax(mk, SLOSH_MASS_FLOOR * M);
        A[r * na + iy] = A[iy * na + r] = mk;
        A[r * na + it] = A[it * na + r] = mk * xik;
        acc[r] = -ck[k] * zd[k] - kk[k] * z[k] - mk * n0 + thd * thd * mk * yk[k];
        for (size_t i = 0; i < n; i++) {
            A[(iq + i) * na + iy] += mk * ph[i];
            A[(iq + i) * na + it] += mk * xik * ph[i];
            A[r * na + iq + i] = A[(iq + i) * na + r] = mk * ph[i];
            for (size_t j = 0; j < n; j++) A[(iq + i) * na + iq + j] += mk * ph[i] * ph[j];
            acc[iq + i] += -mk * ph[i] * n0 + thd * thd * mk * ph[i] * yk[k];
        }
    }
    for (size_t i = 0; i < n; i++) {
        A[iy * na + iq + i] = A[(iq + i) * na + iy];
        A[it * na + iq + i] = A[(iq + i) * na + it];
    }
    if (cholesky_factor(A, na)) return FA_ELINALG;
    cholesky_solve(A, acc, na);
    return 0;
}

int fa_eom_rhs(double t, const double *y, double *dydt, void *params)
{
    return fa_eom_eval((fa_eom *)params, t, y, dydt, NULL);
}

int fa_eom_eval(fa_eom *w, double t, const double *y, double *dydt, fa_aux *auxp)
{
    const fa_model *m = w->m;
    const fa_spec *s = m->spec;
    const fa_layout *L = &m->lay;
    const fa_row_layout *rl = &m->rl;
    const size_t n = m->n_modes, ns = m->n_slosh;
    fa_aux local;
    fa_aux *aux = auxp ? auxp : &local;

    double tw = s->frozen ? 0.0 : t;
    size_t na = 2 + n + ns;
    if (!w->cache_valid || w->cache_tw != tw) {
        fa_model_row(m, tw, &w->hint_t, w->row, NULL, NULL);
        fa_row_totals(m, w->row, &w->mass, &w->xcg, &w->inertia);
        w->cache_valid = 0;
        if (s->equations != FA_EQ_FULL) { /* the full equations factor their own matrix */
            mass_matrix(m, w->row, w->mass, w->xcg, w->inertia, w->chol);
            if (cholesky_factor(w->chol, na)) return FA_ELINALG;
        }
        w->cache_valid = 1;
        w->cache_tw = tw;
    }
    const double *row = w->row;
    if (auxp) memcpy(aux->row, row, rl->len * sizeof *row);
    double M = w->mass, xcg = w->xcg;

    double th = y[FA_Y_THETA], thd = y[FA_Y_THETADOT];
    double vx = y[FA_Y_VX], vy = y[FA_Y_VY], h = y[FA_Y_H];
    double cth = cos(th), sth = sin(th);
    const double *q = y + L->q, *qd = y + L->qdot, *z = y + L->zeta, *zd = y + L->zetadot;
    double dl = y[L->delta], dld = y[L->deltadot], dldd = y[L->deltaddot];

    /* atmosphere and wind */
    fa_atmos at;
    fa_atmosphere(s->frozen ? s->launch_altitude : h, m->units, &at);
    double vw = s->wind.n ? fa_table_eval(&s->wind, h, &w->hint_wind) : 0.0;
    double ux = vx + vw * cth, uy = vy - vw * sth;
    double vmw = sqrt(ux * ux + uy * uy);
    double rho = s->aero_on ? at.density : 0.0;
    double qbar = 0.5 * rho * vmw * vmw;
    double mach = s->nominal_mach ? fa_table_eval(&s->nominal_mach_table, t, NULL)
                                  : vmw / at.speed_of_sound;
    double alpha_r = vmw > 0 ? atan2(-uy, ux) : 0.0;
    double Sref = s->ref_area;

    /* aerodynamic integrals at (tw, mach): bilinear in table time and Mach */
    double ar[3 + 4 * FA_MAX_MODES + 2 * FA_MAX_MODES * FA_MAX_MODES];
    {
        size_t al = m->al.len, im = 0;
        double wm = 0;
        if (m->nm > 1) {
            im = fa_bracket(m->mach, m->nm, mach, &w->hint_mach);
            wm = (mach - m->mach[im]) / (m->mach[im + 1] - m->mach[im]);
            if (wm < 0) wm = 0;
            if (wm > 1) wm = 1;
        }
        size_t jt = 0;
        double wt = 0;
        if (m->nt > 1) {
            size_t hh = w->hint_t;
            jt = fa_bracket(m->tt, m->nt, tw, &hh);
            wt = (tw - m->tt[jt]) / (m->tt[jt + 1] - m->tt[jt]);
            if (wt < 0) wt = 0;
            if (wt > 1) wt = 1;
        }
        const double *a00 = m->aero + (jt * m->nm + im) * al;
        const double *a01 = m->nm > 1 ? a00 + al : a00;
        const double *a10 = m->nt > 1 ? a00 + m->nm * al : a00;
        const double *a11 = m->nm > 1 ? a10 + al : a10;
        double c00 = (1 - wt) * (1 - wm), c01 = (1 - wt) * wm, c10 = wt * (1 - wm), c11 = wt * wm;
        for (size_t i = 0; i < al; i++)
            ar[i] = c00 * a00[i] + c01 * a01[i] + c10 * a10[i] + c11 * a11[i];
    }
    const fa_aero_layout *A = &m->al;
    double qs = qbar * Sref;
    double hrv = s->aero_pitch_damping ? 0.5 * rho * vmw * Sref : 0.0; /* q S / V */
    double hrv_el = 0.5 * rho * vmw * Sref;
    double a0 = ar[A->a0], a1c = ar[A->a1] - xcg * a0;
    double a2c = ar[A->a2] - 2 * xcg * ar[A->a1] + xcg * xcg * a0;
    double N = qs * alpha_r * a0 - hrv * thd * a1c;
    double MA = qs * alpha_r * a1c - hrv * thd * a2c;
    double QA[FA_MAX_MODES];
    for (size_t i = 0; i < n; i++) {
        double bi = ar[A->b + i], bxc = ar[A->bx + i] - xcg * bi;
        double cj = ar[A->c + i], cxc = ar[A->cx + i] - xcg * cj;
        N += qs * cj * q[i] - hrv_el * bi * qd[i];
        MA += qs * cxc * q[i] - hrv_el * bxc * qd[i];
        double Qi = qs * alpha_r * bi - hrv * thd * bxc;
        for (size_t j = 0; j < n; j++)
            Qi += qs * ar[A->d + i * n + j] * q[j] - hrv_el * ar[A->e + i * n + j] * qd[j];
        QA[i] = Qi;
    }
    double axial = qs * (s->axial_coeff.n ? fa_table_eval(&s->axial_coeff, mach, NULL) : 0.0);

    /* thrust, gimbal, engine inertia (MODEL.md §5.3) */
    double T = fa_thrust(s, t, at.pressure, &w->hint_thrust);
    double Tc = s->gimbaled_fraction * T;
    double lc = xcg - s->gimbal_station;
    double ug = 0;
    if (s->thrust_follower)
        for (size_t i = 0; i < n; i++) ug += row[rl->dphi_g + i] * q[i];
    double fxT, fyT;
    if (ug == 0) { /* rigid, or the follower term off: one sincos */
        fxT = Tc * cos(dl) + (T - Tc);
        fyT = -Tc * sin(dl);
    } else {
        fxT = Tc * cos(ug - dl) + (T - Tc) * cos(ug);
        fyT = Tc * sin(ug - dl) + (T - Tc) * sin(ug);
    }
    double MT = -lc * fyT;
    double fyE = 0, ME = 0;
    if (s->tail_wags_dog) {
        fyE = -s->engine_mass * s->engine_cg_offset * dldd;
        ME = (m->ig + s->engine_mass * s->engine_cg_offset * lc) * dldd;
    }
    double fx = fxT - axial;
    double ax = fx / M;
    double fy = N + fyT + fyE;
    double mcg = MA + MT + ME;
    double g = s->gravity_on ? m->g0 : 0.0;
    if (g > 0 && s->gravity_inverse_square) {
        double r0 = s->units == FA_UNITS_SI ? FA_EARTH_RADIUS_M : FA_EARTH_RADIUS_M / FA_FT;
        double rr = r0 / (r0 + h);
        g *= rr * rr;
    }
    double n0 = thd * vx + g * cth;

    /* right-hand side of the mass-matrix system (MODEL.md §6.3), solved with the cached
       factor */
    double *f = aux->acc;
    const size_t iy = 0, it = 1, iq = 2, iz = 2 + n;
    f[iy] = fy - M * g * cth - M * thd * vx;
    f[it] = mcg;
    for (size_t i = 0; i < n; i++) {
        double om = row[rl->omega + i], zt = row[rl->zeta + i], Mi = row[rl->gmass + i];
        double Qi = QA[i] + row[rl->phi_g + i] * (fyT + fyE);
        if (s->tail_wags_dog) Qi += m->ig * row[rl->dphi_g + i] * dldd;
        f[iq + i] = Qi - Mi * (2 * zt * om * qd[i] + om * om * q[i]);
    }
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k];
        double w2 = m->slosh_scaled[k] ? row[rl->sl_k + k] * fmax(ax, 0.0) : row[rl->sl_k + k];
        double kk = mk * w2, ck = 2 * row[rl->sl_zeta + k] * mk * sqrt(w2);
        double Ck = s->slosh_couple ? ax * mk * z[k] : 0.0;
        aux->slosh_force[k] = kk * z[k] + ck * zd[k];
        aux->slosh_couple[k] = Ck;
        const double *ph = row + rl->sl_phi + k * n, *dph = row + rl->sl_dphi + k * n;
        f[it] += Ck;
        f[iz + k] = -ck * zd[k] - kk * z[k] - mk * n0;
        for (size_t i = 0; i < n; i++) f[iq + i] += dph[i] * Ck - mk * ph[i] * n0;
    }
    double vxdot = thd * vy - g * sth + ax;
    if (s->equations == FA_EQ_FULL) {
        double kk[FA_MAX_SLOSH], ck[FA_MAX_SLOSH], Qf[FA_MAX_MODES], full[FA_MAX_ACC + 1];
        for (size_t k = 0; k < ns; k++) {
            double mk = row[rl->sl_mass + k];
            double w2 = m->slosh_scaled[k] ? row[rl->sl_k + k] * fmax(ax, 0.0) : row[rl->sl_k + k];
            kk[k] = mk * w2;
            ck[k] = 2 * row[rl->sl_zeta + k] * mk * sqrt(w2);
        }
        for (size_t i = 0; i < n; i++) {
            Qf[i] = QA[i] + row[rl->phi_g + i] * (fyT + fyE);
            if (s->tail_wags_dog) Qf[i] += m->ig * row[rl->dphi_g + i] * dldd;
        }
        if (full_equations(m, row, y, M, xcg, w->inertia, g, fx, fy, mcg, Qf, kk, ck, full))
            return FA_ELINALG;
        vxdot = full[0];
        memcpy(f, full + 1, na * sizeof *f);
    } else {
        cholesky_solve(w->chol, f, na);
    }

    /* rigid-body kinematics */
    dydt[FA_Y_R] = vx * cth - vy * sth;
    dydt[FA_Y_H] = vx * sth + vy * cth;
    dydt[FA_Y_VX] = vxdot;
    dydt[FA_Y_VY] = f[iy];
    dydt[FA_Y_THETA] = thd;
    dydt[FA_Y_THETADOT] = f[it];
    for (size_t i = 0; i < n; i++) {
        dydt[L->q + i] = qd[i];
        dydt[L->qdot + i] = f[iq + i];
    }
    for (size_t k = 0; k < ns; k++) {
        /* a drained tank has no slosh mass, and a tank slosh analogue needs the liquid settled
           by a positive axial acceleration (not so in a coast): the coordinate then stays
           where it was (the result carries a warning) */
        int frozen = !(row[rl->sl_mass + k] > 0) || (m->slosh_scaled[k] && !(ax > 0));
        dydt[L->zeta + k] = frozen ? 0.0 : zd[k];
        dydt[L->zetadot + k] = frozen ? 0.0 : f[iz + k];
    }

    /* sensors, autopilot (MODEL.md §7) */
    double thc_rate = 0;
    double thc = fa_theta_command(m, t, &thc_rate, &w->hint_pitch);
    double ths = th, thds = thd;
    for (size_t i = 0; i < n; i++) {
        ths += row[rl->dphi_att + i] * q[i];
        thds += row[rl->dphi_rate + i] * qd[i];
    }
    double KA = fa_table_eval(&s->gain_a, t, NULL), KR = fa_table_eval(&s->gain_r, t, NULL);
    double KI = s->gain_i.n ? fa_table_eval(&s->gain_i, t, NULL) : 0.0;
    double thf = ths + KR * (thds - (s->command_rate_feedforward ? thc_rate : 0.0));
    double eps = thc - thf;
    double xf1 = y[L->xf1], xf2 = y[L->xf2], xI = y[L->xi];
    const double *nu = s->filter_num, *de = s->filter_den;
    double yF = (nu[0] - nu[2] * de[0]) * xf1 + (nu[1] - nu[2] * de[1]) * xf2 + nu[2] * eps;
    double dc = 0;
    if (s->control_on) {
        double raw = KA * (yF + KI * xI);
        dc = raw;
        int sat = 0;
        if (dc > s->delta_max) { dc = s->delta_max; sat = 1; }
        if (dc < -s->delta_max) { dc = -s->delta_max; sat = 1; }
        dydt[L->xf1] = xf2;
        dydt[L->xf2] = -de[0] * xf1 - de[1] * xf2 + eps;
        /* anti-windup: freeze the integrator while saturated and pushing further */
        dydt[L->xi] = (sat && raw * KA * KI * eps > 0) ? 0.0 : eps;
    } else {
        dydt[L->xf1] = dydt[L->xf2] = dydt[L->xi] = 0;
    }
    /* third-order actuator (MODEL.md §7.3) */
    double ta = s->actuator_tau, wa = s->actuator_omega, za = s->actuator_zeta;
    double rate = dld;
    if (s->delta_rate_max > 0) {
        if (rate > s->delta_rate_max) rate = s->delta_rate_max;
        if (rate < -s->delta_rate_max) rate = -s->delta_rate_max;
    }
    dydt[L->delta] = rate;
    dydt[L->deltadot] = dldd;
    dydt[L->deltaddot] =
        (wa * wa * (dc - dl) - (2 * za * wa + wa * wa * ta) * dld - (1 + 2 * za * wa * ta) * dldd) / ta;

    if (auxp) {
        double vel = sqrt(vx * vx + vy * vy);
        /* on the pad the flight path is undefined: take it along the body (alpha = 0) */
        double gam = vel > 0 ? atan2(dydt[FA_Y_H], dydt[FA_Y_R]) : th;
        aux->tw = tw;
        aux->mass = M;
        aux->xcg = xcg;
        aux->inertia = w->inertia;
        aux->rho = at.density;
        aux->sound = at.speed_of_sound;
        aux->pressure = at.pressure;
        aux->wind = vw;
        aux->vmw = vmw;
        aux->q = qbar;
        aux->mach = mach;
        aux->velocity = vel;
        aux->gamma = gam;
        aux->alpha = th - gam;
        aux->alpha_r = alpha_r;
        aux->alpha_w = alpha_r - (th - gam);
        aux->theta_c = thc;
        aux->thetadot_c = thc_rate;
        aux->thrust = T;
        aux->tc = Tc;
        aux->fx = fx;
        aux->fy = fy;
        aux->mcg = mcg;
        aux->ax = ax;
        aux->normal = N;
        aux->axial = axial;
        aux->fy_thrust = fyT;
        aux->fy_engine = fyE;
        aux->delta_c = dc;
        aux->ny = f[iy] + thd * vx + g * cth;
    }
    return 0;
}
