/* label_cells.h -- empty-space skipping for label maps: the distinct
 * label values each macrocell's samples can read (label_cells.c). */
#ifndef UMBRA_LABEL_CELLS_H
#define UMBRA_LABEL_CELLS_H

#include "base/pool.h"
#include "render/skip/macrocell.h"
#include "render/core/label_field.h"

/* Per macrocell (the same cells as macrocell.h: cell c reads voxels 8c ..
 * 8c+8 on each axis) the sorted list of label values among those voxels.
 * Depends on the label volume only; the renderer keeps it while the
 * volume's data and generation stay the same. */
typedef struct um_label_cells {
    int64_t n[3];                    /* cells per axis */
    int64_t vdims[3];
    uint32_t *first;                 /* cells + 1: cell c's values are list[first[c] .. first[c+1]) */
    uint16_t *list;
    int maxval;                      /* the largest value in the volume */
    const void *data;                /* the volume it describes (cache key, */
    uint64_t generation;             /* with its generation) */
    umbra_type type;
    /* um_label_cells_touch's bits and the values' visibility they were
     * made for (a bit per value 0..touch_nvals-1). */
    uint32_t *touch;
    uint64_t *touch_vis;
    int touch_nvals;
} um_label_cells;

/* NULL with a message when the volume's type is not an integer one or a
 * value lies outside 0..65535. */
um_label_cells *um_label_cells_build(const umbra_volume *labels, um_pool *pool);
int um_label_cells_match(const um_label_cells *lc, const umbra_volume *labels);
void um_label_cells_free(um_label_cells *lc);
/* Mark the cells holding a value whose entry in tab (4 floats per value,
 * extinction first, values 0..nvals-1) has extinction as not empty; with
 * only, every other cell as empty (the intensity TF is not drawn). media
 * (a byte per cell) gets what may be visible in each: UM_MEDIUM_TF where
 * the cell was not empty for the TF (and not only), UM_MEDIUM_LABELS where
 * it holds a visible label. */
void um_label_cells_mark(const um_label_cells *lc, const float *tab, int nvals, uint8_t *empty, int only,
                         uint8_t *media);

/* A bit per voxel (bit i & 31 of word i >> 5, i = x + nx (y + ny z)):
 * set where the cell whose first corner is that voxel (um_label_corners'
 * cell: corners x..x+1, y..y+1, z..z+1, one voxel on a size-1 axis) has a
 * corner whose value has extinction in tab. Where it is clear the labels'
 * field is 0 all through the cell. Kept in lc while the values' visibility
 * stays the same; the array has a word to spare. NULL when out of memory
 * (with a message). */
const uint32_t *um_label_cells_touch(um_label_cells *lc, const umbra_volume *labels, const float *tab, int nvals,
                                     um_pool *pool);

#endif
