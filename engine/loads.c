/* Loads along the vehicle at every mesh node, by force summation from the nose aft.
 * Bending moment and shear of one plane (MODEL.md §8): distributed aerodynamic load
 * (hat-function coefficients, the same quadrature as the equations of motion), structure
 * inertia through the consistent element mass matrices (exact integrals of m(x) times the
 * Hermite acceleration field), point masses, slosh spring/damper forces and couples on the
 * tanks, gimbal side forces and the engine-inertia couple; the mode-displacement cross-check
 * (§8.3).  The axial force (LOADS.md §2), common to both planes. */
#include "internal.h"

#include <math.h>
#include <string.h>

int eng_loads_scratch_alloc(const eng_model *m, eng_loads_scratch *ws)
{
    size_t n = m->n_modes ? m->n_modes : 1;
    ws->em = fa_calloc(m->alloc, m->ne, sizeof(double));
    ws->modes = fa_calloc(m->alloc, n * 2 * m->nn, sizeof(double));
    ws->item_f = fa_calloc(m->alloc, m->ne, sizeof(double));
    ws->item_p = fa_calloc(m->alloc, m->ne, sizeof(double));
    ws->item_md = fa_calloc(m->alloc, m->ne, sizeof(double));
    ws->item_mdf = fa_calloc(m->alloc, m->ne, sizeof(double));
    ws->acc_w = fa_calloc(m->alloc, 2 * m->nn, sizeof(double));
    ws->md_field = fa_calloc(m->alloc, 2 * m->nn, sizeof(double));
    ws->aero_g = fa_calloc(m->alloc, m->nn, sizeof(double));
    if (!ws->em || !ws->modes || !ws->item_f || !ws->item_p || !ws->item_md || !ws->item_mdf ||
        !ws->acc_w || !ws->md_field || !ws->aero_g) {
        eng_loads_scratch_free(m, ws);
        return FA_ENOMEM;
    }
    return FA_OK;
}

void eng_loads_scratch_free(const eng_model *m, eng_loads_scratch *ws)
{
    fa_free(m->alloc, ws->em);
    fa_free(m->alloc, ws->modes);
    fa_free(m->alloc, ws->item_f);
    fa_free(m->alloc, ws->item_p);
    fa_free(m->alloc, ws->item_md);
    fa_free(m->alloc, ws->item_mdf);
    fa_free(m->alloc, ws->acc_w);
    fa_free(m->alloc, ws->md_field);
    fa_free(m->alloc, ws->aero_g);
    memset(ws, 0, sizeof *ws);
}

/* Point item at x: force F (+Y) and couple C; md: mode-displacement moment contribution
 * (force and couple folded to the moment about station 0 is done by the caller). */
static void add_item(const eng_model *m, eng_loads_scratch *ws, double x, double F, double C)
{
    size_t e = eng_mesh_element(m, x);
    ws->item_f[e] += F;
    ws->item_p[e] += F * x + C;
}

void eng_loads_prepare(const eng_model *m, const eng_aux *aux, eng_loads_scratch *ws)
{
    eng_model_elem_mass_at(m, aux->tw, ws->em);
    if (m->n_modes) eng_model_modes_at(m, aux->tw, ws->modes);
}

