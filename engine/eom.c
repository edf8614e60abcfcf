/* Equations of motion: MODEL.md §6.3 (baseline) and §6.2 (full), in one or two planes
 * (LOADS.md §1).  One evaluation is a sequence of named steps, each a static function below,
 * in this order:
 *   table time  -> the time row, mass totals and (baseline) the factored mass matrix, cached
 *                  per table time (tables_at), with the schedules of time: the attitude
 *                  command and the gains (schedules_at, used by the control step)
 *   state       -> the state vector unpacked (unpack): the trajectory and each plane's block
 *   air data    -> atmosphere, winds, airspeed, dynamic pressure, Mach (from the trajectory
 *                  plane), each plane's air-relative angle (alpha, beta)
 *   forces      -> the axial force and thrust (shared), then per plane: aerodynamics (§5.1),
 *                  gimbal side force and engine inertia (§5.3), the modal forces
 *   solve       -> per plane, the accelerations: the baseline right-hand side solved with
 *                  the factor cached for the table time (both planes have the same mass
 *                  matrix), or the full equations (pitch plane only) with their
 *                  state-dependent matrix
 *   derivatives -> kinematics (trajectory plane), per plane the elastic and slosh rates,
 *                  sensors, autopilot, actuator (§7)
 * The two planes run the same functions on their own blocks with plane-specific inputs: the
 * wind component (headwind or crosswind), gravity (normal component cos theta in pitch, none
 * in yaw), the attitude command (the pitch program, or 0 in yaw), the autopilot.  The
 * trajectory (altitude, speed, q, Mach, thrust, mass) is the pitch plane's: the yaw plane
 * does not act back on it (LOADS.md §1: cross-coupling neglected), so a flight's pitch plane
 * is the same, to the last bit, with or without the yaw plane.  Everything is inlined: one
 * evaluation is one function after compilation, one copy per mode count (eng_eom_eval). */
#include "internal.h"

#include <math.h>
#include <string.h>

/* Diagonal floor of a slosh mass relative to the vehicle mass (only for a drained tank). */
#define SLOSH_MASS_FLOOR 1e-12

/* Aerodynamic integrals of one (table time, Mach) record: eng_aero_layout.len at most. */
#define AERO_MAX (3 + 4 * FA_MAX_MODES + 2 * FA_MAX_MODES * FA_MAX_MODES)

/* ---- linear algebra --------------------------------------------------------------------- */

/* The full equations' dense Cholesky factor and solve: their matrix depends on the state, so
 * it is factored at every evaluation (the baseline matrix has a structure of its own,
 * eng_mass_factor below). */
#if defined(__GNUC__)
#define EOM_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define EOM_ALWAYS_INLINE static inline
#endif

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

/* ---- the mass matrix -------------------------------------------------------------------- */

/* The pitch-plane block of the mass matrix (MODEL.md §6.3) into A (na x na, row-major,
 * zeroed here), its rows and columns [Vy, theta, q[n], zeta[m]] starting at index off: the
 * baseline matrix is this block alone (off 0: eng_mass_matrix), the full equations' matrix
 * has the axial velocity before it (off 1) and adds their state-dependent terms. */
static inline void mass_block(const eng_model *m, const double *row, double M, double xcg,
                              double I, size_t off, size_t na, double *A)
{
    const eng_row_layout *rl = &m->rl;
    const size_t n = m->n_modes, ns = m->n_slosh;
    const size_t iy = off, it = off + 1, iq = off + 2, iz = off + 2 + n;
    memset(A, 0, na * na * sizeof *A);
    A[iy * na + iy] = M;
    A[it * na + it] = I;
    for (size_t i = 0; i < n; i++) A[(iq + i) * na + iq + i] = row[rl->gmass + i];
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k], xik = row[rl->sl_x + k] - xcg;
        const double *ph = row + rl->sl_phi + k * n;
        size_t r = iz + k;
        /* a drained tank has no slosh mass: keep the matrix definite, the DOF then decouples
           and stays at rest (its forcing is zero too) */
        A[r * na + r] = fmax(mk, SLOSH_MASS_FLOOR * M);
        A[r * na + iy] = A[iy * na + r] = mk;
        A[r * na + it] = A[it * na + r] = mk * xik;
        for (size_t i = 0; i < n; i++) {
            A[(iq + i) * na + iy] += mk * ph[i];
            A[(iq + i) * na + it] += mk * xik * ph[i];
            A[r * na + iq + i] = A[(iq + i) * na + r] = mk * ph[i];
            for (size_t j = 0; j < n; j++) A[(iq + i) * na + iq + j] += mk * ph[i] * ph[j];
        }
    }
    for (size_t i = 0; i < n; i++) {
        A[iy * na + iq + i] = A[(iq + i) * na + iy];
        A[it * na + iq + i] = A[(iq + i) * na + it];
    }
}

void eng_mass_matrix(const eng_model *m, const double *row, double M, double xcg,
                     double inertia, double *A)
{
    mass_block(m, row, M, xcg, inertia, 0, 2 + m->n_modes + m->n_slosh, A);
}

