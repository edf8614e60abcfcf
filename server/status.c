/* The names of the job states (OGC API - Processes statusCode values). */
#include "server.h"

#include <string.h>

static const char *const names[SRV_NSTATUS] = {"accepted", "running", "successful", "failed",
                                               "dismissed"};

const char *srv_status_name(srv_status s)
{
    return (s >= 0 && s < SRV_NSTATUS) ? names[s] : "unknown";
}

int srv_status_parse(const char *name, size_t len)
{
    for (int i = 0; i < SRV_NSTATUS; i++)
        if (strlen(names[i]) == len && memcmp(names[i], name, len) == 0) return i;
    return -1;
}

int srv_status_final(srv_status s)
{
    return s == SRV_SUCCESSFUL || s == SRV_FAILED || s == SRV_DISMISSED;
}

void srv_copy_text(char *dst, size_t cap, const char *src)
{
    if (!cap) return;
    const unsigned char *p = (const unsigned char *)src;
    size_t n = strlen(src), k = 0;
    while (n) {
        size_t len = api_utf8_seq(p, n);
        if (!len) { /* not UTF-8 (a message cut inside a character, say): one '?' a byte */
            if (k + 1 >= cap) break;
            dst[k++] = '?';
            p++;
            n--;
            continue;
        }
        if (k + len >= cap) break;
        memcpy(dst + k, p, len);
        k += len;
        p += len;
        n -= len;
    }
    dst[k] = '\0';
}
