/* srv_accept_quality (server/negotiate.c), the content negotiation of GET / and GET /api:
 * q-values, the precedence of the most specific range (RFC 9110 12.5.1 and its example),
 * media-type parameters, malformed weights, the Accept headers real clients send. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "server/server.h"

/* qualities are decimals with at most three digits: compare to a thousandth */
#define Q(accept, type, want) assert_int_equal((int)(srv_accept_quality(accept, type) * 1000 + 0.5), (int)((want) * 1000 + 0.5))

static void no_preference(void **state)
{
    (void)state;
    Q(NULL, "text/html", 1);
    Q("", "application/json", 1);
    Q("  ", "application/json", 1);
    Q("*/*", "text/html", 1);
    Q("*/*", "application/json", 1);
}

static void q_values(void **state)
{
    (void)state;
    Q("text/html;q=0.5, application/json", "text/html", 0.5);
    Q("text/html;q=0.5, application/json", "application/json", 1);
    Q("text/html ; q=0.123", "text/html", 0.123);
    Q("text/html;Q=1.000", "text/html", 1);
    Q("text/html;q=0", "text/html", 0);
    Q("application/json", "text/html", 0); /* nothing matches */
}

/* The example of RFC 9110 12.5.1: the most specific range counts. */
static void precedence(void **state)
{
    (void)state;
    const char *a = "text/*;q=0.3, text/plain;q=0.7, text/plain;format=flowed, "
                    "text/plain;format=fixed;q=0.4, */*;q=0.5";
    Q(a, "text/plain;format=flowed", 1);
    Q(a, "text/plain", 0.7);
    Q(a, "text/html", 0.3);
    Q(a, "image/jpeg", 0.5);
    Q(a, "text/plain;format=fixed", 0.4);
    Q(a, "text/html;level=3", 0.3);
}

static void parameters(void **state)
{
    (void)state;
    const char *a = "application/vnd.oai.openapi+json;version=3.0, application/json;q=0.9";
    Q(a, "application/vnd.oai.openapi+json;version=3.0", 1);
    Q(a, "application/vnd.oai.openapi+json;version=3.1", 0); /* the range asks for 3.0 */
    Q(a, "application/json", 0.9);
    Q("TEXT/HTML", "text/html", 1); /* case-insensitive */
}

/* A malformed weight drops its range; the others still count. */
static void malformed(void **state)
{
    (void)state;
    Q("text/html;q=2, application/json;q=0.5", "text/html", 0);
    Q("text/html;q=abc, */*;q=0.2", "text/html", 0.2);
    Q("text/html;q=0.5x", "text/html", 0);
    Q("garbage, text/html;q=0.4", "text/html", 0.4);
    Q(",,, ;q=1, text/html", "text/html", 1);
    Q("text/html", "nonsense", 0);
}

/* What clients send: a browser prefers HTML to JSON; OWSLib, curl and requests state none. */
static void clients(void **state)
{
    (void)state;
    const char *chromium = "text/html,application/xhtml+xml,application/xml;q=0.9,image/avif,"
                           "image/webp,image/apng,*/*;q=0.8,application/signed-exchange;v=b3;q=0.7";
    Q(chromium, "text/html", 1);
    Q(chromium, "application/json", 0.8);
    const char *firefox = "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8";
    Q(firefox, "text/html", 1);
    Q(firefox, "application/json", 0.8);
    Q("*/*", "text/html", 1); /* curl, python-requests: equal, so JSON wins at GET / */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(no_preference), cmocka_unit_test(q_values),
        cmocka_unit_test(precedence),    cmocka_unit_test(parameters),
        cmocka_unit_test(malformed),     cmocka_unit_test(clients),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
