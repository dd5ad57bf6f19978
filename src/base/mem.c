/* mem.c -- how much memory this process may still take, allocation checks
 * against it, big aligned buffers, and scratch buffers kept between frames. */
#define _GNU_SOURCE
#include "mem.h"
#include "umbra.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

/* ---- how much memory this process may still take ----
 * The least of the machine's MemAvailable, the headroom under ulimit -v
 * and ulimit -d (RLIMIT_AS, RLIMIT_DATA: the limit less what is mapped
 * already), and the headroom under every cgroup memory limit above this
 * process (v2 memory.max, v1 memory.limit_in_bytes, less the usage, plus
 * the inactive page cache the kernel would reclaim first). */

/* The number a "Key: N kB" line of a /proc file gives in bytes, or -1. */
static long long proc_kb_bytes(const char *file, const char *key)
{
    FILE *f = fopen(file, "r");
    char line[256];
    size_t nk = strlen(key);
    long long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, nk) && line[nk] == ':') {
            char *end;
            errno = 0;
            long long v = strtoll(line + nk + 1, &end, 10);
            if (end != line + nk + 1 && errno == 0 && v >= 0 && v < LLONG_MAX / 1024) kb = v;
            break;
        }
    if (f) fclose(f);
    return kb < 0 ? -1 : kb * 1024;
}

/* Bytes left under a resource limit, UINT64_MAX if there is none. */
static uint64_t rlimit_headroom(int resource, const char *status_key)
{
    struct rlimit rl;
    if (getrlimit(resource, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return UINT64_MAX;
    long long used = proc_kb_bytes("/proc/self/status", status_key);
    uint64_t u = used > 0 ? (uint64_t)used : 0;
    return (uint64_t)rl.rlim_cur > u ? (uint64_t)rl.rlim_cur - u : 0;
}

/* The unsigned number that file starts with; 0 if it holds none ("max"). */
static int read_u64(const char *path, uint64_t *out)
{
    FILE *f = fopen(path, "r");
    unsigned long long v;
    int ok = f && fscanf(f, "%llu", &v) == 1;
    if (f) fclose(f);
    if (ok) *out = v;
    return ok;
}

/* The value of line "key N" of a memory.stat file, 0 if none. */
static uint64_t stat_value(const char *dir, const char *key)
{
    char path[PATH_MAX + 16], line[256];
    snprintf(path, sizeof path, "%s/memory.stat", dir);
    FILE *f = fopen(path, "r");
    size_t nk = strlen(key);
    unsigned long long v = 0;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, nk) && line[nk] == ' ') {
            if (sscanf(line + nk + 1, "%llu", &v) != 1) v = 0;
            break;
        }
    if (f) fclose(f);
    return v;
}

/* Headroom under the limits of cgroup dir and each of its parents up to
 * top (v2: memory.max, memory.current; v1: memory.limit_in_bytes,
 * memory.usage_in_bytes). */
static uint64_t cgroup_dir_headroom(char *dir, size_t top, int v2)
{
    uint64_t best = UINT64_MAX;
    for (;;) {
        char path[PATH_MAX + 32];
        uint64_t limit, used;
        snprintf(path, sizeof path, "%s/%s", dir, v2 ? "memory.max" : "memory.limit_in_bytes");
        int have = read_u64(path, &limit);
        snprintf(path, sizeof path, "%s/%s", dir, v2 ? "memory.current" : "memory.usage_in_bytes");
        if (have && read_u64(path, &used)) {
            uint64_t reclaimable = stat_value(dir, v2 ? "inactive_file" : "total_inactive_file");
            uint64_t room = limit > used ? limit - used : 0;
            room = room > UINT64_MAX - reclaimable ? UINT64_MAX : room + reclaimable;
            if (room > limit) room = limit;
            if (room < best) best = room;
        }
        char *slash = strrchr(dir, '/');
        if (!slash || (size_t)(slash - dir) < top) break;
        *slash = '\0';
    }
    return best;
}

