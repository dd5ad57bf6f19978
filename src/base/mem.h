/* mem.h -- allocation: size checks against the memory there is, big
 * aligned buffers, and scratch buffers kept between frames. */
#ifndef UMBRA_BASE_MEM_H
#define UMBRA_BASE_MEM_H

#include <stddef.h>
#include <stdint.h>

/* Bytes of memory this process may still allocate, or 0 if unknown: the
 * least of MemAvailable, the room under ulimit -v and -d, and the room
 * under the cgroup memory limits (v1 and v2) above this process. */
uint64_t um_mem_available(void);
/* The room under the cgroup memory limits of the cgroups listed in
 * self_cgroup (a /proc/PID/cgroup file) with the cgroup file systems
 * mounted under root (/sys/fs/cgroup); UINT64_MAX if none limits it. */
uint64_t um_cgroup_headroom(const char *self_cgroup, const char *root);
/* Fails with a message naming 'what' if bytes cannot sensibly be allocated. */
int um_check_alloc(uint64_t bytes, const char *what);
/* a*b with overflow check; returns 0 on overflow. */
int um_mul_u64(uint64_t a, uint64_t b, uint64_t *out);

/* malloc for buffers of megabytes (light grids, the slicer's arrays): 2 MiB
 * aligned and marked for transparent huge pages, so that first touching
 * them costs one page fault per 2 MiB instead of per 4 kB (Debian's default
 * THP mode is "madvise"). Smaller ones: 64-byte aligned. Release with free(). */
void *um_alloc_big(size_t bytes);
/* um_alloc_big, zeroed (calloc's promise): the volumes' voxels and the
 * images' pixels. */
void *um_zalloc_big(size_t bytes);

/* A renderer keeps its per-frame work arrays (tens of megabytes for the
 * slicer) from one frame to the next, since fresh pages cost a page fault
 * each. Slots are the caller's; a slot grows when asked for more and keeps
 * its (stale) contents otherwise. */
enum { UM_SCRATCH_SLOTS = 24 };
typedef struct { void *p[UM_SCRATCH_SLOTS]; size_t cap[UM_SCRATCH_SLOTS]; } um_scratch;
/* At least bytes (> 0) in slot; NULL (with the error set) if out of memory. */
void *um_scratch_get(um_scratch *s, int slot, size_t bytes, const char *what);
void um_scratch_free(um_scratch *s);

#endif
