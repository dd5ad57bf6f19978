/* slice.h -- half-angle slicing (render_slice.c): the rows and batches
 * its scalar loops and its vector kernels (slice_simd.h) share. */
#ifndef UMBRA_RENDER_SLICE_H
#define UMBRA_RENDER_SLICE_H

#include "render/frame/frame.h"
#include "render/simd/table.h"

#include <math.h>
#include <string.h>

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
    const float *shift;       /* eye rows: ray x's sample lies shift[x] (ray parameter) off the
                               * slice's plane, at base + x du + shift[x] ds; light rows: NULL */
    float ds[3];
    float half[3];            /* |half a segment| per axis: the whole-segment test */
    float hi[3];              /* the box, index space: [0, hi] */
    /* The clipping planes this row honours (eye rows: all; light rows:
     * all with clip_shadows cut, else none): a segment is whole only if
     * it lies on the kept side of each, m.q <= e' with e' = e - |m.half
     * segment|, so a segment a plane cuts goes to the clipped list. */
    int nplanes;
    float plane[UM_MAX_PLANES][4];
    int32_t *clipped;         /* out: active rays whose segment the box clips (the caller's; room for
                               * UM_MAX_LANES more than the row has rays) */
    int32_t nclipped;
    int64_t samples;          /* out: samples taken (not counting the clipped) */
} um_slice_row;

/* The light at an eye sample is the light buffer's (the light that passed
 * the slices above the previous one, stored as optical depth) dimmed over
 * the sample's own light path, from the sample up to the previous slice's
 * top, cut where the light enters the box: own_light_path (index point p)
 * = min(to that top, to the box along the light). The top is `top -
 * (tops . p)` away, the box (exit[a] - p[a]) * inv[a] along axis a. The
 * path's extinction is pre-integrated between the values at its two ends
 * (um_own_sigma), so that where it crosses a surface the light does not
 * depend on where the slice planes cut that surface. */
typedef struct um_own_light {
    float top, tops[3];       /* top: the top of the slice before slice k (per slice) */
    float exit[3], inv[3];    /* per axis: the face the light enters by, 1 / (light step, index/world);
                               * an axis the light runs across: exit 1e30, inv 1 */
    float step[3];            /* the light step, index units per unit of path */
} um_own_light;

static inline float um_own_light_path(const um_own_light *o, float x, float y, float z)
{
    float t = o->top - (o->tops[0] * x + o->tops[1] * y + o->tops[2] * z);
    float e0 = (o->exit[0] - x) * o->inv[0], e1 = (o->exit[1] - y) * o->inv[1], e2 = (o->exit[2] - z) * o->inv[2];
    t = e0 < t ? e0 : t;
    t = e1 < t ? e1 : t;
    t = e2 < t ? e2 : t;
    return t;
}

/* The 1D table's extinction integrated from entry 0 to table position u
 * (cum: its integral at the entries; beyond the table the TF is its end
 * entries'). Written so that the vector kernels repeat it op for op. */
static inline float um_cum_at(const um_lut *lut, const float *cum, float u)
{
    const float top = (float)(lut->n - 1);
    const float uc = u > 0.f ? (u < top ? u : top) : 0.f;
    int i = (int)uc;
    i = i < lut->n - 2 ? i : lut->n - 2;
    const float f = uc - (float)i, s0 = lut->sigma[i], s1 = lut->sigma[i + 1];
    const float beyond = u < 0.f ? lut->sigma[0] : lut->sigma[lut->n - 1];
    return (cum[i] + f * (s0 + 0.5f * f * (s1 - s0))) + (u - uc) * beyond;
}

/* The mean extinction of a light path whose value runs linearly from va to
 * vb: the 1D table's, integrated (pre-integration of the extinction alone;
 * Engel, Kraus and Ertl 2001). Less than an entry apart, the table is
 * linear between them and the mean is its value halfway. */
static inline float um_own_sigma(const um_lut *lut, const float *cum, float va, float vb)
{
    const float ua = (va - lut->lo) * lut->scale, ub = (vb - lut->lo) * lut->scale, du = ub - ua;
    if (du < 1.f && du > -1.f) return um_lut_sigma(lut, 0.5f * (va + vb));
    return (um_cum_at(lut, cum, ub) - um_cum_at(lut, cum, ua)) / du;
}

/* e^-x for the light's own path, in float operations the vector kernels
 * repeat one for one (slice_simd.h's exp_neg_v): 2^-t = 2^-n e^(-f ln 2),
 * n = round(t), |f| <= 1/2, Taylor to degree 6 (relative error ~2e-7).
 * x <= 0 or NaN gives 1; large x 2^-126. */
static inline float um_exp_neg(float x)
{
    float t = x * 1.44269504f;
    t = t > 0.f ? t : 0.f;
    t = t < 126.f ? t : 126.f;
    const float n = floorf(t + 0.5f), h = (t - n) * -0.693147181f;
    float e = 1.f / 720.f;
    e = e * h + 1.f / 120.f;
    e = e * h + 1.f / 24.f;
    e = e * h + 1.f / 6.f;
    e = e * h + 0.5f;
    e = e * h + 1.f;
    e = e * h + 1.f;
    const int32_t bits = (int32_t)(127.f - n) << 23;
    float scale;
    memcpy(&scale, &bits, sizeof scale);
    return e * scale;
}

/* An image row, orthographic camera: samples shaded with the light
 * buffer's light (one channel), read at texel coordinates
 * (u0 + x dudx, v0 + x dvdx), and composited. */
typedef struct um_eye_row {
    um_slice_row r;
    float *rgba;              /* the image row */
    float u0, dudx, v0, dvdx;
    float duds, dvds;         /* texel coordinates per unit of the ray's shift */
    um_own_light own;         /* the sample's own light path */
    const float *cum;         /* the 1D table's integrated extinction (um_own_sigma) */
    const float *tau;         /* the light buffer's optical depths, lw x lh texels */
    const float *entry;       /* and where each texel's light ray enters the box */
    int32_t lw, lh;
    int front;                /* composite front to back (else back to front) */
    const um_view *view;
} um_eye_row;

/* The slicer's light below 0.1% (an optical depth above -ln 0.001) is
 * treated as gone: well under what an 8-bit image shows, like early ray
 * termination for the eye. */
#define UM_LIGHT_GONE_DEPTH 6.9077553f
/* A texel whose light is gone leaves the list with this depth, not the
 * one it had, which would stay too low: where light grazes a face of the
 * box, a lookup blends it with the texels beside it whose light has not
 * entered yet (light_depth), and a depth frozen at 7 lit the face in
 * speckles. */
#define UM_LIGHT_DARK_DEPTH 1e4f

/* A row of the light buffer (one channel): samples dim the light. */
typedef struct um_light_row {
    um_slice_row r;
    float *tau;               /* the row's optical depths (the light is e^-tau) */
    float seg;                /* a light segment's length (world) */
    int fading;               /* texels whose light is gone leave the list */
} um_light_row;

/* Half-angle slicing (render_slice.c). */
int um_render_slices(um_frame *fr, umbra_image *img, umbra_stats *st);
/* Isosurfaces (--mode iso) under half-angle slicing (slice_iso.c); no_skip:
 * without the macrocells. */
int um_render_slice_iso(um_frame *fr, umbra_image *img, int no_skip);

#endif
