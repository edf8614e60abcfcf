/* The job store: SQLite in WAL mode under --data (jobs.db).
 *
 * Two database files: jobs.db (id, spec, status, timestamps, message, progress, name) and
 * results.db (id, json), so a result is stored exactly once, status listings never read
 * result pages, and writing a multi-MB result (milliseconds) never holds the write lock that
 * a submission needs.  A result is committed before its job is marked finished: after a crash
 * a job is either finished with its result or still accepted/running (it is then run again
 * and its result replaced).
 * synchronous=NORMAL: in WAL mode a commit survives a crash of the process (kill -9); only a
 * power loss can roll back the last transactions, which are then simply run again.
 *
 * One connection per file, each guarded by its own mutex; statements prepared once.
 */
#include "server.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

enum {
    ST_INSERT, ST_RUNNING, ST_PROGRESS, ST_SUCCEED, ST_RESULT_PUT, ST_FAIL, ST_DISMISS,
    ST_RESULT_DEL, ST_REQUEUE, ST_RESULT_GET, ST_SPEC_GET,
    ST_COUNT
};

static const char *const sql_text[ST_COUNT] = {
    [ST_INSERT] = "INSERT INTO jobs(id, spec, status, created, updated, message, progress, name) "
                  "VALUES(?1, ?2, 'accepted', ?3, ?3, 'queued', 0, ?4)",
    [ST_RUNNING] = "UPDATE jobs SET status='running', started=?2, updated=?2, "
                   "message='running', progress=0 WHERE id=?1 AND status IN "
                   "('accepted','running')",
    [ST_PROGRESS] = "UPDATE jobs SET progress=?2, updated=?3 WHERE id=?1 AND status='running'",
    [ST_SUCCEED] = "UPDATE jobs SET status='successful', finished=?2, updated=?2, message=?3, "
                   "progress=100 WHERE id=?1 AND status IN ('accepted','running')",
    [ST_RESULT_PUT] = "INSERT OR REPLACE INTO results(id, json) VALUES(?1, ?2)",
    [ST_FAIL] = "UPDATE jobs SET status='failed', finished=?2, updated=?2, message=?3 "
                "WHERE id=?1 AND status IN ('accepted','running')",
    [ST_DISMISS] = "UPDATE jobs SET status='dismissed', finished=?2, updated=?2, message=?3 "
                   "WHERE id=?1",
    [ST_RESULT_DEL] = "DELETE FROM results WHERE id=?1",
    [ST_REQUEUE] = "UPDATE jobs SET status='accepted', started=NULL, updated=?2, "
                   "message='queued (requeued)', progress=0 WHERE id=?1 AND status='running'",
    [ST_RESULT_GET] = "SELECT json FROM results WHERE id=?1",
    [ST_SPEC_GET] = "SELECT spec FROM jobs WHERE id=?1",
};

struct srv_store {
    int lockfd;              /* flock on dir/lock: one daemon per data directory */
    sqlite3 *db;             /* jobs.db */
    sqlite3 *rdb;            /* results.db */
    pthread_mutex_t mu;      /* guards db */
    pthread_mutex_t rmu;     /* guards rdb */
    sqlite3 *ck[2];          /* checkpoint-only connections to jobs.db and results.db */
    pthread_mutex_t ckmu;    /* one checkpoint at a time */
    sqlite3_stmt *st[ST_COUNT];
    int failing;
    char results_path[1100];
};

/* The results statements run on results.db, every other one on jobs.db. */
static int on_results(int which)
{
    return which == ST_RESULT_PUT || which == ST_RESULT_DEL || which == ST_RESULT_GET;
}

static sqlite3 *conn(const srv_store *s, int which) { return on_results(which) ? s->rdb : s->db; }

static _Thread_local char last_error[512];

const char *srv_store_error(void) { return last_error; }
int srv_store_failing(const srv_store *s) { return s ? s->failing : 1; }

static const char *const status_names[SRV_NSTATUS] = {
    "accepted", "running", "successful", "failed", "dismissed"};

const char *srv_status_name(srv_status s)
{
    return (s >= 0 && s < SRV_NSTATUS) ? status_names[s] : "unknown";
}

int srv_status_parse(const char *name, size_t len)
{
    for (int i = 0; i < SRV_NSTATUS; i++)
        if (strlen(status_names[i]) == len && memcmp(status_names[i], name, len) == 0) return i;
    return -1;
}