/* The baseline mass matrix factored in the order [zeta[m], Vy, theta, q[n]].  Eliminating
 * slosh DOF k (pivot m_k, its row m_k [v_k^T, 1] with v_k = [1, xi_k, phi_1k .. phi_nk])
 * takes m_k v_k v_k^T from the rest, and the matrix's rest is, by its table,
 *   diag(M, I, M_1 .. M_n) + sum_k m_k (v_k v_k^T - r_k r_k^T),   r_k = [1, xi_k, 0 .. 0]:
 * the Schur complement is block diagonal, exactly: the 2 x 2 rigid block of the vehicle
 * without its slosh masses, R = [[M - sum m_k, -sum m_k xi_k], [., I - sum m_k xi_k^2]], and the
 * generalized masses M_i (their sum m_k phi phi terms cancel).  The factor is therefore R's
 * LDL^T and the pivots M_i and m_k, computed once per table time; a solve is O(n m) products,
 * no division.  A drained tank (m_k = 0: no mass, no coupling, no force) has its DOF
 * decoupled and at rest.  The matrix is positive definite exactly when R is and every
 * M_i > 0, which is what this checks; -1 otherwise (as a Cholesky factor of the whole fails). */
EOM_ALWAYS_INLINE int mass_factor_n(const eng_model *m, const double *row, double M,
                                    double xcg, double inertia, eng_mass_factored *f,
                                    size_t n)
{
    const eng_row_layout *rl = &m->rl;
    double r00 = M, r01 = 0, r11 = inertia;
    for (size_t k = 0; k < m->n_slosh; k++) {
        double mk = row[rl->sl_mass + k], xik = row[rl->sl_x + k] - xcg;
        f->sl_inv[k] = mk > 0 ? 1.0 / mk : 0.0;
        f->sl_xi[k] = xik;
        if (!(mk > 0)) continue;
        r00 -= mk;
        r01 -= mk * xik;
        r11 -= mk * xik * xik;
    }
    if (!(r00 > 0)) return -1;
    double l = r01 / r00, d = r11 - l * r01;
    if (!(d > 0)) return -1;
    f->r_inv = 1.0 / r00;
    f->r_l = l;
    f->r_dinv = 1.0 / d;
    for (size_t i = 0; i < n; i++) {
        double Mi = row[rl->gmass + i];
        if (!(Mi > 0)) return -1;
        f->gm_inv[i] = 1.0 / Mi;
    }
    return 0;
}

/* Solve the baseline system in place: a holds the right-hand side [f_Y, f_theta, f_q[n],
 * f_zeta[m]] and becomes [Vy', theta'', q''[n], zeta''[m]]. */
EOM_ALWAYS_INLINE void mass_solve_n(const eng_model *m, const double *row,
                                    const eng_mass_factored *f, double *a, size_t n)
{
    const eng_row_layout *rl = &m->rl;
    const size_t ns = m->n_slosh, iz = 2 + n;
    for (size_t k = 0; k < ns; k++) { /* eliminate the slosh DOFs */
        if (f->sl_inv[k] == 0) continue;
        const double *ph = row + rl->sl_phi + k * n;
        double fz = a[iz + k];
        a[0] -= fz;
        a[1] -= f->sl_xi[k] * fz;
        for (size_t i = 0; i < n; i++) a[2 + i] -= ph[i] * fz;
    }
    double th = (a[1] - f->r_l * a[0]) * f->r_dinv; /* the rigid block by its LDL^T */
    a[0] = a[0] * f->r_inv - f->r_l * th;
    a[1] = th;
    for (size_t i = 0; i < n; i++) a[2 + i] *= f->gm_inv[i];
    for (size_t k = 0; k < ns; k++) { /* back: each slosh acceleration */
        if (f->sl_inv[k] == 0) {
            a[iz + k] = 0;
            continue;
        }
        const double *ph = row + rl->sl_phi + k * n;
        double u = a[0] + f->sl_xi[k] * a[1];
        for (size_t i = 0; i < n; i++) u += ph[i] * a[2 + i];
        a[iz + k] = a[iz + k] * f->sl_inv[k] - u;
    }
}

int eng_mass_factor(const eng_model *m, const double *row, double M, double xcg,
                    double inertia, eng_mass_factored *f)
{
    return mass_factor_n(m, row, M, xcg, inertia, f, m->n_modes);
}

void eng_mass_solve(const eng_model *m, const double *row, const eng_mass_factored *f,
                    double *a)
{
    mass_solve_n(m, row, f, a, m->n_modes);
}

/* ---- step: table time ------------------------------------------------------------------- */

/* The time row at tw, the mass totals and, for the baseline equations, the factored mass
 * matrix (eng_mass_factor) into w->cur: a cached entry of that table time, or the oldest
 * entry recomputed. */
EOM_ALWAYS_INLINE int tables_at(eng_eom *w, double tw, size_t n)
{
    for (unsigned i = 0; i < ENG_EOM_CACHE; i++)
        if (w->cache[i].valid && w->cache[i].tw == tw) {
            w->cur = &w->cache[i];
            return 0;
        }
    const eng_model *m = w->m;
    eng_eom_tables *c = &w->cache[w->cache_next];
    w->cache_next = (w->cache_next + 1) % ENG_EOM_CACHE;
    c->valid = c->t_valid = 0;
    eng_model_row(m, tw, &w->hint_t, c->row, NULL, NULL);
    eng_row_totals(m, c->row, &c->mass, &c->xcg, &c->inertia);
    if (m->spec->equations != FA_EQ_FULL) { /* the full equations factor their own matrix */
        if (mass_factor_n(m, c->row, c->mass, c->xcg, c->inertia, &c->fac, n))
            return FA_ELINALG;
    }
    c->valid = 1;
    c->tw = tw;
    w->cur = c;
    return 0;
}

