/* `flexascent campaign ...`: one vehicle through many winds (docs/campaign.md).
 *   flexascent campaign CAMPAIGN.json [-j N] [--shard K/N] [-o OUT.json]
 *   flexascent campaign merge SHARD.json... -o OUT.json
 *   flexascent campaign validate CAMPAIGN.json
 *   flexascent campaign member CAMPAIGN.json INDEX      (the member's job spec, to fly alone)
 *   flexascent campaign example                         (a runnable campaign of the example)
 * Exit codes: 0 success (members that failed or are NO-GO are results, not errors), 1 the run
 * could not complete (I/O, memory, interrupted), 2 bad usage or a bad campaign. */
#include "campaign/campaign.h"
#include "cli/cli.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { EXIT_OK = 0, EXIT_RUN = 1, EXIT_USAGE = 2 };

static const char campaign_usage[] =
    "usage: flexascent campaign CAMPAIGN.json [-j N] [--shard K/N] [-o OUT.json]\n"
    "       flexascent campaign merge SHARD.json... -o OUT.json\n"
    "       flexascent campaign validate CAMPAIGN.json\n"
    "       flexascent campaign member CAMPAIGN.json INDEX\n"
    "       flexascent campaign example\n"
    "\n"
    "  -j N          worker threads (default: the online CPUs)\n"
    "  --shard K/N   fly only the members m with m % N == K (0 <= K < N); merge the N\n"
    "                shard documents with 'campaign merge'\n"
    "  -o FILE       the result document (default: stdout)\n"
    "member prints the job spec of member INDEX (its wind as flown) for 'flexascent run';\n"
    "example prints a campaign: the example vehicle through 20 turbulence realisations\n"
    "on its wind at two azimuths.\n"
    "docs: docs/campaign.md\n";

static int usage(const char *msg)
{
    if (msg) fprintf(stderr, "flexascent campaign: %s\n", msg);
    fputs("try 'flexascent campaign --help'\n", stderr);
    return EXIT_USAGE;
}

static void report(FILE *f, const api_issues *is)
{
    for (size_t i = 0; i < is->n; i++)
        fprintf(f, "%s%s%s\n", is->items[i].path, is->items[i].path[0] ? ": " : "",
                is->items[i].message);
}

