/* 1-D tables: piecewise-linear interpolation with held end values and a cached bracket.
 *
 * The wind table can hold 10^6 levels and is queried at every right-hand-side evaluation at
 * altitudes that move a little between calls, so the bracket search is a hunt (Numerical
 * Recipes `hunt`): test the cached interval, then gallop outward from it (1, 2, 4, ...
 * intervals: the first step is the neighbour), then bisect the interval the gallop enclosed.
 * Cost O(1) for nearby queries, O(log d) for a query d intervals away, O(log n) at worst.
 */
#include "flexascent.h"

#include <math.h>

/* Bisection on lo < hi with x[lo] <= xq < x[hi]: returns i with x[i] <= xq < x[i+1]. */
static size_t bisect(const double *x, size_t lo, size_t hi, double xq)
{
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (x[mid] <= xq)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

size_t fa_bracket(const double *x, size_t n, double xq, size_t *hint)
{
    if (n < 2) {
        if (hint) *hint = 0;
        return 0;
    }
    const size_t last = n - 2; /* last interval */
    size_t i = (hint && *hint <= last) ? *hint : last / 2;

    if (xq < x[i]) {
        /* Answer below i: gallop down keeping x[hi] > xq. */
        size_t hi = i, step = 1, lo;
        for (;;) {
            lo = hi > step ? hi - step : 0;
            if (x[lo] <= xq) {
                i = bisect(x, lo, hi, xq);
                break;
            }
            if (lo == 0) { /* below the table: first interval */
                i = 0;
                break;
            }
            hi = lo;
            step *= 2;
        }
    } else if (i < last && xq >= x[i + 1]) {
        /* Answer above i: gallop up keeping x[lo] <= xq; x[n-1] is the top sentinel. */
        size_t lo = i + 1, step = 1, hi;
        for (;;) {
            if (lo >= last) { /* at or above x[n-2]: last interval (held above the table) */
                i = last;
                break;
            }
            hi = (n - 1 - lo > step) ? lo + step : n - 1;
            if (xq < x[hi]) {
                i = bisect(x, lo, hi, xq);
                break;
            }
            lo = hi;
            step *= 2;
        }
    }
    /* else: x[i] <= xq < x[i+1] (or i == last and xq >= x[last]), or xq is NaN: keep i. */

    if (hint) *hint = i;
    return i;
}

double fa_table_eval(const fa_table *t, double xq, size_t *hint)
{
    if (!t || t->n == 0) return 0.0;
    const double *x = t->x, *y = t->y;
    size_t n = t->n;
    if (n == 1) return y[0];
    size_t i = fa_bracket(x, n, xq, hint);
    if (xq <= x[0]) return y[0];
    if (xq >= x[n - 1]) return y[n - 1];
    return y[i] + (xq - x[i]) * ((y[i + 1] - y[i]) / (x[i + 1] - x[i]));
}

/* Right-continuous at interior knots (the piece starting there); the last piece at x[n-1]
 * itself; 0 strictly outside [x[0], x[n-1]] where the end values are held. */
double fa_table_slope(const fa_table *t, double xq, size_t *hint)
{
    if (!t || t->n < 2) return 0.0;
    const double *x = t->x, *y = t->y;
    size_t n = t->n;
    size_t i = fa_bracket(x, n, xq, hint);
    if (!(xq >= x[0] && xq <= x[n - 1])) return isnan(xq) ? xq : 0.0; /* NaN propagates */
    return (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
}

/* Trapezoids over the whole pieces below xq, then the partial piece, then the held end
 * value beyond x[n-1]: exact for the piecewise-linear function.  O(i) time: no cumulative
 * table is cached in the borrowed arrays, so call it on short tables (thrust, mass flow) or
 * rarely. */
double fa_table_integral(const fa_table *t, double xq)
{
    if (!t || t->n == 0) return 0.0;
    const double *x = t->x, *y = t->y;
    size_t n = t->n;
    if (isnan(xq)) return xq;
    if (xq <= x[0]) return 0.0;
    if (n == 1) return y[0] * (xq - x[0]);

    double top = xq < x[n - 1] ? xq : x[n - 1];
    size_t hint = 0;
    size_t k = fa_bracket(x, n, top, &hint);
    double sum = 0.0, c = 0.0; /* Kahan-compensated: 10^6-piece tables */
    for (size_t i = 0; i < k; i++) {
        double term = 0.5 * (y[i] + y[i + 1]) * (x[i + 1] - x[i]) - c;
        double s = sum + term;
        c = (s - sum) - term;
        sum = s;
    }
    /* partial piece [x[k], top] */
    double yk = y[k], dx = top - x[k];
    double ytop = yk + dx * ((y[k + 1] - yk) / (x[k + 1] - x[k]));
    sum += 0.5 * (yk + ytop) * dx;
    if (xq > x[n - 1]) sum += y[n - 1] * (xq - x[n - 1]);
    return sum;
}