/* The schedules of time at t into w->cur (the attitude command and each of the np planes'
 * gains), unless it holds them for t already: the RK stages that share a time share them. */
static inline void schedules_at(eng_eom *w, double t, size_t np)
{
    eng_eom_tables *c = w->cur;
    if (c->t_valid && c->t == t) return;
    const eng_model *m = w->m;
    c->thc_rate = 0;
    c->thc = eng_theta_command(m, t, &c->thc_rate, &w->hint_pitch);
    for (size_t pl = 0; pl < np; pl++) {
        const fa_autopilot *ap = &m->ap[pl];
        c->gain[pl][0] = fa_table_eval(&ap->gain_a, t, &w->hint_gain[pl][0]);
        c->gain[pl][1] = fa_table_eval(&ap->gain_r, t, &w->hint_gain[pl][1]);
        c->gain[pl][2] = ap->gain_i.n ? fa_table_eval(&ap->gain_i, t, &w->hint_gain[pl][2]) : 0.0;
    }
    c->t = t;
    c->t_valid = 1;
}

/* ---- step: state ------------------------------------------------------------------------ */

/* One plane's block of the state. */
typedef struct {
    double vy, th, thd;         /* lateral velocity (body axes), attitude and its rate */
    double gc;                  /* gravity's direction cosine normal to the axis (pitch:
                                   cos theta; yaw: 0, gravity lies in the trajectory plane) */
    const double *q, *qd;       /* [n] modal coordinates and rates */
    const double *z, *zd;       /* [m] slosh coordinates and rates */
    double xf1, xf2, xi;        /* filter and integrator */
    double dl, dld, dldd;       /* gimbal angle and its first two rates */
} eom_plane_state;

typedef struct {
    double h, vx;               /* altitude, axial velocity */
    double cth, sth;            /* of the trajectory-plane attitude theta */
    size_t np;                  /* planes flown */
    eom_plane_state p[FA_PLANES];
} eom_state;

static inline void unpack_plane(const fa_plane_layout *P, const double *y, eom_plane_state *ps)
{
    ps->vy = y[P->vy];
    ps->th = y[P->th];
    ps->thd = y[P->thd];
    ps->q = y + P->q;
    ps->qd = y + P->qdot;
    ps->z = y + P->zeta;
    ps->zd = y + P->zetadot;
    ps->xf1 = y[P->xf1];
    ps->xf2 = y[P->xf2];
    ps->xi = y[P->xi];
    ps->dl = y[P->delta];
    ps->dld = y[P->deltadot];
    ps->dldd = y[P->deltaddot];
}

static inline void unpack(const fa_layout *L, const double *y, eom_state *st)
{
    st->vx = y[FA_Y_VX];
    st->h = y[FA_Y_H];
    st->np = L->n_planes;
    unpack_plane(&L->plane[FA_PLANE_PITCH], y, &st->p[FA_PLANE_PITCH]);
    for (size_t pl = 1; pl < st->np; pl++) unpack_plane(&L->plane[pl], y, &st->p[pl]);
    st->cth = cos(st->p[FA_PLANE_PITCH].th);
    st->sth = sin(st->p[FA_PLANE_PITCH].th);
    st->p[FA_PLANE_PITCH].gc = st->cth;
    if (st->np > 1) st->p[FA_PLANE_YAW].gc = 0.0;
}

/* ---- step: air data --------------------------------------------------------------------- */

typedef struct {
    fa_atmos at;
    double wind[FA_PLANES]; /* headwind, crosswind at the altitude */
    double ux;              /* air-relative velocity along the axis */
    double vmw;             /* airspeed (velocity minus wind), trajectory plane */
    double rho;             /* density acting on the vehicle (0 with aerodynamics off) */
    double qbar, mach;
    double angle[FA_PLANES];/* air-relative rigid-body angle: alpha (pitch), beta (yaw) */
} eom_air;

