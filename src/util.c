/* util.c -- errors, memory checks, time, vectors: the small shared things. */
#define _GNU_SOURCE
#include "internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <unistd.h>

static _Thread_local char error_message[1024];

const char *umbra_error(void) { return error_message; }

int umbra_error_set(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(error_message, sizeof error_message, fmt, ap);
    va_end(ap);
    return -1;
}

void umbra_error_prefix(const char *prefix)
{
    char old[sizeof error_message];
    size_t np = strlen(prefix), no = strlen(error_message);
    memcpy(old, error_message, no + 1);
    if (np > 512) np = 512;
    if (no > sizeof error_message - np - 3) no = sizeof error_message - np - 3;
    memcpy(error_message, prefix, np);
    memcpy(error_message + np, ": ", 2);
    memcpy(error_message + np + 2, old, no);
    error_message[np + 2 + no] = '\0';
}

double v3_normalize(double a[3])
{
    double n = sqrt(v3_dot(a, a));
    if (n > 0) { a[0] /= n; a[1] /= n; a[2] /= n; }
    return n;
}

uint64_t umbra_mem_available(void)
{
    FILE *f = fopen("/proc/meminfo", "r");
    char line[256];
    unsigned long long kb = 0;
    if (!f) return 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "MemAvailable: %llu kB", &kb) == 1) break;
    fclose(f);
    return (uint64_t)kb * 1024u;
}

int umbra_mul_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a) return 0;
    *out = a * b;
    return 1;
}

int umbra_check_alloc(uint64_t bytes, const char *what)
{
    uint64_t avail = umbra_mem_available();
    if (bytes > (uint64_t)PTRDIFF_MAX)
        return umbra_error_set("%s would need %.3g GB, more than can be addressed",
                               what, (double)bytes / 1e9);
    /* Leave a tenth of the free memory for everything else. */
    if (avail && bytes > avail - avail / 10)
        return umbra_error_set("%s would need %.3g GB but only %.3g GB of memory is available",
                               what, (double)bytes / 1e9, (double)avail / 1e9);
    return 0;
}

void *umbra_alloc_big(size_t bytes)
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

void *umbra_zalloc_big(size_t bytes)
{
    void *p = umbra_alloc_big(bytes);
    if (p) memset(p, 0, bytes);
    return p;
}

void umbra_find_program(const char *env, const char *name, const char *built, char *out, size_t n)
{
    const char *e = getenv(env);
    if (e && *e) {
        snprintf(out, n, "%s", e);
        return;
    }
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    char *slash = len > 0 ? (exe[len] = '\0', strrchr(exe, '/')) : NULL;
    if (slash) {
        *slash = '\0';
        snprintf(out, n, "%s/%s", exe, name);
        if (access(out, X_OK) == 0) return;
    }
    snprintf(out, n, "%s", built);
}

void *umbra_scratch_get(umbra_scratch *s, int slot, size_t bytes, const char *what)
{
    if (bytes == 0) bytes = 1;
    if (s->cap[slot] >= bytes) return s->p[slot];
    if (umbra_check_alloc(bytes, what)) return NULL;
    free(s->p[slot]);
    s->cap[slot] = 0;
    if (!(s->p[slot] = umbra_alloc_big(bytes))) {
        umbra_error_set("out of memory for %s", what);
        return NULL;
    }
    s->cap[slot] = bytes;
    return s->p[slot];
}

void umbra_scratch_free(umbra_scratch *s)
{
    for (int i = 0; i < UMBRA_SCRATCH_SLOTS; i++) free(s->p[i]);
    memset(s, 0, sizeof *s);
}

double umbra_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

int umbra_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (int)n;
}

int umbra_host_is_big_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 0;
}

void umbra_swap_bytes(void *data, int64_t n, size_t size)
{
    uint8_t *p = data;
    if (size < 2) return;
    for (int64_t i = 0; i < n; i++, p += size)
        for (size_t a = 0, b = size - 1; a < b; a++, b--) {
            uint8_t t = p[a]; p[a] = p[b]; p[b] = t;
        }
}
