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

#endif
