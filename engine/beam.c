/* Free-free Euler-Bernoulli beam modes by finite elements (MODEL.md §9.1): Hermite cubic
 * elements, consistent mass, point masses and inertias through the shape functions, solved as
 * the banded symmetric-definite generalized eigenproblem K phi = w^2 M phi for its lowest
 * elastic pairs by subspace iteration with the banded Cholesky factor of K + alpha M
 * (dpbtrf/dpbtrs, O(n) a vector) and a dense Rayleigh-Ritz step (dsygv, block size p), in the
 * M-orthogonal complement of the exact rigid-body modes (translation and rotation). */
#include "internal.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

#define KD 3 /* half bandwidth: 2 DOFs per node, 4 per element */
/* A mode whose gimbal-station deflection is below this fraction of its peak is not
 * normalized at the gimbal (near a node) but to unit peak deflection. */
#define GIMBAL_NODE_FRACTION 0.05
/* The shift alpha of K + alpha M, as a fraction of the first elastic eigenvalue of the
 * equivalent uniform beam: positive (K + alpha M definite), and small against the wanted
 * eigenvalues so that each iteration shrinks the unwanted components by
 * (lambda_i + alpha) / (lambda_p+1 + alpha), ~ (i / (p + 1))^4 for a beam. */
#define SHIFT_FRACTION 0.5
/* The n lowest Ritz values are settled when none moves by more than this, relatively, in one
 * iteration (a few times the round-off of the projected problem). */
#define SUBSPACE_TOLERANCE 1e-13
/* Iterations before giving up: the convergence factor above is at most ~(n / (2n + 5))^4 <
 * 0.06 per iteration for the n-th mode, so round-off is reached in about 12. */
#define SUBSPACE_ITERATIONS_MAX 60
/* Refinement steps of every solve (residual()). */
#define REFINE_STEPS 2
/* dsygv's work array for a p x p problem: 3p - 1 is its minimum, 64 p an ample blocked size. */
#define SYGV_LWORK(p) (64 * (p) + 8)

/* Add a 4x4 element matrix at DOF offset d into upper band storage (column major). */
static void add_band(double *ab, size_t ld, size_t d, const double k[4][4])
{
    for (size_t c = 0; c < 4; c++)
        for (size_t r = 0; r <= c; r++) ab[(KD + (d + r) - (d + c)) + (d + c) * ld] += k[r][c];
}

static void band_mul(const double *ab, size_t ld, size_t n, const double *u, double *out)
{
    /* out = B u for symmetric band B (upper storage) */
    for (size_t i = 0; i < n; i++) out[i] = 0;
    for (size_t j = 0; j < n; j++) {
        size_t i0 = j >= KD ? j - KD : 0;
        for (size_t i = i0; i <= j; i++) {
            double b = ab[(KD + i - j) + j * ld];
            out[i] += b * u[j];
            if (i != j) out[j] += b * u[i];
        }
    }
}

/* out = z - (K + alpha M) y in long double, K y element by element with the nodal
 * differences taken first: in the assembled band the terms of K y cancel by a factor ~ the
 * element count to the fourth power, element by element only by its square. */
static void residual(const eng_model *m, const double *ei, const double *mb, double alpha,
                     size_t ld, const double *y, const double *z, double *out, long double *acc)
{
    size_t n = 2 * m->nn;
    for (size_t i = 0; i < n; i++) acc[i] = z[i];
    for (size_t j = 0; j < n; j++) {
        size_t i0 = j >= KD ? j - KD : 0;
        for (size_t i = i0; i <= j; i++) {
            long double a = (long double)alpha * mb[(KD + i - j) + j * ld];
            acc[i] -= a * y[j];
            if (i != j) acc[j] -= a * y[i];
        }
    }
    for (size_t e = 0; e < m->ne; e++) {
        long double l = (long double)m->x[e + 1] - m->x[e];
        long double c = ei[e] / (l * l * l);
        const double *v = y + 2 * e;
        long double dw = (long double)v[0] - v[2], t1 = v[1], t2 = v[3];
        long double f = c * (12 * dw + 6 * l * (t1 + t2));
        acc[2 * e] -= f;
        acc[2 * e + 1] -= c * (6 * l * dw + l * l * (4 * t1 + 2 * t2));
        acc[2 * e + 2] += f;
        acc[2 * e + 3] -= c * (6 * l * dw + l * l * (2 * t1 + 4 * t2));
    }
    for (size_t i = 0; i < n; i++) out[i] = (double)acc[i];
}

