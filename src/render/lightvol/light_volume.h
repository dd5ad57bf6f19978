/* light_volume.h -- pass 1 of the two-pass light volume method (DESIGN 5):
 * the light arriving at every node of a 3D grid over the volume. */
#ifndef UMBRA_LIGHT_VOLUME_H
#define UMBRA_LIGHT_VOLUME_H

#include "render/frame/iso_cross.h"
#include "render/frame/light_grid.h"
#include "render/simd/table.h"

/* The key of the grid this frame needs: a hash of the volume, the
 * transfer-function table, the light direction, the step and the grid size. */
uint64_t um_light_grid_key(const um_frame *fr);
/* Compute the grid for this frame (pass 1). */
um_light_grid *um_light_grid_build(const um_frame *fr, int64_t *nsamples);
/* ---- the sweep of pass 1 (light_volume.c), shared with its vector rows
 * (sweep_simd.h) ---- */
typedef struct um_sweep {
    const um_frame *fr;
    um_light_grid *g;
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
    /* The box the segments are cut to (the sampler's; a brick render's:
     * the whole box's last index) and the offset subtracted from a point
     * to sample it (0; a brick's brick_offset). Row iw = wlo + task, its
     * nodes ulo .. uhi - 1 (the whole grid; a brick's own nodes). */
    float hi[3], off[3];
    int64_t wlo, ulo, uhi;
    um_counters *counts;  /* per worker */
    const um_simd *simd;  /* rows by its sweep_row, NULL: the scalar rows */
    const um_iso_field *iso;  /* --mode iso: the surfaces (um_iso_sweep_row), else NULL */
} um_sweep;

/* What is the same for every node of a row (along u) of the layer. */
typedef struct um_sweep_row {
    float p0[3], p1[3];      /* m and w coordinates of the nodes and of their segments' far ends */
    int row_inside;          /* the far ends' m and w lie inside the box */
    int64_t crow0, crow1;    /* the m and w parts of the near and far ends' cells */
    int64_t cstride_m, cstride_u, cstride_w;   /* cells per cell step along m, u, w */
    int prev_row_ok;         /* the two rows of layer prev it reads exist */
    int64_t du, su;          /* whether the bilinear read needs a second node along u; its offset */
    const uint16_t *r0, *r1; /* those two rows (at the stored box's first u node, org[u]) */
    uint16_t *out;           /* the row's first node computed (ulo) */
} um_sweep_row;

void um_sweep_row_setup(const um_sweep *sw, int64_t iw, um_sweep_row *r);
/* Row wlo + task of the layer for --mode iso (iso_sweep.c; a pool task over rows). */
void um_iso_sweep_row(void *ctx, int64_t task, int worker);

#endif
