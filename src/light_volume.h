/* light_volume.h -- pass 1 of the two-pass light volume method (DESIGN 5):
 * the light arriving at every node of a 3D grid over the volume. */
#ifndef UMBRA_LIGHT_VOLUME_H
#define UMBRA_LIGHT_VOLUME_H

#include "render.h"

typedef struct umbra_light_grid {
    int64_t n[3];            /* grid nodes per axis */
    float to_grid[3];        /* grid coordinate per volume index coordinate */
    int channels;            /* 1, or 3 with chromatic attenuation */
    float *T;                /* n[0]*n[1]*n[2]*channels */
    /* Floats from a node to its neighbour along each axis: x fastest, but
     * y fastest (then z, then x) when the sweep runs along x, so that its
     * rows of nodes lie side by side (see light_volume.c). */
    int64_t stride[3];
    uint64_t key;            /* what it was computed from (see light_volume.c) */
} umbra_light_grid;

/* The key of the grid this frame needs: a hash of the volume, the
 * transfer-function table, the light direction, the step and the grid size. */
uint64_t umbra_light_grid_key(const umbra_frame *fr);
/* Compute the grid for this frame (pass 1). */
umbra_light_grid *umbra_light_grid_build(const umbra_frame *fr, int64_t *nsamples);
void umbra_light_grid_free(umbra_light_grid *g);
size_t umbra_light_grid_bytes(const umbra_light_grid *g);

/* Whether every float of the grid has an int32 offset (the vector
 * kernels' gathers). */
static inline int umbra_light_grid_fits_int32(const umbra_light_grid *g)
{
    return (double)g->n[0] * (double)g->n[1] * (double)g->n[2] * g->channels < 2147483647.0;
}

/* Light transmittance at volume index coordinates p (trilinear). */
static inline void umbra_light_grid_lookup(const umbra_light_grid *g, const float p[3], float T[3])
{
    float q[3];
    int64_t i[3];
    float f[3];
    for (int a = 0; a < 3; a++) {
        q[a] = p[a] * g->to_grid[a];
        int64_t c = (int64_t)q[a];
        if (c > g->n[a] - 2) c = g->n[a] - 2;
        if (c < 0) c = 0;
        i[a] = c;
        f[a] = g->n[a] > 1 ? q[a] - (float)c : 0.f;
    }
    int64_t sx = g->n[0] > 1 ? g->stride[0] : 0;
    int64_t sy = g->n[1] > 1 ? g->stride[1] : 0;
    int64_t sz = g->n[2] > 1 ? g->stride[2] : 0;
    const float *b = g->T + i[0] * g->stride[0] + i[1] * g->stride[1] + i[2] * g->stride[2];
    for (int c = 0; c < g->channels; c++) {
        const float *p0 = b + c;
        float c00 = p0[0] + f[0] * (p0[sx] - p0[0]);
        float c10 = p0[sy] + f[0] * (p0[sy + sx] - p0[sy]);
        float c01 = p0[sz] + f[0] * (p0[sz + sx] - p0[sz]);
        float c11 = p0[sz + sy] + f[0] * (p0[sz + sy + sx] - p0[sz + sy]);
        float c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
        T[c] = c0 + f[2] * (c1 - c0);
    }
    if (g->channels == 1) T[1] = T[2] = T[0];
}

/* ---- the sweep of pass 1 (light_volume.c), shared with its vector rows
 * (simd_kernels.h) ---- */
typedef struct umbra_sweep {
    const umbra_frame *fr;
    umbra_light_grid *g;
    int m, u, w;             /* sweep axis and the two layer axes */
    int64_t layer, prev;     /* current layer and the one it reads, nearer the light */
    float lg[3];             /* l in grid units per world unit */
    float seg;               /* world length from a node to layer prev */
    int nsub;
    /* Per layer: every node reads layer prev at the same fractional offset,
     * so the bilinear weights are the same for all of them. */
    int64_t off_u, off_w;    /* integer part of the offset, in nodes */
    float fu, fw;            /* fractional part */
    float dp[3];             /* volume index coords per unit of t along l */
    float from_grid[3];      /* volume index coords per grid coord */
    umbra_counters *counts;  /* per worker */
    const umbra_simd *simd;  /* rows by its sweep_row, NULL: the scalar rows */
} umbra_sweep;

/* What is the same for every node of a row (along u) of the layer. */
typedef struct umbra_sweep_row {
    float p0[3], p1[3];      /* m and w coordinates of the nodes and of their segments' far ends */
    int row_inside;          /* the far ends' m and w lie inside the box */
    int64_t crow0, crow1;    /* the m and w parts of the near and far ends' cells */
    int64_t cstride_m, cstride_u, cstride_w;   /* cells per cell step along m, u, w */
    int prev_row_ok;         /* the two rows of layer prev it reads exist */
    int64_t du, su;          /* whether the bilinear read needs a second node along u; its offset */
    const float *r0, *r1;    /* those two rows */
    float *out;              /* the row's first node */
} umbra_sweep_row;

void umbra_sweep_row_setup(const umbra_sweep *sw, int64_t iw, umbra_sweep_row *r);

#endif
