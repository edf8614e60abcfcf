/* HTTP load client for bench/server_bench.sh (figures, not assertions).
 *   build/bench/server_bench PORT CLIENTS REQUESTS BODYFILE [IDS_OUT|-] [RATE]
 *   build/bench/server_bench PORT wait N [SECONDS]
 * CLIENTS threads, each on its own keep-alive connection to 127.0.0.1:PORT, send REQUESTS
 * POST /processes/flight/execution with "Prefer: respond-async" and BODYFILE as the body,
 * measuring each request from the first byte sent to the last byte of the reply.  Prints
 * count, status counts, p50/p90/p99/max latency (ms) and requests/s; IDS_OUT (optional)
 * receives the job IDs, one a line.  RATE (requests/s per client, optional): each client
 * paces itself (an open-loop load with a random phase) instead of sending back to back.
 * "wait" polls GET /health every 10 ms on one keep-alive connection until N jobs are finished
 * (successful or failed) and prints the seconds it waited (cheap: no process per poll).
 * Plain sockets: no library between the clock and the
 * wire. */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct {
    int port, requests;
    double period;         /* seconds between requests (0: back to back) */
    unsigned seed;
    const char *req;       /* full request text (headers + body) */
    size_t req_len;
    double *lat;           /* [requests] */
    int n_done, n_201, n_503, n_other, n_err;
    char (*ids)[37];
    pthread_t th;
} client;