static double band_quad(const double *ab, size_t ld, size_t n, const double *u, const double *v)
{
    /* u^T B v for symmetric band B (upper storage) */
    double s = 0;
    for (size_t j = 0; j < n; j++) {
        size_t i0 = j >= KD ? j - KD : 0;
        for (size_t i = i0; i <= j; i++) {
            double b = ab[(KD + i - j) + j * ld];
            s += u[i] * b * v[j];
            if (i != j) s += u[j] * b * v[i];
        }
    }
    return s;
}

/* The eigen-solve's matrices and work arrays (all through the allocator hook). */
typedef struct {
    const fa_alloc *al;
    size_t nd, ld, p;             /* DOFs, band rows, block size */
    double *ka, *mb;              /* K and M, upper band storage */
    double *fa;                   /* K + alpha M, then its Cholesky factor (dpbtrf) */
    double *r;                    /* [2 nd] the rigid-body modes, M-orthonormal */
    double *x, *y, *z;            /* [nd p] iterates, solves, M times the iterates */
    double *kr, *mr, *q, *lam, *work; /* [p p] projected K, M, vectors; [p]; dsyev work */
    double *res;                  /* [nd p] residuals of the solves */
    long double *acc;             /* [nd] their accumulator */
} beam_work;

static void work_free(beam_work *b)
{
    fa_free(b->al, b->ka);
    fa_free(b->al, b->mb);
    fa_free(b->al, b->fa);
    fa_free(b->al, b->r);
    fa_free(b->al, b->x);
    fa_free(b->al, b->y);
    fa_free(b->al, b->z);
    fa_free(b->al, b->kr);
    fa_free(b->al, b->mr);
    fa_free(b->al, b->q);
    fa_free(b->al, b->lam);
    fa_free(b->al, b->work);
    fa_free(b->al, b->res);
    fa_free(b->al, b->acc);
}

static int work_alloc(beam_work *b, const fa_alloc *al, size_t nd, size_t p)
{
    memset(b, 0, sizeof *b);
    b->al = al;
    b->nd = nd;
    b->ld = KD + 1;
    b->p = p;
    size_t ld = b->ld;
    b->ka = fa_calloc(al, ld * nd, sizeof(double));
    b->mb = fa_calloc(al, ld * nd, sizeof(double));
    b->fa = fa_calloc(al, ld * nd, sizeof(double));
    b->r = fa_calloc(al, 2 * nd, sizeof(double));
    b->x = fa_calloc(al, nd * p, sizeof(double));
    b->y = fa_calloc(al, nd * p, sizeof(double));
    b->z = fa_calloc(al, nd * p, sizeof(double));
    b->kr = fa_calloc(al, p * p, sizeof(double));
    b->mr = fa_calloc(al, p * p, sizeof(double));
    b->q = fa_calloc(al, p * p, sizeof(double));
    b->lam = fa_calloc(al, p, sizeof(double));
    b->work = fa_calloc(al, SYGV_LWORK(p), sizeof(double));
    b->res = fa_calloc(al, nd * p, sizeof(double));
    b->acc = fa_calloc(al, nd, sizeof(long double));
    if (!b->res || !b->acc || !b->ka || !b->mb || !b->fa || !b->r || !b->x || !b->y || !b->z || !b->kr || !b->mr ||
        !b->q || !b->lam || !b->work)
        return FA_ENOMEM;
    return FA_OK;
}

/* Stiffness and consistent mass of the Hermite elements (mass em, stiffness ei per
 * element), the point masses and inertias through the shape functions. */
static void assemble(const eng_model *m, const double *em, const double *ei, beam_work *b)
{
    size_t ld = b->ld;
    for (size_t e = 0; e < m->ne; e++) {
        double l = m->x[e + 1] - m->x[e], l2 = l * l;
        double c = ei[e] / (l2 * l);
        double K[4][4] = {{12 * c, 6 * l * c, -12 * c, 6 * l * c},
                          {6 * l * c, 4 * l2 * c, -6 * l * c, 2 * l2 * c},
                          {-12 * c, -6 * l * c, 12 * c, -6 * l * c},
                          {6 * l * c, 2 * l2 * c, -6 * l * c, 4 * l2 * c}};
        double f = em[e] * l / 420.0;
        double M[4][4] = {{156 * f, 22 * l * f, 54 * f, -13 * l * f},
                          {22 * l * f, 4 * l2 * f, 13 * l * f, -3 * l2 * f},
                          {54 * f, 13 * l * f, 156 * f, -22 * l * f},
                          {-13 * l * f, -3 * l2 * f, -22 * l * f, 4 * l2 * f}};
        add_band(b->ka, ld, 2 * e, K);
        add_band(b->mb, ld, 2 * e, M);
    }
    for (size_t p = 0; p < m->np; p++) {
        size_t e = eng_mesh_element(m, m->pts[p].x);
        double l = m->x[e + 1] - m->x[e];
        double N[4], dN[4], P[4][4];
        eng_hermite(m->pts[p].x - m->x[e], l, N, dN);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                P[r][c] = m->pts[p].mass * N[r] * N[c] + m->pts[p].inertia * dN[r] * dN[c];
        add_band(b->mb, ld, 2 * e, P);
    }
}

