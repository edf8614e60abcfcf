/* One line per event on stderr, prefixed with an RFC 3339 UTC time stamp. */
#include "server.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double srv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

double srv_mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

void srv_deadline(struct timespec *ts, double seconds)
{
    clock_gettime(CLOCK_REALTIME, ts);
    long ns = ts->tv_nsec + (long)(seconds * 1e9);
    ts->tv_sec += ns / 1000000000L;
    ts->tv_nsec = ns % 1000000000L;
}

void srv_rfc3339(double t, char *buf, size_t len)
{
    if (!buf || len == 0) return;
    buf[0] = '\0';
    if (!(t > 0)) return;
    time_t sec = (time_t)t;
    int ms = (int)((t - (double)sec) * 1000.0);
    if (ms > 999) ms = 999;
    if (ms < 0) ms = 0;
    struct tm tm;
    if (!gmtime_r(&sec, &tm)) return;
    snprintf(buf, len, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
             tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
}

void srv_log(const char *fmt, ...)
{
    char line[1024];
    char ts[40];
    srv_rfc3339(srv_now(), ts, sizeof ts);
    int n = snprintf(line, sizeof line, "%s " SRV_NAME ": ", ts);
    if (n < 0) return;
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(line + n, sizeof line - (size_t)n, fmt, ap);
    va_end(ap);
    size_t total = (size_t)n + (m < 0 ? 0 : (size_t)m);
    if (total > sizeof line - 2) total = sizeof line - 2;
    /* no control characters from request data reach the terminal */
    for (size_t i = (size_t)n; i < total; i++)
        if ((unsigned char)line[i] < 0x20) line[i] = '?';
    line[total++] = '\n';
    /* one write(2) per line keeps lines whole between threads */
    ssize_t w = write(STDERR_FILENO, line, total);
    (void)w;
}
