/* roof_avx2.h -- the roofline's AVX2 ray (roof_avx2.c). */
#ifndef UMBRA_ROOF_AVX2_H
#define UMBRA_ROOF_AVX2_H

#include "render.h"

/* The sum of the values (and gradients, with grad) of the ns samples
 * base + st * (k + 1/2) dt of a ray, eight at a time. Only where
 * umbra_simd_name() is "avx2" and the type is 8-bit, 16-bit or float. */
float roof_ray_avx2(const umbra_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                    int64_t ns, int grad);

#endif
