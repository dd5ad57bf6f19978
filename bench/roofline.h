/* roofline.h -- the bench's roofline kernels: raw trilinear samples (and
 * gradients) along a ray, with the renderers' vector sampling but no
 * classification or compositing (roofline_simd.h, compiled per width by
 * roofline_avx2.c and roofline_avx512.c). */
#ifndef UMBRA_BENCH_ROOFLINE_H
#define UMBRA_BENCH_ROOFLINE_H

#include "render/core/sampler.h"

/* The sum of the values (and gradients, with grad) of the ns samples
 * base + st (k + 1/2) dt of a ray; NULL where the compiler cannot build
 * the width. */
typedef float (*bench_roof_ray_fn)(const um_sampler *s, umbra_type type, const float base[3],
                                   const float st[3], float dt, int64_t ns, int grad);
bench_roof_ray_fn bench_roof_ray_avx2(void);
bench_roof_ray_fn bench_roof_ray_avx512(void);

#endif
