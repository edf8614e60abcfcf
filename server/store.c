/* The job store: SQLite in WAL mode under --data.
 *
 * jobs.db holds jobs(id, status, times, message, progress, name) -- small rows, so a status or
 * progress update writes a few hundred bytes -- and specs(id, codec, data): a job's spec,
 * compressed (codec.c), written once at submission and deleted when the job finishes (the
 * result document echoes the spec as run).  results.db holds results(id, codec, json): each
 * result document once, compressed, in its own file with its own write lock, so storing a
 * result never holds the lock a submission needs and listings never read result pages.
 * A result is committed before its job is marked finished: after a crash a job is either
 * finished with its result or still accepted/running (it then runs again, its result replaced).
 * synchronous=NORMAL: in WAL mode a commit survives a crash of the process (kill -9); only a
 * power loss can roll back the last transactions, which are then simply run again.
 *
 * The write-ahead logs stay small: the workers run a passive checkpoint after every job and
 * the housekeeper a truncating one when the daemon is idle, through connections of their own
 * (each primed with a read at open: a connection that has never read a WAL database does not
 * know it is one and checkpoints nothing); journal_size_limit cuts a log back after a
 * checkpoint; wal_autocheckpoint in the writers is the safety net.  New stores use
 * auto_vacuum=INCREMENTAL, so pages freed by retention go back to the file system.
 *
 * One connection per file for the statements, each guarded by its own mutex; statements
 * prepared once and reset after every use (a statement left unreset would hold a snapshot).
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

/* A write-ahead log is cut back to this size after a checkpoint resets it. */
#define WAL_KEEP_BYTES "4194304"
/* Pages in a write-ahead log before the committing connection checkpoints it itself (only
 * reached when the workers' checkpoints cannot keep up): 16 MiB of 4 KiB pages. */
#define WAL_AUTOCHECKPOINT "4096"
/* A stored document is at most this large when read back (SQLite's own limit). */
#define DOC_MAX ((size_t)1000000000)
#define SCHEMA_VERSION 3

enum {
    ST_INSERT, ST_SPEC_PUT, ST_RUNNING, ST_PROGRESS, ST_SUCCEED, ST_FAIL, ST_DISMISS, ST_REQUEUE,
    ST_SPEC_GET, ST_SPEC_DEL, ST_SPEC_DEL_DONE, ST_JOB_DEL, ST_MEMBERS_DONE,
    ST_RESULT_PUT, ST_RESULT_DEL, ST_RESULT_GET, /* results.db from here on */
    ST_MEMBER_PUT, ST_MEMBER_DEL, ST_MEMBER_GET,
    ST_COUNT
};