static int connect_to(int port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return -1;
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((unsigned short)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

/* Read one HTTP response (Content-Length framed); returns the status or -1. */
static int read_reply(int fd, char *buf, size_t cap, char *id_out)
{
    size_t len = 0;
    long body_len = -1;
    size_t head_len = 0;
    for (;;) {
        if (len == cap - 1) return -1;
        ssize_t n = recv(fd, buf + len, cap - 1 - len, 0);
        if (n <= 0) return -1;
        len += (size_t)n;
        buf[len] = '\0';
        if (!head_len) {
            char *e = strstr(buf, "\r\n\r\n");
            if (!e) continue;
            head_len = (size_t)(e - buf) + 4;
            body_len = 0;
            for (char *p = buf; p + 17 < e; p++)
                if (strncasecmp(p, "\r\nContent-Length:", 17) == 0) {
                    body_len = strtol(p + 17, NULL, 10);
                    break;
                }
        }
        if (head_len && len >= head_len + (size_t)body_len) break;
    }
    int status = atoi(buf + 9);
    char *j = strstr(buf + head_len, "\"jobID\":\"");
    if (j && id_out) {
        memcpy(id_out, j + 9, 36);
        id_out[36] = '\0';
    }
    return status;
}

static void *run_client(void *arg)
{
    client *c = arg;
    int fd = connect_to(c->port);
    char *buf = malloc(1 << 16);
    if (!buf) return NULL;
    double next = now();
    if (c->period > 0) next += c->period * (double)(rand_r(&c->seed) % 1000) / 1000.0;
    for (int i = 0; i < c->requests; i++) {
        if (c->period > 0) {
            double w = next - now();
            if (w > 0) {
                struct timespec ts = {(time_t)w, (long)((w - (double)(time_t)w) * 1e9)};
                nanosleep(&ts, NULL);
            }
            next += c->period;
        }
        if (fd < 0) fd = connect_to(c->port);
        if (fd < 0) { c->n_err++; continue; }
        double t0 = now();
        size_t off = 0;
        while (off < c->req_len) {
            ssize_t n = send(fd, c->req + off, c->req_len - off, MSG_NOSIGNAL);
            if (n <= 0) break;
            off += (size_t)n;
        }
        int st = off == c->req_len ? read_reply(fd, buf, 1 << 16, c->ids[c->n_done]) : -1;
        double dt = now() - t0;
        if (st < 0) {
            c->n_err++;
            close(fd);
            fd = -1;
            continue;
        }
        c->lat[c->n_done++] = dt;
        if (st == 201) c->n_201++;
        else if (st == 503) c->n_503++;
        else c->n_other++;
    }
    if (fd >= 0) close(fd);
    free(buf);
    return NULL;
}

/* Poll /health until jobs.successful + jobs.failed >= n; 0 when reached. */
static int wait_finished(int port, long n, double secs)
{
    static const char req[] = "GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    char *buf = malloc(1 << 16);
    int fd = -1, ret = 1;
    double t0 = now();
    while (buf && now() - t0 < secs) {
        if (fd < 0) fd = connect_to(port);
        if (fd >= 0 && send(fd, req, sizeof req - 1, MSG_NOSIGNAL) == (ssize_t)(sizeof req - 1) &&
            read_reply(fd, buf, 1 << 16, NULL) == 200) {
            const char *sp = strstr(buf, "\"successful\":"), *fp = strstr(buf, "\"failed\":");
            long done = (sp ? strtol(sp + 13, NULL, 10) : 0) + (fp ? strtol(fp + 9, NULL, 10) : 0);
            if (done >= n) { ret = 0; break; }
        } else if (fd >= 0) {
            close(fd);
            fd = -1;
        }
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    if (fd >= 0) close(fd);
    free(buf);
    printf("%.3f\n", now() - t0);
    return ret;
}

int main(int argc, char **argv)
{
    if (argc >= 4 && strcmp(argv[2], "wait") == 0)
        return wait_finished(atoi(argv[1]), atol(argv[3]), argc > 4 ? atof(argv[4]) : 600.0);
    if (argc < 5) {
        fprintf(stderr, "usage: server_bench PORT CLIENTS REQUESTS BODYFILE [IDS_OUT|-] [RATE]\n");
        return 2;
    }
    int port = atoi(argv[1]), nc = atoi(argv[2]), nr = atoi(argv[3]);
    double rate = argc > 6 ? atof(argv[6]) : 0.0;
    if (port <= 0 || nc <= 0 || nr <= 0 || nc > 1000) return 2;
    FILE *f = fopen(argv[4], "rb");
    if (!f) { perror(argv[4]); return 2; }
    fseek(f, 0, SEEK_END);
    long blen = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *body = malloc((size_t)blen + 1);
    if (!body || fread(body, 1, (size_t)blen, f) != (size_t)blen) { fclose(f); return 2; }
    fclose(f);
    size_t cap = (size_t)blen + 512;
    char *req = malloc(cap);
    if (!req) return 2;
    int hl = snprintf(req, cap,
                      "POST /processes/flight/execution HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      "Content-Type: application/json\r\nPrefer: respond-async\r\n"
                      "Content-Length: %ld\r\n\r\n", blen);
    memcpy(req + hl, body, (size_t)blen);
    size_t req_len = (size_t)hl + (size_t)blen;

    client *cs = calloc((size_t)nc, sizeof *cs);
    if (!cs) return 2;
    for (int i = 0; i < nc; i++) {
        cs[i].port = port;
        cs[i].requests = nr;
        cs[i].req = req;
        cs[i].req_len = req_len;
        cs[i].period = rate > 0 ? 1.0 / rate : 0.0;
        cs[i].seed = (unsigned)i * 2654435761u + 1u;
        cs[i].lat = calloc((size_t)nr, sizeof(double));
        cs[i].ids = calloc((size_t)nr, 37);
        if (!cs[i].lat || !cs[i].ids) return 2;
    }
    double t0 = now();
    for (int i = 0; i < nc; i++) pthread_create(&cs[i].th, NULL, run_client, &cs[i]);
    for (int i = 0; i < nc; i++) pthread_join(cs[i].th, NULL);
    double wall = now() - t0;

    size_t total = 0;
    int n201 = 0, n503 = 0, nother = 0, nerr = 0;
    for (int i = 0; i < nc; i++) {
        total += (size_t)cs[i].n_done;
        n201 += cs[i].n_201;
        n503 += cs[i].n_503;
        nother += cs[i].n_other;
        nerr += cs[i].n_err;
    }
    double *all = malloc((total ? total : 1) * sizeof *all);
    if (!all) return 2;
    size_t k = 0;
    FILE *ids = argc > 5 && strcmp(argv[5], "-") != 0 ? fopen(argv[5], "w") : NULL;
    for (int i = 0; i < nc; i++)
        for (int j = 0; j < cs[i].n_done; j++) {
            all[k++] = cs[i].lat[j] * 1e3;
            if (ids && cs[i].ids[j][0]) fprintf(ids, "%s\n", cs[i].ids[j]);
        }
    if (ids) fclose(ids);
    qsort(all, total, sizeof *all, cmp);
#define PCT(p) (total ? all[(size_t)((p) * (double)(total - 1) + 0.5)] : 0.0)
    if (rate > 0) printf("paced %.1f req/s per client: ", rate);
    printf("clients=%d requests=%zu 201=%d 503=%d other=%d errors=%d  latency ms: p50 %.3f  "
           "p90 %.3f  p99 %.3f  max %.3f  (%.0f req/s)\n",
           nc, total, n201, n503, nother, nerr, PCT(0.50), PCT(0.90), PCT(0.99),
           total ? all[total - 1] : 0.0, (double)total / wall);
    for (int i = 0; i < nc; i++) {
        free(cs[i].lat);
        free(cs[i].ids);
    }
    free(cs);
    free(all);
    free(req);
    free(body);
    return nerr ? 1 : 0;
}
