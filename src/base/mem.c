/* mem.c -- allocation checks against the memory there is, big aligned
 * buffers, and scratch buffers kept between frames. */
#define _GNU_SOURCE
#include "mem.h"
#include "umbra.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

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