static const char *const sql_text[ST_COUNT] = {
    [ST_INSERT] = "INSERT INTO jobs(id, status, created, updated, message, progress, name, "
                  "process, members_total) VALUES(?1, 'accepted', ?2, ?2, 'queued', 0, ?3, ?4, ?5)",
    [ST_SPEC_PUT] = "INSERT OR REPLACE INTO specs(id, codec, data) VALUES(?1, ?2, ?3)",
    [ST_RUNNING] = "UPDATE jobs SET status='running', started=?2, updated=?2, "
                   "message='running', progress=0 WHERE id=?1 AND status IN "
                   "('accepted','running')",
    [ST_PROGRESS] = "UPDATE jobs SET progress=?2, updated=?3 WHERE id=?1 AND status='running'",
    [ST_SUCCEED] = "UPDATE jobs SET status='successful', finished=?2, updated=?2, message=?3, "
                   "progress=100 WHERE id=?1 AND status IN ('accepted','running')",
    [ST_FAIL] = "UPDATE jobs SET status='failed', finished=?2, updated=?2, message=?3 "
                "WHERE id=?1 AND status IN ('accepted','running')",
    [ST_DISMISS] = "UPDATE jobs SET status='dismissed', finished=?2, updated=?2, message=?3 "
                   "WHERE id=?1",
    [ST_REQUEUE] = "UPDATE jobs SET status='accepted', started=NULL, updated=?2, "
                   "message='queued (requeued)', progress=0 WHERE id=?1 AND status='running'",
    [ST_SPEC_GET] = "SELECT codec, data FROM specs WHERE id=?1",
    [ST_SPEC_DEL] = "DELETE FROM specs WHERE id=?1",
    /* a finished campaign keeps its spec: its members' job specs are derived from it */
    [ST_SPEC_DEL_DONE] = "DELETE FROM specs WHERE id=?1 AND "
                         "(SELECT process FROM jobs WHERE id=?1) IS NOT 'campaign'",
    [ST_MEMBERS_DONE] = "UPDATE jobs SET progress=?2, updated=?3, members_done=?4 "
                        "WHERE id=?1 AND status='running'",
    [ST_JOB_DEL] = "DELETE FROM jobs WHERE id=?1",
    [ST_RESULT_PUT] = "INSERT OR REPLACE INTO results(id, codec, json) VALUES(?1, ?2, ?3)",
    [ST_RESULT_DEL] = "DELETE FROM results WHERE id=?1",
    [ST_RESULT_GET] = "SELECT codec, json FROM results WHERE id=?1",
    [ST_MEMBER_PUT] = "INSERT OR REPLACE INTO members(id, member, codec, data) "
                      "VALUES(?1, ?4, ?2, ?3)",
    [ST_MEMBER_DEL] = "DELETE FROM members WHERE id=?1",
    [ST_MEMBER_GET] = "SELECT member, codec, data FROM members WHERE id=?1 ORDER BY member",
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
    _Atomic int failing;
    _Atomic unsigned long errors;
    char paths[4][1100];     /* jobs.db, jobs.db-wal, results.db, results.db-wal */
};

static int on_results(int which) { return which >= ST_RESULT_PUT; }
static sqlite3 *conn(const srv_store *s, int which) { return on_results(which) ? s->rdb : s->db; }

static _Thread_local char last_error[512];

const char *srv_store_error(void) { return last_error; }
int srv_store_failing(const srv_store *s) { return s ? s->failing : 1; }
unsigned long srv_store_errors(const srv_store *s) { return s ? s->errors : 0; }

static int fail_conn(srv_store *s, sqlite3 *c, const char *what)
{
    snprintf(last_error, sizeof last_error, "job store: %s: %s", what,
             c ? sqlite3_errmsg(c) : "not open");
    if (s) {
        s->failing = 1;
        s->errors++;
    }
    return -1;
}

static int exec_sql(sqlite3 *db, const char *sql, char *err, size_t errlen)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        snprintf(err, errlen, "%.200s: %s", sql, msg ? msg : sqlite3_errmsg(db));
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

/* 1 when the query returns a row. */
static int has_row(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *q = NULL;
    int yes = sqlite3_prepare_v2(db, sql, -1, &q, NULL) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW;
    sqlite3_finalize(q);
    return yes;
}

