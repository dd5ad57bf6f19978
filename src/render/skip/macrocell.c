/* macrocell.c -- min/max cells for empty-space skipping (macrocell.h). */
#include "render/skip/macrocell.h"
#include "base/pool.h"
#include "render/core/classify.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const umbra_volume *vol;
    um_macrocells *mc;
    float *rows;                /* per worker: the min and max of each voxel x over a row of cells */
} build_job;

/* Cell (ci,cj,ck) covers voxels [8c, 8c+8] on each axis: a sample whose
 * cell is c reads voxels up to 8c+8. */
static inline int64_t last_voxel(int64_t first, int64_t n)
{
    return first + (1 << UM_CELL_SHIFT) < n - 1 ? first + (1 << UM_CELL_SHIFT) : n - 1;
}

/* Folds a row's voxels into lo and hi, voxel by voxel (NaN voxels never
 * count): the loop vectorises. */
#define FOLD_ROW(T)                                                              \
    static void fold_row_##T(const T *row, int64_t nx, float *lo, float *hi)     \
    {                                                                            \
        for (int64_t i = 0; i < nx; i++) {                                       \
            const float v = (float)row[i];                                       \
            lo[i] = v < lo[i] ? v : lo[i];                                       \
            hi[i] = v > hi[i] ? v : hi[i];                                       \
        }                                                                        \
    }
FOLD_ROW(uint8_t) FOLD_ROW(int8_t) FOLD_ROW(uint16_t) FOLD_ROW(int16_t)
FOLD_ROW(uint32_t) FOLD_ROW(int32_t) FOLD_ROW(float) FOLD_ROW(double)

static void fold_row(const umbra_volume *vol, int64_t y, int64_t z, float *lo, float *hi)
{
    const int64_t nx = vol->dims[0], at = nx * (y + vol->dims[1] * z);
    const void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: fold_row_uint8_t((const uint8_t *)d + at, nx, lo, hi); break;
    case UMBRA_INT8: fold_row_int8_t((const int8_t *)d + at, nx, lo, hi); break;
    case UMBRA_UINT16: fold_row_uint16_t((const uint16_t *)d + at, nx, lo, hi); break;
    case UMBRA_INT16: fold_row_int16_t((const int16_t *)d + at, nx, lo, hi); break;
    case UMBRA_UINT32: fold_row_uint32_t((const uint32_t *)d + at, nx, lo, hi); break;
    case UMBRA_INT32: fold_row_int32_t((const int32_t *)d + at, nx, lo, hi); break;
    case UMBRA_FLOAT32: fold_row_float((const float *)d + at, nx, lo, hi); break;
    default: fold_row_double((const double *)d + at, nx, lo, hi); break;
    }
}

/* The cells of layer ck, a row of cells (along x) at a time: the 9 x 9
 * rows of voxels they cover folded voxel by voxel, then each cell's 9
 * columns of the fold: a loop the compiler vectorises, where a cell-by-cell
 * fold (9 voxels innermost) reads every face twice and does not vectorise
 * (docs/perf-log.md, "Empty-space skipping"). */
static void build_slab(void *ctx, int64_t ck, int worker)
{
    build_job *job = ctx;
    const umbra_volume *vol = job->vol;
    um_macrocells *mc = job->mc;
    const int64_t nx = vol->dims[0];
    float *lo = job->rows + (size_t)worker * (size_t)nx * 2, *hi = lo + nx;
    const int64_t z0 = ck << UM_CELL_SHIFT, z1 = last_voxel(z0, vol->dims[2]);
    for (int64_t cj = 0; cj < mc->n[1]; cj++) {
        const int64_t y0 = cj << UM_CELL_SHIFT, y1 = last_voxel(y0, vol->dims[1]);
        for (int64_t x = 0; x < nx; x++) { lo[x] = INFINITY; hi[x] = -INFINITY; }
        for (int64_t z = z0; z <= z1; z++)
            for (int64_t y = y0; y <= y1; y++) fold_row(vol, y, z, lo, hi);
        float *out = mc->minmax + 2 * mc->n[0] * (cj + mc->n[1] * ck);
        for (int64_t ci = 0; ci < mc->n[0]; ci++) {
            const int64_t x0 = ci << UM_CELL_SHIFT, x1 = last_voxel(x0, nx);
            float mn = INFINITY, mx = -INFINITY;
            for (int64_t x = x0; x <= x1; x++) {
                if (lo[x] < mn) mn = lo[x];
                if (hi[x] > mx) mx = hi[x];
            }
            out[2 * ci] = mn;
            out[2 * ci + 1] = mx;
        }
    }
}

