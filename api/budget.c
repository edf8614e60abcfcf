/* How large a spec's result document will be, before it flies: an upper bound from the
 * counts the spec fixes (samples, histories, modes, beam nodes, table times), for a service
 * that must refuse what it could not store. */
#include "api.h"
#include "result_vars.h"

#include <math.h>

/* The widest number the writer prints (%.17g: "-2.2250738585072014e-308") and its comma. */
#define NUMBER_BYTES 25.0
/* Summary, units, warnings, names: far below this. */
#define FIXED_BYTES 65536.0

double api_result_size_bound(const fa_spec *s, size_t spec_bytes, const char **path)
{
    const fa_modes_given *g = s->modes_given;
    double n_modes = (double)(g ? g->n_modes : s->n_modes);
    /* the model's nodes: the beam mesh, or the stations the given modes are tabulated on */
    double nodes = (double)(s->n_elements + 1);
    if (g && (double)g->n_stations > nodes) nodes = (double)g->n_stations;
    double times = (double)s->n_table_times;
    if (g && (double)g->n_times > times) times = (double)g->n_times;
    double slosh = (double)(s->n_tanks + s->n_slosh_given);
    double samples = s->output_interval > 0 ? floor(s->t_final / s->output_interval) + 2 : 2;
    /* every history of api_vars: scalars, two per mode and tank, three per station, closure */
    double columns = FA_H_COUNT + 2 * n_modes + 2 * slosh + 3 * (double)s->n_stations + 2;
    double histories = samples * columns * NUMBER_BYTES;
    /* the envelope: the bending moment at every node at every sample, and four values a node */
    double envelope = (s->envelope ? samples * nodes : 0) * NUMBER_BYTES + 4 * nodes * NUMBER_BYTES;
    /* modes as flown: frequency, damping, generalized mass and a shape at every node, at
     * every table time */
    double modes = times * n_modes * (3 + nodes) * NUMBER_BYTES;
    /* the spec as run (defaults filled in) is echoed; its text at most doubles */
    double total = histories + envelope + modes + 2.0 * (double)spec_bytes + FIXED_BYTES;
    if (path)
        *path = histories >= envelope && histories >= modes ? "integration.output_interval"
                : envelope >= modes                         ? "outputs.envelope"
                                                            : "vehicle.table_times";
    return total;
}