static inline void air_data(eng_eom *w, double t, const eom_state *st, eom_air *air)
{
    const eng_model *m = w->m;
    const fa_spec *s = m->spec;
    fa_atmosphere(s->frozen ? s->launch_altitude : st->h, m->units, &air->at);
    double vw = s->wind.n ? fa_table_eval(&s->wind, st->h, &w->hint_wind) : 0.0;
    double ux = st->vx + vw * st->cth, uy = st->p[FA_PLANE_PITCH].vy - vw * st->sth;
    air->wind[FA_PLANE_PITCH] = vw;
    air->ux = ux;
    air->vmw = sqrt(ux * ux + uy * uy);
    air->rho = s->aero_on ? air->at.density : 0.0;
    air->qbar = 0.5 * air->rho * air->vmw * air->vmw;
    air->mach = s->nominal_mach ? fa_table_eval(&s->nominal_mach_table, t, &w->hint_nominal_mach)
                                : air->vmw / air->at.speed_of_sound;
    air->angle[FA_PLANE_PITCH] = air->vmw > 0 ? atan2(-uy, ux) : 0.0;
    if (st->np > 1) {
        /* the crosswind blows along the yaw plane's lateral axis, which the yaw attitude
           turns by psi (as the headwind's projection sin theta in pitch) */
        const eom_plane_state *Y = &st->p[FA_PLANE_YAW];
        double vc = s->crosswind.n ? fa_table_eval(&s->crosswind, st->h, &w->hint_cross) : 0.0;
        double uz_neg = vc * cos(Y->th) - Y->vy; /* -uz, +0 when both are 0 (beta = +0) */
        air->wind[FA_PLANE_YAW] = vc;
        air->angle[FA_PLANE_YAW] = air->vmw > 0 ? atan2(uz_neg, ux) : 0.0;
    }
}

/* ---- step: forces ----------------------------------------------------------------------- */

/* Forces and moments of one plane, moments about the c.g. */
typedef struct {
    double normal, moment;         /* aerodynamic normal force N and moment M_A */
    double Q[FA_MAX_MODES];        /* generalized forces of the modes (all sources) */
    double fy_thrust, m_thrust;    /* thrust side force at the gimbal and its moment */
    double fy_engine, m_engine;    /* engine inertia (tail wags dog) */
    double fy, mcg;                /* totals */
} eom_plane;

typedef struct {
    double axial;                  /* aerodynamic axial force */
    double thrust, tc;             /* total and gimbaled thrust */
    double fx_thrust;              /* thrust along the body axis */
    double fx, ax;                 /* axial force and acceleration */
    double g;                      /* gravity at the altitude */
    double kk[FA_MAX_SLOSH], ck[FA_MAX_SLOSH]; /* slosh springs and dampers at ax */
    eom_plane p[FA_PLANES];
} eom_forces;