static int fail_conn(srv_store *s, sqlite3 *c, const char *what)
{
    snprintf(last_error, sizeof last_error, "job store: %s: %s", what,
             c ? sqlite3_errmsg(c) : "not open");
    if (s) s->failing = 1;
    srv_metrics_store_error();
    return -1;
}

static int fail_db(srv_store *s, const char *what) { return fail_conn(s, s ? s->db : NULL, what); }

static int exec_sql(sqlite3 *db, const char *sql, char *err, size_t errlen)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        snprintf(err, errlen, "%s: %s", sql, msg ? msg : sqlite3_errmsg(db));
        sqlite3_free(msg);
        return -1;
    }
    return 0;
}

/* What to do when the data directory refuses this process (a host directory bind-mounted into
 * the container, a volume written by another uid): "" for other errors. */
static const char *access_hint(int e, const char *dir, char *buf, size_t len)
{
    if (e != EACCES && e != EPERM) return "";
    unsigned u = (unsigned)getuid(), g = (unsigned)getgid();
    snprintf(buf, len, "; the data directory must be writable by uid %u gid %u: chown -R %u:%u %s",
             u, g, u, g, dir);
    return buf;
}

static int mkdir_p(const char *dir, char *err, size_t errlen)
{
    char path[1024];
    if (snprintf(path, sizeof path, "%s", dir) >= (int)sizeof path) {
        snprintf(err, errlen, "data directory path too long");
        return -1;
    }
    for (char *p = path + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(path, 0700) != 0 && errno != EEXIST) {
                int e = errno;
                char hint[1200];
                snprintf(err, errlen, "cannot create %s: %s%s", path, strerror(e),
                         access_hint(e, dir, hint, sizeof hint));
                return -1;
            }
            *p = c;
            if (c == '\0') break;
        }
    }
    return 0;
}

