/* Model building: mesh (mesh.c), time-tabulated mass distribution (MODEL.md §4), tank slosh
 * parameters (§10.1), bending modes (§9, beam.c), distributed aerodynamics (§5.1).
 * Everything the equations of motion need per table time goes into one row vector, so the
 * right-hand side interpolates one contiguous array. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Remaining propellant below this fraction of the load counts as a drained tank. */
#define DRAINED_FRACTION 1e-9
/* First root of J1' (MODEL.md §10.1). */
#define SLOSH_XI1 1.841184
/* Floor on the structure's mass per length, as a fraction of the mean: the consistent mass
 * matrix must stay positive definite where the spec leaves a gap between segments. */
#define MASS_FLOOR_FRACTION 1e-6

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- mesh ------------------------------------------------------------------------------ */

/* Add mass `mass` spread uniformly over [a, b] to per-length element masses. */
static void spread(const eng_model *m, double *em, double a, double b, double mass)
{
    if (b <= a || mass == 0) return;
    double lin = mass / (b - a);
    for (size_t e = 0; e < m->ne; e++) {
        double lo = fmax(a, m->x[e]), hi = fmin(b, m->x[e + 1]);
        if (hi > lo) em[e] += lin * (hi - lo) / (m->x[e + 1] - m->x[e]);
    }
}

/* ---- tank slosh (MODEL.md §10.1) ------------------------------------------------------- */

typedef struct {
    double m1, x1, kappa, m0, x0a, x0b;
} tank_state;

static void tank_at(const fa_spec *s, const fa_tank *k, double used_total, tank_state *ts)
{
    double w = k->mass0 - k->flow_fraction * used_total;
    /* a drained tank: the integral of the flow leaves a round-off residue, which would be a
       vanishing slosh mass floating free after burnout */
    if (w <= DRAINED_FRACTION * k->mass0) w = 0;
    double R = k->radius, area = FA_PI * R * R;
    double h = w / (k->density * area);
    memset(ts, 0, sizeof *ts);
    if (w <= 0) return;
    double xi = SLOSH_XI1;
    double th = tanh(xi * h / R);
    double m1 = 0, z1 = 0;
    if (k->slosh) {
        m1 = w * 2 * R * th / (xi * (xi * xi - 1) * h);
        z1 = h / 2 - (2 * R / xi) * tanh(xi * h / (2 * R));
        ts->kappa = xi * th / R;
    }
    double m0 = w - m1;
    double z0 = m0 > 0 ? -m1 * z1 / m0 : 0;
    ts->m1 = m1;
    ts->x1 = k->x_bottom + h / 2 + z1;
    ts->m0 = m0;
    ts->x0a = fmax(0.0, k->x_bottom + z0);
    ts->x0b = fmin(s->length, k->x_bottom + h + z0);
}

/* ---- aero nodal coefficients ------------------------------------------------------------ */

static double aero_component(const fa_aero_component *c, double x, double cn)
{
    switch (c->kind) {
    case FA_AERO_NOSE_LINEAR: {
        double ln = c->x1 - c->x0;
        return (x >= c->x0 && x <= c->x1) ? cn * 2 * (c->x1 - x) / (ln * ln) : 0;
    }
    case FA_AERO_EXP_DECAY:
        return x < c->x1 ? cn / c->decay_length * exp(-(c->x1 - x) / c->decay_length) : 0;
    case FA_AERO_UNIFORM:
        return (x >= c->x0 && x <= c->x1) ? cn / (c->x1 - c->x0) : 0;
    }
    return 0;
}

/* Per element, the integrals of c(x) times the two linear hat functions, by 5-point
 * Gauss-Legendre on each piece between component breakpoints (exact for the polynomial
 * components, 1e-10 relative for the exponential on 2-ft elements). */
