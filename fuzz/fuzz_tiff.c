/* fuzz_tiff.c -- TIFF through libtiff: the input is one (multi-page) file,
 * written as in.tif, or several files separated by FUZZ_NEXT_FILE, written
 * into a folder and read as a stack. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (fuzz_contains(data, size, FUZZ_NEXT_FILE)) {
        int n;
        const char *folder = fuzz_write_folder("stack", "tif", data, size, &n);
        if (folder) fuzz_load(folder);
        return 0;
    }
    const char *path = fuzz_write("in.tif", data, size);
    if (!path) return 0;
    fuzz_load(path);
    fuzz_remove("in.tif");
    return 0;
}