/* ---- files named in the campaign: read here, the library takes texts ----------------------- */
/* dir/name, or name when absolute (malloc'd). */
static char *join(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    if (p) snprintf(p, n, "%s%s%s", name[0] == '/' ? "" : dir, name[0] == '/' ? "" : "/", name);
    return p;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* {"name": base name, "text": contents} of file `path` appended to arr. */
static int add_file(cJSON *arr, const char *path, const char *where)
{
    size_t len;
    char *text = cli_read_all(path, &len);
    if (!text) {
        fprintf(stderr, "flexascent campaign: %s: cannot read %s\n", where, path);
        return -1;
    }
    const char *base = strrchr(path, '/');
    cJSON *e = cJSON_CreateObject();
    int ok = e && cJSON_AddStringToObject(e, "name", base ? base + 1 : path) &&
             cJSON_AddStringToObject(e, "text", text) && cJSON_AddItemToArray(arr, e);
    if (!ok) cJSON_Delete(e);
    free(text);
    return ok ? 0 : -1;
}

/* "soundings": {"directory": D} or {"files": [...]} -> [{"name", "text"}, ...] (a directory's
 * regular files, not hidden, in name order); "igra": {"file": F, ...} -> {"text": ..., ...}. */
static int expand_source(cJSON *src, const char *dir, const char *where)
{
    cJSON *v = src->child;
    if (!v || !cJSON_IsObject(v)) return 0;
    char at[128];
    snprintf(at, sizeof at, "%s.%s", where, v->string);
    if (!strcmp(v->string, "igra")) {
        cJSON *f = cJSON_GetObjectItemCaseSensitive(v, "file");
        if (!f) return 0;
        char *path = cJSON_IsString(f) ? join(dir, f->valuestring) : NULL;
        size_t len;
        char *text = path ? cli_read_all(path, &len) : NULL;
        if (!text) fprintf(stderr, "flexascent campaign: %s.file: cannot read it\n", at);
        free(path);
        if (!text) return -1;
        cJSON_DeleteItemFromObjectCaseSensitive(v, "file");
        int ok = cJSON_AddStringToObject(v, "text", text) != NULL;
        free(text);
        return ok ? 0 : -1;
    }
    if (strcmp(v->string, "soundings")) return 0;
    cJSON *d = cJSON_GetObjectItemCaseSensitive(v, "directory");
    cJSON *files = cJSON_GetObjectItemCaseSensitive(v, "files");
    cJSON *arr = cJSON_CreateArray();
    if (!arr) return -1;
    int rc = 0;
    if (cJSON_IsString(d)) {
        char *path = join(dir, d->valuestring);
        DIR *dd = path ? opendir(path) : NULL;
        char **names = NULL;
        size_t n = 0, cap = 0;
        struct dirent *de;
        while (dd && (de = readdir(dd)))
            if (de->d_name[0] != '.') {
                if (n == cap) {
                    char **nn = realloc(names, (cap = cap ? 2 * cap : 64) * sizeof *names);
                    if (!nn) break;
                    names = nn;
                }
                names[n++] = join(path, de->d_name);
            }
        if (!dd) {
            fprintf(stderr, "flexascent campaign: %s.directory: cannot open %s: %s\n", at,
                    path ? path : d->valuestring, strerror(errno));
            rc = -1;
        } else {
            closedir(dd);
            qsort(names, n, sizeof *names, cmp_str);
            for (size_t i = 0; i < n && rc == 0; i++) rc = names[i] ? add_file(arr, names[i], at) : -1;
            if (rc == 0 && n == 0) {
                fprintf(stderr, "flexascent campaign: %s.directory: %s holds no file\n", at, path);
                rc = -1;
            }
        }
        for (size_t i = 0; i < n; i++) free(names[i]);
        free(names);
        free(path);
    } else if (cJSON_IsArray(files)) {
        for (cJSON *f = files->child; f && rc == 0; f = f->next) {
            char *path = cJSON_IsString(f) ? join(dir, f->valuestring) : NULL;
            rc = path ? add_file(arr, path, at) : -1;
            if (!path) fprintf(stderr, "flexascent campaign: %s.files: names must be strings\n", at);
            free(path);
        }
    } else {
        cJSON_Delete(arr);
        return 0; /* not ours: the library says what is wrong */
    }
    if (rc != 0) {
        cJSON_Delete(arr);
        return -1;
    }
    cJSON_ReplaceItemInObjectCaseSensitive(src, "soundings", arr);
    return 0;
}

/* The campaign text with the files it names read in (malloc'd; NULL after a message).  A text
 * that is not JSON is returned as it is, for the library to report. */
static char *expand_files(const char *path, char *text, size_t *len)
{
    cJSON *root = cJSON_ParseWithLength(text, *len);
    cJSON *mem = root ? cJSON_GetObjectItemCaseSensitive(root, "members") : NULL;
    if (!mem) {
        cJSON_Delete(root);
        return text;
    }
    const char *slash = strrchr(path, '/');
    char *dir = slash ? strndup(path, (size_t)(slash - path)) : strdup(".");
    int rc = dir ? 0 : -1;
    if (cJSON_IsObject(mem) && rc == 0) rc = expand_source(mem, dir, "members");
    size_t i = 0;
    for (cJSON *e = cJSON_IsArray(mem) ? mem->child : NULL; e && rc == 0; e = e->next, i++) {
        char where[32];
        snprintf(where, sizeof where, "members[%zu]", i);
        if (cJSON_IsObject(e)) rc = expand_source(e, dir, where);
    }
    free(dir);
    char *out = rc == 0 ? cJSON_PrintUnformatted(root) : NULL;
    cJSON_Delete(root);
    free(text);
    if (out) *len = strlen(out);
    return out;
}

/* Read and parse a campaign; problems go to `to`.  Returns an exit code. */
static int load(const char *path, camp_campaign **c, FILE *to)
{
    size_t len = 0;
    char *text = cli_read_all(path, &len);
    if (text) text = expand_files(path, text, &len);
    if (!text) return EXIT_USAGE;
    api_issues is;
    api_issues_init(&is);
    int rc = camp_parse(text, len, c, &is);
    free(text);
    report(to, &is);
    api_issues_free(&is);
    if (rc == FA_ENOMEM) fprintf(stderr, "flexascent: out of memory\n");
    return rc == FA_OK ? EXIT_OK : rc == FA_ESPEC ? EXIT_USAGE : EXIT_RUN;
}

static atomic_int stop_flag;
static void on_sigint(int sig)
{
    (void)sig;
    atomic_store_explicit(&stop_flag, 1, memory_order_relaxed);
}

static void progress(size_t done, size_t total, void *ud)
{
    (void)ud;
    fprintf(stderr, "\r  members %zu / %zu", done, total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
}

static int parse_uint(const char *s, unsigned long max, unsigned long *out)
{
    char *end;
    errno = 0;
    unsigned long v = strtoul(s, &end, 10);
    if (errno || end == s || *end || s[0] == '-' || v > max) return -1;
    *out = v;
    return 0;
}

static int cmd_run(int argc, char **argv)
{
    const char *in = NULL, *out = "-";
    camp_run_opts o;
    camp_run_opts_init(&o);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    o.threads = ncpu < 1 ? 1 : ncpu > CAMP_MAX_THREADS ? CAMP_MAX_THREADS : (unsigned)ncpu;
    for (int i = 0; i < argc; i++) {
        unsigned long v, k;
        if (!strcmp(argv[i], "-j") || !strcmp(argv[i], "--threads") ||
            !strncmp(argv[i], "-j", 2)) {
            const char *val = argv[i][1] == 'j' && argv[i][2] ? argv[i] + 2
                              : ++i < argc                    ? argv[i]
                                                              : "";
            if (parse_uint(val, CAMP_MAX_THREADS, &v) || v < 1)
                return usage("-j needs a thread count 1..256");
            o.threads = (unsigned)v;
        } else if (!strcmp(argv[i], "--shard")) {
            char *slash = ++i < argc ? strchr(argv[i], '/') : NULL;
            if (!slash) return usage("--shard needs K/N");
            *slash = 0;
            if (parse_uint(argv[i], 1u << 20, &k) || parse_uint(slash + 1, 1u << 20, &v) ||
                v < 1 || k >= v)
                return usage("--shard K/N needs 0 <= K < N");
            o.shard_index = (unsigned)k;
            o.shard_count = (unsigned)v;
        } else if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) {
            if (++i >= argc) return usage("-o needs a file name");
            out = argv[i];
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "flexascent campaign: unknown option '%s'\n", argv[i]);
            return usage(NULL);
        } else if (!in) {
            in = argv[i];
        } else {
            return usage("takes one CAMPAIGN.json");
        }
    }
    if (!in) return usage("needs CAMPAIGN.json");
    camp_campaign *c = NULL;
    int code = load(in, &c, stderr);
    if (code != EXIT_OK) return code;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    o.cancel = &stop_flag;
    if (isatty(STDERR_FILENO)) o.progress = progress;
    camp_doc *d = NULL;
    fa_error err;
    memset(&err, 0, sizeof err);
    int rc = camp_run(c, &o, &d, &err);
    if (rc != FA_OK) {
        fprintf(stderr, "flexascent campaign: %s%s%s\n", err.path, err.path[0] ? ": " : "",
                err.message[0] ? err.message : fa_strerror(rc));
        camp_free(&c);
        return rc == FA_EINVAL ? EXIT_USAGE : EXIT_RUN;
    }
    char *doc = camp_doc_json(d);
    if (!doc) fprintf(stderr, "flexascent campaign: out of memory writing the result\n");
    code = doc && cli_write_text(out, doc) == 0 ? EXIT_OK : EXIT_RUN;
    free(doc);
    camp_doc_free(&d);
    camp_free(&c);
    return code;
}

