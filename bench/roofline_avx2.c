/* roofline_avx2.c -- the roofline ray at 8 lanes (compiled with -mavx2). */
#include "roofline.h"

#if defined(__AVX2__)
#define SIMD_WIDTH 8
#include "roofline_simd.h"

bench_roof_ray_fn bench_roof_ray_avx2(void) { return roof_ray; }
#else
bench_roof_ray_fn bench_roof_ray_avx2(void) { return NULL; }
#endif