/* u^T M v and the M-norm. */
static double mdot(const beam_work *b, const double *u, const double *v)
{
    return band_quad(b->mb, b->ld, b->nd, u, v);
}

/* Remove from v its components along the columns of the M-orthonormal set q[0..n-1] (of
 * stride nd), twice (classical Gram-Schmidt with reorthogonalization). */
static void m_deflate(const beam_work *b, const double *q, size_t n, double *v, double *mv)
{
    size_t nd = b->nd;
    for (int pass = 0; pass < 2; pass++) {
        band_mul(b->mb, b->ld, nd, v, mv);
        for (size_t k = 0; k < n; k++) {
            double c = 0;
            for (size_t d = 0; d < nd; d++) c += q[k * nd + d] * mv[d];
            for (size_t d = 0; d < nd; d++) v[d] -= c * q[k * nd + d];
        }
    }
}

/* The two rigid-body modes of the free beam, exactly: translation (w = 1, slope 0) and
 * rotation (w = x - x_cg, slope 1), M-orthonormalized into b->r. */
static int rigid_modes(const eng_model *m, beam_work *b)
{
    size_t nd = b->nd, nn = m->nn;
    double *t = b->r, *rot = b->r + nd;
    for (size_t s = 0; s < nn; s++) {
        t[2 * s] = 1;
        t[2 * s + 1] = 0;
        rot[2 * s] = m->x[s] - m->x[0];
        rot[2 * s + 1] = 1;
    }
    double nt = sqrt(mdot(b, t, t));
    if (!(nt > 0)) return FA_EEIGEN;
    for (size_t d = 0; d < nd; d++) t[d] /= nt;
    m_deflate(b, t, 1, rot, b->z);
    double nr = sqrt(mdot(b, rot, rot));
    if (!(nr > 0)) return FA_EEIGEN;
    for (size_t d = 0; d < nd; d++) rot[d] /= nr;
    return FA_OK;
}

/* M-orthonormalize the p columns of x (stride nd) in order, and against the rigid modes
 * (modified Gram-Schmidt, each column twice); a column that vanishes is replaced by a fresh
 * shape.  mv is scratch [nd]. */
static void m_orthonormalize(const eng_model *m, beam_work *b, double *x, size_t p, double *mv)
{
    size_t nd = b->nd;
    for (size_t j = 0; j < p; j++) {
        double *v = x + j * nd;
        for (int attempt = 0; attempt < 3; attempt++) {
            double before = sqrt(fmax(mdot(b, v, v), 0));
            m_deflate(b, b->r, 2, v, mv);
            m_deflate(b, x, j, v, mv);
            double nrm = sqrt(fmax(mdot(b, v, v), 0));
            if (nrm > 1e-10 * before && nrm > 0) {
                for (size_t d = 0; d < nd; d++) v[d] /= nrm;
                break;
            }
            /* dependent on the others: a shape of a new wave number */
            for (size_t s = 0; s < m->nn; s++) {
                double u = FA_PI * (double)(j + 3 + attempt) * (m->x[s] - m->x[0]) /
                           (m->x[m->nn - 1] - m->x[0]);
                v[2 * s] = cos(u + 0.3 * (double)attempt);
                v[2 * s + 1] = 0;
            }
        }
    }
}

/* The lowest n elastic modes of K phi = w^2 M phi by subspace iteration on the shifted
 * inverse (K + alpha M)^-1 M: a block of p M-orthonormal vectors X (kept M-orthogonal to the
 * exact rigid-body modes) gives Y = (K + alpha M)^-1 M X, the projection H = X^T M Y (whose
 * eigenvalues are 1 / (lambda + alpha)) gives the Ritz vectors Y Q, M-orthonormalized into
 * the next X, until the n lowest eigenvalues settle.  K is never multiplied: its largest
 * eigenvalues, which grow like the element count to the fourth power (and far more on a mesh
 * with short elements), never enter the answer, as they do in a banded reduction (dsbgvx
 * loses eps times the largest eigenvalue in every one, which broke the free-free check at 200
 * elements).  On return the columns of b->x are the modes (M-normalized) and b->lam their
 * eigenvalues, ascending. */
