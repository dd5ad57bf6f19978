/* macrocell.c -- min/max cells for empty-space skipping (macrocell.h). */
#include "macrocell.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct { const umbra_volume *vol; umbra_macrocells *mc; } build_job;

/* Cell (ci,cj,ck) covers voxels [8c, 8c+8] on each axis: a sample whose
 * cell is c reads voxels up to 8c+8. */
#define CELL_MINMAX(T)                                                              \
    static void minmax_##T(const T *d, const int64_t *dims, const int64_t lo[3],    \
                           const int64_t hi[3], float *out)                         \
    {                                                                               \
        float mn = INFINITY, mx = -INFINITY;                                        \
        for (int64_t k = lo[2]; k <= hi[2]; k++)                                    \
            for (int64_t j = lo[1]; j <= hi[1]; j++) {                              \
                const T *row = d + dims[0] * (j + dims[1] * k);                     \
                for (int64_t i = lo[0]; i <= hi[0]; i++) {                          \
                    float v = (float)row[i];                                        \
                    if (v < mn) mn = v;                                             \
                    if (v > mx) mx = v;                                             \
                }                                                                   \
            }                                                                       \
        out[0] = mn;                                                                \
        out[1] = mx;                                                                \
    }
CELL_MINMAX(uint8_t) CELL_MINMAX(int8_t) CELL_MINMAX(uint16_t) CELL_MINMAX(int16_t)
CELL_MINMAX(uint32_t) CELL_MINMAX(int32_t) CELL_MINMAX(float) CELL_MINMAX(double)

static void build_slab(void *ctx, int64_t ck, int worker)
{
    build_job *job = ctx;
    const umbra_volume *vol = job->vol;
    umbra_macrocells *mc = job->mc;
    (void)worker;
    for (int64_t cj = 0; cj < mc->n[1]; cj++)
        for (int64_t ci = 0; ci < mc->n[0]; ci++) {
            int64_t c[3] = {ci, cj, ck}, lo[3], hi[3];
            for (int a = 0; a < 3; a++) {
                lo[a] = c[a] << UMBRA_CELL_SHIFT;
                hi[a] = lo[a] + (1 << UMBRA_CELL_SHIFT);
                if (hi[a] > vol->dims[a] - 1) hi[a] = vol->dims[a] - 1;
            }
            float *out = mc->minmax + 2 * (ci + mc->n[0] * (cj + mc->n[1] * ck));
            const void *d = vol->data;
            switch (vol->type) {
            case UMBRA_UINT8: minmax_uint8_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_INT8: minmax_int8_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_UINT16: minmax_uint16_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_INT16: minmax_int16_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_UINT32: minmax_uint32_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_INT32: minmax_int32_t(d, vol->dims, lo, hi, out); break;
            case UMBRA_FLOAT32: minmax_float(d, vol->dims, lo, hi, out); break;
            default: minmax_double(d, vol->dims, lo, hi, out); break;
            }
        }
}

umbra_macrocells *umbra_macrocells_build(const umbra_volume *vol, umbra_pool *pool)
{
    umbra_macrocells *mc = calloc(1, sizeof *mc);
    if (!mc) { umbra_error_set("out of memory for the empty-space cells"); return NULL; }
    int64_t cells = 1;
    for (int a = 0; a < 3; a++) {
        int64_t last = vol->dims[a] > 1 ? vol->dims[a] - 2 : 0;   /* highest cell index a sample uses */
        mc->n[a] = (last >> UMBRA_CELL_SHIFT) + 1;
        mc->vdims[a] = vol->dims[a];
        mc->imax[a] = last;
        cells *= mc->n[a];
    }
    mc->minmax = malloc((size_t)cells * 2 * sizeof(float));
    mc->empty = calloc((size_t)cells, 1);
    if (!mc->minmax || !mc->empty) {
        umbra_macrocells_free(mc);
        umbra_error_set("out of memory for the empty-space cells");
        return NULL;
    }
    mc->data = vol->data;
    mc->type = vol->type;
    build_job job = {vol, mc};
    umbra_pool_run(pool, mc->n[2], build_slab, &job);
    return mc;
}

int umbra_macrocells_match(const umbra_macrocells *mc, const umbra_volume *vol)
{
    return mc && mc->data == vol->data && mc->type == vol->type && mc->vdims[0] == vol->dims[0] &&
           mc->vdims[1] == vol->dims[1] && mc->vdims[2] == vol->dims[2];
}