int srv_store_open(const char *dir, long max_pages, srv_store **out, char *err, size_t errlen)
{
    *out = NULL;
    if (mkdir_p(dir, err, errlen) != 0) return -1;
    char path[1100];
    snprintf(path, sizeof path, "%s/jobs.db", dir);
    srv_store *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    s->lockfd = -1;
    pthread_mutex_init(&s->mu, NULL);
    pthread_mutex_init(&s->rmu, NULL);
    pthread_mutex_init(&s->ckmu, NULL);
    snprintf(s->results_path, sizeof s->results_path, "%s/results.db", dir);
    char lockpath[1100];
    snprintf(lockpath, sizeof lockpath, "%s/lock", dir);
    s->lockfd = open(lockpath, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (s->lockfd < 0) {
        int e = errno;
        char hint[1200];
        snprintf(err, errlen, "cannot open %s: %s%s", lockpath, strerror(e),
                 access_hint(e, dir, hint, sizeof hint));
        goto fail;
    }
    if (flock(s->lockfd, LOCK_EX | LOCK_NB) != 0) {
        snprintf(err, errlen, "%s is in use by another " SRV_NAME " (or cannot be locked: %s)",
                 dir, strerror(errno));
        goto fail;
    }
    if (sqlite3_open_v2(path, &s->db,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        NULL) != SQLITE_OK) {
        snprintf(err, errlen, "cannot open %s: %s", path,
                 s->db ? sqlite3_errmsg(s->db) : "out of memory");
        goto fail;
    }
    sqlite3_busy_timeout(s->db, 5000);
    if (exec_sql(s->db, "PRAGMA journal_mode=WAL", err, errlen) ||
        exec_sql(s->db, "PRAGMA synchronous=NORMAL", err, errlen) ||
        /* results are MBs: without a limit the WAL file keeps its largest size forever */
        exec_sql(s->db, "PRAGMA journal_size_limit=67108864", err, errlen) ||
        exec_sql(s->db,
                 "CREATE TABLE IF NOT EXISTS jobs("
                 " id TEXT PRIMARY KEY, spec TEXT NOT NULL, status TEXT NOT NULL,"
                 " created REAL NOT NULL, started REAL, finished REAL, updated REAL NOT NULL,"
                 " message TEXT NOT NULL DEFAULT '', progress REAL NOT NULL DEFAULT 0,"
                 " name TEXT NOT NULL DEFAULT '');"
                 "CREATE INDEX IF NOT EXISTS jobs_created ON jobs(created);"
                 "PRAGMA user_version=2;",
                 err, errlen))
        goto fail;
    if (sqlite3_open_v2(s->results_path, &s->rdb,
                        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        NULL) != SQLITE_OK) {
        snprintf(err, errlen, "cannot open %s: %s", s->results_path,
                 s->rdb ? sqlite3_errmsg(s->rdb) : "out of memory");
        goto fail;
    }
    sqlite3_busy_timeout(s->rdb, 5000);
    if (exec_sql(s->rdb, "PRAGMA journal_mode=WAL", err, errlen) ||
        exec_sql(s->rdb, "PRAGMA synchronous=NORMAL", err, errlen) ||
        exec_sql(s->rdb, "PRAGMA journal_size_limit=67108864", err, errlen) ||
        exec_sql(s->rdb, "CREATE TABLE IF NOT EXISTS results(id TEXT PRIMARY KEY, json TEXT NOT NULL);",
                 err, errlen))
        goto fail;
    {
        /* a store written before results had their own file: move them over */
        sqlite3_stmt *q = NULL;
        int old = sqlite3_prepare_v2(s->db, "SELECT 1 FROM sqlite_master WHERE type='table' "
                                            "AND name='results'", -1, &q, NULL) == SQLITE_OK &&
                  sqlite3_step(q) == SQLITE_ROW;
        sqlite3_finalize(q);
        if (old) {
            char *sql = sqlite3_mprintf("ATTACH DATABASE %Q AS r;"
                                        "INSERT OR IGNORE INTO r.results SELECT id, json FROM main.results;"
                                        "DROP TABLE main.results; DETACH DATABASE r;",
                                        s->results_path);
            int bad = !sql || exec_sql(s->db, sql, err, errlen);
            sqlite3_free(sql);
            if (bad) goto fail;
        }
    }
    /* stores made before jobs had a name column get it (an error means it is there) */
    sqlite3_exec(s->db, "ALTER TABLE jobs ADD COLUMN name TEXT NOT NULL DEFAULT ''", NULL, NULL,
                 NULL);
    /* No automatic checkpoints in the committing thread (a submission would pay for copying
     * the WAL and the fsync, about 1 in 140): the workers checkpoint after each job through
     * connections of their own (srv_store_checkpoint), without taking the write mutexes. */
    if (exec_sql(s->db, "PRAGMA wal_autocheckpoint=0", err, errlen) ||
        exec_sql(s->rdb, "PRAGMA wal_autocheckpoint=0", err, errlen))
        goto fail;
    {
        const char *paths[2] = {path, s->results_path};
        for (int i = 0; i < 2; i++) {
            if (sqlite3_open_v2(paths[i], &s->ck[i], SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX,
                                NULL) != SQLITE_OK) {
                snprintf(err, errlen, "cannot open %s: %s", paths[i],
                         s->ck[i] ? sqlite3_errmsg(s->ck[i]) : "out of memory");
                goto fail;
            }
            sqlite3_busy_timeout(s->ck[i], 100);
        }
    }
    if (max_pages > 0) {
        char sql[64];
        snprintf(sql, sizeof sql, "PRAGMA max_page_count=%ld", max_pages);
        if (exec_sql(s->db, sql, err, errlen) || exec_sql(s->rdb, sql, err, errlen)) goto fail;
    }
    for (int i = 0; i < ST_COUNT; i++) {
        if (sqlite3_prepare_v3(conn(s, i), sql_text[i], -1, SQLITE_PREPARE_PERSISTENT, &s->st[i],
                               NULL) != SQLITE_OK) {
            snprintf(err, errlen, "prepare %s: %s", sql_text[i], sqlite3_errmsg(conn(s, i)));
            goto fail;
        }
    }
    *out = s;
    return 0;
fail:
    srv_store_close(&s);
    return -1;
}

void srv_store_close(srv_store **pp)
{
    if (!pp || !*pp) return;
    srv_store *s = *pp;
    for (int i = 0; i < ST_COUNT; i++) sqlite3_finalize(s->st[i]);
    if (s->db) sqlite3_close(s->db); /* checkpoints the WAL */
    if (s->rdb) sqlite3_close(s->rdb);
    for (int i = 0; i < 2; i++)
        if (s->ck[i]) sqlite3_close(s->ck[i]);
    pthread_mutex_destroy(&s->rmu);
    pthread_mutex_destroy(&s->ckmu);
    if (s->lockfd >= 0) close(s->lockfd);
    pthread_mutex_destroy(&s->mu);
    free(s);
    *pp = NULL;
}

/* Run a prepared statement to completion (DML).  Returns sqlite3_changes or -1. */
static int step_done(srv_store *s, int which, const char *what)
{
    sqlite3_stmt *st = s->st[which];
    int rc = sqlite3_step(st);
    int changes = rc == SQLITE_DONE ? sqlite3_changes(conn(s, which)) : -1;
    if (rc != SQLITE_DONE) fail_conn(s, conn(s, which), what);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return changes;
}

static void bind_text(sqlite3_stmt *st, int i, const char *t, size_t len)
{
    sqlite3_bind_text64(st, i, t ? t : "", t ? (sqlite3_uint64)len : 0, SQLITE_STATIC, SQLITE_UTF8);
}

static void bind_str(sqlite3_stmt *st, int i, const char *t)
{
    bind_text(st, i, t, t ? strlen(t) : 0);
}

int srv_store_insert(srv_store *s, const char *id, const char *spec, const char *name,
                     double created)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_INSERT];
    bind_str(st, 1, id);
    bind_str(st, 2, spec);
    sqlite3_bind_double(st, 3, created);
    bind_str(st, 4, name ? name : "");
    int rc = step_done(s, ST_INSERT, "insert job");
    if (rc > 0) s->failing = 0;
    pthread_mutex_unlock(&s->mu);
    return rc > 0 ? 0 : -1;
}

