/* Shared helpers for the cmocka unit tests. */
#ifndef FA_TESTUTIL_H
#define FA_TESTUTIL_H

#include <math.h>

/* |a - b| <= tol, reporting both values and the tolerance on failure (cmocka 1.1.5 has no
 * double comparison). */
#define assert_close(a, b, tol)                                                               \
    do {                                                                                      \
        double a_ = (a), b_ = (b), t_ = (tol);                                                \
        if (!(fabs(a_ - b_) <= t_))                                                           \
            fail_msg("%s = %.17g, expected %s = %.17g within %.3g (diff %.3g)", #a, a_, #b,   \
                     b_, t_, a_ - b_);                                                        \
    } while (0)

/* The built-in example NAME parsed (asserting it is valid); free *job with api_job_free. */
#ifdef FLEXASCENT_API_H
#include <stdlib.h>
#include <string.h>
static inline api_job *example_job(const char *name)
{
    char *txt = api_example_spec(name);
    assert_non_null(txt);
    api_issues is;
    api_issues_init(&is);
    api_job *job = NULL;
    int rc = api_job_parse(txt, strlen(txt), &job, &is);
    if (rc != FA_OK)
        fail_msg("example %s does not parse: %s %s", name, is.n ? is.items[0].path : "",
                 is.n ? is.items[0].message : "");
    api_issues_free(&is);
    free(txt);
    return job;
}
#endif

#endif