static int subspace(const eng_model *m, const double *ei, beam_work *b, size_t n, fa_error *err)
{
    size_t nd = b->nd, ld = b->ld, p = b->p;
    /* the shift: a fraction of the first elastic eigenvalue of the uniform beam of the same
     * length, total mass and mean stiffness, so K + alpha M is definite and well scaled */
    double L = m->x[m->nn - 1] - m->x[0], ei_mean = 0;
    for (size_t d = 0; d < nd; d++) b->z[d] = d % 2 == 0; /* translation: u^T M u = mass */
    double mass = mdot(b, b->z, b->z);
    for (size_t e = 0; e < m->ne; e++) ei_mean += ei[e] * (m->x[e + 1] - m->x[e]) / L;
    double alpha = SHIFT_FRACTION * pow(4.730040745 / L, 4) * ei_mean / (mass / L);
    if (!(alpha > 0) || !isfinite(alpha)) {
        fa_error_set(err, FA_EEIGEN, "stiffness", "beam eigen-solve: no stiffness or no mass");
        return FA_EEIGEN;
    }
    for (size_t i = 0; i < ld * nd; i++) b->fa[i] = b->ka[i] + alpha * b->mb[i];
    lapack_int info = LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', (lapack_int)nd, KD, b->fa,
                                          (lapack_int)ld);
    if (info != 0) {
        fa_error_set(err, FA_EEIGEN, "stiffness",
                     "beam eigen-solve failed (K + alpha M not definite: dpbtrf %d)", (int)info);
        return FA_EEIGEN;
    }
    if (rigid_modes(m, b)) {
        fa_error_set(err, FA_EEIGEN, "stiffness", "beam eigen-solve: the beam has no mass");
        return FA_EEIGEN;
    }
    /* start: smooth, independent shapes (sin and cos of growing wave numbers) */
    double x0 = m->x[0];
    for (size_t j = 0; j < p; j++) {
        double *v = b->x + j * nd, k = FA_PI * (double)(j / 2 + 1) / L;
        for (size_t s = 0; s < m->nn; s++) {
            double u = k * (m->x[s] - x0);
            v[2 * s] = j % 2 ? cos(u) : sin(u);
            v[2 * s + 1] = j % 2 ? -k * sin(u) : k * cos(u);
        }
    }
    m_orthonormalize(m, b, b->x, p, b->z);
    double prev[2 * FA_MAX_MODES + 4];
    for (size_t i = 0; i < n; i++) prev[i] = -1;
    for (int it = 0; it < SUBSPACE_ITERATIONS_MAX; it++) {
        /* Z = M X, Y = (K + alpha M)^-1 Z */
        for (size_t j = 0; j < p; j++) band_mul(b->mb, ld, nd, b->x + j * nd, b->z + j * nd);
        memcpy(b->y, b->z, nd * p * sizeof(double));
        info = LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', (lapack_int)nd, KD, (lapack_int)p,
                                   b->fa, (lapack_int)ld, b->y, (lapack_int)nd);
        /* iterative refinement: the residual element by element in long double (residual),
         * the correction by the same factor */
        for (int r = 0; r < REFINE_STEPS && info == 0; r++) {
            for (size_t j = 0; j < p; j++)
                residual(m, ei, b->mb, alpha, ld, b->y + j * nd, b->z + j * nd,
                         b->res + j * nd, b->acc);
            info = LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', (lapack_int)nd, KD, (lapack_int)p,
                                       b->fa, (lapack_int)ld, b->res, (lapack_int)nd);
            for (size_t i = 0; i < nd * p; i++) b->y[i] += b->res[i];
        }
        if (info != 0) break;
        /* H = X^T M Y = Z^T Y (symmetric), its eigenvectors Q: largest 1 / (lambda + alpha)
         * first */
        for (size_t i = 0; i < p; i++)
            for (size_t j = 0; j <= i; j++) {
                double a = 0, c = 0;
                for (size_t d = 0; d < nd; d++) {
                    a += b->z[i * nd + d] * b->y[j * nd + d];
                    c += b->z[j * nd + d] * b->y[i * nd + d];
                }
                b->q[j * p + i] = b->q[i * p + j] = 0.5 * (a + c);
            }
        info = LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'U', (lapack_int)p, b->q, (lapack_int)p,
                                  b->mr, b->work, (lapack_int)SYGV_LWORK(p));
        if (info != 0) break;
        for (size_t k = 0; k < p; k++) { /* descending mu = ascending lambda */
            double mu = b->mr[p - 1 - k];
            b->lam[k] = mu > 0 ? 1.0 / mu - alpha : -1;
        }
        /* X = Y Q (columns reordered), M-orthonormalized */
        for (size_t k = 0; k < p; k++) {
            const double *qk = b->q + (p - 1 - k) * p;
            double *xk = b->x + k * nd;
            for (size_t d = 0; d < nd; d++) {
                double sum = 0;
                for (size_t i = 0; i < p; i++) sum += b->y[i * nd + d] * qk[i];
                xk[d] = sum;
            }
        }
        m_orthonormalize(m, b, b->x, p, b->z);
        int settled = it > 0;
        for (size_t i = 0; i < n; i++) {
            if (!(fabs(b->lam[i] - prev[i]) <= SUBSPACE_TOLERANCE * fabs(b->lam[i]))) settled = 0;
            prev[i] = b->lam[i];
        }
        if (settled) {
            if (!(b->lam[0] > 0)) break;
            return FA_OK;
        }
    }
    fa_error_set(err, FA_EEIGEN, "stiffness",
                 "beam eigen-solve did not converge (LAPACK %d; lowest elastic eigenvalue %g)",
                 (int)info, b->lam[0]);
    return FA_EEIGEN;
}

