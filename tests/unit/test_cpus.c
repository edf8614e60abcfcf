/* srv_cpus_limit / srv_cpus_usable (server/cpus.c), the default of --workers: cgroup v2
 * cpu.max and v1 CFS quotas read from fixture trees written here (quota, "max", a parent's
 * tighter limit, rounding up, a container whose /proc/self/cgroup path is not under its own
 * mount, unreadable files), and the real affinity mask narrowed with sched_setaffinity. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "server/server.h"

static char root[256];

/* Writes TEXT to ROOT/REL, creating the directories on the way. */
static void put(const char *rel, const char *text)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    for (char *p = path + strlen(root) + 1; *p; p++) {
        if (*p != '/') continue;
        *p = '\0';
        if (mkdir(path, 0755) != 0 && errno != EEXIST) fail_msg("mkdir %s: %s", path, strerror(errno));
        *p = '/';
    }
    FILE *f = fopen(path, "w");
    if (!f) fail_msg("cannot write %s", path);
    fputs(text, f);
    fclose(f);
}

static int setup(void **state)
{
    (void)state;
    snprintf(root, sizeof root, "/tmp/fa-cpus.XXXXXX");
    return mkdtemp(root) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    return system(cmd) == 0 ? 0 : -1;
}

static void test_v2_quota(void **state)
{
    (void)state;
    put("proc/self/cgroup", "0::/system.slice/app.service\n");
    put("sys/fs/cgroup/system.slice/app.service/cpu.max", "200000 100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 2);       /* 2 CPUs of bandwidth */
    assert_int_equal(srv_cpus_limit(root, 1), 1);       /* affinity is tighter */
    /* 1.5 CPUs: rounded up, a worker may use the half */
    put("sys/fs/cgroup/system.slice/app.service/cpu.max", "150000 100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 2);
    /* a tenth of a CPU still gets one worker */
    put("sys/fs/cgroup/system.slice/app.service/cpu.max", "10000 100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 1);
    /* "max": no limit of its own; the parent's 3 CPUs count */
    put("sys/fs/cgroup/system.slice/app.service/cpu.max", "max 100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 8);
    put("sys/fs/cgroup/system.slice/cpu.max", "300000 100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 3);
    /* a tighter child under a looser parent */
    put("sys/fs/cgroup/system.slice/app.service/cpu.max", "100000 50000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 2);
}

static void test_v2_container_root(void **state)
{
    (void)state;
    /* docker without a cgroup namespace: the host path is not under the container's mount,
     * whose root is the container's cgroup */
    put("proc/self/cgroup", "0::/docker/0123abcd\n");
    put("sys/fs/cgroup/cpu.max", "400000 100000\n");
    assert_int_equal(srv_cpus_limit(root, 16), 4);
}

static void test_v1_quota(void **state)
{
    (void)state;
    put("proc/self/cgroup", "12:pids:/x\n4:cpu,cpuacct:/kubepods/pod1\n1:name=systemd:/x\n");
    put("sys/fs/cgroup/cpu,cpuacct/kubepods/pod1/cpu.cfs_quota_us", "250000\n");
    put("sys/fs/cgroup/cpu,cpuacct/kubepods/pod1/cpu.cfs_period_us", "100000\n");
    assert_int_equal(srv_cpus_limit(root, 8), 3);        /* 2.5 rounded up */
    put("sys/fs/cgroup/cpu,cpuacct/kubepods/pod1/cpu.cfs_quota_us", "-1\n");
    assert_int_equal(srv_cpus_limit(root, 8), 8);        /* -1: unlimited */
    /* the separate "cpu" mount is found too */
    put("proc/self/cgroup", "3:cpuset:/\n2:cpuacct:/\n1:cpu:/batch\n0::/\n");
    put("sys/fs/cgroup/cpu/batch/cpu.cfs_quota_us", "100000\n");
    put("sys/fs/cgroup/cpu/batch/cpu.cfs_period_us", "100000\n");
    assert_int_equal(srv_cpus_limit(root, 2), 1);
    /* "cpuacct" alone is not the cpu controller */
    put("proc/self/cgroup", "2:cpuacct:/batch\n");
    assert_int_equal(srv_cpus_limit(root, 2), 2);
}

static void test_unreadable_means_no_limit(void **state)
{
    (void)state;
    /* no /proc/self/cgroup at all */
    assert_int_equal(srv_cpus_limit(root, 6), 6);
    /* garbage and a zero period are ignored, not trusted */
    put("proc/self/cgroup", "0::/a\nnot a cgroup line\n");
    put("sys/fs/cgroup/a/cpu.max", "lots\n");
    assert_int_equal(srv_cpus_limit(root, 6), 6);
    put("sys/fs/cgroup/a/cpu.max", "100000 0\n");
    assert_int_equal(srv_cpus_limit(root, 6), 6);
    /* never 0 */
    assert_int_equal(srv_cpus_limit(root, 0), 1);
}

/* The real process: narrowed to one CPU of its mask (as `taskset -c N` does), it may use 1. */
static void test_affinity(void **state)
{
    (void)state;
    cpu_set_t old, one;
    assert_int_equal(sched_getaffinity(0, sizeof old, &old), 0);
    unsigned before = srv_cpus_usable();
    assert_true(before >= 1);
    assert_true(before <= (unsigned)CPU_COUNT(&old));
    int first = -1;
    for (int i = 0; i < CPU_SETSIZE && first < 0; i++)
        if (CPU_ISSET(i, &old)) first = i;
    CPU_ZERO(&one);
    CPU_SET(first, &one);
    assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
    unsigned narrowed = srv_cpus_usable();
    assert_int_equal(sched_setaffinity(0, sizeof old, &old), 0);
    assert_int_equal(narrowed, 1);
    assert_int_equal(srv_cpus_usable(), before);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_v2_quota, setup, teardown),
        cmocka_unit_test_setup_teardown(test_v2_container_root, setup, teardown),
        cmocka_unit_test_setup_teardown(test_v1_quota, setup, teardown),
        cmocka_unit_test_setup_teardown(test_unreadable_means_no_limit, setup, teardown),
        cmocka_unit_test(test_affinity),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