void eng_loads_nodes(const eng_model *m, const double *y, const eng_aux *aux, int plane,
                    eng_loads_scratch *ws, double *mb, double *sh, double *mb_md)
{
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    const fa_plane_layout *L = &m->lay.plane[plane];
    const eng_aux_plane *ap = &aux->p[plane];
    const size_t n = m->n_modes, nn = m->nn, ne = m->ne, ns = m->n_slosh;
    const double *row = aux->row;
    const double *q = y + L->q, *qd = y + L->qdot;
    double xcg = aux->xcg;
    double thd = y[L->thd];
    double thdd = ap->acc[1], ny = ap->ny;
    const double *qdd = ap->acc + 2;

    /* Mach interpolation of the element aero coefficients */
    size_t im = 0;
    double wm = 0;
    if (m->nm > 1) {
        size_t hh = 0;
        im = fa_bracket(m->mach, m->nm, aux->mach, &hh);
        wm = (aux->mach - m->mach[im]) / (m->mach[im + 1] - m->mach[im]);
        wm = wm < 0 ? 0 : wm > 1 ? 1 : wm;
    }
    const double *ca = m->aero_elem + im * ne * 2;
    const double *cb = m->nm > 1 ? ca + ne * 2 : ca;
    double qs = aux->q * s->ref_area;
    double rv = s->aero_on ? 0.5 * aux->rho * aux->vmw * s->ref_area : 0.0;
    double rv_rigid = s->aero_pitch_damping ? rv : 0.0;
    if (!s->aero_on) qs = 0;
    int aero = qs != 0 || rv != 0;

    /* acceleration field (w, slope DOFs), elastic velocity/deflection and the
       mode-displacement field, per node; and the node's aerodynamic load per unit
       coefficient (local angle from the elastic slope, damping from the elastic velocity),
       which both elements at the node weigh with their own coefficient */
    double *aw = ws->acc_w, *md = ws->md_field, *ag = ws->aero_g;
    for (size_t k = 0; k < nn; k++) {
        double a_w = ny + (m->x[k] - xcg) * thdd, a_t = thdd, m_w = 0, m_t = 0;
        double up = 0, ud = 0;
        for (size_t i = 0; i < n; i++) {
            const double *f = ws->modes + i * 2 * nn + 2 * k;
            double om = row[rl->omega + i];
            a_w += f[0] * qdd[i];
            a_t += f[1] * qdd[i];
            m_w += om * om * q[i] * f[0];
            m_t += om * om * q[i] * f[1];
            up += f[1] * q[i];
            ud += f[0] * qd[i];
        }
        aw[2 * k] = a_w;
        aw[2 * k + 1] = a_t;
        md[2 * k] = m_w;
        md[2 * k + 1] = m_t;
        if (aero)
            ag[k] = qs * (ap->alpha_r + up) - rv_rigid * thd * (m->x[k] - xcg) - rv * ud;
    }

    /* point items, bucketed per element */
    memset(ws->item_f, 0, ne * sizeof(double));
    memset(ws->item_p, 0, ne * sizeof(double));
    memset(ws->item_md, 0, ne * sizeof(double));
    memset(ws->item_mdf, 0, ne * sizeof(double));
    for (size_t p = 0; p < m->np; p++) {
        double x = m->pts[p].x, uw = 0, ut = 0, vw = 0, vt = 0;
        double mass = m->pts[p].mass, J = m->pts[p].inertia;
        eng_field_eval(m, aw, x, &uw, &ut);
        add_item(m, ws, x, -mass * uw, -J * ut);
        eng_field_eval(m, md, x, &vw, &vt);
        size_t e = eng_mesh_element(m, x);
        ws->item_md[e] += mass * vw * x + J * vt;
        ws->item_mdf[e] += mass * vw;
    }
    for (size_t k = 0; k < ns; k++)
        add_item(m, ws, row[rl->sl_x + k], ap->slosh_force[k], ap->slosh_couple[k]);
    double tw_couple = s->tail_wags_dog ? m->ig * y[L->deltaddot] : 0.0;
    add_item(m, ws, s->gimbal_station, ap->fy_thrust + ap->fy_engine, tw_couple);

    double S = 0, P = 0, Smd = 0, Pmd = 0;
    mb[nn - 1] = sh[nn - 1] = 0;
    if (mb_md && n == 0) { /* no modes: the mode-displacement moment is zero everywhere */
        memset(mb_md, 0, nn * sizeof *mb_md);
        mb_md = NULL;
    }
    if (mb_md) mb_md[nn - 1] = 0;
    for (size_t e = ne; e-- > 0;) {
        double xa = m->x[e], xb = m->x[e + 1], l = xb - xa, l2 = l * l;
        double fm = ws->em[e] * l / 420.0;
        const double *v = aw + 2 * e;
        double f0 = fm * (156 * v[0] + 22 * l * v[1] + 54 * v[2] - 13 * l * v[3]);
        double f1 = fm * (22 * l * v[0] + 4 * l2 * v[1] + 13 * l * v[2] - 3 * l2 * v[3]);
        double f2 = fm * (54 * v[0] + 13 * l * v[1] + 156 * v[2] - 22 * l * v[3]);
        double f3 = fm * (-13 * l * v[0] - 3 * l2 * v[1] - 22 * l * v[2] + 4 * l2 * v[3]);
        S -= f0 + f2;
        P -= xa * f0 + f1 + xb * f2 + f3;
        if (mb_md) {
            const double *u = md + 2 * e;
            double g0 = fm * (156 * u[0] + 22 * l * u[1] + 54 * u[2] - 13 * l * u[3]);
            double g1 = fm * (22 * l * u[0] + 4 * l2 * u[1] + 13 * l * u[2] - 3 * l2 * u[3]);
            double g2 = fm * (54 * u[0] + 13 * l * u[1] + 156 * u[2] - 22 * l * u[3]);
            double g3 = fm * (-13 * l * u[0] - 3 * l2 * u[1] - 22 * l * u[2] + 4 * l2 * u[3]);
            Smd += g0 + g2 + ws->item_mdf[e];
            Pmd += xa * g0 + g1 + xb * g2 + g3 + ws->item_md[e];
        }
        /* aerodynamics at the two nodes of the element */
        if (aero) {
            for (int side = 0; side < 2; side++) {
                size_t k = e + (size_t)side;
                double c = (1 - wm) * ca[2 * e + (size_t)side] + wm * cb[2 * e + (size_t)side];
                double dn = c * ag[k];
                S += dn;
                P += dn * m->x[k];
            }
        }
        S += ws->item_f[e];
        P += ws->item_p[e];
        sh[e] = S;
        mb[e] = P - S * xa;
        if (mb_md) mb_md[e] = Pmd - Smd * xa;
    }
}

