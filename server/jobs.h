/* The job index of the schedule (jobs.c): internal to server/, used by schedule.c only.
 * Every job the daemon knows has a record; the index finds it by ID, keeps the creation order
 * (listings), the FIFO of queued flights, the finished jobs in the order they finished (the
 * retention policy removes from the oldest end) and the counts by status.  Not thread-safe:
 * the schedule's mutex guards it. */
#ifndef FLEXASCENT_SERVER_JOBS_H
#define FLEXASCENT_SERVER_JOBS_H

#include "server.h"

typedef struct srv_jobrec {
    srv_job_info info;
    atomic_int cancel;          /* read by the engine every step */
    int cancel_why;             /* SRV_WHY_* */
    void *waiter;               /* sync execution: the suspended request */
    struct srv_jobrec *qnext, *qprev;  /* queued flights */
    int queued;
    struct srv_jobrec *fnext, *fprev;  /* finished jobs, oldest first */
    int in_finished;
    struct srv_jobrec *hnext;          /* index bucket */
    double store_progress_at;
    double run_started;         /* srv_mono() when it started flying */
    int flying;                 /* a worker holds it (retention must not free it) */
    unsigned long long bytes;   /* stored spec and result */
} srv_jobrec;

typedef struct {
    srv_jobrec **all;            /* creation order */
    size_t n_all, cap_all;
    srv_jobrec **buckets;        /* hash index by id */
    size_t n_buckets;
    srv_jobrec *head, *tail;     /* queued flights */
    size_t n_queued;
    srv_jobrec *fin_head, *fin_tail; /* finished jobs, oldest first */
    size_t n_finished;
    unsigned long long fin_bytes, stored_bytes;
    size_t by_status[SRV_NSTATUS];
    size_t removed;              /* by the retention policy */
} srv_jobs;

/* A new record (accepted, "queued"); NULL on no memory.  free() it when not added. */
srv_jobrec *srv_jobs_record(const char *id, double created);
/* Add to the index (0), -1 on no memory; remove from it (the record stays the caller's). */
int srv_jobs_add(srv_jobs *x, srv_jobrec *j);
void srv_jobs_del(srv_jobs *x, srv_jobrec *j);
srv_jobrec *srv_jobs_find(srv_jobs *x, const char *id);
/* The FIFO of queued flights. */
void srv_jobs_enqueue(srv_jobs *x, srv_jobrec *j);
void srv_jobs_dequeue(srv_jobs *x, srv_jobrec *j);
/* Status change: a final state makes j the newest finished job. */
void srv_jobs_set_status(srv_jobs *x, srv_jobrec *j, srv_status s);
void srv_jobs_finished(srv_jobs *x, srv_jobrec *j);
void srv_jobs_set_bytes(srv_jobs *x, srv_jobrec *j, unsigned long long bytes);
/* Unlink from the index the finished jobs the retention policy of cfg removes at time now
 * (oldest finished first; never a queued or running job, nor one a worker holds); returns them
 * chained through hnext, for the caller to remove from the store and free. */
srv_jobrec *srv_jobs_victims(srv_jobs *x, const srv_config *cfg, double now);
/* Fill the index from the store (at start, before any thread): finished jobs as they are,
 * accepted and running ones queued again (running ones marked accepted in the store). */
int srv_jobs_restore(srv_jobs *x, srv_store *store, size_t *requeued);
void srv_jobs_free(srv_jobs *x); /* frees every record */

#endif
