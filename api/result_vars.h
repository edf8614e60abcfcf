/* The histories of a result document: the scalar FA_HIST_LIST entries plus the per-mode,
 * per-tank and per-station arrays.  Shared by the JSON/CSV writer and the reader. */
#ifndef FA_API_RESULT_VARS_H
#define FA_API_RESULT_VARS_H

#include "internal.h"

enum { API_V_SCALAR, API_V_MODE, API_V_SLOSH, API_V_STATION, API_V_CLOSURE };

typedef struct {
    const char *name;
    const char *unit; /* unit class (fa_unit_label) */
    int kind;         /* API_V_* */
    int id;           /* FA_H_* for scalars; which array otherwise */
} api_var;

#define API_N_VARS (FA_H_COUNT + 21)
extern const api_var api_vars[API_N_VARS];
extern const size_t api_n_vars;

/* Where v's data lives in r ([components][cap_out], or [cap_out] for scalars). */
double **api_var_slot(fa_result *r, const api_var *v);
/* Number of components (modes, tanks, stations; 1 for a scalar). */
size_t api_var_components(const fa_result *r, const api_var *v);
/* Nonzero when v is an array of histories (one per mode, tank or station). */
int api_var_is_array(const api_var *v);
/* The variable named name[0..len), or NULL. */
const api_var *api_var_find(const char *name, size_t len);
/* "successful", "failed" or "cancelled". */
const char *api_status_name(int status);

#endif
