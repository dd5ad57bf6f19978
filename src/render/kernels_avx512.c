/* kernels_avx512.c -- the vector kernels at sixteen lanes, with AVX-512F:
 * this file alone is compiled with -mavx512f (and no FMA). */
#include "render/kernels.h"

#if defined(__AVX512F__)
#define SIMD_WIDTH 16
#define SIMD_NAME "avx512"
#define SIMD_TABLE avx512_kernels
#include "render/kernels_table.h"
#include "umbra.h"

const um_simd *um_simd_avx512(void) { return &avx512_kernels; }
#else
const um_simd *um_simd_avx512(void) { return NULL; }
#endif