/* The aerodynamic integrals at (tw, mach): bilinear in table time and Mach. */
static inline void aero_integrals(eng_eom *w, double tw, double mach, double *ar)
{
    const eng_model *m = w->m;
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

/* One plane's aerodynamic normal force, moment and modal forces (MODEL.md §5.1) from the
 * integrals ar, at the plane's air-relative angle alpha_r. */
EOM_ALWAYS_INLINE void aero_forces(const eng_model *m, const double *ar, const eom_air *air,
                                   double alpha_r, const eom_plane_state *ps, double xcg,
                                   eom_plane *P, size_t n)
{
    const fa_spec *s = m->spec;
    const eng_aero_layout *A = &m->al;
    const double *q = ps->q, *qd = ps->qd;
    double thd = ps->thd, Sref = s->ref_area;
    double qs = air->qbar * Sref;
    double hrv = s->aero_pitch_damping ? 0.5 * air->rho * air->vmw * Sref : 0.0; /* q S / V */
    double hrv_el = 0.5 * air->rho * air->vmw * Sref;
    double a0 = ar[A->a0], a1c = ar[A->a1] - xcg * a0;
    double a2c = ar[A->a2] - 2 * xcg * ar[A->a1] + xcg * xcg * a0;
    double N = qs * alpha_r * a0 - hrv * thd * a1c;
    double MA = qs * alpha_r * a1c - hrv * thd * a2c;
    for (size_t i = 0; i < n; i++) {
        double bi = ar[A->b + i], bxc = ar[A->bx + i] - xcg * bi;
        double cj = ar[A->c + i], cxc = ar[A->cx + i] - xcg * cj;
        N += qs * cj * q[i] - hrv_el * bi * qd[i];
        MA += qs * cxc * q[i] - hrv_el * bxc * qd[i];
        double Qi = qs * alpha_r * bi - hrv * thd * bxc;
        for (size_t j = 0; j < n; j++)
            Qi += qs * ar[A->d + i * n + j] * q[j] - hrv_el * ar[A->e + i * n + j] * qd[j];
        P->Q[i] = Qi;
    }
    P->normal = N;
    P->moment = MA;
}

/* One plane's thrust side force, gimbal and engine inertia (MODEL.md §5.3) with its modal
 * forces; returns the thrust along the body axis that this plane's deflections leave. */
EOM_ALWAYS_INLINE double plane_thrust(const eng_model *m, const double *row,
                                      const eom_plane_state *ps, double T, double Tc,
                                      double lc, eom_plane *P, size_t n)
{
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    const double *q = ps->q;
    double dl = ps->dl, dldd = ps->dldd;
    double ug = 0;
    if (s->thrust_follower)
        for (size_t i = 0; i < n; i++) ug += row[rl->dphi_g + i] * q[i];
    double fxT, fyT;
    if (ug == 0) { /* rigid, or the follower term off: one sincos */
        fxT = Tc * cos(dl) + (T - Tc);
        fyT = -Tc * sin(dl);
    } else {
        /* the fixed engines' share: none when every engine gimbals (the default), then the
           second sincos is not needed (0 cos ug and 0 sin ug are +0 and a zero of the sign
           of ug, for |ug| < pi/2: the same sums, bit for bit) */
        double Tf = T - Tc, cu = 1.0, su = copysign(0.0, ug);
        if (Tf != 0) {
            cu = cos(ug);
            su = sin(ug);
        }
        fxT = Tc * cos(ug - dl) + Tf * cu;
        fyT = Tc * sin(ug - dl) + Tf * su;
    }
    double MT = -lc * fyT;
    double fyE = 0, ME = 0;
    if (s->tail_wags_dog) {
        fyE = -s->engine_mass * s->engine_cg_offset * dldd;
        ME = (m->ig + s->engine_mass * s->engine_cg_offset * lc) * dldd;
    }
    P->fy_thrust = fyT;
    P->m_thrust = MT;
    P->fy_engine = fyE;
    P->m_engine = ME;
    P->fy = P->normal + fyT + fyE;
    P->mcg = P->moment + MT + ME;
    for (size_t i = 0; i < n; i++) {
        double Qi = P->Q[i] + row[rl->phi_g + i] * (fyT + fyE);
        if (s->tail_wags_dog) Qi += m->ig * row[rl->dphi_g + i] * dldd;
        P->Q[i] = Qi;
    }
    return fxT;
}

/* Slosh mass k's spring and damper at the axial acceleration ax (a tank's frequency scales
 * with ax, MODEL.md §10.1; a given slosh mass has its own). */
static inline void slosh_spring(const eng_model *m, const double *row, size_t k, double ax,
                                double *kk, double *ck)
{
    const eng_row_layout *rl = &m->rl;
    double mk = row[rl->sl_mass + k];
    double w2 = m->slosh_scaled[k] ? row[rl->sl_k + k] * fmax(ax, 0.0) : row[rl->sl_k + k];
    *kk = mk * w2;
    *ck = 2 * row[rl->sl_zeta + k] * mk * sqrt(w2);
}

/* Every force: the axial force, thrust and gravity (the trajectory plane's), then each
 * plane's aerodynamics and gimbal loads, and the slosh springs at the axial acceleration. */
EOM_ALWAYS_INLINE void forces(eng_eom *w, double t, double tw, const eom_state *st,
                              const eom_air *air, const double *row, eom_forces *F, size_t n)
{
    const eng_model *m = w->m;
    const fa_spec *s = m->spec;
    double ar[AERO_MAX];
    aero_integrals(w, tw, air->mach, ar);
    for (size_t pl = 0; pl < st->np; pl++)
        aero_forces(m, ar, air, air->angle[pl], &st->p[pl], w->cur->xcg, &F->p[pl], n);
    F->axial = air->qbar * s->ref_area *
               (s->axial_coeff.n ? fa_table_eval(&s->axial_coeff, air->mach, &w->hint_axial) : 0.0);
    double T = eng_thrust(s, t, air->at.pressure, &w->hint_thrust);
    double Tc = s->gimbaled_fraction * T;
    double lc = w->cur->xcg - s->gimbal_station;
    /* the axial thrust is the trajectory plane's (the yaw deflection's cosine loss is of
       second order and neglected with the other cross-couplings) */
    double fxT = plane_thrust(m, row, &st->p[FA_PLANE_PITCH], T, Tc, lc, &F->p[FA_PLANE_PITCH], n);
    for (size_t pl = 1; pl < st->np; pl++)
        plane_thrust(m, row, &st->p[pl], T, Tc, lc, &F->p[pl], n);
    F->thrust = T;
    F->tc = Tc;
    F->fx_thrust = fxT;
    F->fx = fxT - F->axial;
    F->ax = F->fx / w->cur->mass;
    double g = s->gravity_on ? m->g0 : 0.0;
    if (g > 0 && s->gravity_inverse_square) {
        double r0 = s->units == FA_UNITS_SI ? FA_EARTH_RADIUS_M : FA_EARTH_RADIUS_M / FA_FT;
        double rr = r0 / (r0 + st->h);
        g *= rr * rr;
    }
    F->g = g;
    for (size_t k = 0; k < m->n_slosh; k++) slosh_spring(m, row, k, F->ax, &F->kk[k], &F->ck[k]);
}

/* ---- step: solve ------------------------------------------------------------------------ */

/* Baseline equations (MODEL.md §6.3) of one plane: the right-hand side [Vy', theta'', q''[n],
 * zeta''[m]] into the plane's aux->acc, to be solved with the cached factor (solve_planes);
 * its slosh forces and couples into the plane's aux. */
EOM_ALWAYS_INLINE void rhs_baseline(const eng_eom *w, const double *row, double vx,
                                    const eom_plane_state *ps, const eom_forces *F,
                                    const eom_plane *P, eng_aux_plane *ap, size_t n)
{
    const eng_model *m = w->m;
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    const size_t ns = m->n_slosh;
    const size_t iy = 0, it = 1, iq = 2, iz = 2 + n;
    const double *q = ps->q, *qd = ps->qd, *z = ps->z, *zd = ps->zd;
    double *acc = ap->acc;
    double M = w->cur->mass, g = F->g, ax = F->ax;
    double n0 = ps->thd * vx + g * ps->gc;
    acc[iy] = P->fy - M * g * ps->gc - M * ps->thd * vx;
    acc[it] = P->mcg;
    for (size_t i = 0; i < n; i++) {
        double om = row[rl->omega + i], zt = row[rl->zeta + i], Mi = row[rl->gmass + i];
        acc[iq + i] = P->Q[i] - Mi * (2 * zt * om * qd[i] + om * om * q[i]);
    }
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k], kk = F->kk[k], ck = F->ck[k];
        double Ck = s->slosh_couple ? ax * mk * z[k] : 0.0;
        ap->slosh_force[k] = kk * z[k] + ck * zd[k];
        ap->slosh_couple[k] = Ck;
        const double *ph = row + rl->sl_phi + k * n, *dph = row + rl->sl_dphi + k * n;
        acc[it] += Ck;
        acc[iz + k] = -ck * zd[k] - kk * z[k] - mk * n0;
        for (size_t i = 0; i < n; i++) acc[iq + i] += dph[i] * Ck - mk * ph[i] * n0;
    }
}

