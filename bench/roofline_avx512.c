/* roofline_avx512.c -- the roofline ray at 16 lanes (compiled with -mavx512f). */
#include "roofline.h"

#if defined(__AVX512F__)
#define SIMD_WIDTH 16
#include "roofline_simd.h"

bench_roof_ray_fn bench_roof_ray_avx512(void) { return roof_ray; }
#else
bench_roof_ray_fn bench_roof_ray_avx512(void) { return NULL; }
#endif
