/* The ranking of member rows: severity and the worst k (used by the document, the statistics
 * and the runner, which keeps the worst members' flights). */
#include "internal.h"
#include <math.h>
#include <string.h>

/* Severity: with allowables the least margin, negated; else the largest peak moment over the
 * output stations and the body envelope.  Failed flights are not ranked. */
double camp_row_severity(const camp_doc *d, size_t row)
{
    const camp_row *w = &d->rows[row];
    if (!(w->status == FA_OK || w->status == FA_REACHED_END)) return -INFINITY;
    if (d->has_margins && isfinite(w->min_margin)) return -w->min_margin;
    double s = isfinite(w->body_peak) ? w->body_peak : -INFINITY;
    for (size_t k = 0; k < d->n_st; k++)
        if (d->peak[row * d->n_st + k] > s) s = d->peak[row * d->n_st + k];
    return s;
}

int camp_row_worse(const camp_doc *d, size_t a, size_t b)
{
    double sa = camp_row_severity(d, a), sb = camp_row_severity(d, b);
    if (sa != sb) return sa > sb;
    return d->rows[a].index < d->rows[b].index;
}

size_t camp_worst_rows(const camp_doc *d, size_t k, size_t *out)
{
    size_t n = 0;
    for (size_t r = 0; r < d->n_rows; r++) {
        if (!isfinite(camp_row_severity(d, r))) continue;
        /* insertion into the sorted top k */
        size_t pos = n < k ? n : k;
        while (pos > 0 && camp_row_worse(d, r, out[pos - 1])) pos--;
        if (pos >= k) continue;
        size_t end = n < k ? n : k - 1;
        memmove(out + pos + 1, out + pos, (end - pos) * sizeof *out);
        out[pos] = r;
        if (n < k) n++;
    }
    return n;
}
