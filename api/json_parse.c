/* JSON text -> cJSON tree, a syntax error reported as an issue naming line and column.  The
 * one process-wide lock of api (api/api.h, "Threads"). */
#include "internal.h"

#include <pthread.h>

static void line_col(const char *text, size_t pos, size_t *line, size_t *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < pos; i++) {
        if (text[i] == '\n') { (*line)++; *col = 1; }
        else (*col)++;
    }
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
        }
        return root;
    }
    if (pos > len) pos = len;
    size_t line, col;
    line_col(text, pos, &line, &col);
    if (pos >= len)
        api_issues_add(issues, "", "JSON syntax error: the document ends early (line %zu, column "
                       "%zu)", line, col);
    else
        api_issues_add(issues, "", "JSON syntax error at line %zu, column %zu (near '%.20s')",
                       line, col, text + pos);
    return NULL;
}
