/* The finite-element mesh along the vehicle (MODEL.md §9.1): its nodes (uniform, plus exact
 * nodes at the output stations, the gimbal and the sensors), the element holding a station,
 * and the Hermite cubic shape functions that interpolate nodal (w, slope) fields. */
#include "internal.h"

#include <stdlib.h>

/* A node closer than this fraction of an element to an inserted station is reused. */
#define MESH_MERGE_FRACTION 1e-6

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int eng_mesh_build(eng_model *m, const fa_spec *s)
{
    size_t nu = s->n_elements + 1;
    size_t extra = s->n_stations + 3 + 2 * s->n_segments;
    double *xs = fa_malloc(m->alloc, (nu + extra) * sizeof *xs);
    if (!xs) return FA_ENOMEM;
    size_t n = 0;
    for (size_t i = 0; i < nu; i++) xs[n++] = s->length * (double)i / (double)s->n_elements;
    /* exact nodes at output stations, the gimbal and the sensors, so loads and slopes there
       need no interpolation across an element */
    for (size_t i = 0; i < s->n_stations; i++) xs[n++] = s->stations[i];
    xs[n++] = s->gimbal_station;
    xs[n++] = s->sensor_attitude_station;
    xs[n++] = s->sensor_rate_station;
    qsort(xs, n, sizeof *xs, cmp_double);
    double tol = MESH_MERGE_FRACTION * s->length / (double)s->n_elements;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (xs[i] < 0 || xs[i] > s->length) continue;
        if (k > 0 && xs[i] - xs[k - 1] <= tol) continue;
        xs[k++] = xs[i];
    }
    /* ensure the ends are exact */
    xs[0] = 0.0;
    xs[k - 1] = s->length;
    m->x = xs;
    m->nn = k;
    m->ne = k - 1;
    return FA_OK;
}

size_t eng_mesh_element(const eng_model *m, double xq)
{
    size_t h = 0;
    return fa_bracket(m->x, m->nn, xq, &h);
}

void eng_hermite(double s, double l, double N[4], double dN[4])
{
    double r = s / l, r2 = r * r, r3 = r2 * r;
    N[0] = 1 - 3 * r2 + 2 * r3;
    N[1] = l * (r - 2 * r2 + r3);
    N[2] = 3 * r2 - 2 * r3;
    N[3] = l * (-r2 + r3);
    dN[0] = (-6 * r + 6 * r2) / l;
    dN[1] = 1 - 4 * r + 3 * r2;
    dN[2] = (6 * r - 6 * r2) / l;
    dN[3] = -2 * r + 3 * r2;
}

void eng_field_eval(const eng_model *m, const double *f, double xq, double *w, double *dw)
{
    size_t e = eng_mesh_element(m, xq);
    double l = m->x[e + 1] - m->x[e], s = xq - m->x[e];
    if (s < 0) s = 0;
    if (s > l) s = l;
    double N[4], dN[4];
    eng_hermite(s, l, N, dN);
    const double *v = f + 2 * e;
    if (w) *w = N[0] * v[0] + N[1] * v[1] + N[2] * v[2] + N[3] * v[3];
    if (dw) *dw = dN[0] * v[0] + dN[1] * v[1] + dN[2] * v[2] + dN[3] * v[3];
}