static int mkdir_p(const char *dir, char *err, size_t errlen)
{
    char path[1024];
    if (snprintf(path, sizeof path, "%s", dir) >= (int)sizeof path) {
        snprintf(err, errlen, "data directory path too long");
        return -1;
    }
    for (char *p = path + 1;; p++) {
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

static int open_db(const char *path, int flags, sqlite3 **db, char *err, size_t errlen)
{
    if (sqlite3_open_v2(path, db, flags | SQLITE_OPEN_FULLMUTEX, NULL) != SQLITE_OK) {
        snprintf(err, errlen, "cannot open %s: %s", path, *db ? sqlite3_errmsg(*db) : "no memory");
        return -1;
    }
    return 0;
}

/* The pragmas of a writer connection.  auto_vacuum only takes effect in a new file. */
static int tune(sqlite3 *db, char *err, size_t errlen)
{
    return exec_sql(db, "PRAGMA auto_vacuum=INCREMENTAL", err, errlen) ||
           exec_sql(db, "PRAGMA journal_mode=WAL", err, errlen) ||
           exec_sql(db, "PRAGMA synchronous=NORMAL", err, errlen) ||
           exec_sql(db, "PRAGMA journal_size_limit=" WAL_KEEP_BYTES, err, errlen) ||
           exec_sql(db, "PRAGMA wal_autocheckpoint=" WAL_AUTOCHECKPOINT, err, errlen);
}

/* Schema 3 on jobs.db, upgrading the stores of earlier versions in place: results kept inside
 * jobs.db (moved to results.db), jobs without a name column, and (version 2) the spec in the
 * jobs row (moved to specs, so that status updates stop rewriting it). */
static int schema_jobs(srv_store *s, char *err, size_t errlen)
{
    sqlite3 *db = s->db;
    if (exec_sql(db,
                 "CREATE TABLE IF NOT EXISTS jobs("
                 " id TEXT PRIMARY KEY, status TEXT NOT NULL,"
                 " created REAL NOT NULL, started REAL, finished REAL, updated REAL NOT NULL,"
                 " message TEXT NOT NULL DEFAULT '', progress REAL NOT NULL DEFAULT 0,"
                 " name TEXT NOT NULL DEFAULT '');"
                 "CREATE TABLE IF NOT EXISTS specs("
                 " id TEXT PRIMARY KEY, codec INTEGER NOT NULL, data BLOB NOT NULL);"
                 "CREATE INDEX IF NOT EXISTS jobs_created ON jobs(created);",
                 err, errlen))
        return -1;
    if (has_row(db, "SELECT 1 FROM sqlite_master WHERE type='table' AND name='results'")) {
        char *sql = sqlite3_mprintf("ATTACH DATABASE %Q AS r;"
                                    "INSERT OR IGNORE INTO r.results(id, codec, json) "
                                    " SELECT id, 0, json FROM main.results;"
                                    "DROP TABLE main.results; DETACH DATABASE r;",
                                    s->paths[2]);
        int bad = !sql || exec_sql(db, sql, err, errlen);
        sqlite3_free(sql);
        if (bad) return -1;
    }
    if (has_row(db, "SELECT 1 FROM pragma_table_info('jobs') WHERE name='spec'")) {
        if (!has_row(db, "SELECT 1 FROM pragma_table_info('jobs') WHERE name='name'") &&
            exec_sql(db, "ALTER TABLE jobs ADD COLUMN name TEXT NOT NULL DEFAULT ''", err, errlen))
            return -1;
        /* finished jobs need no spec (their document echoes it) */
        if (exec_sql(db,
                     "BEGIN;"
                     "INSERT OR REPLACE INTO specs(id, codec, data) SELECT id, 0, CAST(spec AS BLOB)"
                     " FROM jobs WHERE status IN ('accepted','running');"
                     "CREATE TABLE jobs3("
                     " id TEXT PRIMARY KEY, status TEXT NOT NULL,"
                     " created REAL NOT NULL, started REAL, finished REAL, updated REAL NOT NULL,"
                     " message TEXT NOT NULL DEFAULT '', progress REAL NOT NULL DEFAULT 0,"
                     " name TEXT NOT NULL DEFAULT '');"
                     "INSERT INTO jobs3 SELECT id, status, created, started, finished, updated,"
                     " message, progress, name FROM jobs;"
                     "DROP TABLE jobs; ALTER TABLE jobs3 RENAME TO jobs;"
                     "CREATE INDEX IF NOT EXISTS jobs_created ON jobs(created);"
                     "COMMIT;",
                     err, errlen)) {
            sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
            return -1;
        }
        srv_log("job store: upgraded %s to schema %d (specs in their own table)", s->paths[0],
                SCHEMA_VERSION);
    }
    /* campaigns (a second process): the process of each job and its members' progress */
    if (!has_row(db, "SELECT 1 FROM pragma_table_info('jobs') WHERE name='process'") &&
        exec_sql(db,
                 "ALTER TABLE jobs ADD COLUMN process TEXT NOT NULL DEFAULT 'flight';"
                 "ALTER TABLE jobs ADD COLUMN members_done INTEGER NOT NULL DEFAULT 0;"
                 "ALTER TABLE jobs ADD COLUMN members_total INTEGER NOT NULL DEFAULT 0;",
                 err, errlen))
        return -1;
    return exec_sql(db, "PRAGMA user_version=3", err, errlen);
}

static int schema_results(srv_store *s, char *err, size_t errlen)
{
    if (exec_sql(s->rdb,
                 "CREATE TABLE IF NOT EXISTS results(id TEXT PRIMARY KEY, "
                 " codec INTEGER NOT NULL DEFAULT 0, json BLOB NOT NULL);"
                 "CREATE TABLE IF NOT EXISTS members(id TEXT NOT NULL, member INTEGER NOT NULL,"
                 " codec INTEGER NOT NULL, data BLOB NOT NULL, PRIMARY KEY(id, member))"
                 " WITHOUT ROWID;",
                 err, errlen))
        return -1;
    /* version 2 results were plain text without a codec column */
    if (!has_row(s->rdb, "SELECT 1 FROM pragma_table_info('results') WHERE name='codec'") &&
        exec_sql(s->rdb, "ALTER TABLE results ADD COLUMN codec INTEGER NOT NULL DEFAULT 0", err,
                 errlen))
        return -1;
    return 0;
}

int srv_store_open(const char *dir, long max_pages, srv_store **out, char *err, size_t errlen)
{
    *out = NULL;
    if (mkdir_p(dir, err, errlen) != 0) return -1;
    srv_store *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    s->lockfd = -1;
    pthread_mutex_init(&s->mu, NULL);
    pthread_mutex_init(&s->rmu, NULL);
    pthread_mutex_init(&s->ckmu, NULL);
    static const char *const names[4] = {"jobs.db", "jobs.db-wal", "results.db", "results.db-wal"};
    for (int i = 0; i < 4; i++) snprintf(s->paths[i], sizeof s->paths[i], "%s/%s", dir, names[i]);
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
    int rw = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
    if (open_db(s->paths[0], rw, &s->db, err, errlen) || open_db(s->paths[2], rw, &s->rdb, err, errlen))
        goto fail;
    sqlite3_busy_timeout(s->db, 5000);
    sqlite3_busy_timeout(s->rdb, 5000);
    if (tune(s->db, err, errlen) || tune(s->rdb, err, errlen) || schema_results(s, err, errlen) ||
        schema_jobs(s, err, errlen))
        goto fail;
    for (int i = 0; i < 2; i++) {
        if (open_db(s->paths[2 * i], SQLITE_OPEN_READWRITE, &s->ck[i], err, errlen)) goto fail;
        sqlite3_busy_timeout(s->ck[i], 100);
        /* the read makes the connection open the WAL: before it, a checkpoint does nothing */
        if (exec_sql(s->ck[i], "PRAGMA journal_size_limit=" WAL_KEEP_BYTES, err, errlen) ||
            exec_sql(s->ck[i], "SELECT count(*) FROM sqlite_master", err, errlen))
            goto fail;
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
    if (s->db && s->ck[0]) srv_store_checkpoint(s, 1);
    for (int i = 0; i < 2; i++)
        if (s->ck[i]) sqlite3_close(s->ck[i]);
    if (s->db) sqlite3_close(s->db);   /* the last connection checkpoints what is left */
    if (s->rdb) sqlite3_close(s->rdb);
    pthread_mutex_destroy(&s->mu);
    pthread_mutex_destroy(&s->rmu);
    pthread_mutex_destroy(&s->ckmu);
    if (s->lockfd >= 0) close(s->lockfd);
    free(s);
    *pp = NULL;
}

int srv_store_checkpoint(srv_store *s, int truncate)
{
    if (!s) return -1;
    if (pthread_mutex_trylock(&s->ckmu) != 0) return 0; /* another thread is at it */
    int ret = 0;
    for (int i = 0; i < 2; i++) {
        int n_log = 0, n_done = 0;
        int rc = sqlite3_wal_checkpoint_v2(s->ck[i], NULL,
                                           truncate ? SQLITE_CHECKPOINT_TRUNCATE
                                                    : SQLITE_CHECKPOINT_PASSIVE,
                                           &n_log, &n_done);
        if (rc != SQLITE_OK && rc != SQLITE_BUSY && rc != SQLITE_LOCKED) {
            fail_conn(s, s->ck[i], "checkpoint");
            ret = -1;
        } else if (rc != SQLITE_OK || n_done < n_log) {
            ret = -1; /* busy: a reader or a writer is in the way; the next one catches up */
            snprintf(last_error, sizeof last_error, "job store: checkpoint: %d of %d frames (busy)",
                     n_done, n_log);
        }
    }
    pthread_mutex_unlock(&s->ckmu);
    return ret;
}

unsigned long long srv_store_disk_bytes(const srv_store *s)
{
    unsigned long long total = 0;
    for (int i = 0; s && i < 4; i++) {
        struct stat sb;
        if (stat(s->paths[i], &sb) == 0) total += (unsigned long long)sb.st_size;
    }
    return total;
}

/* ------------------------------------------------------------------------------------------ */
/* Statements                                                                                   */
/* ------------------------------------------------------------------------------------------ */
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

static void bind_str(sqlite3_stmt *st, int i, const char *t)
{
    sqlite3_bind_text64(st, i, t ? t : "", t ? strlen(t) : 0, SQLITE_STATIC, SQLITE_UTF8);
}

/* UPDATE jobs ... WHERE id=?1 with ?2 a time and ?3 (when given) a message.  Returns the rows
 * changed or -1. */
static int update_job(srv_store *s, int which, const char *what, const char *id, double t,
                      const char *message)
{
    sqlite3_stmt *st = s->st[which];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, t);
    if (message) bind_str(st, 3, message);
    return step_done(s, which, what);
}

/* DELETE ... WHERE id=?1 on either file (caller holds that file's mutex). */
static int delete_row(srv_store *s, int which, const char *what, const char *id)
{
    bind_str(s->st[which], 1, id);
    return step_done(s, which, what);
}

/* BEGIN/COMMIT on jobs.db around a few statements (caller holds s->mu). */
static int begin(srv_store *s) { return sqlite3_exec(s->db, "BEGIN", NULL, NULL, NULL) == SQLITE_OK ? 0 : fail_conn(s, s->db, "begin"); }
static int commit(srv_store *s, int ok)
{
    if (ok && sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL) == SQLITE_OK) return 0;
    if (ok) fail_conn(s, s->db, "commit");
    sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
    return -1;
}

/* Compress doc and bind it as ?2 (codec) and ?3 (data) of st; the packed bytes are returned
 * for the caller to free after the step. */
static void *bind_packed(sqlite3_stmt *st, const char *doc, size_t len, size_t *packed_len)
{
    void *packed = NULL;
    int codec = srv_codec_pack(doc, len, &packed, packed_len);
    if (codec < 0) return NULL;
    sqlite3_bind_int(st, 2, codec);
    sqlite3_bind_blob64(st, 3, packed, *packed_len, SQLITE_STATIC);
    return packed;
}

int srv_store_insert(srv_store *s, const char *id, const char *spec, size_t spec_len,
                     const char *name, const char *process, size_t members_total,
                     double created, unsigned long long *bytes)
{
    size_t packed_len = 0;
    sqlite3_stmt *sp = s->st[ST_SPEC_PUT];
    pthread_mutex_lock(&s->mu);
    void *packed = bind_packed(sp, spec, spec_len, &packed_len);
    if (!packed) {
        pthread_mutex_unlock(&s->mu);
        snprintf(last_error, sizeof last_error, "job store: out of memory compressing the spec");
        return -1;
    }
    int ok = begin(s) == 0;
    if (ok) {
        sqlite3_stmt *st = s->st[ST_INSERT];
        bind_str(st, 1, id);
        sqlite3_bind_double(st, 2, created);
        bind_str(st, 3, name ? name : "");
        bind_str(st, 4, process);
        sqlite3_bind_int64(st, 5, (sqlite3_int64)members_total);
        ok = step_done(s, ST_INSERT, "insert job") > 0;
        bind_str(sp, 1, id);
        ok = ok && step_done(s, ST_SPEC_PUT, "store spec") > 0;
        ok = commit(s, ok) == 0;
    }
    sqlite3_reset(sp);
    sqlite3_clear_bindings(sp);
    free(packed);
    if (ok) s->failing = 0;
    pthread_mutex_unlock(&s->mu);
    if (bytes) *bytes = packed_len;
    return ok ? 0 : -1;
}

int srv_store_running(srv_store *s, const char *id, double started)
{
    pthread_mutex_lock(&s->mu);
    int rc = update_job(s, ST_RUNNING, "mark running", id, started, NULL);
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

int srv_store_members_progress(srv_store *s, const char *id, size_t done, double progress,
                               double updated)
{
    pthread_mutex_lock(&s->mu);
    sqlite3_stmt *st = s->st[ST_MEMBERS_DONE];
    bind_str(st, 1, id);
    sqlite3_bind_double(st, 2, progress);
    sqlite3_bind_double(st, 3, updated);
    sqlite3_bind_int64(st, 4, (sqlite3_int64)done);
    int rc = step_done(s, ST_MEMBERS_DONE, "members progress");
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

int srv_store_member_put(srv_store *s, const char *id, size_t member, const char *doc,
                         size_t len)
{
    size_t packed_len = 0;
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = s->st[ST_MEMBER_PUT];
    void *packed = bind_packed(st, doc, len, &packed_len);
    int put = -1;
    if (packed) {
        bind_str(st, 1, id);
        sqlite3_bind_int64(st, 4, (sqlite3_int64)member);
        put = step_done(s, ST_MEMBER_PUT, "store member");
    } else {
        snprintf(last_error, sizeof last_error, "job store: out of memory compressing a member");
    }
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    free(packed);
    if (put >= 0) s->failing = 0;
    pthread_mutex_unlock(&s->rmu);
    return put >= 0 ? 0 : -1;
}

int srv_store_members(srv_store *s, const char *id,
                      int (*fn)(size_t member, const char *doc, size_t len, void *ud), void *ud)
{
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = s->st[ST_MEMBER_GET];
    bind_str(st, 1, id);
    int rc, ret = 0;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        char err[200], *text = NULL;
        size_t n = 0;
        if (srv_codec_unpack(sqlite3_column_int(st, 1), sqlite3_column_blob(st, 2),
                             (size_t)sqlite3_column_bytes(st, 2), DOC_MAX, &text, &n, err,
                             sizeof err) != 0) {
            snprintf(last_error, sizeof last_error, "job store: member %lld: %s",
                     (long long)sqlite3_column_int64(st, 0), err);
            s->errors++;
            ret = -1;
            break;
        }
        int stop = fn((size_t)sqlite3_column_int64(st, 0), text, n, ud);
        free(text);
        if (stop) {
            ret = 1;
            break;
        }
    }
    if (ret == 0 && rc != SQLITE_DONE) ret = fail_conn(s, s->rdb, "read members");
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    pthread_mutex_unlock(&s->rmu);
    return ret;
}

int srv_store_members_clear(srv_store *s, const char *id)
{
    pthread_mutex_lock(&s->rmu);
    int rc = delete_row(s, ST_MEMBER_DEL, "delete members", id);
    pthread_mutex_unlock(&s->rmu);
    return rc >= 0 ? 0 : -1;
}

int srv_store_requeue(srv_store *s, const char *id, double updated)
{
    pthread_mutex_lock(&s->mu);
    int rc = update_job(s, ST_REQUEUE, "requeue", id, updated, NULL);
    pthread_mutex_unlock(&s->mu);
    return rc >= 0 ? 0 : -1;
}

/* Status change `mark` and the spec's deletion in one transaction.  Returns rows changed by
 * the status change, or -1. */
static int mark_final(srv_store *s, int mark, const char *what, const char *id, double t,
                      const char *message)
{
    pthread_mutex_lock(&s->mu);
    int changed = -1;
    if (begin(s) == 0) {
        changed = update_job(s, mark, what, id, t, message);
        int del = mark == ST_DISMISS ? ST_SPEC_DEL : ST_SPEC_DEL_DONE;
        int ok = changed >= 0 && delete_row(s, del, "delete spec", id) >= 0;
        if (commit(s, ok) != 0) changed = -1;
    }
    if (changed >= 0) s->failing = 0;
    pthread_mutex_unlock(&s->mu);
    return changed;
}

static int delete_result(srv_store *s, const char *id)
{
    pthread_mutex_lock(&s->rmu);
    int rc = delete_row(s, ST_RESULT_DEL, "delete result", id);
    pthread_mutex_unlock(&s->rmu);
    return rc;
}

int srv_store_finish(srv_store *s, const char *id, srv_status status, double finished,
                     const char *message, const char *doc, size_t doc_len, int *gone,
                     unsigned long long *bytes)
{
    *gone = 0;
    size_t packed_len = 0;
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = s->st[ST_RESULT_PUT];
    void *packed = bind_packed(st, doc, doc_len, &packed_len);
    int put = -1;
    if (packed) {
        bind_str(st, 1, id);
        put = step_done(s, ST_RESULT_PUT, "store result");
    } else {
        snprintf(last_error, sizeof last_error, "job store: out of memory compressing the result");
    }
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    free(packed);
    pthread_mutex_unlock(&s->rmu);
    if (put < 0) return -1; /* the job stays unfinished: it runs again after a restart */
    if (bytes) *bytes = packed_len;
    int changed = status == SRV_SUCCESSFUL
                      ? mark_final(s, ST_SUCCEED, "mark successful", id, finished, message)
                      : mark_final(s, ST_FAIL, "mark failed", id, finished, message);
    if (changed < 0) return -1; /* still unfinished in the store: runs again, result replaced */
    if (changed == 0) {         /* dismissed meanwhile */
        delete_result(s, id);
        *gone = 1;
    }
    srv_store_members_clear(s, id); /* a campaign's members are in its result now */
    return 0;
}

int srv_store_fail(srv_store *s, const char *id, double finished, const char *message)
{
    if (mark_final(s, ST_FAIL, "mark failed", id, finished, message) < 0) return -1;
    srv_store_members_clear(s, id);
    return 0;
}

int srv_store_dismiss(srv_store *s, const char *id, double finished, const char *message)
{
    if (mark_final(s, ST_DISMISS, "mark dismissed", id, finished, message) < 0) return -1;
    return delete_result(s, id) < 0 || srv_store_members_clear(s, id) < 0 ? -1 : 0;
}

int srv_store_remove(srv_store *s, const char *id)
{
    if (delete_result(s, id) < 0 || srv_store_members_clear(s, id) < 0)
        return -1; /* first: a crash leaves a job without result */
    pthread_mutex_lock(&s->mu);
    int ok = begin(s) == 0;
    if (ok) {
        ok = delete_row(s, ST_SPEC_DEL, "delete spec", id) >= 0 &&
             delete_row(s, ST_JOB_DEL, "delete job", id) >= 0;
        ok = commit(s, ok) == 0;
    }
    pthread_mutex_unlock(&s->mu);
    return ok ? 0 : -1;
}

void srv_store_compact(srv_store *s)
{
    pthread_mutex_lock(&s->rmu);
    sqlite3_exec(s->rdb, "PRAGMA incremental_vacuum", NULL, NULL, NULL);
    pthread_mutex_unlock(&s->rmu);
    pthread_mutex_lock(&s->mu);
    sqlite3_exec(s->db, "PRAGMA incremental_vacuum", NULL, NULL, NULL);
    pthread_mutex_unlock(&s->mu);
}

/* Read and decompress (codec, data) of `which` for id. */
static int get_doc(srv_store *s, int which, const char *id, char **text, size_t *len)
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
        char err[200];
        size_t n = 0;
        if (srv_codec_unpack(sqlite3_column_int(st, 0), sqlite3_column_blob(st, 1),
                             (size_t)sqlite3_column_bytes(st, 1), DOC_MAX, text, &n, err,
                             sizeof err) == 0) {
            if (len) *len = n;
            ret = 0;
        } else {
            snprintf(last_error, sizeof last_error, "job store: %s", err);
            s->errors++;
        }
    } else if (rc == SQLITE_DONE) {
        snprintf(last_error, sizeof last_error, "job store: no such document");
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
    return get_doc(s, ST_RESULT_GET, id, text, len);
}

int srv_store_spec(srv_store *s, const char *id, char **text, size_t *len)
{
    return get_doc(s, ST_SPEC_GET, id, text, len);
}

int srv_store_load(srv_store *s, int (*fn)(const srv_job_row *row, void *ud), void *ud)
{
    pthread_mutex_lock(&s->mu);
    pthread_mutex_lock(&s->rmu);
    sqlite3_stmt *st = NULL;
    int ret = -1;
    char *attach = sqlite3_mprintf("ATTACH DATABASE %Q AS r", s->paths[2]);
    int attached = attach && sqlite3_exec(s->db, attach, NULL, NULL, NULL) == SQLITE_OK;
    sqlite3_free(attach);
    if (!attached) {
        fail_conn(s, s->db, "attach results");
        goto out;
    }
    if (sqlite3_prepare_v2(s->db,
                           "SELECT id, status, created, started, finished, updated, message, "
                           "progress, name, "
                           "(SELECT length(rr.json) FROM r.results rr WHERE rr.id = jobs.id), "
                           "(SELECT length(sp.data) FROM specs sp WHERE sp.id = jobs.id), "
                           "process, members_done, members_total, "
                           "(SELECT count(*) FROM r.members m WHERE m.id = jobs.id) "
                           "FROM jobs ORDER BY created, rowid",
                           -1, &st, NULL) != SQLITE_OK) {
        fail_conn(s, s->db, "load");
        goto out;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        srv_job_row row;
        const char *status = (const char *)sqlite3_column_text(st, 1);
        row.id = (const char *)sqlite3_column_text(st, 0);
        int sv = status ? srv_status_parse(status, strlen(status)) : -1;
        row.status = sv < 0 ? SRV_FAILED : (srv_status)sv;
        row.created = sqlite3_column_double(st, 2);
        row.started = sqlite3_column_double(st, 3);
        row.finished = sqlite3_column_double(st, 4);
        row.updated = sqlite3_column_double(st, 5);
        row.message = (const char *)sqlite3_column_text(st, 6);
        row.progress = sqlite3_column_double(st, 7);
        row.name = (const char *)sqlite3_column_text(st, 8);
        row.has_result = sqlite3_column_type(st, 9) != SQLITE_NULL;
        row.bytes = (unsigned long long)sqlite3_column_int64(st, 9) +
                    (unsigned long long)sqlite3_column_int64(st, 10);
        const char *proc = (const char *)sqlite3_column_text(st, 11);
        row.campaign = proc && strcmp(proc, "campaign") == 0;
        row.members_done = (size_t)sqlite3_column_int64(st, 12);
        row.members_total = (size_t)sqlite3_column_int64(st, 13);
        row.members_stored = (size_t)sqlite3_column_int64(st, 14);
        if (!row.id) continue;
        if (!row.name) row.name = "";
        if (!row.message) row.message = "";
        if (fn(&row, ud) != 0) break;
    }
    ret = (rc == SQLITE_ROW || rc == SQLITE_DONE) ? 0 : fail_conn(s, s->db, "load");
out:
    sqlite3_finalize(st);
    if (attached) sqlite3_exec(s->db, "DETACH DATABASE r", NULL, NULL, NULL);
    pthread_mutex_unlock(&s->rmu);
    pthread_mutex_unlock(&s->mu);
    return ret;
}
