/* The verdict of a flight as the CLI prints it (stderr): one line GO / NO-GO with the least
 * margin and the controlling station, then one line per violation. */
#include "cli/cli.h"
#include "engine/flexascent.h"

#include <math.h>

/* A margin or a value: finite with sign, else what it means. */
static void value(FILE *f, double v, const char *unit)
{
    if (isfinite(v)) fprintf(f, "%.4g%s%s", v, unit && *unit ? " " : "", unit ? unit : "");
    else fputs("-", f);
}

static const char *crit_unit_class(int c)
{
    switch (c) {
    case FA_CRIT_LINE_COMPRESSION:
    case FA_CRIT_LINE_TENSION: return "F/L";
    case FA_CRIT_BENDING: return "F*L";
    case FA_CRIT_GIMBAL: return "deg";
    case FA_CRIT_GIMBAL_RATE: return "deg/s";
    case FA_CRIT_Q_ALPHA: return "F/L2*deg";
    case FA_CRIT_WIND_TABLE: return "L";
    default: return "s";
    }
}

int cli_print_verdict(FILE *f, const fa_result *r)
{
    const fa_verdict *v = &r->verdict;
    if (!v->assessed) {
        fputs("verdict: not assessed (the spec gives no allowables)\n", f);
        return 0;
    }
    const char *L = fa_unit_label("L", r->units);
    const fa_margin *c = &v->controlling;
    if (isfinite(v->factor_of_safety))
        fprintf(f, "verdict: %s (factor of safety %g", v->go ? "GO" : "NO-GO", v->factor_of_safety);
    else /* assessed only because the wind must cover the flight (above_top refuse) */
        fprintf(f, "verdict: %s (no allowables given: the wind's cover of the flight alone",
                v->go ? "GO" : "NO-GO");
    if (isfinite(c->margin))
        fprintf(f, "; least margin %+.3f at x = %g %s, %s, t = %.2f s, %s plane", c->margin,
                c->station, L, fa_criterion_name(c->criterion), c->time,
                fa_plane_name(c->plane));
    else if (isnan(c->margin))
        fputs("; no structural allowable", f);
    fprintf(f, ")%s\n", v->n_violations ? ":" : "");
    for (size_t i = 0; i < v->n_violations; i++) {
        const fa_violation *x = &v->violations[i];
        const char *u = fa_unit_label(crit_unit_class(x->criterion), r->units);
        fprintf(f, "  %s", fa_criterion_name(x->criterion));
        if (isfinite(x->station)) {
            fprintf(f, " at x = %g %s", x->station, L);
            if (x->station_to > x->station_from)
                fprintf(f, " (%g-%g %s)", x->station_from, x->station_to, L);
        }
        if (x->criterion == FA_CRIT_WIND_TABLE) {
            fprintf(f, ": the wind ended at %g %s, the flight passed it at t = %.2f s "
                    "(altitude %g %s)\n", x->allowable, u, x->time, x->applied, u);
            continue;
        }
        if (x->plane >= 0) fprintf(f, ", %s plane", fa_plane_name(x->plane));
        fprintf(f, ", t = %.2f s: applied ", x->time);
        value(f, x->applied, u);
        fputs(", allowable ", f);
        value(f, x->allowable, u);
        fputs(", margin ", f);
        value(f, x->margin, NULL);
        fputc('\n', f);
    }
    return v->go ? 0 : 1;
}
