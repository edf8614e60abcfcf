/* The job: an fa_spec and everything it borrows, freed with it. */
#include "spec_job.h"

#include <stdlib.h>

void *aps_job_adopt(api_job *j, void *mem)
{
    if (!mem) return NULL;
    blk *b = malloc(sizeof *b);
    if (!b) { free(mem); return NULL; }
    b->mem = mem;
    b->next = j->blocks;
    j->blocks = b;
    return mem;
}

void api_job_free(api_job **pp)
{
    if (!pp || !*pp) return;
    api_job *j = *pp;
    for (blk *b = j->blocks, *nx; b; b = nx) {
        nx = b->next;
        free(b->mem);
        free(b);
    }
    free(j->spec_json);
    free(j->wind_qc_json);
    free(j->wind_stats_json);
    free(j);
    *pp = NULL;
}

const fa_spec *api_job_spec(const api_job *job) { return job ? &job->spec : NULL; }
const char *api_job_spec_json(const api_job *job) { return job ? job->spec_json : NULL; }
const char *api_job_spec_hash(const api_job *job) { return job ? job->hash : NULL; }