/* Share of a load spread uniformly over [a, b] that lies at or forward of x. */
static double share_forward(double a, double b, double x)
{
    if (!(b > a)) return x <= a ? 1.0 : 0.0;
    if (x <= a) return 1.0;
    if (x >= b) return 0.0;
    return (b - x) / (b - a);
}

void eng_loads_axial(const eng_model *m, const eng_aux *aux, const eng_loads_scratch *ws,
                    double *nx)
{
    const fa_spec *s = m->spec;
    const eng_row_layout *rl = &m->rl;
    const size_t nn = m->nn, ne = m->ne;
    const double *row = aux->row;
    double ax = aux->ax; /* sensed axial acceleration (T_x - A)/M */
    double A = aux->axial, xs = s->length - s->nose_length;
    double An = A * s->axial_share[FA_AXIAL_NOSE], Ab = A * s->axial_share[FA_AXIAL_BODY];
    double Abase = A * s->axial_share[FA_AXIAL_BASE];
    /* mass forward of each node: elements from the nose, then the point and slosh masses at
       or forward of the node (the bucketing of the lateral loads: an item at a node counts
       there) */
    double mf = 0;
    nx[nn - 1] = 0;
    for (size_t e = ne; e-- > 0;) {
        mf += ws->em[e] * (m->x[e + 1] - m->x[e]);
        nx[e] = mf;
    }
    for (size_t p = 0; p < m->np; p++) {
        size_t e = eng_mesh_element(m, m->pts[p].x);
        for (size_t k = 0; k <= e; k++) nx[k] += m->pts[p].mass;
    }
    for (size_t k = 0; k < m->n_slosh; k++) {
        size_t e = eng_mesh_element(m, row[rl->sl_x + k]);
        for (size_t j = 0; j <= e; j++) nx[j] += row[rl->sl_mass + k];
    }
    for (size_t k = 0; k + 1 < nn; k++) {
        double x = m->x[k];
        double af = An * share_forward(xs, s->length, x) + Ab * share_forward(0.0, xs, x) +
                    (k == 0 ? Abase : 0.0);
        double v = nx[k] * ax + af;
        /* the thrust acts at the gimbal: it pushes the structure forward of it, so the nodes
           aft of the gimbal see it taken away again (at the aft end: the closure) */
        if (x < s->gimbal_station) v -= aux->fx_thrust;
        nx[k] = v;
    }
}
