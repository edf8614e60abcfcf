/* JSON text -> cJSON tree, a syntax error reported as an issue naming line and column.  The
 * text must be UTF-8 (RFC 8259): every string and member name is checked after the parse
 * (cJSON passes bytes through as they are), and the escape \u0000 is refused (a C string would
 * end there, silently).  The one process-wide lock of api (api/api.h, "Threads"). */
#include "internal.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>

static void line_col(const char *text, size_t pos, size_t *line, size_t *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < pos; i++) {
        if (text[i] == '\n') { (*line)++; *col = 1; }
        else (*col)++;
    }
}

size_t api_utf8_seq(const unsigned char *p, size_t n)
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
        return 0;
    return len;
}

/* Byte offset of the first byte of s that is not UTF-8, or -1. */
static long bad_utf8(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    size_t n = strlen(s);
    for (size_t i = 0; i < n;) {
        size_t k = api_utf8_seq(p + i, n - i);
        if (!k) return (long)i;
        i += k;
    }
    return -1;
}

/* Every string and member name below node, checked; path is node's JSON path. */
static void check_strings(const cJSON *node, char *path, size_t cap, api_issues *is, int depth)
{
    if (depth > 256 || is->n >= 64) return; /* cJSON nests at most 1000; enough is reported */
    size_t base = strlen(path);
    if (cJSON_IsString(node) && node->valuestring) {
        long at = bad_utf8(node->valuestring);
        if (at >= 0)
            api_issues_add(is, path, "the string is not UTF-8 (byte 0x%02x at offset %ld): JSON "
                           "text must be UTF-8", (unsigned char)node->valuestring[at], at);
        return;
    }
    size_t idx = 0;
    for (const cJSON *c = node->child; c; c = c->next, idx++) {
        if (cJSON_IsObject(node) && c->string) {
            if (bad_utf8(c->string) >= 0) {
                api_issues_add(is, path, "a member name is not UTF-8: JSON text must be UTF-8");
                continue;
            }
            snprintf(path + base, cap - base, "%s%.60s", base ? "." : "", c->string);
        } else {
            snprintf(path + base, cap - base, "[%zu]", idx);
        }
        check_strings(c, path, cap, is, depth + 1);
        path[base] = '\0';
    }
}

/* Offset of a \u0000 escape inside a string of the text, or -1. */
static long nul_escape(const char *text, size_t len)
{
    int in_string = 0;
    for (size_t i = 0; i < len; i++) {
        char c = text[i];
        if (!in_string) {
            if (c == '"') in_string = 1;
            continue;
        }
        if (c == '"') {
            in_string = 0;
        } else if (c == '\\' && i + 1 < len) {
            if (text[i + 1] == 'u' && i + 5 < len && memcmp(text + i + 2, "0000", 4) == 0)
                return (long)i;
            i++; /* the escaped character */
        }
    }
    return -1;
}

/* The text near pos for a message: at most 20 bytes, never past len, printable ASCII only (a
 * message is JSON text too). */
static void snippet(const char *text, size_t len, size_t pos, char *out, size_t cap)
{
    size_t k = 0;
    for (size_t i = pos; i < len && k + 1 < cap && k < 20; i++) {
        unsigned char c = (unsigned char)text[i];
        out[k++] = c >= 0x20 && c < 0x7f ? (char)c : '?';
    }
    out[k] = '\0';
}

cJSON *api_json_parse(const char *text, size_t len, api_issues *issues)
{
    if (!text || len == 0) {
        api_issues_add(issues, "", "empty document: expected a JSON object");
        return NULL;
    }
    const char *end = NULL;
    /* cJSON 1.7.15 resets (and on failure sets) a process-wide error position on every parse;
     * the lock keeps concurrent parses (daemon threads) free of that data race.  The error
     * position itself comes back through `end`, never through cJSON_GetErrorPtr. */
    static pthread_mutex_t parse_lock = PTHREAD_MUTEX_INITIALIZER;
    pthread_mutex_lock(&parse_lock);
    cJSON *root = cJSON_ParseWithLengthOpts(text, len, &end, 0);
    pthread_mutex_unlock(&parse_lock);
    size_t pos = end ? (size_t)(end - text) : 0;
    if (root) {
        while (pos < len && (text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\n' ||
                             text[pos] == '\r'))
            pos++;
        if (pos < len && !(text[pos] == 0 && pos + 1 == len)) {
            cJSON_Delete(root);
            root = NULL;
            size_t line, col;
            line_col(text, pos, &line, &col);
            api_issues_add(issues, "", "JSON syntax error at line %zu, column %zu: text after the "
                           "end of the document", line, col);
            return NULL;
        }
        size_t n0 = issues->n;
        long nul = nul_escape(text, len);
        if (nul >= 0) {
            size_t line, col;
            line_col(text, (size_t)nul, &line, &col);
            api_issues_add(issues, "", "line %zu, column %zu: the escape \\u0000 (a NUL "
                           "character) is not allowed in a string", line, col);
        }
        char path[160] = "";
        check_strings(root, path, sizeof path, issues, 0);
        if (issues->n > n0) {
            cJSON_Delete(root);
            return NULL;
        }
        return root;
    }
    if (pos > len) pos = len;
    size_t line, col;
    line_col(text, pos, &line, &col);
    if (pos >= len)
        api_issues_add(issues, "", "JSON syntax error: the document ends early (line %zu, column "
                       "%zu)", line, col);
    else {
        char near[24];
        snippet(text, len, pos, near, sizeof near);
        api_issues_add(issues, "", "JSON syntax error at line %zu, column %zu (near '%s')", line,
                       col, near);
    }
    return NULL;
}