uint64_t um_cgroup_headroom(const char *self_cgroup, const char *root)
{
    FILE *f = fopen(self_cgroup, "r");
    char line[PATH_MAX + 256];
    uint64_t best = UINT64_MAX;
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        char *c1 = strchr(line, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (!c2 || c2[1] != '/') continue;
        *c1 = *c2 = '\0';
        const char *controllers = c1 + 1, *cg = c2 + 1;
        int v2 = !strcmp(line, "0") && !*controllers, v1 = 0;
        for (const char *p = controllers; !v2 && *p; p += strcspn(p, ","), p += *p == ',')
            if (!strncmp(p, "memory", 6) && (p[6] == ',' || p[6] == '\0')) v1 = 1;
        if (!v1 && !v2) continue;
        char base[PATH_MAX], dir[PATH_MAX];
        snprintf(base, sizeof base, "%s%s", root, v2 ? "" : "/memory");
        /* Inside a container the listed path may be the host's: then the
         * mount's own top is this process's cgroup. */
        int n = snprintf(dir, sizeof dir, "%s%s", base, strcmp(cg, "/") ? cg : "");
        if (n < 0 || (size_t)n >= sizeof dir || strstr(cg, "/..") || access(dir, F_OK) != 0)
            snprintf(dir, sizeof dir, "%s", base);
        uint64_t room = cgroup_dir_headroom(dir, strlen(base), v2);
        if (room < best) best = room;
    }
    if (f) fclose(f);
    return best;
}

/* Bytes this process may still allocate, 0 if unknown; *why names the
 * limit that bounds it. */
static uint64_t mem_available_why(const char **why)
{
    long long avail = proc_kb_bytes("/proc/meminfo", "MemAvailable");
    uint64_t best = avail >= 0 ? (uint64_t)avail : UINT64_MAX;
    *why = "MemAvailable";
    struct { uint64_t room; const char *name; } limits[] = {
        {rlimit_headroom(RLIMIT_AS, "VmSize"), "ulimit -v"},
        {rlimit_headroom(RLIMIT_DATA, "VmData"), "ulimit -d"},
        {um_cgroup_headroom("/proc/self/cgroup", "/sys/fs/cgroup"), "the cgroup's memory limit"},
    };
    for (size_t i = 0; i < sizeof limits / sizeof limits[0]; i++)
        if (limits[i].room < best) { best = limits[i].room; *why = limits[i].name; }
    if (best == UINT64_MAX) return 0;
    return best ? best : 1;      /* known, and nothing left: not "unknown" */
}

uint64_t um_mem_available(void)
{
    const char *why;
    return mem_available_why(&why);
}

int um_mul_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a) return 0;
    *out = a * b;
    return 1;
}

int um_check_alloc(uint64_t bytes, const char *what)
{
    const char *why;
    uint64_t avail = mem_available_why(&why);
    if (bytes > (uint64_t)PTRDIFF_MAX)
        return umbra_error_set("%s would need %.3g GB, more than can be addressed",
                               what, (double)bytes / 1e9);
    /* Leave a tenth of the free memory for everything else. */
    if (avail && bytes > avail - avail / 10)
        return umbra_error_set("%s would need %.3g GB but only %.3g GB of memory is available (%s)",
                               what, (double)bytes / 1e9, (double)avail / 1e9, why);
    return 0;
}

void *um_alloc_big(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
    void *p = NULL;
    if (bytes < huge) return posix_memalign(&p, 64, bytes ? bytes : 1) == 0 ? p : NULL;   /* cache lines */
    if (bytes > SIZE_MAX - huge) return NULL;
    size_t rounded = (bytes + huge - 1) & ~(huge - 1);
    if (posix_memalign(&p, huge, rounded) != 0) return NULL;
#ifdef MADV_HUGEPAGE
    madvise(p, rounded, MADV_HUGEPAGE);     /* advice only: failure is harmless */
#endif
    return p;
}

void *um_zalloc_big(size_t bytes)
{
    void *p = um_alloc_big(bytes);
    if (p) memset(p, 0, bytes);
    return p;
}

void *um_scratch_get(um_scratch *s, int slot, size_t bytes, const char *what)
{
    if (bytes == 0) bytes = 1;
    if (s->cap[slot] >= bytes) return s->p[slot];
    if (um_check_alloc(bytes, what)) return NULL;
    free(s->p[slot]);
    s->cap[slot] = 0;
    if (!(s->p[slot] = um_alloc_big(bytes))) {
        umbra_error_set("out of memory for %s", what);
        return NULL;
    }
    s->cap[slot] = bytes;
    return s->p[slot];
}

void um_scratch_free(um_scratch *s)
{
    for (int i = 0; i < UM_SCRATCH_SLOTS; i++) free(s->p[i]);
    memset(s, 0, sizeof *s);
}
