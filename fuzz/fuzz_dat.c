/* fuzz_dat.c -- Voreen/Inviwo .dat text headers with a raw data file: the
 * input is the .dat; its ObjectFileName may be one of the fixed files of
 * fuzz_common.h (d.raw: 4096 bytes). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write("in.dat", data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove("in.dat");
    return 0;
}
