/* The built model at one table time tw: its time row, mode shapes and structure mass per
 * length, linearly interpolated between the two table times around tw (held at the ends). */
#include "internal.h"

#include <string.h>

void eng_model_row(const eng_model *m, double tw, size_t *hint, double *out, size_t *j0,
                   double *wt)
{
    size_t L = m->rl.len;
    if (m->nt == 1) {
        memcpy(out, m->rows, L * sizeof *out);
        if (j0) *j0 = 0;
        if (wt) *wt = 0;
        return;
    }
    size_t j = fa_bracket(m->tt, m->nt, tw, hint);
    double w = (tw - m->tt[j]) / (m->tt[j + 1] - m->tt[j]);
    if (w < 0) w = 0;
    if (w > 1) w = 1;
    const double *a = m->rows + j * L, *b = a + L;
    for (size_t i = 0; i < L; i++) out[i] = a[i] + w * (b[i] - a[i]);
    if (j0) *j0 = j;
    if (wt) *wt = w;
}

static void lerp_block(const eng_model *m, const double *base, size_t len, double tw, double *out)
{
    if (m->nt == 1) {
        memcpy(out, base, len * sizeof *out);
        return;
    }
    size_t h = 0, j = fa_bracket(m->tt, m->nt, tw, &h);
    double w = (tw - m->tt[j]) / (m->tt[j + 1] - m->tt[j]);
    if (w < 0) w = 0;
    if (w > 1) w = 1;
    const double *a = base + j * len, *b = a + len;
    for (size_t i = 0; i < len; i++) out[i] = a[i] + w * (b[i] - a[i]);
}

void eng_model_modes_at(const eng_model *m, double tw, double *out)
{
    lerp_block(m, m->modes, m->n_modes * 2 * m->nn, tw, out);
}

void eng_model_elem_mass_at(const eng_model *m, double tw, double *out)
{
    lerp_block(m, m->elem_mass, m->ne, tw, out);
}
