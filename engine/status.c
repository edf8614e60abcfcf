/* Status messages, the caller-owned error object and the allocator hook. */
#include "flexascent.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *fa_strerror(int status)
{
    switch (status) {
#define FA_X_CASE(name, value, msg) case value: return msg;
        FA_STATUS_LIST(FA_X_CASE)
#undef FA_X_CASE
    default: return "unknown status";
    }
}

void fa_error_set(fa_error *err, int status, const char *path, const char *fmt, ...)
{
    if (!err) return;
    err->status = status;
    snprintf(err->path, sizeof err->path, "%s", path ? path : "");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}

void fa_problem(fa_problem_fn fn, void *ud, int *count, const char *field, const char *fmt, ...)
{
    if (count) (*count)++;
    if (!fn) return;
    char msg[sizeof ((fa_error *)0)->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fn(ud, field, msg);
}

void fa_problem_keep_first(void *ud, const char *field, const char *message)
{
    fa_error *err = ud;
    if (err && err->status == FA_OK) fa_error_set(err, FA_ESPEC, field, "%s", message);
}

static void *default_alloc(void *ud, void *ptr, size_t size)
{
    (void)ud;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    return realloc(ptr, size);
}

static const fa_alloc default_allocator = {default_alloc, NULL};

const fa_alloc *fa_alloc_default(void) { return &default_allocator; }

void *fa_malloc(const fa_alloc *a, size_t size)
{
    if (!a) a = &default_allocator;
    return size ? a->fn(a->ud, NULL, size) : NULL;
}

void *fa_calloc(const fa_alloc *a, size_t n, size_t size)
{
    if (n && size > (size_t)-1 / n) return NULL;
    void *p = fa_malloc(a, n * size);
    if (p) memset(p, 0, n * size);
    return p;
}

void *fa_realloc(const fa_alloc *a, void *p, size_t size)
{
    if (!a) a = &default_allocator;
    return a->fn(a->ud, p, size);
}

void fa_free(const fa_alloc *a, void *p)
{
    if (!p) return;
    if (!a) a = &default_allocator;
    (void)a->fn(a->ud, p, 0);
}

double fa_g0(fa_units u) { return u == FA_UNITS_SI ? FA_G0_SI : FA_G0_US; }
