/* fuzz_nifti.c -- NIfTI-1/-2 through niftilib. A gzip stream is written as
 * in.nii.gz; a header with the "ni1"/"ni2" magic (a .hdr/.img pair) as
 * in.hdr beside the fixed in.img (4096 bytes), as is a header alone (348
 * bytes: ANALYZE 7.5); anything else as in.nii. */
#include "fuzz_common.h"

#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *name = "in.nii";
    if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) name = "in.nii.gz";
    else if ((size >= 348 && !memcmp(data + 344, "ni1", 4)) || (size >= 8 && !memcmp(data + 4, "ni2", 4)) ||
             size == 348)
        name = "in.hdr";
    const char *path = fuzz_write(name, data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove(name);
    return 0;
}
