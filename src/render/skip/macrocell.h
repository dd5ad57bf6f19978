/* macrocell.h -- empty-space skipping: the volume is divided into cells of
 * 8^3 voxels, each with the min and max of the voxels its samples can
 * read. For a transfer function, a cell is empty when no value in its
 * range has any opacity; every sample inside it then contributes exactly
 * nothing, so skipping it leaves the image unchanged. */
#ifndef UMBRA_MACROCELL_H
#define UMBRA_MACROCELL_H

#include "base/pool.h"
#include "render/core/classify.h"

enum { UM_CELL_SHIFT = 3 };       /* 8 voxels a side */

typedef struct um_macrocells {
    int64_t n[3];                    /* cells per axis */
    int64_t vdims[3];                /* the volume's dims */
    int64_t imax[3];                 /* the sampler's last cell index: max(n-2, 0) */
    float *minmax;                   /* 2 per cell, x fastest */
    uint8_t *empty;                  /* 1 per cell, for the current TF (3 bytes more allocated) */
    const void *data;                /* the volume it describes (cache key, */
    uint64_t generation;             /* with its generation: umbra.h) */
    umbra_type type;
} um_macrocells;

/* Min/max per cell (depends only on the volume). */
um_macrocells *um_macrocells_build(const umbra_volume *vol, um_pool *pool);
int um_macrocells_match(const um_macrocells *mc, const umbra_volume *vol);
/* Mark the cells in which this table gives no opacity anywhere. */
void um_macrocells_classify(um_macrocells *mc, const um_lut *lut, int none_empty);
void um_macrocells_free(um_macrocells *mc);
/* The runs [ta[i], tb[i]] of the segment [t0, t1] of the ray base + step t
 * (index space) that pass non-empty cells, with a voxel of margin, in
 * order; at most max_runs (the closest runs are merged). Returns the count. */
int um_macrocell_ray_runs(const um_macrocells *mc, const float base[3], const float step[3],
                             float t0, float t1, float *ta, float *tb, int max_runs);
/* The second half of um_macrocell_ray_runs, for runs a vector walk
 * found (as the DDA would): widen n runs by the margin, merge those that
 * touch; returns the count. */
int um_macrocell_runs_widen(const float step[3], float t0, float t1, float *ta, float *tb, int n);
/* The DDA's bookkeeping when a ray has more runs than it keeps: merge the
 * two neighbouring runs with the smallest gap between them. */
void um_macrocell_merge_closest(float *ta, float *tb, int *n);
/* The part [ta, tb] of the segment [t0, t1] of the ray base + step t (index
 * space) that passes non-empty cells, with a voxel of margin; 0 if none. */
int um_macrocell_ray_range(const um_macrocells *mc, const float base[3], const float step[3],
                              float t0, float t1, float *ta, float *tb);

/* The margin the ranges are widened by, in units of t. */
float um_macrocell_margin(const float step[3]);
/* The cell coordinate along axis a of index coordinate x >= 0, chosen as
 * the sampler chooses its cell. */
static inline int64_t um_macrocell_coord(const um_macrocells *mc, float x, int a)
{
    int64_t i = (int64_t)x;
    if (i > mc->imax[a]) i = mc->imax[a];
    return i >> UM_CELL_SHIFT;
}

/* The cell of index point p (inside the volume). */
static inline int64_t um_macrocell_index(const um_macrocells *mc, const float p[3], int64_t c[3])
{
    for (int a = 0; a < 3; a++) c[a] = um_macrocell_coord(mc, p[a], a);
    return c[0] + mc->n[0] * (c[1] + mc->n[1] * c[2]);
}

/* Whether index point (x, y, z) lies in an empty cell; written out per
 * axis, which the compiler keeps in registers (the slicer's samples). */
static inline int um_macrocell_empty_at(const um_macrocells *mc, float x, float y, float z)
{
    return mc->empty[um_macrocell_coord(mc, x, 0) +
                     mc->n[0] * (um_macrocell_coord(mc, y, 1) + mc->n[1] * um_macrocell_coord(mc, z, 2))];
}

static inline int um_macrocell_empty(const um_macrocells *mc, const float p[3])
{
    return um_macrocell_empty_at(mc, p[0], p[1], p[2]);
}

#endif
