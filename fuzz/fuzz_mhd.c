/* fuzz_mhd.c -- MetaImage. An input with "ElementDataFile = LOCAL" is a
 * .mha (data attached); otherwise it is a .mhd header whose data file may
 * be one of the fixed files of fuzz_common.h (d.raw, d.raw.gz, s%d.raw). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *name = fuzz_contains(data, size, "LOCAL") ? "in.mha" : "in.mhd";
    const char *path = fuzz_write(name, data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove(name);
    return 0;
}
