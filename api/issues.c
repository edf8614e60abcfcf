/* Validation issues: a growable list of (JSON path, message), and its JSON form. */
#include "internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void api_issues_init(api_issues *is)
{
    is->n = is->cap = 0;
    is->items = NULL;
}

void api_issues_free(api_issues *is)
{
    if (!is) return;
    free(is->items);
    api_issues_init(is);
}

void api_issues_vadd(api_issues *is, const char *path, const char *fmt, va_list ap)
{
    if (!is) return;
    if (is->n == is->cap) {
        size_t cap = is->cap ? 2 * is->cap : 8;
        api_issue *p = realloc(is->items, cap * sizeof *p);
        if (!p) return; /* out of memory: the issue is lost, the caller still fails */
        is->items = p;
        is->cap = cap;
    }
    api_issue *it = &is->items[is->n++];
    snprintf(it->path, sizeof it->path, "%s", path ? path : "");
    vsnprintf(it->message, sizeof it->message, fmt, ap);
}

void api_issues_add(api_issues *is, const char *path, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    api_issues_vadd(is, path, fmt, ap);
    va_end(ap);
}

char *api_issues_json(const api_issues *is)
{
    api_sb b;
    api_sb_init(&b);
    api_sb_putc(&b, '[');
    for (size_t i = 0; is && i < is->n; i++) {
        if (i) api_sb_putc(&b, ',');
        api_sb_puts(&b, "{\"path\":");
        api_sb_str(&b, is->items[i].path);
        api_sb_puts(&b, ",\"message\":");
        api_sb_str(&b, is->items[i].message);
        api_sb_putc(&b, '}');
    }
    api_sb_putc(&b, ']');
    return api_sb_take(&b);
}
