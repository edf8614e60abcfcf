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

/* Length of the well-formed UTF-8 sequence at p (at most n bytes), or 0. */
static size_t utf8_len(const unsigned char *p, size_t n)
{
    if (p[0] < 0x80) return 1;
    size_t len = p[0] >= 0xF0 ? 4 : p[0] >= 0xE0 ? 3 : p[0] >= 0xC2 ? 2 : 0;
    if (!len || len > n || p[0] > 0xF4) return 0;
    for (size_t i = 1; i < len; i++)
        if ((p[i] & 0xC0) != 0x80) return 0;
    unsigned cp = len == 2 ? (p[0] & 0x1Fu) : len == 3 ? (p[0] & 0x0Fu) : (p[0] & 0x07u);
    for (size_t i = 1; i < len; i++) cp = cp << 6 | (p[i] & 0x3Fu);
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
        (cp >= 0xD800 && cp <= 0xDFFF))
        return 0; /* overlong, out of range, surrogate */
    return len;
}

void srv_copy_text(char *dst, size_t cap, const char *src)
{
    if (!cap) return;
    const unsigned char *p = (const unsigned char *)src;
    size_t n = strlen(src), k = 0;
    while (n) {
        size_t len = utf8_len(p, n);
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
