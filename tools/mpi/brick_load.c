/* brick_load.c -- a rank's brick cut out of the loaded volume
 * (brick_load.h). */
#include "brick_load.h"

#include <stdlib.h>
#include <string.h>

umbra_volume *um_brick_extract(const umbra_volume *whole, const um_brick *b)
{
    umbra_volume *v = malloc(sizeof *v);
    if (!v) { umbra_error_set("out of memory for the brick"); return NULL; }
    *v = *whole;
    v->borrowed = 0;
    v->release = NULL;
    v->release_user = NULL;
    for (int a = 0; a < 3; a++) v->dims[a] = b->hi[a] - b->lo[a] + 1;
    const size_t es = umbra_type_size(whole->type), row = (size_t)v->dims[0] * es;
    v->data = malloc(umbra_volume_bytes(v));
    if (!v->data) {
        umbra_error_set("out of memory for the brick (%zu bytes)", umbra_volume_bytes(v));
        free(v);
        return NULL;
    }
    /* Row by row: x runs fastest in both. */
    char *dst = v->data;
    const char *src = whole->data;
    for (int64_t z = b->lo[2]; z <= b->hi[2]; z++)
        for (int64_t y = b->lo[1]; y <= b->hi[1]; y++) {
            const size_t at = (size_t)((z * whole->dims[1] + y) * whole->dims[0] + b->lo[0]) * es;
            memcpy(dst, src + at, row);
            dst += row;
        }
    return v;
}
