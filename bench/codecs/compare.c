/* Compression codecs on one document (bench/codecs.sh): ratio, compress and decompress speed
 * of zlib, zstd and lz4 at a few levels.  Prints one row per codec and level; medians of
 * several runs.  Not built by the Makefile (it links libraries the project may not use). */
#include <lz4.h>
#include <lz4hc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <zlib.h>
#include <zstd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

enum { RUNS = 7 };

typedef size_t (*comp_fn)(const char *in, size_t n, char *out, size_t cap, int level);
typedef size_t (*decomp_fn)(const char *in, size_t n, char *out, size_t cap);

static size_t z_c(const char *in, size_t n, char *out, size_t cap, int level)
{
    uLongf len = cap;
    return compress2((Bytef *)out, &len, (const Bytef *)in, n, level) == Z_OK ? len : 0;
}
static size_t z_d(const char *in, size_t n, char *out, size_t cap)
{
    uLongf len = cap;
    return uncompress((Bytef *)out, &len, (const Bytef *)in, n) == Z_OK ? len : 0;
}
static size_t zs_c(const char *in, size_t n, char *out, size_t cap, int level)
{
    size_t r = ZSTD_compress(out, cap, in, n, level);
    return ZSTD_isError(r) ? 0 : r;
}
static size_t zs_d(const char *in, size_t n, char *out, size_t cap)
{
    size_t r = ZSTD_decompress(out, cap, in, n);
    return ZSTD_isError(r) ? 0 : r;
}
static size_t l4_c(const char *in, size_t n, char *out, size_t cap, int level)
{
    int r = level > 1 ? LZ4_compress_HC(in, out, (int)n, (int)cap, level)
                      : LZ4_compress_default(in, out, (int)n, (int)cap);
    return r > 0 ? (size_t)r : 0;
}
static size_t l4_d(const char *in, size_t n, char *out, size_t cap)
{
    int r = LZ4_decompress_safe(in, out, (int)n, (int)cap);
    return r > 0 ? (size_t)r : 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: compare FILE\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 1; }
    fseek(f, 0, SEEK_END);
    size_t n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    char *in = malloc(n), *back = malloc(n);
    size_t cap = n + n / 10 + 1024;
    char *out = malloc(cap);
    if (!in || !back || !out || fread(in, 1, n, f) != n) return 1;
    fclose(f);
    static const struct { const char *name; comp_fn c; decomp_fn d; int level; } codecs[] = {
        {"zlib", z_c, z_d, 1}, {"zlib", z_c, z_d, 6}, {"zlib", z_c, z_d, 9},
        {"zstd", zs_c, zs_d, 1}, {"zstd", zs_c, zs_d, 3}, {"zstd", zs_c, zs_d, 9},
        {"zstd", zs_c, zs_d, 19},
        {"lz4", l4_c, l4_d, 1}, {"lz4hc", l4_c, l4_d, 9},
    };
    printf("document: %zu bytes\n", n);
    printf("%-6s %5s %10s %7s %12s %12s\n", "codec", "level", "bytes", "ratio", "comp MB/s",
           "decomp MB/s");
    for (size_t i = 0; i < sizeof codecs / sizeof codecs[0]; i++) {
        double tc[RUNS], td[RUNS];
        size_t clen = 0;
        int bad = 0;
        for (int r = 0; r < RUNS; r++) {
            double t0 = now();
            clen = codecs[i].c(in, n, out, cap, codecs[i].level);
            double t1 = now();
            size_t dlen = codecs[i].d(out, clen, back, n);
            double t2 = now();
            if (!clen || dlen != n || memcmp(in, back, n) != 0) bad = 1;
            tc[r] = t1 - t0;
            td[r] = t2 - t1;
        }
        qsort(tc, RUNS, sizeof tc[0], cmp_d);
        qsort(td, RUNS, sizeof td[0], cmp_d);
        printf("%-6s %5d %10zu %7.2f %12.0f %12.0f%s\n", codecs[i].name, codecs[i].level, clen,
               (double)n / (double)clen, (double)n / tc[RUNS / 2] / 1e6,
               (double)n / td[RUNS / 2] / 1e6, bad ? "  ROUND TRIP FAILED" : "");
    }
    free(in);
    free(back);
    free(out);
    return 0;
}
