/* campaign internals shared by its files and its unit tests; not part of campaign.h.
 * The campaign reads JSON through the api layer's internals (cJSON, the string buffer with
 * exact numbers) so that its numbers follow the job spec's rules exactly. */
#ifndef FA_CAMPAIGN_INTERNAL_H
#define FA_CAMPAIGN_INTERNAL_H

#include <stdarg.h>
#include <stdint.h>

#include "../api/internal.h"
#include "../wind/wind.h"
#include "campaign.h"

/* ---- validation context: the current JSON path and the issue list ------------------------ */
typedef struct {
    api_issues *is;
    char path[256];
    size_t plen;
    size_t n_issues;  /* added through this context (capped at API_MAX_ISSUES) */
    int oom;
    fa_units units;   /* of the base spec */
} camp_ctx;

size_t camp_push(camp_ctx *x, const char *key); /* returns the old length for camp_pop */
size_t camp_pushi(camp_ctx *x, size_t i);
void camp_pop(camp_ctx *x, size_t old);
void camp_issue(camp_ctx *x, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* "a number", "an object", ... for messages */
const char *camp_tname(const cJSON *it);
/* Every member of o must be in keys (NULL-terminated); each other is an issue. */
void camp_check_keys(camp_ctx *x, const cJSON *o, const char *const keys[]);
/* o[key] as a finite number in [lo, hi] (integer when integral != 0).  Absent: *out = def and
 * returns 1 unless req (then an issue).  Returns 1 when *out holds a valid value. */
int camp_number(camp_ctx *x, const cJSON *o, const char *key, int req, double def, double lo,
                double hi, int integral, double *out);

/* ---- wind profiles ------------------------------------------------------------------------ */
/* A profile on n levels: altitude (geometric, spec length units) and one of: an in-plane
 * headwind (no direction); a speed and direction (degrees, where the wind blows from);
 * east/north components u, v, optionally on top of an in-plane headwind (WINDS.md §1). */
typedef struct {
    size_t n;
    double *alt, *head, *speed, *dir, *u, *v;
    int owned;    /* arrays malloc'd by this profile (else borrowed) */
    int relative; /* directions are relative to the flight (design winds: 0 = headwind) */
    int has_qc;   /* read from a sounding file: its quality control in numbers */
    size_t qc_read, qc_used, qc_dropped, qc_gaps;
} camp_wind;

void camp_wind_release(camp_wind *w);
/* Has a direction (can be flown at several azimuths). */
int camp_wind_directional(const camp_wind *w);
/* The wind as flown at azimuth az_deg, on the profile's levels: speed and direction (deg) and
 * from them, with the job spec's own expressions, the headwind and the crosswind (positive
 * from the right, WINDS.md §1), so that a job spec of that speed and direction flies the same
 * numbers.  Returns 1; or 0 for a headwind table (head only; speed, dir, cross untouched).
 * cross may be NULL. */
int camp_wind_flown(const camp_wind *w, double az_deg, double *speed, double *dir_deg,
                    double *head, double *cross);
/* A member's job-spec wind object (docs/spec.md "wind") at the context's path, without
 * flight_azimuth (the campaign's azimuths apply): headwind or speed + direction tables read
 * here; csv or sounding texts read by the job spec parser on a copy of c's base (the same
 * formats and options as `flexascent run`).  Returns 1 and an owned profile, 0 after issues. */
int camp_wind_parse(camp_ctx *x, const cJSON *w, const camp_campaign *c, camp_wind *out);
/* The wind of a parsed job spec (headwind and, when given, crosswind at azimuth az_deg) as a
 * profile: east/north components, or a headwind table without direction.  FA_OK, FA_ENOMEM. */
int camp_wind_from_spec(const fa_spec *sp, double az_deg, camp_wind *out);
/* A wind library profile (SI) as a campaign profile in the spec's units (owned arrays).
 * FA_OK or FA_ENOMEM. */
int camp_wind_from_profile(const wind_profile *p, fa_units units, camp_wind *out);
/* One sounding read from a JSON string (the file's text) with ro; problems are issues at the
 * context's path with the file's line.  *keep (may be NULL) receives the profile (caller
 * frees).  Returns 1 on success. */
int camp_wind_sounding(camp_ctx *x, const cJSON *text, const wind_read_opts *ro,
                       camp_wind *out, wind_profile **keep);

/* ---- member sources ----------------------------------------------------------------------- */
typedef struct {
    char name[CAMP_NAME_MAX];
    char source[128];   /* JSON path of the item in the campaign */
    uint64_t seed;
    int has_seed;
    long pair;          /* pair number (>= 0) for members of a profile pair, else -1 */
    int pair_role;      /* 0 the earlier profile, 1 the later */
} camp_item_info;

/* A member source: a small generator of wind profiles.  parse reads the kind's value (at the
 * context's path) into a state; item(i) gives the i-th profile (thread-safe, state read-only;
 * the profile may borrow from the state) and its label. */
typedef struct camp_source_type {
    const char *kind;
    int (*parse)(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state);
    size_t (*count)(const void *state);
    int (*item)(const void *state, const camp_campaign *c, size_t i, camp_wind *w,
                camp_item_info *info);
    void (*free)(void *state);
} camp_source_type;

extern const camp_source_type camp_source_winds;
extern const camp_source_type camp_source_synthetic;
extern const camp_source_type camp_source_pairs;
extern const camp_source_type camp_source_soundings;
extern const camp_source_type camp_source_igra;
extern const camp_source_type camp_source_design;

typedef struct {
    const camp_source_type *type;
    void *state;
    size_t first_item, n_items;
    char path[48];      /* "members[2].synthetic" */
} camp_source;

struct camp_campaign {
    api_job *base;
    camp_wind base_wind;     /* empty (n == 0) when the base is calm */
    double base_azimuth;     /* deg, the base wind's flight_azimuth (0 when none) */
    int base_has_azimuth;
    char *name;
    uint64_t seed;
    size_t n_az;
    double *az;              /* deg */
    size_t n_src;
    camp_source src[CAMP_MAX_SOURCES];
    size_t n_items, n_members;
    size_t worst, bootstrap;
    size_t n_keep;
    size_t *keep;            /* sorted member indices whose flight is kept on request */
    int has_pairs;
    char hash[65];           /* SHA-256 of the campaign's compact JSON */
};

/* Item and azimuth of member m, and its profile (release with camp_wind_release). */
int camp_member_wind(const camp_campaign *c, size_t m, camp_wind *w, camp_item_info *info,
                     double *azimuth_deg);

/* ---- the document ------------------------------------------------------------------------- */
typedef struct {
    size_t index;
    char *name, *source, *reason;  /* owned; reason NULL on success */
    double azimuth;                /* deg */
    uint64_t seed;
    int has_seed;
    int status;                    /* fa_status of the flight */
    int go;
    int verdict;                   /* -1: the engine gives none yet; 0 NO-GO; 1 GO */
    double controlling_station;    /* of the least margin (with allowables), else of the largest
                                      peak moment among the output stations; NaN none */
    double min_margin;             /* the flight's least structural margin (NaN: none) */
    double body_peak, body_peak_station; /* max resultant |M| over the envelope (NaN without) */
    double max_q, max_q_time, max_qalpha, max_qalpha_time, max_gimbal, max_gimbal_time;
    long pair;
    int pair_role;
    unsigned long steps;
    int has_qc; /* the member's wind came from a sounding file */
    size_t qc_read, qc_used, qc_dropped, qc_gaps;
} camp_row;

typedef struct {
    size_t index;
    int asked;  /* kept on request (else among the worst) */
    char *json; /* the flight's result document, compact, numbers shortest-exact */
} camp_flight;

struct camp_doc {
    char *name;
    char hash[65], spec_hash[65];
    fa_units units;
    uint64_t seed;
    size_t n_members, worst, bootstrap;
    size_t n_keep;
    size_t *keep;
    unsigned shard_index, shard_count;
    size_t n_st;
    double *stations;
    double *allow_moment;      /* [n_st] bending-moment allowable / factor of safety (the
                                  largest resultant moment with MS >= 0), NaN none; or NULL */
    int has_margins;
    size_t n_rows;
    camp_row *rows;            /* sorted by index */
    double *peak, *peak_time;  /* [row * n_st + station]: max |M| and when */
    double *margin;            /* [row * n_st + station] minimum margin, or NULL */
    size_t n_env;
    double *env_station, *env_max, *env_min; /* pitch-plane moment, signed */
    double *env_res;           /* resultant moment (both planes) */
    long *env_imax, *env_imin, *env_ires; /* member index setting each value, -1 none */
    size_t n_flights;
    camp_flight *flights;      /* sorted by index */
    double wall, cpu;
    unsigned threads;
};

camp_doc *camp_doc_alloc(size_t n_rows, size_t n_st, size_t n_env);
/* The campaign's identity and settings (name, hashes, units, seed, members, worst,
 * bootstrap, kept indices, stations, margins) from one document to another of as many
 * stations; the margin table is allocated for to's rows.  FA_OK or FA_ENOMEM. */
int camp_doc_copy_header(camp_doc *to, const camp_doc *from);
/* Row q of from into row r of to (names copied).  FA_OK or FA_ENOMEM. */
int camp_doc_copy_row(camp_doc *to, size_t r, const camp_doc *from, size_t q);
/* The worst-member order: larger is worse; failed flights -inf. */
double camp_row_severity(const camp_doc *d, size_t row);
/* 1 when row a ranks worse than row b (severity, then lower index). */
int camp_row_worse(const camp_doc *d, size_t a, size_t b);
/* Row positions of the k worst flown members, worst first; returns how many (<= k). */
size_t camp_worst_rows(const camp_doc *d, size_t k, size_t *out);
/* The design value of sorted[0..n-1] (n >= 1) at CAMP_P_DESIGN: the empirical quantile when
 * n >= CAMP_EMPIRICAL_MIN_N, else the moments-fitted Gumbel value; *empirical says which. */
double camp_design_value(const double *sorted, size_t n, int *empirical);
/* The statistics object of a complete document (campaign/stats.c). */
void camp_stats_write(api_sb *b, const camp_doc *d);
/* Normalise a JSON text to the compact shortest-exact form (NULL on bad JSON / no memory). */
char *camp_json_normalise(const char *text, size_t len);

#endif
