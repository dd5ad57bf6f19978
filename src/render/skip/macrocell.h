/* macrocell.h -- empty-space skipping: the volume is divided into cells of
 * 8^3 voxels, each with the min and max of the voxels its samples can
 * read. For a transfer function, a cell is empty when no value in its
 * range has any opacity; every sample inside it then contributes exactly
 * nothing, so skipping it leaves the image unchanged. */
#ifndef UMBRA_MACROCELL_H
#define UMBRA_MACROCELL_H

#include "base/pool.h"
#include "render/core/classify.h"

enum { UMBRA_CELL_SHIFT = 3 };       /* 8 voxels a side */

typedef struct umbra_macrocells {
    int64_t n[3];                    /* cells per axis */
    int64_t vdims[3];                /* the volume's dims */
    int64_t imax[3];                 /* the sampler's last cell index: max(n-2, 0) */
    float *minmax;                   /* 2 per cell, x fastest */
    uint8_t *empty;                  /* 1 per cell, for the current TF (3 bytes more allocated) */
    const void *data;                /* the volume it describes (cache key) */
    umbra_type type;
} umbra_macrocells;

/* Min/max per cell (depends only on the volume). */
umbra_macrocells *umbra_macrocells_build(const umbra_volume *vol, umbra_pool *pool);
int umbra_macrocells_match(const umbra_macrocells *mc, const umbra_volume *vol);
/* Mark the cells in which this table gives no opacity anywhere. */
void umbra_macrocells_classify(umbra_macrocells *mc, const umbra_lut *lut, int none_empty);
void umbra_macrocells_free(umbra_macrocells *mc);
/* The runs [ta[i], tb[i]] of the segment [t0, t1] of the ray base + step t
 * (index space) that pass non-empty cells, with a voxel of margin, in
 * order; at most max_runs (the closest runs are merged). Returns the count. */
int umbra_macrocell_ray_runs(const umbra_macrocells *mc, const float base[3], const float step[3],
                             float t0, float t1, float *ta, float *tb, int max_runs);
/* The second half of umbra_macrocell_ray_runs, for runs a vector walk
 * found (as the DDA would): widen n runs by the margin, merge those that
 * touch; returns the count. */
int umbra_macrocell_runs_widen(const float step[3], float t0, float t1, float *ta, float *tb, int n);
/* The DDA's bookkeeping when a ray has more runs than it keeps: merge the
 * two neighbouring runs with the smallest gap between them. */
void umbra_macrocell_merge_closest(float *ta, float *tb, int *n);
/* The part [ta, tb] of the segment [t0, t1] of the ray base + step t (index
 * space) that passes non-empty cells, with a voxel of margin; 0 if none. */
int umbra_macrocell_ray_range(const umbra_macrocells *mc, const float base[3], const float step[3],
                              float t0, float t1, float *ta, float *tb);

/* The margin the ranges are widened by, in units of t. */
float umbra_macrocell_margin(const float step[3]);
/* The cell coordinate along axis a of index coordinate x >= 0, chosen as
 * the sampler chooses its cell. */
static inline int64_t umbra_macrocell_coord(const umbra_macrocells *mc, float x, int a)
{
    int64_t i = (int64_t)x;
    if (i > mc->imax[a]) i = mc->imax[a];
    return i >> UMBRA_CELL_SHIFT;
}

/* The cell of index point p (inside the volume). */
static inline int64_t umbra_macrocell_index(const umbra_macrocells *mc, const float p[3], int64_t c[3])
{
    for (int a = 0; a < 3; a++) c[a] = umbra_macrocell_coord(mc, p[a], a);
    return c[0] + mc->n[0] * (c[1] + mc->n[1] * c[2]);
}

/* Whether index point (x, y, z) lies in an empty cell; written out per
 * axis, which the compiler keeps in registers (the slicer's samples). */
static inline int umbra_macrocell_empty_at(const umbra_macrocells *mc, float x, float y, float z)
{
    return mc->empty[umbra_macrocell_coord(mc, x, 0) +
                     mc->n[0] * (umbra_macrocell_coord(mc, y, 1) + mc->n[1] * umbra_macrocell_coord(mc, z, 2))];
}

static inline int umbra_macrocell_empty(const umbra_macrocells *mc, const float p[3])
{
    return umbra_macrocell_empty_at(mc, p[0], p[1], p[2]);
}

#endif
