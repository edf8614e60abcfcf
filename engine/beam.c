/* Free-free Euler-Bernoulli beam modes by finite elements (MODEL.md §9.1): Hermite cubic
 * elements, consistent mass, point masses and inertias through the shape functions, solved as
 * the banded symmetric-definite generalized eigenproblem K phi = w^2 M phi: eigenvalues of the
 * lowest n + 2 pairs by LAPACK dsbgvx (no vectors: forming them costs O(n^2) Givens updates,
 * 40 % of a whole flight), eigenvectors by inverse iteration on the banded K - sigma M
 * (dgbtrf/dgbtrs, O(n)).  The two rigid-body modes are dropped. */
#include "internal.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

#define KD 3 /* half bandwidth: 2 DOFs per node, 4 per element */
/* A mode whose gimbal-station deflection is below this fraction of its peak is not
 * normalized at the gimbal (near a node) but to unit peak deflection. */
#define GIMBAL_NODE_FRACTION 0.05
/* Inverse-iteration shift below the eigenvalue, relative: with neighbours at least ~30 %
 * away, each iteration shrinks every other component by ~1e-8, so two iterations reach
 * round-off; a third is a margin. */
#define INVIT_SHIFT 1e-9
#define INVIT_ITERATIONS 3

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

/* The eigen-solve's matrices and LAPACK work arrays (all through the allocator hook). */
typedef struct {
    const fa_alloc *al;
    size_t nd, ld, want;          /* DOFs, band rows, eigenpairs wanted (modes + 2 rigid) */
    double *ka, *mb;              /* K and M, upper band storage (dsbgvx overwrites them) */
    double *ka_copy, *mb_copy;    /* their copies for inverse iteration and quotients */
    double *gb;                   /* K - sigma M in general band storage (dgbtrf) */
    double *tmp, *lwork, *z, *w;  /* [nd], [7 nd], [nd * want] vectors, [nd] eigenvalues */
    lapack_int *ipiv, *liwork, *ifail;
} beam_work;

static void work_free(beam_work *b)
{
    fa_free(b->al, b->ka);
    fa_free(b->al, b->mb);
    fa_free(b->al, b->mb_copy);
    fa_free(b->al, b->ka_copy);
    fa_free(b->al, b->gb);
    fa_free(b->al, b->tmp);
    fa_free(b->al, b->ipiv);
    fa_free(b->al, b->lwork);
    fa_free(b->al, b->liwork);
    fa_free(b->al, b->z);
    fa_free(b->al, b->w);
    fa_free(b->al, b->ifail);
}

static int work_alloc(beam_work *b, const fa_alloc *al, size_t nd, size_t want)
{
    memset(b, 0, sizeof *b);
    b->al = al;
    b->nd = nd;
    b->ld = KD + 1;
    b->want = want;
    size_t ld = b->ld;
    b->ka = fa_calloc(al, ld * nd, sizeof(double));
    b->mb = fa_calloc(al, ld * nd, sizeof(double));
    b->mb_copy = fa_calloc(al, ld * nd, sizeof(double));
    b->ka_copy = fa_calloc(al, ld * nd, sizeof(double));
    b->gb = fa_calloc(al, (3 * KD + 1) * nd, sizeof(double));
    b->tmp = fa_calloc(al, nd, sizeof(double));
    b->ipiv = fa_calloc(al, nd, sizeof(lapack_int));
    b->lwork = fa_calloc(al, 7 * nd, sizeof(double));
    b->liwork = fa_calloc(al, 5 * nd, sizeof(lapack_int));
    b->z = fa_calloc(al, nd * want, sizeof(double));
    b->w = fa_calloc(al, nd, sizeof(double));
    b->ifail = fa_calloc(al, nd, sizeof(lapack_int));
    if (!b->ka || !b->mb || !b->mb_copy || !b->ka_copy || !b->gb || !b->tmp || !b->ipiv ||
        !b->lwork || !b->liwork || !b->z || !b->w || !b->ifail)
        return FA_ENOMEM;
    return FA_OK;
}

/* Stiffness and consistent mass of the Hermite elements (mass em, stiffness ei per
 * element), the point masses and inertias through the shape functions; copies kept. */
static void assemble(const eng_model *m, const double *em, const double *ei, beam_work *b)
{
    size_t ld = b->ld, nd = b->nd;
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
    memcpy(b->mb_copy, b->mb, ld * nd * sizeof(double));
    memcpy(b->ka_copy, b->ka, ld * nd * sizeof(double));
}

/* The lowest `want` eigenvalues into b->w (dsbgvx, no vectors); the two lowest must be the
 * rigid-body pair of a free-free beam. */