um_macrocells *um_macrocells_build(const umbra_volume *vol, um_pool *pool)
{
    um_macrocells *mc = calloc(1, sizeof *mc);
    if (!mc) { umbra_error_set("out of memory for the empty-space cells"); return NULL; }
    int64_t cells = 1;
    for (int a = 0; a < 3; a++) {
        int64_t last = vol->dims[a] > 1 ? vol->dims[a] - 2 : 0;   /* highest cell index a sample uses */
        mc->n[a] = (last >> UM_CELL_SHIFT) + 1;
        mc->vdims[a] = vol->dims[a];
        mc->imax[a] = last;
        cells *= mc->n[a];
    }
    mc->minmax = malloc((size_t)cells * 2 * sizeof(float));
    mc->empty = calloc((size_t)cells + 3, 1);   /* + 3: the vector kernels read 4 bytes at a cell */
    if (!mc->minmax || !mc->empty) {
        um_macrocells_free(mc);
        umbra_error_set("out of memory for the empty-space cells");
        return NULL;
    }
    mc->data = vol->data;
    mc->generation = vol->generation;
    mc->type = vol->type;
    build_job job = {vol, mc, malloc((size_t)um_pool_threads(pool) * (size_t)vol->dims[0] * 2 * sizeof(float))};
    if (!job.rows) {
        um_macrocells_free(mc);
        umbra_error_set("out of memory for the empty-space cells");
        return NULL;
    }
    um_pool_run(pool, mc->n[2], build_slab, &job);
    free(job.rows);
    return mc;
}

int um_macrocells_match(const um_macrocells *mc, const umbra_volume *vol)
{
    return mc && mc->data == vol->data && mc->generation == vol->generation && mc->type == vol->type && mc->vdims[0] == vol->dims[0] &&
           mc->vdims[1] == vol->dims[1] && mc->vdims[2] == vol->dims[2];
}

void um_macrocells_classify(um_macrocells *mc, const um_lut *lut, int none_empty)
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
        /* (lut->margin: the pre-integrated table's entries reach further) */
        lo = lo < -4.f ? -4.f : lo > (float)n ? (float)n : lo;
        hi = hi < -4.f ? -4.f : hi > (float)n ? (float)n : hi;
        /* Interpolation reads entries floor(u) and floor(u)+1; one more on
         * each side absorbs rounding in the sampler. */
        int a = (int)floorf(lo - lut->margin) - 1, b = (int)floorf(hi + lut->margin) + 2;
        if (a < 0) a = 0;
        if (b > n - 1) b = n - 1;
        if (a > n - 1) a = n - 1;
        if (b < 0) b = 0;
        mc->empty[c] = count[b + 1] - count[a] == 0;
    }
    free(count);
}

void um_macrocells_free(um_macrocells *mc)
{
    if (!mc) return;
    free(mc->minmax);
    free(mc->empty);
    free(mc);
}

void um_macrocell_merge_closest(float *ta, float *tb, int *n)
{
    int best = 0;
    for (int i = 1; i + 1 < *n; i++)
        if (ta[i + 1] - tb[i] < ta[best + 1] - tb[best]) best = i;
    tb[best] = tb[best + 1];
    for (int i = best + 1; i + 1 < *n; i++) { ta[i] = ta[i + 1]; tb[i] = tb[i + 1]; }
    (*n)--;
}

/* The DDA's float cell choice and the sampler's clamped one may disagree
 * right at a boundary: what it finds is widened by a voxel, in units of t. */
float um_macrocell_margin(const float step[3])
{
    float smax = 0.f;
    for (int a = 0; a < 3; a++)
        if (fabsf(step[a]) > smax) smax = fabsf(step[a]);
    return smax > 0.f ? 1.f / smax : 0.f;
}

/* A 3D DDA over the cells the segment [t0, t1] of the ray base + step t
 * (index space) passes. With max_runs > 0 it records the runs of
 * non-empty cells as um_macrocell_ray_runs does; with max_runs = 0 it
 * stops at the first non-empty cell and returns 1 with ta[0] = where the
 * segment enters it. The state is in scalars, not arrays indexed by the
 * axis, so that it stays in registers (with arrays, every step waits for
 * a store to reach the next load). */
