/* kernels.c -- which vector kernels a frame runs: the widest the CPU has (and
 * the options allow) among those built, if they read the volume's type.
 * Compiled without vector flags, so it runs on any x86-64. */
#include "render/kernels.h"
#include "base/sys.h"
#include "umbra.h"

const char *umbra_simd_name(void)
{
    if (um_simd_avx512() && um_cpu_has("avx512")) return "avx512";
    if (um_simd_avx2() && um_cpu_has("avx2")) return "avx2";
    return "scalar";
}

const um_simd *um_simd_for(const umbra_volume *vol, umbra_simd_level level)
{
    if (level == UMBRA_SIMD_SCALAR) return NULL;
    /* Voxel offsets and sample numbers must fit the gathers' int32. */
    if (umbra_volume_count(vol) >= ((int64_t)1 << 31) - 1) return NULL;
    const um_simd *k;
    if ((level == UMBRA_SIMD_AUTO || level == UMBRA_SIMD_AVX512) && (k = um_simd_avx512()) && um_cpu_has("avx512") &&
        k->reads(vol->type))
        return k;
    if ((k = um_simd_avx2()) && um_cpu_has("avx2") && k->reads(vol->type)) return k;
    return NULL;
}