int srv_store_running(srv_store *s, const char *id, double started)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_RUNNING];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, started);
    int rc = step_done(s, ST_RUNNING, "mark running");
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

int srv_store_progress(srv_store *s, const char *id, double progress, double updated)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_PROGRESS];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, progress);
    sqlite3_bind_double(st, 3, updated);
    int rc = step_done(s, ST_PROGRESS, "progress");
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

/* Store a result (results.db, its own lock), then move the job to its final status with
 * statement `mark` (jobs.db).  A job dismissed meanwhile keeps its status and loses the result
 * (*gone = 1). */
static int finish_with_result(srv_store *s, int mark, const char *what, const char *id,
                              double finished, const char *message, const char *result,
                              size_t result_len, int *gone)
{
    *gone = 0;
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = s->st[ST_RESULT_PUT];
    bind_str(st, 1, id);
    bind_text(st, 2, result, result_len);
    int put = step_done(s, ST_RESULT_PUT, "store result");
    pthread_mutex_unlock(&s->rmu);
    if (put < 0) return -1; /* the job stays unfinished: it runs again after a restart */
    pthread_mutex_lock(&s->mu);
    st = s->st[mark];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, finished);
    bind_str(st, 3, message);
    int changed = step_done(s, mark, what);
    pthread_mutex_unlock(&s->mu);
    if (changed < 0) return -1; /* still unfinished in the store: runs again, result replaced */
    if (changed == 0) {         /* dismissed meanwhile */
        pthread_mutex_lock(&s->rmu);
        st = s->st[ST_RESULT_DEL];
        bind_str(st, 1, id);
        step_done(s, ST_RESULT_DEL, "delete result");
        pthread_mutex_unlock(&s->rmu);
        *gone = 1;
        return 0;
    }
    s->failing = 0;
    return 0;
}

int srv_store_succeed(srv_store *s, const char *id, double finished, const char *message,
                      const char *result, size_t result_len, int *gone)
{
    return finish_with_result(s, ST_SUCCEED, "mark successful", id, finished, message, result,
                              result_len, gone);
}

int srv_store_fail(srv_store *s, const char *id, double finished, const char *message)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_FAIL];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, finished);
    bind_str(st, 3, message);
    int rc = step_done(s, ST_FAIL, "mark failed");
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

int srv_store_fail_result(srv_store *s, const char *id, double finished, const char *message,
                          const char *result, size_t result_len)
{
    int gone;
    return finish_with_result(s, ST_FAIL, "mark failed", id, finished, message, result,
                              result_len, &gone);
}

int srv_store_dismiss(srv_store *s, const char *id, double finished, const char *message)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_DISMISS];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, finished);
    bind_str(st, 3, message);
    int rc = step_done(s, ST_DISMISS, "mark dismissed");
    pthread_mutex_unlock(&s->mu);
    if (rc < 0) return -1;
    pthread_mutex_lock(&s->rmu);
    st = s->st[ST_RESULT_DEL];
    bind_str(st, 1, id);
    rc = step_done(s, ST_RESULT_DEL, "delete result");
    pthread_mutex_unlock(&s->rmu);
    return rc < 0 ? -1 : 0;
}

