/* kernels_avx2.c -- the vector kernels at eight lanes, with AVX2: this
 * file alone is compiled with -mavx2 (and no FMA). */
#include "render/kernels.h"

#if defined(__AVX2__)
#define SIMD_WIDTH 8
#define SIMD_NAME "avx2"
#define SIMD_TABLE avx2_kernels
#include "render/kernels_table.h"
#include "umbra.h"

const um_simd *um_simd_avx2(void) { return &avx2_kernels; }
#else
const um_simd *um_simd_avx2(void) { return NULL; }
#endif