/* The baseline accelerations of the planes p0 .. np-1 from their right-hand sides in place,
 * with the factor cached for the table time. */
EOM_ALWAYS_INLINE void solve_planes(const eng_eom *w, eng_aux *aux, size_t p0, size_t np,
                                    size_t n)
{
    for (size_t pl = p0; pl < np; pl++)
        mass_solve_n(w->m, w->cur->row, &w->cur->fac, aux->p[pl].acc, n);
}

/* Full ("Lagrangian-consistent") equations of the pitch plane, MODEL.md §6.2: the
 * accelerations [Vx', Vy', theta'', q'', zeta''] from the (3+n+m) kinetic-energy matrix,
 * which depends on the state through S_y = sum m_k y_k and the q_i.  No caching
 * (state-dependent).  The slosh stiffness uses a_x = F_x/M (the §6.3 value) to avoid an
 * algebraic loop.  Writes Vx' to *vxdot and the rest to ap->acc [2+n+m]; the slosh forces and
 * couples into ap (as baseline). */
static inline int solve_full(const eng_eom *w, const double *row, const eom_state *st,
                             const eom_forces *F, double *vxdot, eng_aux_plane *ap)
{
    const eng_model *m = w->m;
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    const size_t n = m->n_modes, ns = m->n_slosh, na = 3 + n + ns;
    const size_t ix = 0, iy = 1, it = 2, iq = 3, iz = 3 + n;
    const eom_plane_state *ps = &st->p[FA_PLANE_PITCH];
    const eom_plane *P = &F->p[FA_PLANE_PITCH];
    const double *q = ps->q, *qd = ps->qd, *z = ps->z, *zd = ps->zd;
    double M = w->cur->mass, g = F->g, ax = F->ax;
    double thd = ps->thd, vx = st->vx, vy = ps->vy;
    double cth = st->cth, sth = st->sth, n0 = thd * vx + g * cth;
    double A[(ENG_MAX_ACC + 1) * (ENG_MAX_ACC + 1)], b[ENG_MAX_ACC + 1];
    mass_block(m, row, M, w->cur->xcg, w->cur->inertia, 1, na, A);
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
    A[it * na + it] += Syy;
    A[it * na + it] += Mqq;
    b[ix] = F->fx - M * g * sth + M * thd * vy + 2 * thd * Syd;
    b[iy] = P->fy - M * g * cth - M * thd * vx + thd * thd * Sy;
    b[it] = P->mcg + (g * sth - thd * vy) * Sy - 2 * thd * (Syyd + Mqqd);
    for (size_t i = 0; i < n; i++) {
        double Mi = row[rl->gmass + i], om = row[rl->omega + i], zt = row[rl->zeta + i];
        b[iq + i] = P->Q[i] - Mi * (2 * zt * om * qd[i] + om * om * q[i]) +
                    thd * thd * Mi * q[i];
    }
    for (size_t k = 0; k < ns; k++) {
        double mk = row[rl->sl_mass + k], kk = F->kk[k], ck = F->ck[k];
        ap->slosh_force[k] = kk * z[k] + ck * zd[k];
        ap->slosh_couple[k] = s->slosh_couple ? ax * mk * z[k] : 0.0;
        const double *ph = row + rl->sl_phi + k * n;
        b[iz + k] = -ck * zd[k] - kk * z[k] - mk * n0 + thd * thd * mk * yk[k];
        for (size_t i = 0; i < n; i++)
            b[iq + i] += -mk * ph[i] * n0 + thd * thd * mk * ph[i] * yk[k];
    }
    if (cholesky_factor(A, na)) return FA_ELINALG;
    cholesky_solve(A, b, na);
    *vxdot = b[0];
    memcpy(ap->acc, b + 1, (na - 1) * sizeof *ap->acc);
    return 0;
}

/* ---- step: derivatives ------------------------------------------------------------------ */

/* Kinematics of the trajectory plane. */
static inline void kinematics(const eom_state *st, double vxdot, double *dydt)
{
    const eom_plane_state *P = &st->p[FA_PLANE_PITCH];
    dydt[FA_Y_R] = st->vx * st->cth - P->vy * st->sth;
    dydt[FA_Y_H] = st->vx * st->sth + P->vy * st->cth;
    dydt[FA_Y_VX] = vxdot;
}

