/* Wind-library benchmark (figures, not assertions): generates a 10^6-record NCAR/EOL ESC
 * sounding in memory (15 header lines, 21 columns, 1 s records, a height dip every 1000
 * records and missing markers every 5000, as real high-resolution files have), then reads it
 * with wind_read and prints the median wall and CPU time of 5 reads (CPU time: the figure a
 * loaded machine inflates least), the heap the read adds (peak RSS after minus before: the
 * buffer is already resident) and the total peak RSS.
 *   build/bench/wind_bench [--levels N] [--write FILE]   (--write: save the file and exit) */
#include "wind/wind.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double peak_rss_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0; /* KB on Linux */
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define ESC_ROW                                                                               \
    "%6.1f %6.1f %5.1f %5.1f %5.1f %6.1f %6.1f %5.1f %5.1f %5.1f %8.3f %7.3f %5.1f %5.1f %7.1f "    \
    "%4.1f %4.1f %4.1f %4.1f %4.1f %4.1f\n"

/* The ESC text of n records; *len its length.  NULL when out of memory. */
static char *make_esc(size_t n, size_t *len)
{
    static const char *const head[15] = {
        "Data Type:                         High Resolution Sounding/Ascending",
        "Project ID:                        FLEXASCENT-BENCH",
        "Release Site Type/Site ID:         XMR Cape Canaveral, FL",
        "Release Location (lon,lat,alt):    080 33.00'W, 28 28.80'N, -80.550, 28.480, 3.0",
        "UTC Release Time (y,m,d,h,m,s):    2011, 05, 22, 11:00:00",
        "Ascension No:                      1", "Radiosonde Serial Number:          B0000001",
        "Radiosonde Manufacturer:           Synthetic", "/", "/", "/",
        "Nominal Release Time (y,m,d,h,m,s):2011, 05, 22, 12:00:00",
        " Time  Press  Temp  Dewpt  RH    Ucmp   Vcmp   spd   dir   Wcmp     Lon     Lat    Ele"
        "   Azi    Alt    Qp   Qt   Qrh  Qu   Qv   QdZ",
        "  sec    mb     C     C     %     m/s    m/s   m/s   deg   m/s      deg     deg    deg"
        "   deg     m    code code code code code code",
        "------ ------ ----- ----- ----- ------ ------ ----- ----- ----- -------- ------- -----"
        " ----- ------- ---- ---- ---- ---- ---- ----"};
    size_t cap = 4096 + n * 140, off = 0;
    char *b = malloc(cap);
    if (!b) return NULL;
    for (int i = 0; i < 15; i++) off += (size_t)snprintf(b + off, cap - off, "%s\n", head[i]);
    for (size_t i = 0; i < n && off + 200 < cap; i++) {
        double t = (double)i, alt = 3.0 + 0.1 * (double)i; /* 0.1 m per record: distinct */
        if (i % 1000 == 999) alt -= 0.5;                     /* a dip: dropped */
        double u = 5.0 + 40.0 * (double)(i % 20000) / 20000.0, v = -2.0 + (double)(i % 7) * 0.3;
        if (i % 5000 == 4999) /* missing wind: the markers */
            off += (size_t)snprintf(b + off, cap - off, ESC_ROW, t, 500.0, -20.0, -30.0, 40.0, 9999.0,
                                    9999.0, 999.0, 999.0, 999.0, -80.55, 28.48, 999.0, 999.0, alt,
                                    1.0, 1.0, 1.0, 9.0, 9.0, 9.0);
        else
            off += (size_t)snprintf(b + off, cap - off, ESC_ROW, t, 500.0, -20.0, -30.0, 40.0, u, v,
                                    20.0, 270.0, 999.0, -80.55, 28.48, 999.0, 999.0, alt, 1.0, 1.0,
                                    1.0, 1.0, 1.0, 9.0);
    }
    *len = off;
    return b;
}

int main(int argc, char **argv)
{
    size_t n = 1000000;
    const char *out = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--levels") && i + 1 < argc) n = (size_t)strtoul(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--write") && i + 1 < argc) out = argv[++i];
        else {
            fprintf(stderr, "usage: wind_bench [--levels N] [--write FILE]\n");
            return 2;
        }
    }
    size_t len = 0;
    char *text = make_esc(n, &len);
    if (!text) {
        fprintf(stderr, "wind_bench: out of memory\n");
        return 1;
    }
    if (out) {
        FILE *f = fopen(out, "wb");
        int bad = !f || fwrite(text, 1, len, f) != len;
        if (f) bad |= fclose(f) != 0;
        free(text);
        if (bad) fprintf(stderr, "wind_bench: cannot write %s\n", out);
        return bad;
    }
    double rss0 = peak_rss_mb(), t[5], c[5];
    wind_read_opts o;
    wind_read_opts_init(&o);
    size_t used = 0, dropped = 0;
    for (int r = 0; r < 5; r++) {
        wind_profile *p = NULL;
        wind_error err;
        double t0 = now(), c0 = cpu();
        int rc = wind_read(text, len, &o, &p, &err);
        t[r] = now() - t0;
        c[r] = cpu() - c0;
        if (rc != WIND_OK) {
            fprintf(stderr, "wind_bench: %s\n", err.message);
            free(text);
            return 1;
        }
        used = p->n;
        dropped = p->qc.n_dropped;
        wind_profile_free(&p);
    }
    double rss1 = peak_rss_mb();
    qsort(t, 5, sizeof *t, cmp);
    qsort(c, 5, sizeof *c, cmp);
    printf("ESC read, %zu records (%.0f MB of text): %.3f s median of 5 (min %.3f), CPU %.3f s "
           "median  [goal < 0.3 s]\n", n, (double)len / 1e6, t[2], t[0], c[2]);
    printf("  levels used %zu, dropped %zu (dips and missing markers)\n", used, dropped);
    printf("  heap added by the read: %.0f MB peak  [goal < 100 MB]; process peak RSS %.0f MB "
           "(the text buffer included)\n", rss1 - rss0, rss1);
    free(text);
    return 0;
}