static void aero_elements(const eng_model *m, const fa_spec *s, double mach, double *out)
{
    static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                 0.5384693101056831, 0.9061798459386640};
    static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                 0.4786286704993665, 0.2369268850561891};
    double cn[FA_MAX_AERO];
    size_t na = s->n_aero < FA_MAX_AERO ? s->n_aero : FA_MAX_AERO;
    for (size_t i = 0; i < na; i++) cn[i] = fa_table_eval(&s->aero[i].cn_alpha, mach, NULL);
    for (size_t e = 0; e < m->ne; e++) {
        double xa = m->x[e], xb = m->x[e + 1], l = xb - xa;
        double brk[2 + 2 * FA_MAX_AERO];
        size_t nb = 0;
        brk[nb++] = xa;
        for (size_t i = 0; i < na; i++) {
            double p[2] = {s->aero[i].x0, s->aero[i].x1};
            for (int k = 0; k < 2; k++)
                if (p[k] > xa && p[k] < xb) brk[nb++] = p[k];
        }
        brk[nb++] = xb;
        qsort(brk, nb, sizeof *brk, cmp_double);
        double ia = 0, ib = 0;
        for (size_t p = 0; p + 1 < nb; p++) {
            double lo = brk[p], hi = brk[p + 1];
            if (hi <= lo) continue;
            for (int g = 0; g < 5; g++) {
                double xx = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gx[g];
                double wq = 0.5 * (hi - lo) * gw[g];
                double c = 0;
                for (size_t i = 0; i < na; i++) c += aero_component(&s->aero[i], xx, cn[i]);
                double r = (xx - xa) / l;
                ia += wq * c * (1 - r);
                ib += wq * c * r;
            }
        }
        out[2 * e] = ia;
        out[2 * e + 1] = ib;
    }
}

static int build_mach_grid(eng_model *m, const fa_spec *s)
{
    size_t n = 0;
    for (size_t i = 0; i < s->n_aero; i++) n += s->aero[i].cn_alpha.n;
    if (n == 0) n = 1;
    double *g = fa_malloc(m->alloc, n * sizeof *g);
    if (!g) return FA_ENOMEM;
    size_t k = 0;
    for (size_t i = 0; i < s->n_aero; i++)
        for (size_t j = 0; j < s->aero[i].cn_alpha.n; j++) g[k++] = s->aero[i].cn_alpha.x[j];
    if (k == 0) g[k++] = 0.0;
    qsort(g, k, sizeof *g, cmp_double);
    size_t u = 0;
    for (size_t i = 0; i < k; i++)
        if (u == 0 || g[i] > g[u - 1]) g[u++] = g[i];
    m->mach = g;
    m->nm = u;
    return FA_OK;
}

/* ---- rows ------------------------------------------------------------------------------- */

static void layouts(eng_model *m)
{
    size_t n = m->n_modes, k = m->n_slosh, o = 0;
    eng_row_layout *r = &m->rl;
    r->ms0 = o++; r->ms1 = o++; r->ms2 = o++;
    r->omega = o; o += n; r->zeta = o; o += n; r->gmass = o; o += n;
    r->phi_g = o; o += n; r->dphi_g = o; o += n; r->dphi_att = o; o += n; r->dphi_rate = o; o += n;
    r->sl_mass = o; o += k; r->sl_x = o; o += k; r->sl_k = o; o += k; r->sl_zeta = o; o += k;
    r->sl_phi = o; o += k * n; r->sl_dphi = o; o += k * n;
    r->len = o;
    eng_aero_layout *a = &m->al;
    o = 0;
    a->a0 = o++; a->a1 = o++; a->a2 = o++;
    a->b = o; o += n; a->bx = o; o += n; a->c = o; o += n; a->cx = o; o += n;
    a->d = o; o += n * n; a->e = o; o += n * n;
    a->len = o;
}

/* Totals of structure (elements + points) at one table time: mass, first and second moment
 * about station 0.  Piecewise-constant mass per element: exact integrals. */
static void structure_totals(const eng_model *m, const double *em, double *M0, double *M1,
                             double *M2)
{
    double a = 0, b = 0, c = 0;
    for (size_t e = 0; e < m->ne; e++) {
        double xa = m->x[e], xb = m->x[e + 1];
        a += em[e] * (xb - xa);
        b += em[e] * (xb * xb - xa * xa) / 2;
        c += em[e] * (xb * xb * xb - xa * xa * xa) / 3;
    }
    for (size_t p = 0; p < m->np; p++) {
        a += m->pts[p].mass;
        b += m->pts[p].mass * m->pts[p].x;
        c += m->pts[p].mass * m->pts[p].x * m->pts[p].x + m->pts[p].inertia;
    }
    *M0 = a; *M1 = b; *M2 = c;
}

/* Project the given modes (on their own stations) onto the mesh nodes. */
static void given_modes_at(const eng_model *m, const fa_modes_given *g, size_t j, double *out,
                           double *omega2, double *gmass, double *zeta)
{
    size_t n = m->n_modes;
    for (size_t i = 0; i < n; i++) {
        size_t row = (j * g->n_modes + i) * g->n_stations;
        fa_table sh = {g->n_stations, g->stations, g->shape + row};
        fa_table sl = {g->n_stations, g->stations, g->slope + row};
        size_t h1 = 0, h2 = 0;
        for (size_t s = 0; s < m->nn; s++) {
            out[i * 2 * m->nn + 2 * s] = fa_table_eval(&sh, m->x[s], &h1);
            out[i * 2 * m->nn + 2 * s + 1] = fa_table_eval(&sl, m->x[s], &h2);
        }
        double w = 2 * FA_PI * g->frequency_hz[j * g->n_modes + i];
        omega2[i] = w * w;
        gmass[i] = g->generalized_mass[j * g->n_modes + i];
        zeta[i] = g->damping[j * g->n_modes + i];
    }
}

