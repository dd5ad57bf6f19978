/* test_cgroup.c -- the memory check's cgroup limits (issue 26, item 8):
 * um_cgroup_headroom over fake cgroup trees, v2 (memory.max less
 * memory.current, plus inactive_file, the least over the cgroup and its
 * parents, "max" meaning none) and v1 (memory.limit_in_bytes less
 * memory.usage_in_bytes, plus total_inactive_file), with the path
 * /proc/self/cgroup names, or the mount's top when that path is not there
 * (a container's own cgroup namespace). Also: um_mem_available is never
 * more than MemAvailable, and a cgroup or ulimit limit below it wins. */
#include "base/mem.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int fails, checks;
static char root[256];

static void check(int cond, const char *what, unsigned long long got)
{
    checks++;
    if (!cond) {
        fails++;
        fprintf(stderr, "FAILED: %s (got %llu)\n", what, got);
    }
}

static void put(const char *text, const char *fmt, ...)
{
    char path[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(path, sizeof path, fmt, ap);
    va_end(ap);
    FILE *f = fopen(path, "w");
    if (!f) { perror(path); exit(1); }
    fputs(text, f);
    fclose(f);
}

static void dir(const char *fmt, const char *a)
{
    char path[1024];
    snprintf(path, sizeof path, fmt, root, a);
    mkdir(path, 0755);
}

static uint64_t headroom(const char *self)
{
    char cg[512], sys[512];
    snprintf(cg, sizeof cg, "%s/self_cgroup", root);
    snprintf(sys, sizeof sys, "%s/sys", root);
    put(self, "%s", cg);
    return um_cgroup_headroom(cg, sys);
}

static void v2(void)
{
    dir("%s/sys%s", "");
    dir("%s/sys%s", "/user");
    dir("%s/sys%s", "/user/job");
    /* The parent limits to 1000 MB with 900 MB used; the job to 500 MB
     * with 100 MB used, 30 MB of it inactive page cache. */
    put("1000000000\n", "%s/sys/user/memory.max", root);
    put("900000000\n", "%s/sys/user/memory.current", root);
    put("anon 1\ninactive_file 0\n", "%s/sys/user/memory.stat", root);
    put("500000000\n", "%s/sys/user/job/memory.max", root);
    put("100000000\n", "%s/sys/user/job/memory.current", root);
    put("anon 70000000\ninactive_anon 5\ninactive_file 30000000\nactive_file 1\n",
        "%s/sys/user/job/memory.stat", root);
    uint64_t h = headroom("0::/user/job\n");
    check(h == 100000000u, "v2: the parent's limit, the least, wins", h);
    put("max\n", "%s/sys/user/memory.max", root);
    h = headroom("0::/user/job\n");
    check(h == 430000000u, "v2: max - current + inactive_file; \"max\" is no limit", h);
    put("max\n", "%s/sys/user/job/memory.max", root);
    h = headroom("0::/user/job\n");
    check(h == UINT64_MAX, "v2: no limit anywhere", h);
    /* A container: the path listed is the host's, the mount's top is ours. */
    put("200000000\n", "%s/sys/memory.max", root);
    put("50000000\n", "%s/sys/memory.current", root);
    h = headroom("0::/host/path/not/here\n");
    check(h == 150000000u, "v2: a path not under the mount reads the mount's top", h);
    h = headroom("0::/\n");
    check(h == 150000000u, "v2: the root path", h);
    put("40000000\n", "%s/sys/memory.max", root);
    h = headroom("0::/\n");
    check(h == 0, "v2: usage above the limit leaves nothing", h);
}

static void v1(void)
{
    dir("%s/sys%s", "");
    dir("%s/sys%s", "/memory");
    dir("%s/sys%s", "/memory/batch");
    dir("%s/sys%s", "/memory/batch/7");
    put("9223372036854771712\n", "%s/sys/memory/memory.limit_in_bytes", root);
    put("5000000000\n", "%s/sys/memory/memory.usage_in_bytes", root);
    put("9223372036854771712\n", "%s/sys/memory/batch/memory.limit_in_bytes", root);
    put("300000000\n", "%s/sys/memory/batch/memory.usage_in_bytes", root);
    put("300000000\n", "%s/sys/memory/batch/7/memory.limit_in_bytes", root);
    put("120000000\n", "%s/sys/memory/batch/7/memory.usage_in_bytes", root);
    put("cache 1\ninactive_file 5\ntotal_inactive_file 20000000\n", "%s/sys/memory/batch/7/memory.stat", root);
    const char *self = "12:pids:/batch/7\n5:cpu,cpuacct:/batch/7\n4:memory:/batch/7\n0::/batch/7\n";
    uint64_t h = headroom(self);
    check(h == 200000000u, "v1: limit - usage + total_inactive_file (v2's line has no files here)", h);
    h = headroom("4:cpuset,memory:/batch/7\n");
    check(h == 200000000u, "v1: memory among several controllers", h);
    h = headroom("4:memory_x:/batch/7\n4:notmemory:/batch/7\n");
    check(h == UINT64_MAX, "v1: only the memory controller counts", h);
    h = headroom("4:memory:/not/here\n");
    check(h > 4000000000000000000u, "v1: a path not under the mount reads its (unlimited) top", h);
}

int main(void)
{
    snprintf(root, sizeof root, "/tmp/umbra-cgroup-XXXXXX");
    if (!mkdtemp(root)) { perror("mkdtemp"); return 1; }
    v2();
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s/sys'", root);
    if (system(cmd) != 0) return 1;
    v1();
    uint64_t mem = um_mem_available();
    FILE *f = fopen("/proc/meminfo", "r");
    char line[256];
    unsigned long long kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "MemAvailable: %llu kB", &kb) == 1) break;
    if (f) fclose(f);
    check(mem > 0 && (!kb || mem <= kb * 1024ull + (64u << 20)), "umbra_mem_available is at most MemAvailable", mem);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    if (system(cmd) != 0) return 1;
    printf("test_cgroup: %d checks, %d failed\n", checks, fails);
    return fails != 0;
}
