/* internal.h -- declarations shared by libumbra's modules, not public. */
#ifndef UMBRA_INTERNAL_H
#define UMBRA_INTERNAL_H

#include "umbra.h"
#include <stdio.h>

#define UMBRA_PI 3.14159265358979323846

/* Put "prefix: " in front of the current error message. */
void umbra_error_prefix(const char *prefix);

/* ---- small vector helpers ---- */
static inline double v3_dot(const double a[3], const double b[3])
{ return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
static inline void v3_cross(const double a[3], const double b[3], double o[3])
{ double t[3] = { a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0] };
  o[0] = t[0]; o[1] = t[1]; o[2] = t[2]; }
double v3_normalize(double a[3]);       /* returns the old length */

/* ---- memory ---- */
/* Bytes of memory this process may still allocate, or 0 if unknown: the
 * least of MemAvailable, the room under ulimit -v and -d, and the room
 * under the cgroup memory limits (v1 and v2) above this process. */
uint64_t umbra_mem_available(void);
/* The room under the cgroup memory limits of the cgroups listed in
 * self_cgroup (a /proc/PID/cgroup file) with the cgroup file systems
 * mounted under root (/sys/fs/cgroup); UINT64_MAX if none limits it. */
uint64_t umbra_cgroup_headroom(const char *self_cgroup, const char *root);
/* Fails with a message naming 'what' if bytes cannot sensibly be allocated. */
int umbra_check_alloc(uint64_t bytes, const char *what);
/* a*b with overflow check; returns 0 on overflow. */
int umbra_mul_u64(uint64_t a, uint64_t b, uint64_t *out);

/* ---- time ---- */
double umbra_now_ms(void);

/* ---- thread pool ---- */
typedef struct umbra_pool umbra_pool;
umbra_pool *umbra_pool_new(int threads);
void umbra_pool_free(umbra_pool *p);
int umbra_pool_threads(const umbra_pool *p);
/* Run fn(ctx, task, worker) for task = 0..ntasks-1 on all workers (the
 * caller is worker 0); returns when all are done. Tasks are taken in order
 * from a shared counter, so which worker runs a task varies, and results
 * must not depend on it. */
void umbra_pool_run(umbra_pool *p, int64_t ntasks,
                    void (*fn)(void *ctx, int64_t task, int worker), void *ctx);

/* 1 in a build with AddressSanitizer or ThreadSanitizer (gcc or clang),
 * whose runtimes reserve terabytes of address space: no address-space
 * limits then (see the DICOM reader). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UMBRA_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UMBRA_UNDER_SANITIZER 1
#endif
#endif
#ifndef UMBRA_UNDER_SANITIZER
#define UMBRA_UNDER_SANITIZER 0
#endif

/* ---- big buffers (util.c) ---- */
/* malloc for buffers of megabytes (light grids, the slicer's arrays): 2 MiB
 * aligned and marked for transparent huge pages, so that first touching
 * them costs one page fault per 2 MiB instead of per 4 kB (Debian's default
 * THP mode is "madvise"; this is where page faults were a fifth of a light
 * grid's time). Release with free(). */
void *umbra_alloc_big(size_t bytes);   /* smaller ones: 64-byte aligned */
/* umbra_alloc_big, zeroed (calloc's promise): the volumes' voxels and the
 * images' pixels. A volume read into calloc'd 4 kB pages cost a one-shot
 * `umbra render` of B1's 16 MiB volume a third of its time in page faults
 * (0.23-0.26 -> 0.16-0.19 s wall). */
void *umbra_zalloc_big(size_t bytes);

/* ---- umbra's helper programs (util.c) ---- */
/* Where helper program `name` is (the DICOM reader, the viewer: see
 * src/io/dicom_wire.h, tools/view.h): $env if set, else `name` beside the
 * running program, else `built` (the path the build gave it). */
void umbra_find_program(const char *env, const char *name, const char *built, char *out, size_t n);

/* ---- scratch buffers kept between frames (util.c) ---- */
/* A renderer keeps its per-frame work arrays (tens of megabytes for the
 * slicer) from one frame to the next: fresh pages cost a page fault each,
 * which was a tenth of a half-angle frame. Slots are the caller's; a slot
 * grows when asked for more and keeps its (stale) contents otherwise. */
enum { UMBRA_SCRATCH_SLOTS = 24 };
typedef struct { void *p[UMBRA_SCRATCH_SLOTS]; size_t cap[UMBRA_SCRATCH_SLOTS]; } umbra_scratch;
/* At least bytes (> 0) in slot; NULL (with the error set) if out of memory. */
void *umbra_scratch_get(umbra_scratch *s, int slot, size_t bytes, const char *what);
void umbra_scratch_free(umbra_scratch *s);

/* ---- files ---- */
/* Read a whole file into a malloc'd buffer (plus a NUL byte). limit: refuse
 * files larger than this (0 = no limit beyond memory). */
int umbra_read_file(const char *path, uint64_t limit, char **data, size_t *len);
/* Write path whole or not at all: open writes target.tmp-PID-XXXXXX beside
 * the target (path, or where its symlinks lead), commit renames it over
 * the target. Only a regular file or a new name is written: a folder,
 * FIFO, socket or device is refused with a message. */
typedef struct { FILE *f; char *tmp; char *path; char *target; } umbra_atomic_file;
int umbra_atomic_open(umbra_atomic_file *af, const char *path);
int umbra_atomic_commit(umbra_atomic_file *af);   /* closes, renames */
void umbra_atomic_abort(umbra_atomic_file *af);   /* closes, removes tmp */
/* Remove every temporary file still open (for signal handlers). */
void umbra_atomic_cleanup_all(void);

/* ---- volume access for the renderers (volume.c) ---- */
/* Value of the flat voxel index converted to float. */
typedef float (*umbra_fetch_fn)(const void *data, int64_t index);
umbra_fetch_fn umbra_fetch_for(umbra_type type);
/* umbra_volume_stats on at most `threads` threads (0 = one per core). */
int umbra_volume_stats_threads(umbra_volume *vol, int threads);

/* Byte-swap n values of the given size in place. */
void umbra_swap_bytes(void *data, int64_t n, size_t size);
int umbra_host_is_big_endian(void);

/* ---- 3D Slicer transfer functions (tf_slicer.c, tf_slicer_presets.c) ---- */
/* A TF from Slicer's scalarOpacity, gradientOpacity (may be NULL) and
 * colorTransfer strings; 'what' names them in messages. */
umbra_tf *umbra_tf_slicer_strings(const char *scalar_opacity, const char *gradient_opacity,
                                  const char *color_transfer, const char *what);
/* The VolumeProperty of an XML text called name= name (NULL: the first). */
umbra_tf *umbra_tf_parse_slicer_xml(const char *text, size_t len, const char *what, const char *name);
/* For umbra_tf_load: 1 for .vp, .xml, .mrml and "file.xml#Name" paths. */
int umbra_tf_is_slicer_path(const char *path);
umbra_tf *umbra_tf_load_slicer(const char *path);
/* Slicer's presets (by umbra name, alias or Slicer name; NULL if none) and
 * their names and descriptions (NULL past the end). */
umbra_tf *umbra_tf_slicer_preset(const char *name);
const char *umbra_tf_slicer_preset_name(int i);
const char *umbra_tf_slicer_preset_description(int i);

#endif