/* Sizes and layouts: modes, slosh masses, state and row layouts, table times used. */
static int dimensions(eng_model *m, const fa_spec *s, fa_error *err)
{
    m->n_modes = s->modes_given ? s->modes_given->n_modes : s->n_modes;
    if (m->n_modes > FA_MAX_MODES) m->n_modes = FA_MAX_MODES;
    size_t ns = 0;
    for (size_t i = 0; i < s->n_tanks; i++) ns += s->tanks[i].slosh ? 1 : 0;
    ns += s->n_slosh_given;
    if (ns > FA_MAX_SLOSH) {
        fa_error_set(err, FA_ESPEC, "tanks", "at most %d slosh masses", FA_MAX_SLOSH);
        return FA_ESPEC;
    }
    m->n_slosh = ns;
    fa_layout_init_planes(&m->lay, m->n_modes, ns,
                          fa_spec_flies_yaw(s, m->n_modes, ns) ? 2 : 1);
    for (int pl = 0; pl < FA_PLANES; pl++) fa_spec_autopilot(s, pl, &m->ap[pl]);
    layouts(m);
    m->np = s->n_points;
    m->pts = s->points;
    m->ig = s->engine_inertia + s->engine_mass * s->engine_cg_offset * s->engine_cg_offset;
    /* tables past the end of the flight are never read: stop at the first time beyond
       t_final (it is still needed to interpolate up to t_final) */
    m->nt = s->n_table_times;
    for (size_t j = 0; j < s->n_table_times; j++)
        if (s->table_times[j] > s->t_final) {
            m->nt = j + 1;
            break;
        }
    if (s->frozen) m->nt = 1;
    m->tt = s->table_times;
    return FA_OK;
}

/* Slosh masses: tanks first, then the given ones; which scale with the axial acceleration. */
static void slosh_names(eng_model *m, const fa_spec *s)
{
    size_t k = 0;
    for (size_t i = 0; i < s->n_tanks; i++)
        if (s->tanks[i].slosh) {
            m->slosh_scaled[k] = 1;
            memcpy(m->slosh_names[k++], s->tanks[i].name, 32);
        }
    for (size_t i = 0; i < s->n_slosh_given; i++)
        memcpy(m->slosh_names[k++], s->slosh_given[i].name, 32);
}

/* Mass at table time j (MODEL.md §4): the structure and liquid per element into em, the
 * totals and the slosh masses (their stations into sx) into row. */
static void mass_at(const eng_model *m, const fa_spec *s, size_t j, double *em, double *row,
                    double *sx)
{
    size_t ne = m->ne;
    double t = s->table_times[j];
    double used = eng_propellant_used(s, t);
    for (size_t g = 0; g < s->n_segments; g++)
        spread(m, em, s->segments[g].x0, s->segments[g].x1, s->segments[g].mass);
    double sm[FA_MAX_SLOSH];
    size_t k = 0;
    for (size_t i = 0; i < s->n_tanks; i++) {
        tank_state ts;
        tank_at(s, &s->tanks[i], used, &ts);
        spread(m, em, ts.x0a, ts.x0b, ts.m0);
        if (s->tanks[i].slosh) {
            sm[k] = ts.m1;
            sx[k] = ts.x1;
            row[m->rl.sl_k + k] = ts.kappa;
            row[m->rl.sl_zeta + k] = s->tanks[i].slosh_damping;
            k++;
        }
    }
    for (size_t i = 0; i < s->n_slosh_given; i++) {
        const fa_slosh_given *g = &s->slosh_given[i];
        double w = 2 * FA_PI * fa_table_eval(&g->frequency_hz, t, NULL);
        sm[k] = fa_table_eval(&g->mass, t, NULL);
        sx[k] = fa_table_eval(&g->station, t, NULL);
        row[m->rl.sl_k + k] = w * w;
        row[m->rl.sl_zeta + k] = fa_table_eval(&g->damping, t, NULL);
        k++;
    }
    /* floor for gaps (keeps the consistent mass matrix positive definite) */
    double mean = 0;
    for (size_t e = 0; e < ne; e++) mean += em[e] * (m->x[e + 1] - m->x[e]);
    mean /= s->length;
    for (size_t e = 0; e < ne; e++)
        if (em[e] < MASS_FLOOR_FRACTION * mean) em[e] = MASS_FLOOR_FRACTION * mean;

    double M0, M1, M2;
    structure_totals(m, em, &M0, &M1, &M2);
    row[m->rl.ms0] = M0;
    row[m->rl.ms1] = M1;
    row[m->rl.ms2] = M2;
    for (size_t i = 0; i < m->n_slosh; i++) {
        row[m->rl.sl_mass + i] = sm[i];
        row[m->rl.sl_x + i] = sx[i];
    }
}

