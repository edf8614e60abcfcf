/* The PNG cache: figures by key (job, name, parameters), least recently used out first,
 * bounded in bytes.  One object of the daemon context, shared by every worker (one mutex). */
#include "server.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct fig {
    char key[160];
    char *png;
    size_t len;
    struct fig *prev, *next;
} fig;

struct srv_figcache {
    pthread_mutex_t mu;
    fig *head, *tail;
    size_t bytes, budget;
};

int srv_figcache_create(size_t budget, srv_figcache **out)
{
    srv_figcache *c = calloc(1, sizeof *c);
    if (!c) return -1;
    pthread_mutex_init(&c->mu, NULL);
    c->budget = budget;
    *out = c;
    return 0;
}

static void unlink_fig(srv_figcache *c, fig *f)
{
    if (f->prev) f->prev->next = f->next; else c->head = f->next;
    if (f->next) f->next->prev = f->prev; else c->tail = f->prev;
    f->prev = f->next = NULL;
}

static void push_front(srv_figcache *c, fig *f)
{
    f->prev = NULL;
    f->next = c->head;
    if (c->head) c->head->prev = f; else c->tail = f;
    c->head = f;
}

static void drop(srv_figcache *c, fig *f)
{
    unlink_fig(c, f);
    c->bytes -= f->len;
    free(f->png);
    free(f);
}

void srv_figcache_free(srv_figcache **pp)
{
    if (!pp || !*pp) return;
    srv_figcache *c = *pp;
    while (c->head) drop(c, c->head);
    pthread_mutex_destroy(&c->mu);
    free(c);
    *pp = NULL;
}

int srv_figcache_get(srv_figcache *c, const char *key, char **png, size_t *len)
{
    int ret = -1;
    pthread_mutex_lock(&c->mu);
    for (fig *f = c->head; f; f = f->next) {
        if (strcmp(f->key, key) != 0) continue;
        char *copy = malloc(f->len ? f->len : 1);
        if (copy) {
            memcpy(copy, f->png, f->len);
            *png = copy;
            *len = f->len;
            unlink_fig(c, f);
            push_front(c, f);
            ret = 0;
        }
        break;
    }
    pthread_mutex_unlock(&c->mu);
    return ret;
}

void srv_figcache_put(srv_figcache *c, const char *key, const unsigned char *png, size_t len)
{
    if (len > c->budget / 4) return; /* one figure never evicts most of the cache */
    fig *f = calloc(1, sizeof *f);
    if (!f) return;
    f->png = malloc(len ? len : 1);
    if (!f->png) {
        free(f);
        return;
    }
    memcpy(f->png, png, len);
    f->len = len;
    snprintf(f->key, sizeof f->key, "%s", key);
    pthread_mutex_lock(&c->mu);
    for (fig *e = c->head; e; e = e->next) {
        if (strcmp(e->key, key) == 0) { /* a twin rendered meanwhile */
            pthread_mutex_unlock(&c->mu);
            free(f->png);
            free(f);
            return;
        }
    }
    push_front(c, f);
    c->bytes += len;
    while (c->bytes > c->budget && c->tail) drop(c, c->tail);
    pthread_mutex_unlock(&c->mu);
}

void srv_figcache_forget(srv_figcache *c, const char *job_id)
{
    size_t n = strlen(job_id);
    pthread_mutex_lock(&c->mu);
    for (fig *f = c->head, *nx; f; f = nx) {
        nx = f->next;
        if (strncmp(f->key, job_id, n) == 0 && f->key[n] == '/') drop(c, f);
    }
    pthread_mutex_unlock(&c->mu);
}
