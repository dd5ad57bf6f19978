/* kernels.h -- the vector kernels of each width (kernels_avx2.c,
 * kernels_avx512.c) and the choice among them (kernels.c). */
#ifndef UMBRA_RENDER_KERNELS_H
#define UMBRA_RENDER_KERNELS_H

#include "render/simd/table.h"

/* Each width's kernels, NULL where the compiler cannot build them. */
const um_simd *um_simd_avx2(void);
const um_simd *um_simd_avx512(void);
/* The widest kernels this CPU runs, at most `level`, that read this
 * volume (simd.c); NULL for the scalar code. */
const um_simd *um_simd_for(const umbra_volume *vol, umbra_simd_level level);

#endif
