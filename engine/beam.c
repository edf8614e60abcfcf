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

int fa_beam_modes(const fa_model *m, const double *em, const double *ei, size_t n_modes,
                  const double *prev, double *out, double *omega2, double *gmass, fa_error *err)
{
    const fa_alloc *al = m->alloc;
    size_t nn = m->nn, nd = 2 * nn, ld = KD + 1;
    size_t want = n_modes + 2;
    if (want > nd) {
        fa_error_set(err, FA_ESPEC, "n_modes", "more modes than the mesh has");
        return FA_ESPEC;
    }
    double *ka = fa_calloc(al, ld * nd, sizeof(double));
    double *mb = fa_calloc(al, ld * nd, sizeof(double));
    double *mb_copy = fa_calloc(al, ld * nd, sizeof(double));
    double *ka_copy = fa_calloc(al, ld * nd, sizeof(double));
    double *gb = fa_calloc(al, (3 * KD + 1) * nd, sizeof(double));
    double *tmp = fa_calloc(al, nd, sizeof(double));
    lapack_int *ipiv = fa_calloc(al, nd, sizeof(lapack_int));
    double *lwork = fa_calloc(al, 7 * nd, sizeof(double));
    lapack_int *liwork = fa_calloc(al, 5 * nd, sizeof(lapack_int));
    double *z = fa_calloc(al, nd * want, sizeof(double));
    double *w = fa_calloc(al, nd, sizeof(double));
    lapack_int *ifail = fa_calloc(al, nd, sizeof(lapack_int));
    int rc = FA_OK;
    if (!ka || !mb || !mb_copy || !ka_copy || !gb || !tmp || !ipiv || !lwork || !liwork || !z || !w ||
        !ifail) {
        rc = FA_ENOMEM;
        fa_error_set(err, rc, "", "out of memory in the beam eigen-solve");
        goto done;
    }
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
        add_band(ka, ld, 2 * e, K);
        add_band(mb, ld, 2 * e, M);
    }
    for (size_t p = 0; p < m->np; p++) {
        size_t e = fa_mesh_element(m, m->pts[p].x);
        double l = m->x[e + 1] - m->x[e];
        double N[4], dN[4], P[4][4];
        fa_hermite(m->pts[p].x - m->x[e], l, N, dN);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                P[r][c] = m->pts[p].mass * N[r] * N[c] + m->pts[p].inertia * dN[r] * dN[c];
        add_band(mb, ld, 2 * e, P);
    }
    memcpy(mb_copy, mb, ld * nd * sizeof(double));
    memcpy(ka_copy, ka, ld * nd * sizeof(double));
    lapack_int found = 0;
    /* the _work entry points take our work arrays: every allocation goes through the hook */
    lapack_int info = LAPACKE_dsbgvx_work(LAPACK_COL_MAJOR, 'N', 'I', 'U', (lapack_int)nd, KD,
                                          KD, ka, (lapack_int)ld, mb, (lapack_int)ld, NULL, 1,
                                          0.0, 0.0, 1, (lapack_int)want, 0.0, &found, w, NULL,
                                          1, lwork, liwork, ifail);
    if (info != 0 || (size_t)found < want) {
        rc = FA_EEIGEN;
        fa_error_set(err, rc, "stiffness",
                     "beam eigen-solve failed (LAPACK dsbgvx info %d, %d of %zu modes)", (int)info,
                     (int)found, want);
        goto done;
    }
    /* free-free check: the two lowest eigenvalues are the rigid modes */
    if (!(fabs(w[1]) < 1e-6 * w[2])) {
        rc = FA_EEIGEN;
        fa_error_set(err, rc, "stiffness",
                     "beam is not free-free: rigid-mode eigenvalue %g vs first elastic %g", w[1],
                     w[2]);
        goto done;
    }
    for (size_t c = 2; c < want; c++) {
        /* general band storage of A = K - sigma M for dgbtrf: kl = ku = KD */
        size_t lg = 3 * KD + 1;
        double sigma = w[c] * (1 - INVIT_SHIFT);
        memset(gb, 0, lg * nd * sizeof(double));
        for (size_t j = 0; j < nd; j++) {
            size_t i0 = j >= KD ? j - KD : 0;
            for (size_t i = i0; i <= j; i++) {
                double v = ka_copy[(KD + i - j) + j * ld] - sigma * mb_copy[(KD + i - j) + j * ld];
                gb[(2 * KD + i - j) + j * lg] = v; /* (i, j) */
                gb[(2 * KD + j - i) + i * lg] = v; /* (j, i) */
            }
        }
        info = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, (lapack_int)nd, (lapack_int)nd, KD, KD, gb,
                              (lapack_int)lg, ipiv);
        if (info < 0) {
            rc = FA_EEIGEN;
            fa_error_set(err, rc, "stiffness", "inverse iteration failed (dgbtrf %d)",
                         (int)info);
            goto done;
        }
        double *x = z + c * nd;
        for (size_t d = 0; d < nd; d++) x[d] = 1.0 + 0.37 * sin(0.61 * (double)d + 0.2 * (double)c);
        for (int it = 0; it < INVIT_ITERATIONS; it++) {
            band_mul(mb_copy, ld, nd, x, tmp);
            info = LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', (lapack_int)nd, KD, KD, 1, gb,
                                  (lapack_int)lg, ipiv, tmp, (lapack_int)nd);
            double nrm = sqrt(band_quad(mb_copy, ld, nd, tmp, tmp));
            if (info != 0 || !(nrm > 0) || !isfinite(nrm)) {
                rc = FA_EEIGEN;
                fa_error_set(err, rc, "stiffness", "inverse iteration diverged");
                goto done;
            }
            for (size_t d = 0; d < nd; d++) x[d] = tmp[d] / nrm;
        }
        /* the Rayleigh quotient of the converged vector: accurate to round-off, where the
           bisection eigenvalue is only good to eps times the norm of the whole spectrum */
        w[c] = band_quad(ka_copy, ld, nd, x, x) / band_quad(mb_copy, ld, nd, x, x);
    }
    int used[FA_MAX_MODES] = {0};
    for (size_t k = 0; k < n_modes; k++) {
        /* choose which computed mode becomes slot k: in order, or by MAC with prev */
        size_t pick = k + 2;
        if (prev) {
            double best = -1;
            for (size_t c = 2; c < want; c++) {
                if (used[c - 2]) continue;
                const double *zc = z + c * nd;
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
        }
        used[pick - 2] = 1;
        const double *zc = z + pick * nd;
        double wg, peak = 0;
        fa_field_eval(m, zc, m->spec->gimbal_station, &wg, NULL);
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
        double *o = out + k * nd;
        for (size_t d = 0; d < nd; d++) o[d] = zc[d] * scale;
        omega2[k] = w[pick];
        gmass[k] = band_quad(mb_copy, ld, nd, o, o);
    }
done:
    fa_free(al, ka);
    fa_free(al, mb);
    fa_free(al, mb_copy);
    fa_free(al, ka_copy);
    fa_free(al, gb);
    fa_free(al, tmp);
    fa_free(al, ipiv);
    fa_free(al, lwork);
    fa_free(al, liwork);
    fa_free(al, z);
    fa_free(al, w);
    fa_free(al, ifail);
    return rc;
}
