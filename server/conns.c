/* Slow clients: the deadline for a whole request.
 *
 * libmicrohttpd's --timeout counts inactivity only, so a client that sends one header byte
 * every few seconds holds its connection for ever.  Every connection is registered here when
 * MHD accepts it, with a deadline request_timeout seconds away; the deadline is lifted when its
 * request has arrived whole (the handler runs) and set again when the answer has been sent
 * (keep-alive: the next request gets the same time).  A reaper thread shuts down the socket of
 * a connection past its deadline; MHD then sees the end of the stream and closes it.
 *
 * The registry's mutex is held while shutting a socket down, and MHD tells us a connection is
 * closed (srv_conns_closed) before it closes the socket, so a file descriptor is never touched
 * after its connection ended.
 */
#include "server.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

/* How often the reaper looks (the deadline holds to within this). */
#define REAP_PERIOD_MS 250

typedef struct entry {
    int fd;
    double deadline;          /* srv_mono(); 0: exempt (the request is complete) */
    struct entry *prev, *next;
} entry;

struct srv_conns {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    entry *head;
    unsigned timeout;
    int stopping;
    pthread_t reaper;
    int started;
};

static void *reaper_main(void *arg)
{
    srv_conns *c = arg;
    pthread_mutex_lock(&c->mu);
    while (!c->stopping) {
        struct timespec ts;
        srv_deadline(&ts, REAP_PERIOD_MS * 1e-3);
        pthread_cond_timedwait(&c->cv, &c->mu, &ts);
        double now = srv_mono();
        size_t n = 0;
        for (entry *e = c->head; e; e = e->next) {
            if (e->deadline > 0 && now > e->deadline) {
                shutdown(e->fd, SHUT_RDWR);
                e->deadline = 0;
                srv_metrics_slow_client();
                n++;
            }
        }
        if (n)
            srv_log("closed %zu connection%s that sent no whole request within %u s "
                    "(--request-timeout)", n, n == 1 ? "" : "s", c->timeout);
    }
    pthread_mutex_unlock(&c->mu);
    return NULL;
}

int srv_conns_create(unsigned request_timeout, srv_conns **out)
{
    *out = NULL;
    srv_conns *c = calloc(1, sizeof *c);
    if (!c) return -1;
    pthread_mutex_init(&c->mu, NULL);
    pthread_cond_init(&c->cv, NULL);
    c->timeout = request_timeout;
    if (request_timeout && pthread_create(&c->reaper, NULL, reaper_main, c) != 0) {
        srv_conns_free(&c);
        return -1;
    }
    c->started = request_timeout != 0;
    *out = c;
    return 0;
}

void srv_conns_free(srv_conns **pp)
{
    if (!pp || !*pp) return;
    srv_conns *c = *pp;
    pthread_mutex_lock(&c->mu);
    c->stopping = 1;
    pthread_cond_signal(&c->cv);
    pthread_mutex_unlock(&c->mu);
    if (c->started) pthread_join(c->reaper, NULL);
    while (c->head) {
        entry *e = c->head;
        c->head = e->next;
        free(e);
    }
    pthread_cond_destroy(&c->cv);
    pthread_mutex_destroy(&c->mu);
    free(c);
    *pp = NULL;
}

void srv_conns_opened(srv_conns *c, int fd, void **slot)
{
    *slot = NULL;
    if (!c || !c->timeout) return;
    entry *e = calloc(1, sizeof *e);
    if (!e) return; /* no memory: this connection goes without a deadline */
    e->fd = fd;
    e->deadline = srv_mono() + c->timeout;
    pthread_mutex_lock(&c->mu);
    e->next = c->head;
    if (c->head) c->head->prev = e;
    c->head = e;
    pthread_mutex_unlock(&c->mu);
    *slot = e;
}

void srv_conns_closed(srv_conns *c, void **slot)
{
    entry *e = *slot;
    if (!c || !e) return;
    pthread_mutex_lock(&c->mu);
    if (e->prev) e->prev->next = e->next; else c->head = e->next;
    if (e->next) e->next->prev = e->prev;
    pthread_mutex_unlock(&c->mu);
    free(e);
    *slot = NULL;
}

static void set_deadline(srv_conns *c, void *slot, double deadline)
{
    entry *e = slot;
    if (!c || !e) return;
    pthread_mutex_lock(&c->mu);
    e->deadline = deadline;
    pthread_mutex_unlock(&c->mu);
}

void srv_conns_received(srv_conns *c, void *slot) { set_deadline(c, slot, 0); }

void srv_conns_answered(srv_conns *c, void *slot)
{
    if (c) set_deadline(c, slot, srv_mono() + c->timeout);
}
