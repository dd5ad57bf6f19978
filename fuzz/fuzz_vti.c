/* fuzz_vti.c -- VTK XML ImageData (.vti) through expat: the input is the whole file, written as in.vti. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write("in.vti", data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove("in.vti");
    return 0;
}
