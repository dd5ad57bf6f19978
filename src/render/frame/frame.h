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

#include <math.h>
#include <stdatomic.h>

struct um_light_grid;
struct um_macrocells;
struct um_simd;
struct um_label_field;

/* An extra channel (umbra_render_options.channel[1..]): its volume's
 * sampler and its TF's table, for the view-ray spacing as um_frame.lut. */
typedef struct um_channel {
    um_sampler smp;
    um_lut lut;
} um_channel;

/* The colour volumes (umbra_render_options.color): their samplers, the
 * factor from a value to [0,1], and with srgb the decoding table (value
 * in [0,1] times UM_COLOR_TABLE, linear between entries). */
enum { UM_COLOR_TABLE = 1024 };
typedef struct um_color {
    um_sampler smp[3];
    float scale;
    int srgb;
    float decode[UM_COLOR_TABLE + 1];
} um_color;

/* A worker's counters, a cache line each: workers add to them after every
 * task, and counters sharing a line would bounce it between the cores on
 * every task. */
typedef struct {
    _Alignas(64) int64_t rays;
    int64_t samples, light_samples;
} um_counters;

/* Everything a renderer needs for one frame, set up once by umbra_render. */
typedef struct um_frame {
    const umbra_volume *vol;
    const umbra_render_options *opt;
    const umbra_tf *tf;      /* the projections map their value through it */
    um_camera cam;           /* in the volume's own frame; cam.world_right and
                                cam.world_up are the image's axes in the world */
    umbra_space space;       /* the world's anatomical space: vol->space, NONE
                                with index_space (for the orientation marker) */
    um_sampler smp;
    um_lut lut;           /* for view-ray spacing dt */
    um_shader sh;
    double l[3];             /* light direction (world, unit) */
    double dt;               /* view-ray sample spacing (world) */
    double dt_light;         /* the light's sample spacing (world): shadow rays, light-grid marches */
    double min_spacing;
    int nplanes;             /* the kept region (--clip, --crop): m.q <= e, index space */
    double planes[UM_MAX_PLANES][4];
    int light_cut;           /* nplanes and clip_shadows cut: light passes what they remove */
    float ert;               /* stop when A >= ert */
    um_pool *pool;
    struct um_light_grid *grid;   /* lightvolume only */
    const struct um_macrocells *mc; /* empty-space skipping */
    um_scratch *scratch;  /* the renderer's work arrays, kept between frames */
    /* progress over all tasks of the current phase (render.c) */
    struct { const char *phase; int64_t total; int64_t done; } prog;
    atomic_int cancelled;    /* set when the progress callback cancels */
    um_counters *count;   /* per worker, summed into the stats */
    const struct um_simd *simd;   /* the vector kernels, NULL: the scalar code */
    void *projection_cells;  /* MIP/MinIP: each worker's projection_cap cells of a ray */
    int projection_cap;
    /* The label map (umbra_render_options.labels) with its table, NULL
     * without; medium.h adds it to every sample. */
    const struct um_label_field *labels;
    /* A brick render (umbra_render_options.have_brick): the whole volume
     * (vol's header with whole_dims, no data) whose box the rays clip
     * and clamp to, its last index per axis, the brick's offset and the
     * own region, all in whole index coordinates. */
    struct {
        int on;
        const umbra_volume *whole;
        float hi[3], off[3], lo[3], own_hi[3];
        int closed[3];
    } brick;
    /* The channels after the first (which is vol with tf), nchan of them,
     * NULL without; medium.h adds them to every sample as the labels. */
    int nchan;
    const um_channel *chan;
    /* Per macrocell the media that may be visible in it (UM_MEDIUM_ bits,
     * label_field.h), with labels or channels; NULL: the TF alone. */
    const uint8_t *media;
    /* The colour from the data (options color), NULL without. */
    const um_color *color;
} um_frame;

/* Whether index point p lies in what the clipping planes remove (the
 * light passes there without loss when light_cut). In float, summed left
 * to right: the light volume's vector kernels (simd/classify.h,
 * removed_v) decide op for op alike. */
static inline int um_frame_removed(const um_frame *fr, const float p[3])
{
    for (int i = 0; i < fr->nplanes; i++) {
        const double *m = fr->planes[i];
        const float d = (float)m[0] * p[0] + (float)m[1] * p[1] + (float)m[2] * p[2];
        if (d > (float)m[3]) return 1;
    }
    return 0;
}

/* The capping normal of clipping plane i (VTK-style capping: a sample at
 * the cut face a ray enters through is shaded with the plane's normal, not
 * the field's), as the gradient -n of vol's own frame, strong enough for
 * full Phong (hybrid's weight 1). The ray caster and the slicer both ask. */
static inline void um_frame_cap_gradient(const um_frame *fr, const umbra_volume *vol, int i, float g[3])
{
    const double *m = fr->planes[i];
    float len = 0.f;
    for (int a = 0; a < 3; a++) {
        g[a] = (float)(-m[a] / vol->spacing[a]);    /* grad = -n, n the own frame's outward normal */
        len += g[a] * g[a];
    }
    len = sqrtf(len);
    const float mag = fmaxf(fr->sh.gscale > 0.f ? 1.f / fr->sh.gscale : 1.f, 2.f * fr->sh.gmin);
    for (int a = 0; a < 3; a++) g[a] *= mag / len;
}

/* Report progress of the current phase (only the calling thread, worker
 * 0, reports; others' finished tasks count through the shared counter).
 * Returns 1 when the frame is cancelled (by this call's callback or an
 * earlier one): the renderer stops and fails with um_cancel_error(). */
int um_progress(um_frame *fr, const char *phase, int64_t done, int64_t total, int worker);

/* Whether the frame was cancelled: workers check it before each task. */
static inline int um_cancelled(const um_frame *fr)
{
    return atomic_load_explicit(&((um_frame *)fr)->cancelled, memory_order_relaxed);
}

/* Record the cancel's message; returns -1. */
int um_cancel_error(void);

#endif