static int eigenvalues(beam_work *b, fa_error *err)
{
    size_t nd = b->nd, ld = b->ld, want = b->want;
    double *w = b->w;
    lapack_int found = 0;
    /* the _work entry points take our work arrays: every allocation goes through the hook */
    lapack_int info = LAPACKE_dsbgvx_work(LAPACK_COL_MAJOR, 'N', 'I', 'U', (lapack_int)nd, KD,
                                          KD, b->ka, (lapack_int)ld, b->mb, (lapack_int)ld,
                                          NULL, 1, 0.0, 0.0, 1, (lapack_int)want, 0.0, &found, w,
                                          NULL, 1, b->lwork, b->liwork, b->ifail);
    if (info != 0 || (size_t)found < want) {
        fa_error_set(err, FA_EEIGEN, "stiffness",
                     "beam eigen-solve failed (LAPACK dsbgvx info %d, %d of %zu modes)", (int)info,
                     (int)found, want);
        return FA_EEIGEN;
    }
    /* free-free check: the two lowest eigenvalues are the rigid modes */
    if (!(fabs(w[1]) < 1e-6 * w[2])) {
        fa_error_set(err, FA_EEIGEN, "stiffness",
                     "beam is not free-free: rigid-mode eigenvalue %g vs first elastic %g", w[1],
                     w[2]);
        return FA_EEIGEN;
    }
    return FA_OK;
}

/* Eigenvector c (M-normalized) into b->z + c nd by inverse iteration on K - sigma M, sigma
 * just below the eigenvalue; the eigenvalue refined to its Rayleigh quotient. */
static int eigenvector(beam_work *b, size_t c, fa_error *err)
{
    size_t nd = b->nd, ld = b->ld;
    /* general band storage of A = K - sigma M for dgbtrf: kl = ku = KD */
    size_t lg = 3 * KD + 1;
    double sigma = b->w[c] * (1 - INVIT_SHIFT);
    memset(b->gb, 0, lg * nd * sizeof(double));
    for (size_t j = 0; j < nd; j++) {
        size_t i0 = j >= KD ? j - KD : 0;
        for (size_t i = i0; i <= j; i++) {
            size_t u = (KD + i - j) + j * ld; /* (i, j) in upper band storage */
            double v = b->ka_copy[u] - sigma * b->mb_copy[u];
            b->gb[(2 * KD + i - j) + j * lg] = v; /* (i, j) */
            b->gb[(2 * KD + j - i) + i * lg] = v; /* (j, i) */
        }
    }
    lapack_int info = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, (lapack_int)nd, (lapack_int)nd, KD,
                                          KD, b->gb, (lapack_int)lg, b->ipiv);
    if (info < 0) {
        fa_error_set(err, FA_EEIGEN, "stiffness", "inverse iteration failed (dgbtrf %d)",
                     (int)info);
        return FA_EEIGEN;
    }
    double *x = b->z + c * nd, *tmp = b->tmp;
    for (size_t d = 0; d < nd; d++) x[d] = 1.0 + 0.37 * sin(0.61 * (double)d + 0.2 * (double)c);
    for (int it = 0; it < INVIT_ITERATIONS; it++) {
        band_mul(b->mb_copy, ld, nd, x, tmp);
        info = LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', (lapack_int)nd, KD, KD, 1, b->gb,
                                   (lapack_int)lg, b->ipiv, tmp, (lapack_int)nd);
        double nrm = sqrt(band_quad(b->mb_copy, ld, nd, tmp, tmp));
        if (info != 0 || !(nrm > 0) || !isfinite(nrm)) {
            fa_error_set(err, FA_EEIGEN, "stiffness", "inverse iteration diverged");
            return FA_EEIGEN;
        }
        for (size_t d = 0; d < nd; d++) x[d] = tmp[d] / nrm;
    }
    /* the Rayleigh quotient of the converged vector: accurate to round-off, where the
       bisection eigenvalue is only good to eps times the norm of the whole spectrum */
    b->w[c] = band_quad(b->ka_copy, ld, nd, x, x) / band_quad(b->mb_copy, ld, nd, x, x);
    return FA_OK;
}

/* Which computed mode (2 .. want-1, not yet used) becomes slot k: in order, or the best
 * match (MAC of the deflections) with the previous table time's mode k. */
static size_t pick_mode(const beam_work *b, size_t nn, size_t k, const double *prev,
                        const int *used)
{
    size_t pick = k + 2, nd = b->nd;
    if (!prev) return pick;
    double best = -1;
    for (size_t c = 2; c < b->want; c++) {
        if (used[c - 2]) continue;
        const double *zc = b->z + c * nd;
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
    size_t want = n_modes + 2;
    if (want > nd) {
        fa_error_set(err, FA_ESPEC, "n_modes", "more modes than the mesh has");
        return FA_ESPEC;
    }
    beam_work b;
    int rc = work_alloc(&b, m->alloc, nd, want);
    if (rc) {
        fa_error_set(err, rc, "", "out of memory in the beam eigen-solve");
        goto done;
    }
    assemble(m, em, ei, &b);
    if ((rc = eigenvalues(&b, err))) goto done;
    for (size_t c = 2; c < want; c++)
        if ((rc = eigenvector(&b, c, err))) goto done;
    int used[FA_MAX_MODES] = {0};
    for (size_t k = 0; k < n_modes; k++) {
        size_t pick = pick_mode(&b, nn, k, prev, used);
        used[pick - 2] = 1;
        double *o = out + k * nd;
        normalize(m, b.z + pick * nd, k, prev, o);
        omega2[k] = b.w[pick];
        gmass[k] = band_quad(b.mb_copy, b.ld, nd, o, o);
    }
done:
    work_free(&b);
    return rc;
}
