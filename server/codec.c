/* Stored documents (specs, result documents) are compressed with zstd at level 1: on the
 * example's 2.7 MB result document it has the best ratio of zlib, zstd and lz4 at their fast
 * levels and compresses ~5x faster than zlib (bench/codecs.sh; the table is in
 * docs/server.md, "Disk").  Documents the daemon wrote before it compressed them are read as
 * they are (SRV_CODEC_PLAIN). */
#include "server.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

/* Level 1: see the header comment. */
#define ZSTD_LEVEL 1

int srv_codec_pack(const void *data, size_t len, void **out, size_t *out_len)
{
    *out = NULL;
    *out_len = 0;
    size_t cap = ZSTD_compressBound(len);
    void *buf = malloc(cap ? cap : 1);
    if (!buf) return -1;
    size_t n = ZSTD_compress(buf, cap, data, len, ZSTD_LEVEL);
    if (ZSTD_isError(n)) {
        free(buf);
        return -1;
    }
    void *fit = realloc(buf, n ? n : 1); /* give the bound's slack back */
    *out = fit ? fit : buf;
    *out_len = n;
    return SRV_CODEC_ZSTD;
}

int srv_codec_unpack(int codec, const void *data, size_t len, size_t max_len, char **text,
                     size_t *text_len, char *err, size_t errlen)
{
    *text = NULL;
    *text_len = 0;
    size_t n;
    if (codec == SRV_CODEC_PLAIN) {
        n = len;
    } else if (codec == SRV_CODEC_ZSTD) {
        unsigned long long sz = ZSTD_getFrameContentSize(data, len);
        if (sz == ZSTD_CONTENTSIZE_ERROR || sz == ZSTD_CONTENTSIZE_UNKNOWN) {
            snprintf(err, errlen, "stored document is corrupt (no zstd frame)");
            return -1;
        }
        if (sz > max_len) {
            snprintf(err, errlen, "stored document of %llu bytes is over the limit %zu", sz,
                     max_len);
            return -1;
        }
        n = (size_t)sz;
    } else {
        snprintf(err, errlen, "stored document has an unknown codec %d", codec);
        return -1;
    }
    char *t = malloc(n + 1);
    if (!t) {
        snprintf(err, errlen, "out of memory reading a stored document of %zu bytes", n);
        return -1;
    }
    if (codec == SRV_CODEC_PLAIN) {
        if (n) memcpy(t, data, n);
    } else {
        size_t got = ZSTD_decompress(t, n, data, len);
        if (ZSTD_isError(got) || got != n) {
            snprintf(err, errlen, "stored document is corrupt: %s",
                     ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short frame");
            free(t);
            return -1;
        }
    }
    t[n] = '\0';
    *text = t;
    *text_len = n;
    return 0;
}