/* Bending modes at table time j (MODEL.md §9): given, or of the beam (mass em, stiffness
 * ei per element; tracked from the previous time's), into md; their frequencies, damping,
 * generalized masses and the shape values the equations read (gimbal, sensors, slosh
 * stations sx) into row. */
static int modes_at(const eng_model *m, const fa_spec *s, size_t j, const double *em,
                    const double *ei, const double *sx, double *md, double *row, fa_error *err)
{
    size_t n = m->n_modes, nn = m->nn, ns = m->n_slosh;
    if (n == 0) return FA_OK;
    double om2[FA_MAX_MODES], gm[FA_MAX_MODES], zt[FA_MAX_MODES];
    if (s->modes_given) {
        size_t jg = j < s->modes_given->n_times ? j : s->modes_given->n_times - 1;
        given_modes_at(m, s->modes_given, jg, md, om2, gm, zt);
    } else {
        const double *prev = j > 0 ? md - n * 2 * nn : NULL;
        int rc = eng_beam_modes(m, em, ei, n, prev, md, om2, gm, err);
        if (rc) return rc;
        for (size_t i = 0; i < n; i++) zt[i] = s->modal_damping;
    }
    for (size_t i = 0; i < n; i++) {
        const double *f = md + i * 2 * nn;
        double w, dw;
        row[m->rl.omega + i] = sqrt(fmax(om2[i], 0));
        row[m->rl.zeta + i] = zt[i];
        row[m->rl.gmass + i] = gm[i];
        eng_field_eval(m, f, s->gimbal_station, &w, &dw);
        row[m->rl.phi_g + i] = w;
        row[m->rl.dphi_g + i] = dw;
        eng_field_eval(m, f, s->sensor_attitude_station, NULL, &dw);
        row[m->rl.dphi_att + i] = dw;
        eng_field_eval(m, f, s->sensor_rate_station, NULL, &dw);
        row[m->rl.dphi_rate + i] = dw;
        for (size_t k2 = 0; k2 < ns; k2++) {
            eng_field_eval(m, f, sx[k2], &w, &dw);
            row[m->rl.sl_phi + k2 * n + i] = w;
            row[m->rl.sl_dphi + k2 * n + i] = dw;
        }
    }
    return FA_OK;
}

/* Aerodynamic integrals at table time j, per Mach point, with the modes md of that time. */
static void aero_at(eng_model *m, size_t j, const double *md)
{
    size_t n = m->n_modes, nn = m->nn, ne = m->ne;
    for (size_t im = 0; im < m->nm; im++) {
        const double *ae = m->aero_elem + im * ne * 2;
        double *ar = m->aero + (j * m->nm + im) * m->al.len;
        for (size_t e = 0; e < ne; e++) {
            for (int side = 0; side < 2; side++) {
                size_t node = e + (size_t)side;
                double c = ae[2 * e + (size_t)side], xs = m->x[node];
                ar[m->al.a0] += c;
                ar[m->al.a1] += c * xs;
                ar[m->al.a2] += c * xs * xs;
                for (size_t i = 0; i < n; i++) {
                    double pi = md[i * 2 * nn + 2 * node], dpi = md[i * 2 * nn + 2 * node + 1];
                    ar[m->al.b + i] += c * pi;
                    ar[m->al.bx + i] += c * xs * pi;
                    ar[m->al.c + i] += c * dpi;
                    ar[m->al.cx + i] += c * xs * dpi;
                    for (size_t q = 0; q < n; q++) {
                        double pq = md[q * 2 * nn + 2 * node];
                        double dpq = md[q * 2 * nn + 2 * node + 1];
                        ar[m->al.d + i * n + q] += c * pi * dpq;
                        ar[m->al.e + i * n + q] += c * pi * pq;
                    }
                }
            }
        }
    }
}

int eng_model_build(eng_model *m, const fa_spec *s, const fa_alloc *a, fa_error *err)
{
    return eng_model_build_cancellable(m, s, a, NULL, err);
}

