/* simd.c -- which vector kernels a frame runs: the widest the CPU has (and
 * the options allow) among those built, if they read the volume's type.
 * Compiled without vector flags, so it runs on any x86-64. */
#include "render.h"

#include <string.h>

static const char *const level_names[] = {"auto", "scalar", "avx2", "avx512"};

const char *umbra_simd_level_name(umbra_simd_level level)
{
    return (unsigned)level < 4 ? level_names[level] : "invalid";
}

int umbra_simd_level_parse(const char *name, umbra_simd_level *level)
{
    for (int i = 0; i < 4; i++)
        if (!strcmp(name, level_names[i])) { *level = (umbra_simd_level)i; return 0; }
    return -1;
}

static int cpu_has(const char *isa)
{
#if defined(__x86_64__) || defined(__i386__)
    if (!strcmp(isa, "avx512")) return __builtin_cpu_supports("avx512f");
    if (!strcmp(isa, "avx2")) return __builtin_cpu_supports("avx2");
#endif
    (void)isa;
    return 0;
}

const char *umbra_simd_name(void)
{
    if (umbra_simd_avx512() && cpu_has("avx512")) return "avx512";
    if (umbra_simd_avx2() && cpu_has("avx2")) return "avx2";
    return "scalar";
}

const umbra_simd *umbra_simd_for(const umbra_volume *vol, umbra_simd_level level)
{
    if (level == UMBRA_SIMD_SCALAR) return NULL;
    /* Voxel offsets and sample numbers must fit the gathers' int32. */
    if (umbra_volume_count(vol) >= ((int64_t)1 << 31) - 1) return NULL;
    const umbra_simd *k;
    if ((level == UMBRA_SIMD_AUTO || level == UMBRA_SIMD_AVX512) && (k = umbra_simd_avx512()) && cpu_has("avx512") &&
        k->reads(vol->type))
        return k;
    if ((k = umbra_simd_avx2()) && cpu_has("avx2") && k->reads(vol->type)) return k;
    return NULL;
}