void srv_store_checkpoint(srv_store *s)
{
    if (!s || pthread_mutex_trylock(&s->ckmu) != 0) return; /* another worker is at it */
    for (int i = 0; i < 2; i++)
        if (s->ck[i]) sqlite3_wal_checkpoint_v2(s->ck[i], NULL, SQLITE_CHECKPOINT_PASSIVE, NULL, NULL);
    pthread_mutex_unlock(&s->ckmu);
}

int srv_store_requeue(srv_store *s, const char *id, double updated)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_REQUEUE];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, updated);
    int rc = step_done(s, ST_REQUEUE, "requeue");
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

static int get_text(srv_store *s, int which, const char *id, char **text, size_t *len)
{
    *text = NULL;
    if (len) *len = 0;
    int ret = -1;
    pthread_mutex_t *mu = on_results(which) ? &s->rmu : &s->mu;
    pthread_mutex_lock(mu);
    sqlite3_stmt *st = s->st[which];
    bind_str(st, 1, id);
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(st, 0);
        size_t n = (size_t)sqlite3_column_bytes(st, 0);
        char *copy = t ? malloc(n + 1) : NULL;
        if (copy) {
            memcpy(copy, t, n);
            copy[n] = '\0';
            *text = copy;
            if (len) *len = n;
            ret = 0;
        } else {
            snprintf(last_error, sizeof last_error, "job store: out of memory");
        }
    } else if (rc == SQLITE_DONE) {
        snprintf(last_error, sizeof last_error, "job store: no such row");
        ret = -2;
    } else {
        fail_conn(s, conn(s, which), "read");
    }
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    pthread_mutex_unlock(mu);
    return ret;
}

int srv_store_result(srv_store *s, const char *id, char **text, size_t *len)
{
    return get_text(s, ST_RESULT_GET, id, text, len);
}

int srv_store_spec(srv_store *s, const char *id, char **text, size_t *len)
{
    return get_text(s, ST_SPEC_GET, id, text, len);
}

int srv_store_load(srv_store *s, int (*fn)(const srv_job_row *row, void *ud), void *ud)
{
    pthread_mutex_lock(&s->mu);
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = NULL;
    int ret = -1;
    char *attach = sqlite3_mprintf("ATTACH DATABASE %Q AS r", s->results_path);
    int attached = attach && sqlite3_exec(s->db, attach, NULL, NULL, NULL) == SQLITE_OK;
    sqlite3_free(attach);
    if (!attached) {
        fail_db(s, "attach results");
        goto out;
    }
    if (sqlite3_prepare_v2(s->db,
                           "SELECT id, spec, status, created, started, finished, updated, "
                           "message, progress, name, "
                           "EXISTS(SELECT 1 FROM r.results rr WHERE rr.id = jobs.id) "
                           "FROM jobs ORDER BY created, rowid",
                           -1, &st, NULL) != SQLITE_OK) {
        fail_db(s, "load");
        goto out;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        srv_job_row row;
        const char *status = (const char *)sqlite3_column_text(st, 2);
        row.id = (const char *)sqlite3_column_text(st, 0);
        row.spec = (const char *)sqlite3_column_text(st, 1);
        int sv = status ? srv_status_parse(status, strlen(status)) : -1;
        row.status = sv < 0 ? SRV_FAILED : (srv_status)sv;
        row.created = sqlite3_column_double(st, 3);
        row.started = sqlite3_column_double(st, 4);
        row.finished = sqlite3_column_double(st, 5);
        row.updated = sqlite3_column_double(st, 6);
        row.message = (const char *)sqlite3_column_text(st, 7);
        row.progress = sqlite3_column_double(st, 8);
        row.name = (const char *)sqlite3_column_text(st, 9);
        row.has_result = sqlite3_column_int(st, 10);
        if (!row.name) row.name = "";
        if (!row.id || !row.spec) continue;
        if (!row.message) row.message = "";
        if (fn(&row, ud) != 0) break;
    }
    ret = (rc == SQLITE_ROW || rc == SQLITE_DONE) ? 0 : fail_db(s, "load");
out:
    sqlite3_finalize(st);
    if (attached) sqlite3_exec(s->db, "DETACH DATABASE r", NULL, NULL, NULL);
    pthread_mutex_unlock(&s->rmu);
    pthread_mutex_unlock(&s->mu);
    return ret;
}