int eng_model_build_cancellable(eng_model *m, const fa_spec *s, const fa_alloc *a,
                                const atomic_int *cancel, fa_error *err)
{
    int rc;
    memset(m, 0, sizeof *m);
    m->spec = s;
    m->alloc = a ? a : fa_alloc_default();
    m->units = s->units;
    m->g0 = fa_g0(s->units);
    if ((rc = dimensions(m, s, err))) return rc;
    if ((rc = eng_mesh_build(m, s))) goto nomem;
    if ((rc = build_mach_grid(m, s))) goto nomem;
    size_t n = m->n_modes, nn = m->nn, ne = m->ne, nt = m->nt, ns = m->n_slosh;
    m->rows = fa_calloc(m->alloc, nt * m->rl.len, sizeof(double));
    m->elem_mass = fa_calloc(m->alloc, nt * ne, sizeof(double));
    m->modes = fa_calloc(m->alloc, nt * (n ? n : 1) * 2 * nn, sizeof(double));
    m->slosh_scaled = fa_calloc(m->alloc, ns ? ns : 1, sizeof(int));
    m->slosh_names = fa_calloc(m->alloc, ns ? ns : 1, sizeof *m->slosh_names);
    m->aero_elem = fa_calloc(m->alloc, m->nm * ne * 2, sizeof(double));
    m->aero = fa_calloc(m->alloc, nt * m->nm * m->al.len, sizeof(double));
    double *ei = fa_calloc(m->alloc, ne, sizeof(double));
    if (!m->rows || !m->elem_mass || !m->modes || !m->slosh_scaled || !m->slosh_names ||
        !m->aero_elem || !m->aero || !ei) {
        fa_free(m->alloc, ei);
        rc = FA_ENOMEM;
        goto nomem;
    }
    for (size_t e = 0; e < ne; e++) { /* stiffness per element, at its middle */
        double xm = 0.5 * (m->x[e] + m->x[e + 1]);
        ei[e] = s->stiffness.n ? fa_table_eval(&s->stiffness, xm, NULL) : 1.0;
    }
    for (size_t im = 0; im < m->nm; im++)
        aero_elements(m, s, m->mach[im], m->aero_elem + im * ne * 2);
    slosh_names(m, s);

    for (size_t j = 0; j < nt; j++) {
        /* a table time takes a beam eigen-solve (milliseconds at 2,000 elements): a model of
           many table times stops between two of them when asked */
        if (cancel && atomic_load_explicit(cancel, memory_order_relaxed)) {
            fa_free(m->alloc, ei);
            fa_error_set(err, FA_CANCELLED, "", "cancelled while building the model (table time "
                         "%zu of %zu)", j, nt);
            return FA_CANCELLED;
        }
        double *em = m->elem_mass + j * ne;
        double *row = m->rows + j * m->rl.len;
        double *md = m->modes + j * (n ? n : 1) * 2 * nn;
        double sx[FA_MAX_SLOSH];
        mass_at(m, s, j, em, row, sx);
        if ((rc = modes_at(m, s, j, em, ei, sx, md, row, err))) {
            fa_free(m->alloc, ei);
            return rc;
        }
        aero_at(m, j, md);
    }
    fa_free(m->alloc, ei);
    if (s->pitch_kind == FA_PITCH_ZERO_LIFT) {
        if ((rc = eng_pitch_reference(m, err))) return rc;
    }
    return FA_OK;
nomem:
    fa_error_set(err, rc, "", "%s", fa_strerror(rc));
    return rc;
}

void eng_model_view(eng_model *view, const eng_model *base, const fa_spec *s,
                    const fa_alloc *a)
{
    *view = *base;
    view->spec = s;
    view->alloc = a ? a : fa_alloc_default();
    view->view = 1;
    /* the one wind-dependent part of a model: a crosswind flies the yaw plane */
    fa_layout_init_planes(&view->lay, base->n_modes, base->n_slosh,
                          fa_spec_flies_yaw(s, base->n_modes, base->n_slosh) ? 2 : 1);
}

void eng_model_free(eng_model *m)
{
    if (!m) return;
    if (m->view) {
        memset(m, 0, sizeof *m);
        return;
    }
    const fa_alloc *a = m->alloc;
    fa_free(a, m->x);
    fa_free(a, m->mach);
    fa_free(a, m->rows);
    fa_free(a, m->elem_mass);
    fa_free(a, m->modes);
    fa_free(a, m->slosh_scaled);
    fa_free(a, m->slosh_names);
    fa_free(a, m->aero_elem);
    fa_free(a, m->aero);
    fa_free(a, m->ref_t);
    fa_free(a, m->ref_gamma);
    memset(m, 0, sizeof *m);
}
