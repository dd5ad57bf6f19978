/* fuzz_nrrd.c -- NRRD through Teem. The input is a whole attached .nrrd,
 * or a detached header (it has a "data file" field) written as .nhdr, whose
 * data file may be one of the fixed files of fuzz_common.h (d.raw,
 * d.raw.gz, s0.raw .. s7.raw). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int detached = fuzz_contains(data, size, "data file") || fuzz_contains(data, size, "datafile");
    const char *name = detached ? "in.nhdr" : "in.nrrd";
    const char *path = fuzz_write(name, data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove(name);
    return 0;
}
