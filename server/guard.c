/* Who may ask: the checks http.c makes before a route runs.
 *
 * A web page in any browser can send a "simple" request (a form-encoded or text/plain POST)
 * to a loopback service, and a page of a name the attacker controls can be re-pointed at
 * 127.0.0.1 (DNS rebinding).  So:
 *  - Host must name this daemon: its --listen name, a loopback name (localhost, *.localhost,
 *    127.0.0.0/8, ::1), any numeric address (a numeric Host cannot be rebound), or a name
 *    given by --allow-host.  A request without Host (HTTP/1.0) passes: no browser sends one.
 *  - Origin, when present, must be this daemon's own origin (http(s):// + the Host header),
 *    or one given by --allow-origin, which also gets the CORS headers; "null" never passes.
 *  - A body must be of the route's type (application/json): a simple POST cannot have it.
 *  - The bearer token, compared in constant time.
 */
#include "server.h"

#include <arpa/inet.h>
#include <ctype.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

/* The host name of a Host header value (lower-cased into out): "[::1]:8080" -> "::1",
 * "Example.COM:80" -> "example.com".  Returns -1 when it is malformed. */
static int host_name(const char *value, char *out, size_t cap)
{
    const char *p = value, *end;
    if (*p == '[') {
        end = strchr(p, ']');
        if (!end || (end[1] && end[1] != ':')) return -1;
        p++;
    } else {
        end = strchr(p, ':');
        if (!end) end = p + strlen(p);
    }
    size_t n = (size_t)(end - p);
    if (n == 0 || n >= cap) return -1;
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)p[i];
        if (ch <= ' ' || ch >= 0x7f || ch == '/' || ch == '@') return -1;
        out[i] = (char)tolower(ch);
    }
    out[n] = '\0';
    return 0;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t ls = strlen(s), lx = strlen(suffix);
    return ls >= lx && strcmp(s + ls - lx, suffix) == 0;
}

static int numeric(const char *name)
{
    unsigned char buf[sizeof(struct in6_addr)];
    return inet_pton(AF_INET, name, buf) == 1 || inet_pton(AF_INET6, name, buf) == 1;
}

static int name_allowed(const srv_config *cfg, const char *name)
{
    if (numeric(name) || strcmp(name, "localhost") == 0 || ends_with(name, ".localhost"))
        return 1;
    if (strcasecmp(name, cfg->host) == 0) return 1;
    for (size_t i = 0; i < cfg->n_allow_hosts; i++)
        if (strcasecmp(name, cfg->allow_hosts[i]) == 0) return 1;
    return 0;
}

srv_code srv_guard_host(const srv_config *cfg, const char *host, char *detail, size_t len)
{
    if (!host) return SRV_OUT_OK;
    char name[SRV_NAME_LEN];
    if (host_name(host, name, sizeof name) == 0 && name_allowed(cfg, name)) return SRV_OUT_OK;
    snprintf(detail, len,
             "Host '%.80s' does not name this server (its address, a loopback name, or a name "
             "given to --allow-host)", host);
    return SRV_OUT_MISDIRECTED;
}

srv_code srv_guard_origin(const srv_config *cfg, const char *origin, const char *host,
                          int *cross_allowed, char *detail, size_t len)
{
    *cross_allowed = 0;
    if (!origin) return SRV_OUT_OK;
    for (size_t i = 0; i < cfg->n_allow_origins; i++)
        if (strcasecmp(origin, cfg->allow_origins[i]) == 0) {
            *cross_allowed = 1;
            return SRV_OUT_OK;
        }
    if (host) {
        const char *rest = strncasecmp(origin, "http://", 7) == 0    ? origin + 7
                           : strncasecmp(origin, "https://", 8) == 0 ? origin + 8
                                                                     : NULL;
        if (rest && strcasecmp(rest, host) == 0) return SRV_OUT_OK; /* same origin */
    }
    snprintf(detail, len,
             "requests from the origin '%.80s' are not accepted (only this server's own pages, "
             "and origins given to --allow-origin)", origin);
    return SRV_OUT_FORBIDDEN_ORIGIN;
}

srv_code srv_guard_type(const char *want, const char *content_type, char *detail, size_t len)
{
    if (!want) return SRV_OUT_OK;
    size_t n = strlen(want);
    const char *ct = content_type ? content_type : "";
    while (*ct == ' ') ct++;
    if (strncasecmp(ct, want, n) == 0) {
        const char *p = ct + n;
        while (*p == ' ') p++;
        /* parameters: only a UTF-8 charset (JSON is UTF-8, RFC 8259) */
        if (*p == '\0') return SRV_OUT_OK;
        if (*p == ';') {
            p++;
            while (*p == ' ') p++;
            if (strncasecmp(p, "charset=", 8) == 0) {
                const char *cs = p + 8;
                if (*cs == '"') cs++;
                if (strncasecmp(cs, "utf-8", 5) == 0 && (cs[5] == '\0' || cs[5] == '"' ||
                                                          cs[5] == ' ' || cs[5] == ';'))
                    return SRV_OUT_OK;
            }
        }
    }
    snprintf(detail, len, "the request body must be %s (Content-Type: %.80s)", want,
             content_type ? content_type : "none");
    return SRV_OUT_UNSUPPORTED_MEDIA_TYPE;
}

/* Constant-time comparison of the bearer token: the time depends on the lengths only. */
int srv_guard_token(const char *given, const char *want)
{
    if (!given) return 0;
    if (strncasecmp(given, "Bearer ", 7) != 0) return 0;
    given += 7;
    while (*given == ' ') given++;
    size_t lg = strlen(given), lw = strlen(want);
    size_t n = lg > lw ? lg : lw;
    volatile unsigned char diff = (unsigned char)(lg != lw);
    for (size_t i = 0; i < n; i++) {
        unsigned char a = i < lg ? (unsigned char)given[i] : 0;
        unsigned char b = i < lw ? (unsigned char)want[i] : 0;
        diff |= (unsigned char)(a ^ b);
    }
    return diff == 0;
}
