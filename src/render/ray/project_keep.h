/* project_keep.h -- the cells a projection's samples can change a pixel
 * from, on a grid finer than the macrocells (project_keep.c), for the
 * range map that narrows an orthographic projection's rays: the finer the
 * cells, the fewer rays through a blob's fringe (whose values stay in the
 * TF's transparent window) are left with anything to sample. */
#ifndef UMBRA_RENDER_PROJECT_KEEP_H
#define UMBRA_RENDER_PROJECT_KEEP_H

#include "base/pool.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

/* Which cells matter: MIP, those whose max is above key (the transparent
 * window's end); MinIP, those whose -min is above it; average, those not
 * all zeros. */
typedef struct { umbra_mode mode; float key; } um_keep_rule;
int um_keep_matters(const um_keep_rule *r, float lo, float hi);

/* The macrocells' grid (shift UM_CELL_SHIFT) or a finer one (cells of
 * 2^shift voxels, shift < UM_CELL_SHIFT): out->n, vdims, imax as for the
 * macrocells, out->empty[i] 1 where cell i does not matter (allocated
 * here, + 3 bytes; free with free()), out->minmax NULL. A fine cell c
 * covers voxels [c 2^shift, c 2^shift + 2^shift] (clamped to the volume),
 * the voxels the points in it read; its voxels are read only inside
 * macrocells that partly matter. -1 (the error set) if out of memory. */
int um_keep_cells(const umbra_volume *vol, const um_macrocells *mc, const um_keep_rule *r, int shift, um_pool *pool,
                  um_macrocells *out);

#endif
