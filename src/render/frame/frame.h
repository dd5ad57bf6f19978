/* frame.h -- the state of one frame that every renderer reads: set up once
 * by umbra_render (render.c), read-only for the renderers but for the
 * per-worker counters. */
#ifndef UMBRA_RENDER_FRAME_H
#define UMBRA_RENDER_FRAME_H

#include "umbra.h"
#include "base/mem.h"
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/classify.h"
#include "render/core/sampler.h"
#include "render/core/shade.h"

struct umbra_light_grid;
struct umbra_macrocells;
struct umbra_simd;

/* A worker's counters, a cache line each: workers add to them after every
 * task, and counters sharing a line made the slicer's two threads no
 * faster than one on sparse volumes (the line bounced on every task). */
typedef struct {
    _Alignas(64) int64_t rays;
    int64_t samples, light_samples;
} umbra_counters;

/* Everything a renderer needs for one frame, set up once by umbra_render. */
typedef struct umbra_frame {
    const umbra_volume *vol;
    const umbra_render_options *opt;
    umbra_camera cam;
    umbra_sampler smp;
    umbra_lut lut;           /* for view-ray spacing dt */
    umbra_shader sh;
    double l[3];             /* light direction (world, unit) */
    double dt;               /* view-ray sample spacing (world) */
    double min_spacing;
    float ert;               /* stop when A >= ert */
    umbra_pool *pool;
    struct umbra_light_grid *grid;   /* lightvolume only */
    const struct umbra_macrocells *mc; /* empty-space skipping */
    umbra_scratch *scratch;  /* the renderer's work arrays, kept between frames */
    /* progress over all tasks of the current phase (render.c) */
    struct { const char *phase; int64_t total; int64_t done; } prog;
    umbra_counters *count;   /* per worker, summed into the stats */
    const struct umbra_simd *simd;   /* the vector kernels, NULL: the scalar code */
} umbra_frame;

/* Report progress of the current phase (only the calling thread, worker
 * 0, reports; others' finished tasks count through the shared counter). */
void umbra_progress(umbra_frame *fr, const char *phase, int64_t done, int64_t total, int worker);

#endif
