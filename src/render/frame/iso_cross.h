/* iso_cross.h -- isosurfaces' crossings along a ray (iso_cross.c): the
 * search the view rays of --mode iso make (ray/iso.c), and the light that
 * reaches a surface through the others: the shadow ray (raymarch) and the
 * light grid's sweep and lookup (lightvolume). */
#ifndef UMBRA_RENDER_ISO_CROSS_H
#define UMBRA_RENDER_ISO_CROSS_H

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

/* The frame's values and opacities (opt->iso, iso_opacity), its cells
 * unless no_skip. */
void um_iso_field_init(um_iso_field *f, const um_frame *fr, int no_skip);

/* A crossing: the ray's parameter and the value's index. */
typedef struct { double t; int which; } um_iso_hit;

/* The first crossing of each value along q(t) = base + t step (index
 * space, t in any unit) for t in [t0, t1]: a sign change of f - v between
 * samples at t0 + k dt (and at the ends of each stretch of cells whose
 * [min, max] holds a value still looked for; elsewhere f - v keeps its
 * sign). With refine, each crossing is refined on the trilinear field
 * to below 1e-3 voxel (bisection, then the secant in the last bracket);
 * without, its t is the bracket's far end. Hits are written in ray order;
 * the search stops once the product of (1 - opacity) over the hits found
 * is at most tr_stop, or every value is found. Returns the count;
 * *nsamples grows by the samples taken. */
int um_iso_hits(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                double dt, int refine, double tr_stop, um_iso_hit hits[UM_ISO_MAX], int64_t *nsamples);

/* The light passing q(t) for t in [t0, t1]: the product of (1 - opacity)
 * over every crossing met (a surface crossed twice dims it twice), found
 * as um_iso_hits finds them; 0 as soon as it is 0. */
float um_iso_transmittance(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                           double dt, int64_t *nsamples);

/* The light reaching index point p of a surface: from a hundredth of a
 * voxel off p towards the light (so that p's own surface does not shadow
 * it) to the box, or the kept region with --clip-shadows cut. The shadow
 * ray marches it at the view step; the light grid (fr->grid, swept by
 * lightvol/ with um_iso_transmittance) is read one node spacing nearer
 * the light and the segment between is marched as the shadow ray. */
float um_iso_shadow_ray(const um_frame *fr, const um_iso_field *f, const double p[3], int64_t *nsamples);
float um_iso_light_volume_at(const um_frame *fr, const um_iso_field *f, const double p[3], int64_t *nsamples);

#endif