static int cmd_merge(int argc, char **argv)
{
    const char *out = "-";
    camp_doc **docs = calloc((size_t)argc + 1, sizeof *docs);
    size_t n = 0;
    int code = EXIT_OK;
    if (!docs) return EXIT_RUN;
    for (int i = 0; i < argc && code == EXIT_OK; i++) {
        if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) {
            if (++i >= argc) code = usage("-o needs a file name");
            else out = argv[i];
            continue;
        }
        size_t len = 0;
        char *text = cli_read_all(argv[i], &len);
        if (!text) {
            code = EXIT_USAGE;
            break;
        }
        api_issues is;
        api_issues_init(&is);
        int rc = camp_doc_parse(text, len, &docs[n], &is);
        free(text);
        for (size_t k = 0; k < is.n; k++)
            fprintf(stderr, "%s: %s%s%s\n", argv[i], is.items[k].path,
                    is.items[k].path[0] ? ": " : "", is.items[k].message);
        api_issues_free(&is);
        if (rc != FA_OK) code = rc == FA_ESPEC ? EXIT_USAGE : EXIT_RUN;
        else n++;
    }
    if (code == EXIT_OK && n == 0) code = usage("merge needs SHARD.json files");
    if (code == EXIT_OK) {
        api_issues is;
        api_issues_init(&is);
        camp_doc *m = NULL;
        int rc = camp_merge((const camp_doc *const *)docs, n, &m, &is);
        report(stderr, &is);
        api_issues_free(&is);
        if (rc != FA_OK) {
            code = rc == FA_ESPEC ? EXIT_USAGE : EXIT_RUN;
        } else {
            char *doc = camp_doc_json(m);
            code = doc && cli_write_text(out, doc) == 0 ? EXIT_OK : EXIT_RUN;
            free(doc);
        }
        camp_doc_free(&m);
    }
    for (size_t i = 0; i < n; i++) camp_doc_free(&docs[i]);
    free(docs);
    return code;
}

