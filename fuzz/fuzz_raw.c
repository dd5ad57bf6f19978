/* fuzz_raw.c -- headerless raw volumes (--raw NX,NY,NZ,TYPE[,big]).
 * Input: 4 layout bytes then the voxel bytes.
 *   byte 0..2  nx, ny, nz: 0 means a dimension of 0 (refused), 255 a huge
 *              one (refused before allocation), else the value
 *   byte 3     bits 0-3 type (8..15 are invalid types), bit 4 big-endian,
 *              bit 5 --spacing 0.5,1,2, bit 6 --origin */
#include "fuzz_common.h"
#include "umbra.h"

static int64_t dim(uint8_t b)
{
    if (b == 255) return (int64_t)1 << 40;
    return b;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 4) return 0;
    const char *path = fuzz_write("in.raw", data + 4, size - 4);
    if (!path) return 0;
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.quiet = 1;
    opt.raw = 1;
    for (int a = 0; a < 3; a++) opt.raw_dims[a] = dim(data[a]);
    opt.raw_type = (umbra_type)(data[3] & 15);
    opt.raw_big_endian = (data[3] >> 4) & 1;
    if (data[3] & 32) {
        opt.have_spacing = 1;
        opt.spacing[0] = 0.5; opt.spacing[1] = 1; opt.spacing[2] = 2;
    }
    if (data[3] & 64) {
        opt.have_origin = 1;
        opt.origin[0] = -1; opt.origin[1] = 2; opt.origin[2] = 3;
    }
    umbra_volume *vol = umbra_volume_load(path, &opt);
    if (vol) {
        double v;
        umbra_volume_sample(vol, 0.5 * (double)(vol->dims[0] - 1), 0, 0, &v);
        umbra_volume_free(vol);
    }
    return 0;
}
