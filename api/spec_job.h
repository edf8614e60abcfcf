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
};

/* Hand mem (malloc'd) to the job, which frees it with itself; NULL (mem freed) on no memory. */
void *aps_job_adopt(api_job *j, void *mem);

#endif