void umbra_macrocells_classify(umbra_macrocells *mc, const umbra_lut *lut, int none_empty)
{
    if (none_empty) {
        memset(mc->empty, 0, (size_t)(mc->n[0] * mc->n[1] * mc->n[2]));
        return;
    }
    /* opaque[i] counts table entries < i with any opacity, so a range of
     * entries has opacity iff the count changes across it. */
    int n = lut->n;
    int *count = malloc((size_t)(n + 1) * sizeof *count);
    int64_t cells = mc->n[0] * mc->n[1] * mc->n[2];
    if (!count) {                      /* cannot classify: skip nothing */
        for (int64_t c = 0; c < cells; c++) mc->empty[c] = 0;
        return;
    }
    count[0] = 0;
    for (int i = 0; i < n; i++) count[i + 1] = count[i] + (lut->sigma[i] > 0.f);
    for (int64_t c = 0; c < cells; c++) {
        float lo = (mc->minmax[2 * c] - lut->lo) * lut->scale;
        float hi = (mc->minmax[2 * c + 1] - lut->lo) * lut->scale;
        if (!(lo == lo) || !(hi == hi)) { mc->empty[c] = 0; continue; }   /* NaN data */
        lo = lo < -4.f ? -4.f : lo > (float)n ? (float)n : lo;
        hi = hi < -4.f ? -4.f : hi > (float)n ? (float)n : hi;
        /* Interpolation reads entries floor(u) and floor(u)+1; one more on
         * each side absorbs rounding in the sampler. */
        int a = (int)floorf(lo) - 1, b = (int)floorf(hi) + 2;
        if (a < 0) a = 0;
        if (b > n - 1) b = n - 1;
        if (a > n - 1) a = n - 1;
        if (b < 0) b = 0;
        mc->empty[c] = count[b + 1] - count[a] == 0;
    }
    free(count);
}

void umbra_macrocells_free(umbra_macrocells *mc)
{
    if (!mc) return;
    free(mc->minmax);
    free(mc->empty);
    free(mc);
}

/* Merge the two neighbouring runs with the smallest gap between them. */
static void merge_closest(float *ta, float *tb, int *n)
{
    int best = 0;
    for (int i = 1; i + 1 < *n; i++)
        if (ta[i + 1] - tb[i] < ta[best + 1] - tb[best]) best = i;
    tb[best] = tb[best + 1];
    for (int i = best + 1; i + 1 < *n; i++) { ta[i] = ta[i + 1]; tb[i] = tb[i + 1]; }
    (*n)--;
}

int umbra_macrocell_ray_runs(const umbra_macrocells *mc, const float base[3], const float step[3],
                             float t0, float t1, float *ta, float *tb, int max_runs)
{
    /* 3D DDA over the cells the segment passes, in index space. */
    const float S = (float)(1 << UMBRA_CELL_SHIFT);
    int64_t c[3];
    float tnext[3], tdelta[3], p[3], smax = 0.f;
    int dir[3], n = 0, open = 0;
    for (int a = 0; a < 3; a++) {
        p[a] = base[a] + step[a] * t0;
        c[a] = (int64_t)floorf(p[a] / S);
        if (c[a] < 0) c[a] = 0;
        if (c[a] > mc->n[a] - 1) c[a] = mc->n[a] - 1;
        float as = fabsf(step[a]);
        if (as > smax) smax = as;
        if (step[a] > 0.f) { dir[a] = 1; tnext[a] = t0 + ((float)(c[a] + 1) * S - p[a]) / step[a]; tdelta[a] = S / step[a]; }
        else if (step[a] < 0.f) { dir[a] = -1; tnext[a] = t0 + ((float)c[a] * S - p[a]) / step[a]; tdelta[a] = -S / step[a]; }
        else { dir[a] = 0; tnext[a] = INFINITY; tdelta[a] = INFINITY; }
    }
    float t = t0;
    for (int guard = 0; t < t1 && guard < 1 << 20; guard++) {
        int a = tnext[0] < tnext[1] ? (tnext[0] < tnext[2] ? 0 : 2) : (tnext[1] < tnext[2] ? 1 : 2);
        float tn = tnext[a] < t1 ? tnext[a] : t1;
        int full = !mc->empty[c[0] + mc->n[0] * (c[1] + mc->n[1] * c[2])];
        if (full && !open) {
            if (n == max_runs) merge_closest(ta, tb, &n);
            ta[n] = t;
            tb[n] = tn;
            n++;
            open = 1;
        } else if (full) {
            tb[n - 1] = tn;
        } else {
            open = 0;
        }
        c[a] += dir[a];
        if (c[a] < 0 || c[a] >= mc->n[a]) break;
        t = tnext[a];
        tnext[a] += tdelta[a];
    }
    /* A voxel of margin: the DDA's float cell choice and the sampler's
     * clamped one may disagree right at a boundary. */
    float margin = smax > 0.f ? 1.f / smax : 0.f;
    for (int i = 0; i < n; i++) {
        ta[i] = ta[i] - margin > t0 ? ta[i] - margin : t0;
        tb[i] = tb[i] + margin < t1 ? tb[i] + margin : t1;
    }
    /* Margins may make neighbours touch: merge them. */
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (m > 0 && ta[i] <= tb[m - 1]) { if (tb[i] > tb[m - 1]) tb[m - 1] = tb[i]; continue; }
        ta[m] = ta[i];
        tb[m] = tb[i];
        m++;
    }
    return m;
}

int umbra_macrocell_ray_range(const umbra_macrocells *mc, const float base[3], const float step[3],
                              float t0, float t1, float *ta, float *tb)
{
    float a[2], b[2];
    int n = umbra_macrocell_ray_runs(mc, base, step, t0, t1, a, b, 2);
    if (n == 0) return 0;
    *ta = a[0];
    *tb = b[n - 1];
    return 1;
}
