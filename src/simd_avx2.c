/* simd_avx2.c -- the vector kernels (simd_kernels.h) at eight lanes, with
 * AVX2: this file alone is compiled with -mavx2 (and no FMA). */
#include "render.h"

#if defined(__AVX2__)
#define SIMD_WIDTH 8
#define SIMD_NAME "avx2"
#define SIMD_TABLE avx2_kernels
#include "simd_kernels.h"

const umbra_simd *umbra_simd_avx2(void) { return &avx2_kernels; }
#else
const umbra_simd *umbra_simd_avx2(void) { return NULL; }
#endif
