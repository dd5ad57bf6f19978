/* project_keep.c -- the cells that matter to a projection, on a finer grid
 * than the macrocells (project_keep.h). A fine cell inside a macrocell
 * that does not matter does not either, and one inside a macrocell all of
 * whose values matter does too; only the macrocells in between (the
 * fringes: a blob's values crossing the TF's transparent window) have
 * their fine cells' voxels read. */
#include "render/ray/project_keep.h"
#include "base/error.h"

#include <math.h>
#include <stdlib.h>

int um_keep_matters(const um_keep_rule *r, float lo, float hi)
{
    if (r->mode == UMBRA_MODE_MIP) return hi > r->key;
    if (r->mode == UMBRA_MODE_MINIP) return -lo > r->key;
    return !(lo == 0.f && hi == 0.f);
}

/* Every value in [lo, hi] matters. */
static int all_matter(const um_keep_rule *r, float lo, float hi)
{
    if (r->mode == UMBRA_MODE_MIP) return lo > r->key;
    if (r->mode == UMBRA_MODE_MINIP) return -hi > r->key;
    return lo > 0.f || hi < 0.f;
}

/* Min and max of the voxels in [lo, hi] (inclusive) on each axis; NaN
 * voxels never count, as in the macrocells. */
#define BOX_MINMAX(T)                                                                                      \
    static void box_minmax_##T(const T *d, const int64_t dims[3], const int64_t lo[3], const int64_t hi[3], \
                               float *mn, float *mx)                                                        \
    {                                                                                                      \
        float a = INFINITY, b = -INFINITY;                                                                 \
        for (int64_t z = lo[2]; z <= hi[2]; z++)                                                           \
            for (int64_t y = lo[1]; y <= hi[1]; y++) {                                                     \
                const T *row = d + dims[0] * (y + dims[1] * z);                                            \
                for (int64_t x = lo[0]; x <= hi[0]; x++) {                                                 \
                    const float v = (float)row[x];                                                         \
                    a = v < a ? v : a;                                                                     \
                    b = v > b ? v : b;                                                                     \
                }                                                                                          \
            }                                                                                              \
        *mn = a;                                                                                           \
        *mx = b;                                                                                           \
    }
BOX_MINMAX(uint8_t) BOX_MINMAX(int8_t) BOX_MINMAX(uint16_t) BOX_MINMAX(int16_t)
BOX_MINMAX(uint32_t) BOX_MINMAX(int32_t) BOX_MINMAX(float) BOX_MINMAX(double)

static void box_minmax(const umbra_volume *vol, const int64_t lo[3], const int64_t hi[3], float *mn, float *mx)
{
    const void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: box_minmax_uint8_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_INT8: box_minmax_int8_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_UINT16: box_minmax_uint16_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_INT16: box_minmax_int16_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_UINT32: box_minmax_uint32_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_INT32: box_minmax_int32_t(d, vol->dims, lo, hi, mn, mx); break;
    case UMBRA_FLOAT32: box_minmax_float(d, vol->dims, lo, hi, mn, mx); break;
    default: box_minmax_double(d, vol->dims, lo, hi, mn, mx); break;
    }
}

typedef struct {
    const umbra_volume *vol;
    const um_macrocells *mc;
    const um_keep_rule *rule;
    int shift;
    um_macrocells *out;
} keep_job;

/* The fine cells of macrocell layer ck. */
static void keep_layer(void *ctx, int64_t ck, int worker)
{
    (void)worker;
    const keep_job *job = ctx;
    const um_macrocells *mc = job->mc;
    um_macrocells *f = job->out;
    const int sub = UM_CELL_SHIFT - job->shift, s = job->shift;
    for (int64_t cj = 0; cj < mc->n[1]; cj++)
        for (int64_t ci = 0; ci < mc->n[0]; ci++) {
            const int64_t c = ci + mc->n[0] * (cj + mc->n[1] * ck);
            const float lo = mc->minmax[2 * c], hi = mc->minmax[2 * c + 1];
            const int none = !um_keep_matters(job->rule, lo, hi);
            const int all = !none && (!sub || all_matter(job->rule, lo, hi));   /* a macrocell is its own fine cell */
            int64_t k0[3] = {ci << sub, cj << sub, ck << sub}, k1[3];
            for (int a = 0; a < 3; a++) {
                k1[a] = k0[a] + (1 << sub);
                if (k1[a] > f->n[a]) k1[a] = f->n[a];
            }
            for (int64_t z = k0[2]; z < k1[2]; z++)
                for (int64_t y = k0[1]; y < k1[1]; y++)
                    for (int64_t x = k0[0]; x < k1[0]; x++) {
                        uint8_t empty = (uint8_t)none;
                        if (!none && !all) {
                            const int64_t q[3] = {x, y, z};
                            int64_t v0[3], v1[3];
                            for (int a = 0; a < 3; a++) {
                                v0[a] = q[a] << s;
                                v1[a] = v0[a] + (1 << s) < f->vdims[a] - 1 ? v0[a] + (1 << s) : f->vdims[a] - 1;
                                if (v1[a] < v0[a]) v1[a] = v0[a];
                            }
                            float mn, mx;
                            box_minmax(job->vol, v0, v1, &mn, &mx);
                            empty = (uint8_t)!um_keep_matters(job->rule, mn, mx);
                        }
                        f->empty[x + f->n[0] * (y + f->n[1] * z)] = empty;
                    }
        }
}

int um_keep_cells(const umbra_volume *vol, const um_macrocells *mc, const um_keep_rule *r, int shift, um_pool *pool,
                  um_macrocells *out)
{
    *out = *mc;
    out->minmax = NULL;
    int64_t count = 1;
    for (int a = 0; a < 3; a++) {
        out->n[a] = (mc->imax[a] >> shift) + 1;
        count *= out->n[a];
    }
    if (!(out->empty = calloc((size_t)count + 3, 1))) {
        umbra_error_set("out of memory for the projection's cells");
        return -1;
    }
    keep_job job = {vol, mc, r, shift, out};
    um_pool_run(pool, mc->n[2], keep_layer, &job);
    return 0;
}
