/* A campaign document as the renderer's campaign figures read it (render/render.h
 * render_campaign): the exceedance curve and quantiles of the peak moment per station, the
 * launch availability, the design envelope, the flights' least margins.  The numbers follow
 * the statistics' own definitions (type-7 quantiles, Weibull plotting positions, the design
 * value of camp_design_value, the Wilson interval at z = 1.959964). */
#include "internal.h"
#include "../render/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define Z95 1.959964

static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x > y ? -1 : x < y;
}

static int flown(const camp_row *w) { return w->status == FA_OK || w->status == FA_REACHED_END; }

int camp_doc_plot(const camp_doc *d, render_campaign *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", d->name ? d->name : "");
    out->units = (int)d->units;
    out->p_design = CAMP_P_DESIGN;
    out->members = d->n_rows;
    size_t nf = 0, nm = 0;
    for (size_t r = 0; r < d->n_rows; r++) {
        out->go += d->rows[r].go != 0;
        out->has_verdict |= d->rows[r].verdict >= 0;
        if (flown(&d->rows[r])) {
            nf++;
            nm += isfinite(d->rows[r].min_margin);
        }
    }
    out->flown = nf;
    if (d->n_rows) camp_wilson(out->go, d->n_rows, Z95, &out->wilson_lo, &out->wilson_hi);
    /* one block: stations, then per station the values (desc.) and probabilities, margins */
    size_t n_st = d->n_st;
    size_t bytes = n_st * sizeof *out->st + (2 * n_st * nf + nm + 1) * sizeof(double);
    char *mem = calloc(1, bytes);
    if (!mem) return FA_ENOMEM;
    out->owned = mem;
    out->st = (render_campaign_station *)mem;
    out->n_st = n_st;
    double *v = (double *)(mem + n_st * sizeof *out->st), *marg = v + 2 * n_st * nf;
    for (size_t s = 0; s < n_st; s++) {
        render_campaign_station *q = &out->st[s];
        double *val = v + 2 * s * nf, *p = val + nf;
        size_t n = 0;
        for (size_t r = 0; r < d->n_rows; r++) {
            double x = d->peak[r * n_st + s];
            if (flown(&d->rows[r]) && isfinite(x)) val[n++] = x;
        }
        qsort(val, n, sizeof *val, cmp_desc);
        for (size_t i = 0; i < n; i++) p[i] = (double)(i + 1) / (double)(n + 1);
        q->station = d->stations[s];
        q->n = n;
        q->exc_value = val;
        q->exc_p = p;
        q->allowable = d->allow_moment ? d->allow_moment[s] : NAN;
        q->q50 = q->q95 = q->q99 = q->q99865 = q->max = q->design = NAN;
        if (n == 0) continue;
        /* ascending copy for the quantiles: the values reversed in place of p, then restored */
        for (size_t i = 0; i < n; i++) p[i] = val[n - 1 - i];
        q->q50 = camp_quantile7(p, n, 0.5);
        q->q95 = camp_quantile7(p, n, 0.95);
        q->q99 = camp_quantile7(p, n, 0.99);
        q->q99865 = camp_quantile7(p, n, CAMP_P_DESIGN);
        q->max = p[n - 1];
        q->design = camp_design_value(p, n, &q->design_empirical);
        for (size_t i = 0; i < n; i++) p[i] = (double)(i + 1) / (double)(n + 1);
    }
    size_t k = 0;
    for (size_t r = 0; r < d->n_rows; r++)
        if (flown(&d->rows[r]) && isfinite(d->rows[r].min_margin)) marg[k++] = d->rows[r].min_margin;
    out->n_margin = k;
    out->margin = marg;
    out->n_env = d->n_env;
    out->env_station = d->env_station;
    out->env_res = d->env_res;
    return FA_OK;
}

void camp_plot_free(render_campaign *p)
{
    if (!p) return;
    free(p->owned);
    memset(p, 0, sizeof *p);
}
