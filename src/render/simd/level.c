/* level.c -- the names of the vector code levels. */
#include "umbra.h"

#include <stdio.h>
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
