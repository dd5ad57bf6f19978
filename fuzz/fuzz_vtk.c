/* fuzz_vtk.c -- VTK legacy STRUCTURED_POINTS (.vtk): the input is the whole file, written as in.vtk. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write("in.vtk", data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove("in.vtk");
    return 0;
}
