/* The job of a parsed spec: the fa_spec and every array it borrows (api/spec_*.c only). */
#ifndef FA_API_SPEC_JOB_H
#define FA_API_SPEC_JOB_H

#include "internal.h"

typedef struct blk {
    struct blk *next;
    void *mem;
} blk;

struct api_job {
    fa_spec spec;
    fa_modes_given modes;
    blk *blocks;
    char *spec_json;
    char hash[65];
    /* A wind read by libfawind (wind.sounding, wind.csv): where it came from, its QC and
     * statistics as JSON object texts (malloc'd, NULL without one), and the profile's ends
     * and above-top policy for the flight's report (api_job_run, result wind_qc). */
    char wind_src[16];         /* "wind.sounding", "wind.csv", or "" */
    char *wind_qc_json;        /* members of result.wind_qc known before the flight */
    char *wind_stats_json;     /* members of result.summary.wind from wind_profile_stats */
    double wind_bottom, wind_top; /* spec length units, geometric MSL */
    int wind_above;            /* wind_above_policy */
    size_t n_wind_gaps;        /* the profile's interpolated gaps (spec length units), the
                                * first FA_WIND_GAPS_MAX: copied into the result's */
    double wind_gaps[FA_WIND_GAPS_MAX][2];
};

/* Hand mem (malloc'd) to the job, which frees it with itself; NULL (mem freed) on no memory. */
void *aps_job_adopt(api_job *j, void *mem);

#endif
