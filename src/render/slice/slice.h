/* slice.h -- half-angle slicing (render_slice.c): the rows and batches
 * its scalar loops and its vector kernels (slice_simd.h) share. */
#ifndef UMBRA_RENDER_SLICE_H
#define UMBRA_RENDER_SLICE_H

#include "render/frame/frame.h"
#include "render/simd/table.h"

/* Up to UM_BATCH independent samples for the vector kernels, in plain
 * arrays so that code compiled without vector instructions fills and
 * reads them: the slicer gathers the samples of one slice into batches
 * of the kernels' width. */
enum { UM_BATCH = UM_MAX_LANES };
typedef struct um_batch {
    int n;
    float p[3][UM_BATCH];          /* index-space points inside the volume */
    float value[UM_BATCH];         /* out: the trilinear value */
    float sigma[UM_BATCH], alpha[UM_BATCH];
    float rgb[3][UM_BATCH];        /* out: the TF colour */
    float grad[3][UM_BATCH];       /* out, when shading needs it */
    float T[3][UM_BATCH];          /* in for shading: the light at each sample */
    float out[3][UM_BATCH];        /* out: the shaded colour */
} um_batch;

/* One row of the slicer (of the image or of the light buffer) on one
 * slice: its active rays take their samples there. The rays are parallel,
 * so a ray's sample on a whole segment (one the box does not clip) lies at
 * base + x du (index space), x its pixel or texel in the row. The kernels
 * and render_slice.c's scalar loops do exactly the same arithmetic. */
typedef struct um_slice_row {
    int32_t *x, *kl;          /* active rays and their last slices, compacted in place */
    int32_t n;                /* in: active rays; out: those still active */
    int32_t k;                /* the slice */
    float base[3], du[3];
    float half[3];            /* |half a segment| per axis: the whole-segment test */
    float hi[3];              /* the box, index space: [0, hi] */
    int32_t *clipped;         /* out: active rays whose segment the box clips (the caller's; room for
                               * UM_MAX_LANES more than the row has rays) */
    int32_t nclipped;
    int64_t samples;          /* out: samples taken (not counting the clipped) */
} um_slice_row;

/* An image row, orthographic camera: samples shaded with the light
 * buffer's light (one channel), read at texel coordinates
 * (u0 + x dudx, v0 + x dvdx), and composited. */
typedef struct um_eye_row {
    um_slice_row r;
    float *rgba;              /* the image row */
    float u0, dudx, v0, dvdx;
    const float *L;           /* the light buffer, lw x lh texels */
    int32_t lw, lh;
    int front;                /* composite front to back (else back to front) */
    const um_view *view;
} um_eye_row;

/* The slicer's light below this is treated as gone (0.1%: well under what
 * an 8-bit image shows, like early ray termination for the eye). */
#define UM_LIGHT_GONE 1e-3f

/* A row of the light buffer (one channel): samples dim the light. */
typedef struct um_light_row {
    um_slice_row r;
    float *L;                 /* the row's light */
    int fading;               /* texels whose light is gone leave the list */
} um_light_row;

/* Half-angle slicing (render_slice.c). */
int um_render_slices(um_frame *fr, umbra_image *img, umbra_stats *st);

#endif
