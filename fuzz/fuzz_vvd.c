/* fuzz_vvd.c -- Voreen .vvd (XML through expat) with a raw data file: the
 * input is the .vvd; its RawData filename may be one of the fixed files of
 * fuzz_common.h (d.raw: 4096 bytes). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write("in.vvd", data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove("in.vvd");
    return 0;
}
