/* The spec parser's context (JSON path, issues), the spec-as-run echo and the member readers
 * every section uses (api/spec_*.c only; how the parser works: api/spec_parse.c). */
#ifndef FA_API_SPEC_MEMBERS_H
#define FA_API_SPEC_MEMBERS_H

#include "spec_job.h"

#include <math.h>

/* The engine's limits and defaults (FA_MAX_*, FA_DEFAULT_*) live in engine/flexascent.h;
 * these are the parser's own. */
#define API_MAX_TABLE 10000000       /* any array without an engine limit: a bound on memory */

/* ---- parse context: the current JSON path, the issue list -------------------------------- */
typedef struct {
    api_job *job;
    api_issues *is;
    size_t n_issues; /* issues added by this parse */
    int capped;
    int oom;
    char path[512];
    size_t plen;
    fa_units units;
} aps_ctx;

enum { OPT = 0, REQ = 1 };

/* An issue at the current path (at most API_MAX_ISSUES per parse, then one "too many"). */
void aps_issue(aps_ctx *p, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* An issue at an explicit path (a sub-parser's issue), the current path kept. */
void aps_issue_at(aps_ctx *p, const char *path, const char *msg);
/* fa_problem_fn (ud: the aps_ctx) for the engine's validator (fa_spec_check_all): the problem
 * as an issue at the field's JSON path (api_spec_path), unless the parse already reported that
 * path, a path inside it or one it is inside (the engine then sees a default in its place). */
void aps_engine_problem(void *ud, const char *field, const char *message);
/* Append ".key" or "[i]" to the path; return the mark that aps_pop restores. */
size_t aps_push(aps_ctx *p, const char *key);
size_t aps_pushi(aps_ctx *p, size_t i);
void aps_pop(aps_ctx *p, size_t old);
/* Zeroed job memory (n may be 0); NULL sets p->oom. */
void *aps_alloc(aps_ctx *p, size_t n, size_t size);
/* "a number", "an array", ... for messages. */
const char *aps_tname(const cJSON *it);
/* Member key of object o (NULL when o is NULL or has none). */
const cJSON *aps_get(const cJSON *o, const char *key);
size_t aps_count(const cJSON *arr);

/* ---- the echo (NULL echo object: nothing is added) --------------------------------------- */
void aps_echo_add(aps_ctx *p, cJSON *e, const char *key, cJSON *item); /* takes item */
void aps_echo_ref(aps_ctx *p, cJSON *e, const char *key, const cJSON *item);
cJSON *aps_echo_obj(aps_ctx *p, cJSON *e, const char *key);
cJSON *aps_echo_arr(aps_ctx *p, cJSON *e, const char *key);
cJSON *aps_echo_obj_in_array(aps_ctx *p, cJSON *arr);
void aps_echo_num(aps_ctx *p, cJSON *e, const char *key, double v);
/* A default held in engine units (e.g. radians) shown in JSON units (degrees): the shortest
 * decimal that converts back to exactly the engine's value, so 8 deg echoes as 8. */
double aps_unscale(double v, double scale);

/* ---- rules and member readers ------------------------------------------------------------ */
/* The ranges of the spec's members are the engine's (fa_spec_check_all); the parser's own
 * rules are on numbers the engine never sees (a wind speed, a filter's frequency). */
typedef struct {
    double lo;
    char lo_in; /* bound included; no upper bound */
} aps_rule;

#define R_ANY ((aps_rule){-INFINITY, 0})
#define R_POS ((aps_rule){0, 0})
#define R_NONNEG ((aps_rule){0, 1})

/* Each reader validates member key of object o at the current path (an issue per problem),
 * stores it and echoes it (or its default) into e; returns 1 when *out was set.  req: REQ or
 * OPT; def and stored values are in engine units (JSON value * scale). */
int aps_num_val(aps_ctx *p, const cJSON *it, aps_rule r, double *out);
void aps_check_keys(aps_ctx *p, const cJSON *o, const char *const keys[]);
int aps_num_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                   aps_rule r, double scale, double *out);
int aps_int_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                   double lo, double hi, double *out);
int aps_bool_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int def, int *out);
int aps_str_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, const char *def,
                   char *buf, size_t cap);
/* String enum: *out = index into names (NULL-terminated); def < 0: required. */
int aps_enum_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key,
                    const char *const names[], int def, int *out);
/* Object / array member: returned with the path left pushed at key (the caller pops *mark),
 * or NULL; keys (may be NULL) lists the known members. */
const cJSON *aps_obj_member(aps_ctx *p, const cJSON *o, const char *key, int req,
                            const char *const keys[], size_t *mark);
const cJSON *aps_arr_member(aps_ctx *p, const cJSON *o, const char *key, int req, size_t minlen,
                            size_t maxlen, size_t *n, size_t *mark);
/* Array of numbers into job memory (values * scale). */
int aps_num_array_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req,
                         size_t minlen, size_t maxlen, aps_rule r, double scale, double **out,
                         size_t *n);
/* Length mismatch of a parallel array (path at the object holding them). */
int aps_same_len(aps_ctx *p, const char *key, size_t n, const char *ref, size_t nref);
/* Table object {xk: [...], yk: [...]} of parallel arrays. */
int aps_table_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req,
                     const char *xk, const char *yk, size_t minlen, size_t maxlen, aps_rule rx,
                     aps_rule ry, double sx, double sy, fa_table *out);
/* Schedule: a number or {xk: [...], yk: [...]}; def (engine units) when absent and !req. */
int aps_sched_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int req, double def,
                     const char *xk, const char *yk, aps_rule rx, aps_rule ry, fa_sched *out);
/* N-d array of numbers with known dims (row-major; names of the dimensions for messages). */
int aps_nd_member(aps_ctx *p, const cJSON *o, cJSON *e, const char *key, int nd,
                  const size_t dims[], const char *const names[], aps_rule r, double **out);

#endif
