/* Content negotiation: the quality an Accept header gives a media type (RFC 9110 §12.5.1).
 * Pure string work, no request state (tests/unit/test_negotiate.c). */
#include "server.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* Bounds of one token: [*b, *e) with the spaces around it dropped. */
static void trim(const char **b, const char **e)
{
    while (*b < *e && (**b == ' ' || **b == '\t')) (*b)++;
    while (*e > *b && ((*e)[-1] == ' ' || (*e)[-1] == '\t')) (*e)--;
}

static int token_is(const char *b, const char *e, const char *s, size_t n)
{
    return (size_t)(e - b) == n && strncasecmp(b, s, n) == 0;
}

/* The q of a weight "q=0.5" (RFC 9110 §12.4.2: 0..1, at most three decimals); -1 when it is
 * not one (the range is then ignored). */
static double parse_q(const char *b, const char *e)
{
    if (b >= e || (*b != '0' && *b != '1')) return -1;
    double q = *b == '1' ? 1.0 : 0.0;
    const char *p = b + 1;
    if (p < e && *p == '.') {
        double scale = 0.1;
        int digits = 0;
        for (p++; p < e && isdigit((unsigned char)*p) && digits < 3; p++, digits++) {
            q += (*p - '0') * scale;
            scale /= 10;
        }
    }
    if (p != e || q > 1.0) return -1;
    return q;
}

/* Is parameter [b, e) ("name=value") among the parameters of type (after its ';')? */
static int type_has_param(const char *type_params, const char *b, const char *e)
{
    const char *p = type_params;
    while (p && *p) {
        const char *s = p + (*p == ';');
        const char *next = strchr(s, ';');
        const char *end = next ? next : s + strlen(s);
        const char *tb = s, *te = end;
        trim(&tb, &te);
        if (te - tb == e - b && strncasecmp(tb, b, (size_t)(e - b)) == 0) return 1;
        p = next;
    }
    return 0;
}

double srv_accept_quality(const char *accept, const char *type)
{
    if (!accept) return 1.0;
    const char *a = accept;
    while (*a == ' ' || *a == '\t') a++;
    if (!*a) return 1.0; /* an empty field: no preference stated */
    const char *slash = strchr(type, '/');
    if (!slash) return 0.0;
    const char *tparams = strchr(type, ';');
    size_t main_len = (size_t)(slash - type);
    size_t sub_len = tparams ? (size_t)(tparams - slash - 1) : strlen(slash + 1);
    int best_rank = 0;
    double best_q = 0.0;
    const char *p = accept;
    while (*p) {
        const char *end = strchr(p, ',');
        if (!end) end = p + strlen(p);
        /* the range: up to its first ';' */
        const char *rb = p, *re = memchr(p, ';', (size_t)(end - p));
        if (!re) re = end;
        const char *pe = re;
        trim(&rb, &pe);
        const char *rs = memchr(rb, '/', (size_t)(pe - rb));
        int rank = 0;
        if (rs) {
            int main_any = token_is(rb, rs, "*", 1), sub_any = token_is(rs + 1, pe, "*", 1);
            if (main_any && sub_any) rank = 1;
            else if (!main_any && token_is(rb, rs, type, main_len))
                rank = sub_any ? 2 : token_is(rs + 1, pe, slash + 1, sub_len) ? 3 : 0;
        }
        /* its parameters: q, and media-type parameters the type must carry too */
        double q = 1.0;
        const char *s = re;
        while (rank && s < end) {
            const char *nb = s + 1;
            const char *ne = memchr(nb, ';', (size_t)(end - nb));
            if (!ne) ne = end;
            const char *kb = nb, *ke = ne;
            trim(&kb, &ke);
            if (ke - kb >= 2 && (kb[0] == 'q' || kb[0] == 'Q') && kb[1] == '=') {
                q = parse_q(kb + 2, ke);
                if (q < 0) rank = 0;
                break; /* what follows the weight are extension parameters */
            }
            if (ke > kb) {
                if (!type_has_param(tparams, kb, ke)) rank = 0;
                else rank++;
            }
            s = ne;
        }
        if (rank > best_rank) {
            best_rank = rank;
            best_q = q;
        }
        p = *end ? end + 1 : end;
    }
    return best_q;
}