/* One plane's rigid, elastic and slosh rates from its accelerations acc. */
EOM_ALWAYS_INLINE void rates(const eng_model *m, const fa_plane_layout *L, const double *row,
                             const eom_plane_state *ps, const double *acc, double ax,
                             double *dydt, size_t n)
{
    const eng_row_layout *rl = &m->rl;
    const size_t ns = m->n_slosh;
    const size_t iy = 0, it = 1, iq = 2, iz = 2 + n;
    dydt[L->vy] = acc[iy];
    dydt[L->th] = ps->thd;
    dydt[L->thd] = acc[it];
    for (size_t i = 0; i < n; i++) {
        dydt[L->q + i] = ps->qd[i];
        dydt[L->qdot + i] = acc[iq + i];
    }
    for (size_t k = 0; k < ns; k++) {
        /* a drained tank has no slosh mass, and a tank slosh analogue needs the liquid settled
           by a positive axial acceleration (not so in a coast): the coordinate then stays
           where it was (the result carries a warning) */
        int frozen = !(row[rl->sl_mass + k] > 0) || (m->slosh_scaled[k] && !(ax > 0));
        dydt[L->zeta + k] = frozen ? 0.0 : ps->zd[k];
        dydt[L->zetadot + k] = frozen ? 0.0 : acc[iz + k];
    }
}

/* One plane's sensors, autopilot (MODEL.md §7) and third-order actuator (§7.3): their state
 * rates for the attitude command thc (rate thc_rate) and the gains K = {K_A, K_R, K_I} at
 * the time; returns the gimbal command. */
EOM_ALWAYS_INLINE double control(const eng_model *m, const fa_autopilot *ap,
                                 const fa_plane_layout *L, const double *row,
                                 const eom_plane_state *ps, double thc, double thc_rate,
                                 const double K[3], double *dydt, size_t n)
{
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    double ths = ps->th, thds = ps->thd;
    for (size_t i = 0; i < n; i++) {
        ths += row[rl->dphi_att + i] * ps->q[i];
        thds += row[rl->dphi_rate + i] * ps->qd[i];
    }
    double KA = K[0], KR = K[1], KI = K[2];
    double thf = ths + KR * (thds - (s->command_rate_feedforward ? thc_rate : 0.0));
    double eps = thc - thf;
    double xf1 = ps->xf1, xf2 = ps->xf2, xI = ps->xi;
    const double *nu = ap->filter_num, *de = ap->filter_den;
    double yF = (nu[0] - nu[2] * de[0]) * xf1 + (nu[1] - nu[2] * de[1]) * xf2 + nu[2] * eps;
    double dc = 0;
    if (s->control_on) {
        double raw = KA * (yF + KI * xI);
        dc = raw;
        int sat = 0;
        if (dc > ap->delta_max) { dc = ap->delta_max; sat = 1; }
        if (dc < -ap->delta_max) { dc = -ap->delta_max; sat = 1; }
        dydt[L->xf1] = xf2;
        dydt[L->xf2] = -de[0] * xf1 - de[1] * xf2 + eps;
        /* anti-windup: freeze the integrator while saturated and pushing further */
        dydt[L->xi] = (sat && raw * KA * KI * eps > 0) ? 0.0 : eps;
    } else {
        dydt[L->xf1] = dydt[L->xf2] = dydt[L->xi] = 0;
    }
    /* third-order actuator (MODEL.md §7.3) */
    double dl = ps->dl, dld = ps->dld, dldd = ps->dldd;
    double ta = ap->actuator_tau, wa = ap->actuator_omega, za = ap->actuator_zeta;
    double rate = dld;
    if (ap->delta_rate_max > 0) {
        if (rate > ap->delta_rate_max) rate = ap->delta_rate_max;
        if (rate < -ap->delta_rate_max) rate = -ap->delta_rate_max;
    }
    dydt[L->delta] = rate;
    dydt[L->deltadot] = dldd;
    dydt[L->deltaddot] = (wa * wa * (dc - dl) - (2 * za * wa + wa * wa * ta) * dld -
                          (1 + 2 * za * wa * ta) * dldd) / ta;
    return dc;
}

