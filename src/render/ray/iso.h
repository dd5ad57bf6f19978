/* iso.h -- isosurfaces (--mode iso): the crossing search along a ray
 * (iso_hit.c), shared by view rays and shadow rays, and the renderer
 * (iso.c). */
#ifndef UMBRA_RENDER_ISO_H
#define UMBRA_RENDER_ISO_H

#include "render/core/sampler.h"
#include "render/frame/frame.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <stdint.h>

enum { UM_ISO_MAX = 4 };

/* The field and the values a ray looks for. */
typedef struct {
    const um_sampler *s;
    const um_macrocells *mc;   /* min/max per cell for skipping; NULL: none */
    int n;                     /* values, 1 .. UM_ISO_MAX */
    double v[UM_ISO_MAX];
    double opacity[UM_ISO_MAX];
} um_iso_field;

/* A crossing: the ray's parameter and the value's index. */
typedef struct { double t; int which; } um_iso_hit;

/* The first crossing of each value along q(t) = base + t step (index
 * space, t in any unit) for t in [t0, t1]: a sign change of f - v between
 * samples at t0 + k dt (and at the ends of each stretch of cells whose
 * [min, max] holds a value still looked for; elsewhere f - v keeps its
 * sign). With refine, each crossing is refined on the trilinear field
 * to below 1e-3 voxel (bisection, then the secant in the last bracket);
 * without, its t is the bracket's far end (shadow rays only need to know
 * whether there is one). Hits are written in ray order; the search stops
 * once the product of (1 - opacity) over the hits found is at most
 * tr_stop, or every value is found. Returns the count; *nsamples grows by
 * the samples taken. */
int um_iso_hits(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                double dt, int refine, double tr_stop, um_iso_hit hits[UM_ISO_MAX], int64_t *nsamples);

/* The renderer of --mode iso (iso.c): no_skip turns the cells off. */
int um_render_iso(um_frame *fr, umbra_image *img, int no_skip);

#endif
