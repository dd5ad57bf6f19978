/* box.c -- loading one box of a volume (umbra_volume_load_box): the
 * thread's request, and the reading of raw-encoded data row by row that
 * the readers of raw, MetaImage, Voreen and .dat files go through. */
#include "base/error.h"
#include "base/sys.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>

static _Thread_local um_io_box *request;

um_io_box *um_io_box_pending(void) { return request; }
void um_io_box_set(um_io_box *r) { request = r; }

int um_io_box_choose(um_io_box *b, const char *path, const int64_t dims[3])
{
    b->fn(b->user, dims, b->lo, b->hi);
    for (int a = 0; a < 3; a++) {
        b->whole[a] = dims[a];
        if (b->lo[a] < 0 || b->hi[a] < b->lo[a] || b->hi[a] >= dims[a])
            return umbra_error_set("'%s': the box %lld .. %lld along %c is not inside the volume's %lld voxels",
                                   path, (long long)b->lo[a], (long long)b->hi[a], "xyz"[a], (long long)dims[a]);
    }
    return 0;
}

umbra_volume *um_io_read_volume(FILE *f, const char *path, int64_t offset, const int64_t dims[3], umbra_type type,
                                int big_endian)
{
    um_io_box *b = request;
    const size_t es = umbra_type_size(type);
    umbra_volume *vol;
    if (!b || b->done) {
        const int64_t bytes = um_io_volume_bytes(path, dims, type);
        if (bytes < 0) return NULL;
        if (!(vol = umbra_volume_new(type, dims))) { um_error_prefix(path); return NULL; }
        if (um_io_read_exact(f, path, offset, vol->data, (size_t)bytes)) { umbra_volume_free(vol); return NULL; }
    } else {
        if (um_io_box_choose(b, path, dims)) return NULL;
        const int64_t bd[3] = {b->hi[0] - b->lo[0] + 1, b->hi[1] - b->lo[1] + 1, b->hi[2] - b->lo[2] + 1};
        if (!(vol = umbra_volume_new(type, bd))) { um_error_prefix(path); return NULL; }
        /* One read per row of the box: x runs fastest in file and volume. */
        const size_t row = (size_t)bd[0] * es;
        char *dst = vol->data;
        for (int64_t z = b->lo[2]; z <= b->hi[2]; z++)
            for (int64_t y = b->lo[1]; y <= b->hi[1]; y++, dst += row) {
                const int64_t at = offset + ((z * dims[1] + y) * dims[0] + b->lo[0]) * (int64_t)es;
                if (um_io_read_exact(f, path, at, dst, row)) { umbra_volume_free(vol); return NULL; }
            }
        b->done = 1;
    }
    if (big_endian != um_host_is_big_endian()) um_swap_bytes(vol->data, umbra_volume_count(vol), es);
    return vol;
}