static int cmd_member(int argc, char **argv)
{
    unsigned long idx;
    if (argc != 2) return usage("member takes CAMPAIGN.json INDEX");
    if (parse_uint(argv[1], (unsigned long)CAMP_MAX_MEMBERS, &idx))
        return usage("INDEX must be a member index");
    camp_campaign *c = NULL;
    int code = load(argv[0], &c, stderr);
    if (code != EXIT_OK) return code;
    if (idx >= camp_member_count(c)) {
        fprintf(stderr, "flexascent campaign: member %lu: the campaign has %zu members "
                        "(0..%zu)\n", idx, camp_member_count(c), camp_member_count(c) - 1);
        camp_free(&c);
        return EXIT_USAGE;
    }
    char *spec = camp_member_spec_json(c, (size_t)idx);
    code = spec && cli_write_text("-", spec) == 0 && cli_write_text("-", "\n") == 0 ? EXIT_OK : EXIT_RUN;
    free(spec);
    camp_free(&c);
    return code;
}

static int cmd_example(void)
{
    char *text = camp_example_json();
    if (!text) return EXIT_RUN;
    int ok = fputs(text, stdout) >= 0;
    free(text);
    return ok && fflush(stdout) == 0 ? EXIT_OK : EXIT_RUN;
}

int cli_campaign(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(campaign_usage, stdout);
            return EXIT_OK;
        }
    if (argc < 2)
        return usage("needs CAMPAIGN.json or a subcommand (merge, validate, member, example)");
    if (!strcmp(argv[1], "merge")) return cmd_merge(argc - 2, argv + 2);
    if (!strcmp(argv[1], "member")) return cmd_member(argc - 2, argv + 2);
    if (!strcmp(argv[1], "example")) return argc == 2 ? cmd_example() : usage("example takes no argument");
    if (!strcmp(argv[1], "validate")) {
        if (argc != 3) return usage("validate takes one CAMPAIGN.json");
        camp_campaign *c = NULL;
        int code = load(argv[2], &c, stdout);
        if (code == EXIT_OK) printf("ok: %zu members\n", camp_member_count(c));
        camp_free(&c);
        return code;
    }
    return cmd_run(argc - 1, argv + 1);
}