static int walk(const um_macrocells *mc, const float base[3], const float step[3], float t0,
                float t1, float *ta, float *tb, int max_runs)
{
    const float S = (float)(1 << UM_CELL_SHIFT);
    int64_t c[3], inc[3];
    float tnext[3], tdelta[3];
    for (int a = 0; a < 3; a++) {
        float p = base[a] + step[a] * t0;
        /* Clamped to the cells as a float, before the conversion (NaN: 0). */
        const float f = floorf(p / S), last = (float)(mc->n[a] - 1);
        c[a] = f > 0.f ? (f < last ? (int64_t)f : mc->n[a] - 1) : 0;
        if (step[a] > 0.f) { inc[a] = 1; tnext[a] = t0 + ((float)(c[a] + 1) * S - p) / step[a]; tdelta[a] = S / step[a]; }
        else if (step[a] < 0.f) { inc[a] = -1; tnext[a] = t0 + ((float)c[a] * S - p) / step[a]; tdelta[a] = -S / step[a]; }
        else { inc[a] = 0; tnext[a] = INFINITY; tdelta[a] = INFINITY; }
    }
    int64_t cx = c[0], cy = c[1], cz = c[2];
    const int64_t nx = mc->n[0], ny = mc->n[1], nz = mc->n[2];
    const int64_t ix = inc[0], iy = inc[1] * nx, iz = inc[2] * nx * ny;
    float tx = tnext[0], ty = tnext[1], tz = tnext[2];
    const float dx = tdelta[0], dy = tdelta[1], dz = tdelta[2];
    const uint8_t *empty = mc->empty;
    int64_t cell = cx + nx * (cy + ny * cz);
    float t = t0;
    int n = 0, open = 0;
    for (int guard = 0; t < t1 && guard < 1 << 20; guard++) {
        int a = tx < ty ? (tx < tz ? 0 : 2) : (ty < tz ? 1 : 2);
        float tn = a == 0 ? tx : a == 1 ? ty : tz;
        if (tn > t1) tn = t1;
        if (!empty[cell]) {
            if (max_runs == 0) { ta[0] = t; return 1; }
            if (!open) {
                if (n == max_runs) um_macrocell_merge_closest(ta, tb, &n);
                ta[n] = t;
                n++;
                open = 1;
            }
            tb[n - 1] = tn;
        } else {
            open = 0;
        }
        if (a == 0) {
            cx += inc[0];
            if (cx < 0 || cx >= nx) break;
            cell += ix; t = tx; tx += dx;
        } else if (a == 1) {
            cy += inc[1];
            if (cy < 0 || cy >= ny) break;
            cell += iy; t = ty; ty += dy;
        } else {
            cz += inc[2];
            if (cz < 0 || cz >= nz) break;
            cell += iz; t = tz; tz += dz;
        }
    }
    return n;
}

int um_macrocell_ray_runs(const um_macrocells *mc, const float base[3], const float step[3],
                             float t0, float t1, float *ta, float *tb, int max_runs)
{
    int n = walk(mc, base, step, t0, t1, ta, tb, max_runs);
    return um_macrocell_runs_widen(step, t0, t1, ta, tb, n);
}

int um_macrocell_runs_widen(const float step[3], float t0, float t1, float *ta, float *tb, int n)
{
    const float margin = um_macrocell_margin(step);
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

/* Where the segment [t0, t1] first enters a non-empty cell, less the
 * margin; 0 if it never does. */
static int first_full(const um_macrocells *mc, const float base[3], const float step[3],
                      float t0, float t1, float *t)
{
    float margin = um_macrocell_margin(step), enter;
    if (!walk(mc, base, step, t0, t1, &enter, NULL, 0)) return 0;
    *t = enter - margin > t0 ? enter - margin : t0;
    return 1;
}

/* The first and the last non-empty cell, each found by walking in from
 * its end of the segment: the cells in between are not visited (a ray
 * through a dense middle visits a few cells, not all). */
int um_macrocell_ray_range(const um_macrocells *mc, const float base[3], const float step[3],
                              float t0, float t1, float *ta, float *tb)
{
    if (!first_full(mc, base, step, t0, t1, ta)) return 0;
    /* The same segment backwards: s = t0 + t1 - t. */
    float rbase[3], rstep[3], s;
    for (int a = 0; a < 3; a++) {
        rbase[a] = base[a] + step[a] * (t0 + t1);
        rstep[a] = -step[a];
    }
    if (!first_full(mc, rbase, rstep, t0, t1, &s)) s = t0;
    float b = t0 + t1 - s;
    *tb = b < t1 ? b : t1;
    if (*tb < *ta) *tb = *ta;
    return 1;
}
