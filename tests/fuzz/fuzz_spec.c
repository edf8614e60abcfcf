/* libFuzzer harness of the job-spec parser (make fuzz): api_job_parse on arbitrary bytes, in
 * a buffer of exactly their length (AddressSanitizer catches a read past it), then the budget
 * estimate of whatever validated.  Seeds: tests/fuzz/seeds/ (the built-in examples, a csv
 * wind, broken and hostile texts).  Nothing here may crash, leak or read out of bounds. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/api.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = malloc(size ? size : 1);
    if (!buf) return 0;
    if (size) memcpy(buf, data, size);
    api_issues is;
    api_issues_init(&is);
    api_job *job = NULL;
    if (api_job_parse(buf, size, &job, &is) == 0 && job) {
        const char *path = NULL;
        double bound = api_result_size_bound(api_job_spec(job), size, &path);
        if (!(bound > 0) || !path) abort(); /* a spec that parsed has a positive budget */
        if (strlen(api_job_spec_hash(job)) != 64) abort();
    }
    /* every issue names a path and a message: the issues must be printable JSON */
    char *json = api_issues_json(&is);
    free(json);
    api_job_free(&job);
    api_issues_free(&is);
    free(buf);
    return 0;
}
