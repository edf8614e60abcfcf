/* How many CPUs this process may use: the default of --workers.
 *
 * The smaller of
 *   - the CPUs of its affinity mask (sched_getaffinity: taskset, a container's cpuset), and
 *   - its CPU bandwidth limit, rounded up: cgroup v2 cpu.max "QUOTA PERIOD" (or "max"), or
 *     cgroup v1 cpu.cfs_quota_us / cpu.cfs_period_us (-1: none) — `docker run --cpus`,
 *     Kubernetes CPU limits, systemd CPUQuota.
 * The limit of a cgroup is the tightest along its path up to the hierarchy's root.  Inside a
 * container the path that /proc/self/cgroup names may not exist under the container's own
 * mount (no cgroup namespace): then the mount's root is the container's cgroup, and is read.
 */
#define _GNU_SOURCE
#include "server.h"

#include <limits.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Reads up to two integers or "max" from a small file: 1 when both are numbers, 0 when the
 * first is "max" (no limit), -1 when the file cannot be read or parsed. */
static int read_quota(const char *path, const char *second_path, long long *quota, long long *period)
{
    char buf[128] = "";
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    if (strncmp(buf, "max", 3) == 0) return 0;
    if (!second_path) {                                   /* v2: "QUOTA PERIOD" */
        if (sscanf(buf, "%lld %lld", quota, period) != 2) return -1;
    } else {                                              /* v1: two files */
        if (sscanf(buf, "%lld", quota) != 1) return -1;
        if (*quota < 0) return 0;                         /* -1: no limit */
        f = fopen(second_path, "r");
        if (!f) return -1;
        int ok = fscanf(f, "%lld", period) == 1;
        fclose(f);
        if (!ok) return -1;
    }
    return (*quota > 0 && *period > 0) ? 1 : -1;
}

/* The tightest limit (CPUs, rounded up) from DIR/PATH up to DIR, or UINT_MAX for none.
 * v1 when V1 (files cpu.cfs_quota_us and cpu.cfs_period_us), else v2 (cpu.max). */
static unsigned limit_along(const char *mnt, const char *cgpath, int v1)
{
    char rel[1024], file[1400], file2[1400];
    unsigned best = UINT_MAX;
    snprintf(rel, sizeof rel, "%s", cgpath);
    for (;;) {
        size_t len = strlen(rel);
        while (len > 0 && rel[len - 1] == '/') rel[--len] = '\0';
        long long q = 0, p = 0;
        int r;
        if (v1) {
            snprintf(file, sizeof file, "%s%s/cpu.cfs_quota_us", mnt, rel);
            snprintf(file2, sizeof file2, "%s%s/cpu.cfs_period_us", mnt, rel);
            r = read_quota(file, file2, &q, &p);
        } else {
            snprintf(file, sizeof file, "%s%s/cpu.max", mnt, rel);
            r = read_quota(file, NULL, &q, &p);
        }
        if (r == 1) {
            long long cpus = (q + p - 1) / p;
            if (cpus < 1) cpus = 1;
            if ((unsigned long long)cpus < best) best = (unsigned)cpus;
        }
        if (len == 0) break;
        char *slash = strrchr(rel, '/');
        if (!slash) break;
        *slash = '\0';
    }
    return best;
}

unsigned srv_cpus_limit(const char *root, unsigned cpus)
{
    char path[1200];
    if (cpus < 1) cpus = 1;
    snprintf(path, sizeof path, "%s/proc/self/cgroup", root);
    FILE *f = fopen(path, "r");
    if (!f) return cpus;
    char line[2048];
    unsigned limit = UINT_MAX;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        /* "ID:CONTROLLERS:PATH"; v2 is "0::PATH" */
        char *c1 = strchr(line, ':');
        char *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (!c2) continue;
        *c1 = *c2 = '\0';
        const char *controllers = c1 + 1, *cgpath = c2 + 1;
        char mnt[1400];
        unsigned l = UINT_MAX;
        if (strcmp(line, "0") == 0 && controllers[0] == '\0') {
            snprintf(mnt, sizeof mnt, "%s/sys/fs/cgroup", root);
            l = limit_along(mnt, cgpath, 0);
        } else {
            /* v1: the line whose controller list holds "cpu" */
            char list[256];
            snprintf(list, sizeof list, ",%s,", controllers);
            if (!strstr(list, ",cpu,")) continue;
            static const char *const mounts[] = {"/sys/fs/cgroup/cpu", "/sys/fs/cgroup/cpu,cpuacct"};
            for (size_t i = 0; i < sizeof mounts / sizeof mounts[0] && l == UINT_MAX; i++) {
                snprintf(mnt, sizeof mnt, "%s%s", root, mounts[i]);
                l = limit_along(mnt, cgpath, 1);
            }
        }
        if (l < limit) limit = l;
    }
    fclose(f);
    return limit < cpus ? limit : cpus;
}

unsigned srv_cpus_usable(void)
{
    unsigned n = 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) n = (unsigned)CPU_COUNT(&set);
    if (n == 0) {                     /* more CPUs than a cpu_set_t holds, or no answer */
        long online = sysconf(_SC_NPROCESSORS_ONLN);
        n = online > 0 ? (unsigned)online : 1;
    }
    return srv_cpus_limit("", n);
}