/* The evaluation's diagnostics (flight.c samples them, loads.c uses them). */
static inline void diagnostics(const eng_eom *w, double tw, const eom_state *st,
                               const eom_air *air, const eom_forces *F, const double *dydt,
                               eng_aux *aux)
{
    double vx = st->vx;
    const eom_plane_state *Pp = &st->p[FA_PLANE_PITCH];
    double vy = Pp->vy, th = Pp->th;
    double vel = sqrt(vx * vx + vy * vy);
    /* on the pad the flight path is undefined: take it along the body (alpha = 0) */
    double gam = vel > 0 ? atan2(dydt[FA_Y_H], dydt[FA_Y_R]) : th;
    aux->tw = tw;
    aux->n_planes = st->np;
    aux->mass = w->cur->mass;
    aux->xcg = w->cur->xcg;
    aux->inertia = w->cur->inertia;
    aux->rho = air->at.density;
    aux->sound = air->at.speed_of_sound;
    aux->pressure = air->at.pressure;
    aux->vmw = air->vmw;
    aux->q = air->qbar;
    aux->mach = air->mach;
    aux->velocity = vel;
    aux->gamma = gam;
    aux->thrust = F->thrust;
    aux->tc = F->tc;
    aux->fx = F->fx;
    aux->fx_thrust = F->fx_thrust;
    aux->ax = F->ax;
    aux->axial = F->axial;
    for (size_t pl = 0; pl < st->np; pl++) {
        eng_aux_plane *ap = &aux->p[pl];
        const eom_plane *P = &F->p[pl];
        const eom_plane_state *ps = &st->p[pl];
        ap->wind = air->wind[pl];
        ap->alpha_r = air->angle[pl];
        /* the rigid (inertial) angle: theta - gamma in pitch; in yaw the angle of the body
           to the velocity, -atan2(Vz, Vx) (the same form: theta - gamma = -atan2(Vy, Vx)) */
        ap->alpha = pl == FA_PLANE_PITCH ? th - gam : (vel > 0 ? atan2(-ps->vy, vx) : 0.0);
        ap->fy = P->fy;
        ap->mcg = P->mcg;
        ap->normal = P->normal;
        ap->fy_thrust = P->fy_thrust;
        ap->fy_engine = P->fy_engine;
        ap->ny = ap->acc[0] + ps->thd * vx + F->g * ps->gc;
    }
}

/* ---- one evaluation --------------------------------------------------------------------- */

int eng_eom_rhs(double t, const double *y, double *dydt, void *params)
{
    return eng_eom_eval((eng_eom *)params, t, y, dydt, NULL);
}

/* One evaluation for n bending modes (m->n_modes): always inlined into eng_eom_eval's cases,
 * where n is a constant. */
EOM_ALWAYS_INLINE int eom_eval_n(eng_eom *w, double t, const double *y, double *dydt,
                                 eng_aux *auxp, size_t n)
{
    const eng_model *m = w->m;
    const fa_spec *s = m->spec;
    eng_aux local;
    eng_aux *aux = auxp ? auxp : &local;

    double tw = s->frozen ? 0.0 : t;
    if (tables_at(w, tw, n)) return FA_ELINALG;
    const double *row = w->cur->row;
    if (auxp) memcpy(aux->row, row, m->rl.len * sizeof *row);

    eom_state st;
    unpack(&m->lay, y, &st);
    eom_air air;
    air_data(w, t, &st, &air);
    eom_forces F;
    forces(w, t, tw, &st, &air, row, &F, n);

    double vxdot = st.p[FA_PLANE_PITCH].thd * st.p[FA_PLANE_PITCH].vy - F.g * st.sth + F.ax;
    int full = s->equations == FA_EQ_FULL;
    if (full) {
        if (solve_full(w, row, &st, &F, &vxdot, &aux->p[FA_PLANE_PITCH])) return FA_ELINALG;
    } else {
        rhs_baseline(w, row, st.vx, &st.p[FA_PLANE_PITCH], &F, &F.p[FA_PLANE_PITCH],
                     &aux->p[FA_PLANE_PITCH], n);
    }
    for (size_t pl = 1; pl < st.np; pl++) /* fa_spec_check: the full equations fly one plane */
        rhs_baseline(w, row, st.vx, &st.p[pl], &F, &F.p[pl], &aux->p[pl], n);
    solve_planes(w, aux, full ? 1 : 0, st.np, n);
    kinematics(&st, vxdot, dydt);

    schedules_at(w, t, st.np);
    double thc = w->cur->thc, thc_rate = w->cur->thc_rate;
    for (size_t pl = 0; pl < st.np; pl++) {
        const fa_plane_layout *L = &m->lay.plane[pl];
        rates(m, L, row, &st.p[pl], aux->p[pl].acc, F.ax, dydt, n);
        /* the yaw plane holds the trajectory plane: its attitude command is 0 */
        double c = pl == FA_PLANE_PITCH ? thc : 0.0, cr = pl == FA_PLANE_PITCH ? thc_rate : 0.0;
        aux->p[pl].delta_c = control(m, &m->ap[pl], L, row, &st.p[pl], c, cr,
                                     w->cur->gain[pl], dydt, n);
        aux->p[pl].cmd = c;
        aux->p[pl].cmd_rate = cr;
    }
    if (auxp) diagnostics(w, tw, &st, &air, &F, dydt, aux);
    return 0;
}

/* Dispatched on the mode count: each count the engine accepts (0 .. FA_MAX_MODES) has its own
 * copy of the evaluation, where the loops over the modes have a constant length that the
 * compiler unrolls (the example campaign: 9 % fewer instructions per member, 10-15 % less
 * time); the same operations in the same order, so the results are those of the loops, bit
 * for bit. */
_Static_assert(FA_MAX_MODES == 8, "eng_eom_eval has a case for each mode count up to 8");
int eng_eom_eval(eng_eom *w, double t, const double *y, double *dydt, eng_aux *auxp)
{
#define CASE(N) case N: return eom_eval_n(w, t, y, dydt, auxp, N)
    switch (w->m->n_modes) {
        CASE(0); CASE(1); CASE(2); CASE(3); CASE(4); CASE(5); CASE(6); CASE(7); CASE(8);
    default: return eom_eval_n(w, t, y, dydt, auxp, w->m->n_modes);
    }
#undef CASE
}
