/* project_bundle.h -- MIP and MinIP over a bundle of parallel rays with
 * one walk (project_bundle.c): neighbouring rays of an orthographic
 * camera cross nearly the same cells, so the blocks and cells are walked
 * once for the bundle, as the box of cells its rays' points fall in, and
 * each ray samples its own points in the boxes that can beat its bound. */
#ifndef UMBRA_RENDER_PROJECT_BUNDLE_H
#define UMBRA_RENDER_PROJECT_BUNDLE_H

#include "render/ray/project_line.h"

enum { UM_BUNDLE_MAX = 16 };

typedef struct {
    um_line l;               /* in: the ray's points (um_line_planes) */
    int64_t hint;            /* in: a point to take first, as um_line_extreme's */
    float best;              /* out: um_line_extreme's value */
    int64_t arg, taken;      /* out: its *arg and *taken */
} um_bundle_ray;

/* The runs a bundle's walk can hold: twice a ray's (a box has two faces
 * along each axis). */
int um_bundle_run_cap(const um_macrocells *mc);

/* For each of the n rays (n <= UM_BUNDLE_MAX) what um_line_extreme gives
 * (the same value, bit for bit; the samples taken differ). The walk is
 * shared when every ray with points has the same d and main axis (the
 * lines of parallel rays from um_line_planes); else each ray walks alone.
 * A box's key is the largest key of its cells; a block is entered while
 * it beats the smallest bound of the bundle's rays, and a ray samples the
 * points of a run of boxes that beat its own bound. runs: um_bundle_run_cap
 * of them. */
void um_bundle_extreme(const um_extreme_ctx *x, um_bundle_ray *r, int n, float sign, um_line_run *runs);

#endif