/* Which computed mode (0 .. n-1, not yet used) becomes slot k: in order, or the best match
 * (MAC of the deflections) with the previous table time's mode k. */
static size_t pick_mode(const beam_work *b, size_t nn, size_t n, size_t k, const double *prev,
                        const int *used)
{
    size_t pick = k, nd = b->nd;
    if (!prev) return pick;
    double best = -1;
    for (size_t c = 0; c < n; c++) {
        if (used[c]) continue;
        const double *zc = b->x + c * nd;
        const double *pv = prev + k * nd;
        double num = 0, a2 = 0, b2 = 0;
        for (size_t s = 0; s < nn; s++) {
            num += zc[2 * s] * pv[2 * s];
            a2 += zc[2 * s] * zc[2 * s];
            b2 += pv[2 * s] * pv[2 * s];
        }
        double mac = num * num / (a2 * b2 + 1e-300);
        if (mac > best) {
            best = mac;
            pick = c;
        }
    }
    return pick;
}

/* Mode zc scaled to unit deflection at the gimbal (or, near a node there, to unit peak with
 * the sign of the previous time's mode k) into o. */
static void normalize(const eng_model *m, const double *zc, size_t k, const double *prev,
                      double *o)
{
    size_t nn = m->nn, nd = 2 * nn;
    double wg, peak = 0;
    eng_field_eval(m, zc, m->spec->gimbal_station, &wg, NULL);
    for (size_t s = 0; s < nn; s++) peak = fmax(peak, fabs(zc[2 * s]));
    double scale;
    if (fabs(wg) >= GIMBAL_NODE_FRACTION * peak) {
        scale = 1.0 / wg;
    } else {
        scale = 1.0 / peak;
        double dot = 0;
        if (prev)
            for (size_t s = 0; s < nn; s++) dot += zc[2 * s] * prev[k * nd + 2 * s];
        else
            dot = zc[2 * (nn - 1)];
        if (dot < 0) scale = -scale;
    }
    for (size_t d = 0; d < nd; d++) o[d] = zc[d] * scale;
}

int eng_beam_modes(const eng_model *m, const double *em, const double *ei, size_t n_modes,
                   const double *prev, double *out, double *omega2, double *gmass, fa_error *err)
{
    size_t nn = m->nn, nd = 2 * nn;
    if (n_modes + 2 > nd) {
        fa_error_set(err, FA_ESPEC, "n_modes", "more modes than the mesh has");
        return FA_ESPEC;
    }
    /* the block: the modes wanted and as many again (at least 4 more), within the mesh */
    size_t p = 2 * n_modes + 4;
    if (p > nd - 2) p = nd - 2;
    beam_work b;
    int rc = work_alloc(&b, m->alloc, nd, p);
    if (rc) {
        fa_error_set(err, rc, "", "out of memory in the beam eigen-solve");
        goto done;
    }
    assemble(m, em, ei, &b);
    if ((rc = subspace(m, ei, &b, n_modes, err))) goto done;
    int used[FA_MAX_MODES] = {0};
    for (size_t k = 0; k < n_modes; k++) {
        size_t pick = pick_mode(&b, nn, n_modes, k, prev, used);
        used[pick] = 1;
        double *o = out + k * nd;
        normalize(m, b.x + pick * nd, k, prev, o);
        omega2[k] = b.lam[pick];
        gmass[k] = band_quad(b.mb, b.ld, nd, o, o);
    }
done:
    work_free(&b);
    return rc;
}
