/* label_cells.c -- the label values of each macrocell (label_cells.h). */
#include "render/skip/label_cells.h"
#include "base/pool.h"
#include "umbra.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_VALUE = 65535 };

typedef struct {
    const umbra_volume *vol;
    um_label_cells *lc;
    uint32_t *count;                 /* per cell */
    uint16_t **slab;                 /* per layer of cells: its cells' lists, in cell order */
    uint64_t **seen;                 /* per worker: a bit per value */
    atomic_int bad;                  /* a value outside 0..65535 was met */
    atomic_llong bad_value;
    atomic_int oom;
    atomic_int maxval;
} cells_job;

/* Fold the voxels of one row into the worker's bitmap; returns -1 (and
 * the value) at one outside 0..65535. */
#define SCAN_ROW(T)                                                                        \
    static int scan_row_##T(const T *row, int64_t n, uint64_t *seen, int *hi, long long *badv) \
    {                                                                                      \
        for (int64_t i = 0; i < n; i++) {                                                  \
            const long long v = (long long)row[i];                                         \
            if (v < 0 || v > MAX_VALUE) { *badv = v; return -1; }                          \
            seen[v >> 6] |= 1ull << (v & 63);                                              \
            if (v > *hi) *hi = (int)v;                                                     \
        }                                                                                  \
        return 0;                                                                          \
    }
SCAN_ROW(uint8_t) SCAN_ROW(int8_t) SCAN_ROW(uint16_t) SCAN_ROW(int16_t) SCAN_ROW(uint32_t) SCAN_ROW(int32_t)

static int scan_row(const umbra_volume *vol, int64_t at, int64_t n, uint64_t *seen, int *hi, long long *badv)
{
    const void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: return scan_row_uint8_t((const uint8_t *)d + at, n, seen, hi, badv);
    case UMBRA_INT8: return scan_row_int8_t((const int8_t *)d + at, n, seen, hi, badv);
    case UMBRA_UINT16: return scan_row_uint16_t((const uint16_t *)d + at, n, seen, hi, badv);
    case UMBRA_INT16: return scan_row_int16_t((const int16_t *)d + at, n, seen, hi, badv);
    case UMBRA_UINT32: return scan_row_uint32_t((const uint32_t *)d + at, n, seen, hi, badv);
    default: return scan_row_int32_t((const int32_t *)d + at, n, seen, hi, badv);
    }
}

static inline int64_t last_voxel(int64_t first, int64_t n)
{
    return first + (1 << UM_CELL_SHIFT) < n - 1 ? first + (1 << UM_CELL_SHIFT) : n - 1;
}

/* The cells of layer ck: each cell's voxels into the bitmap, then the set
 * bits out as its list (and cleared). */
static void build_layer(void *ctx, int64_t ck, int worker)
{
    cells_job *job = ctx;
    const umbra_volume *vol = job->vol;
    um_label_cells *lc = job->lc;
    if (atomic_load(&job->bad) || atomic_load(&job->oom)) return;
    uint64_t *seen = job->seen[worker];
    const int64_t nx = vol->dims[0], ny = vol->dims[1];
    const int64_t z0 = ck << UM_CELL_SHIFT, z1 = last_voxel(z0, vol->dims[2]);
    size_t len = 0, cap = 0;
    uint16_t *out = NULL;
    int hi = 0;
    for (int64_t cj = 0; cj < lc->n[1]; cj++) {
        const int64_t y0 = cj << UM_CELL_SHIFT, y1 = last_voxel(y0, ny);
        for (int64_t ci = 0; ci < lc->n[0]; ci++) {
            const int64_t x0 = ci << UM_CELL_SHIFT, x1 = last_voxel(x0, nx);
            long long badv = 0;
            for (int64_t z = z0; z <= z1; z++)
                for (int64_t y = y0; y <= y1; y++)
                    if (scan_row(vol, x0 + nx * (y + ny * z), x1 - x0 + 1, seen, &hi, &badv)) {
                        atomic_store(&job->bad_value, badv);
                        atomic_store(&job->bad, 1);
                        free(out);
                        return;
                    }
            uint32_t n = 0;
            for (int w = 0; w < (MAX_VALUE + 1) / 64; w++) {
                uint64_t bits = seen[w];
                if (!bits) continue;
                seen[w] = 0;
                while (bits) {
                    const int b = __builtin_ctzll(bits);
                    bits &= bits - 1;
                    if (len == cap) {
                        cap = cap ? 2 * cap : 256;
                        uint16_t *t = realloc(out, cap * sizeof *t);
                        if (!t) { free(out); atomic_store(&job->oom, 1); return; }
                        out = t;
                    }
                    out[len++] = (uint16_t)(w * 64 + b);
                    n++;
                }
            }
            job->count[ci + lc->n[0] * (cj + lc->n[1] * ck)] = n;
        }
    }
    job->slab[ck] = out;
    int cur = atomic_load(&job->maxval);
    while (hi > cur && !atomic_compare_exchange_weak(&job->maxval, &cur, hi)) {}
}

um_label_cells *um_label_cells_build(const umbra_volume *vol, um_pool *pool)
{
    const umbra_type t = vol->type;
    if (t != UMBRA_UINT8 && t != UMBRA_INT8 && t != UMBRA_UINT16 && t != UMBRA_INT16 && t != UMBRA_UINT32 &&
        t != UMBRA_INT32) {
        umbra_error_set("a label map must hold integers (uint8, uint16, uint32, int8, int16 or int32 data), not %s: "
                        "its values are label numbers, which are not interpolated", umbra_type_name(t));
        return NULL;
    }
    um_label_cells *lc = calloc(1, sizeof *lc);
    if (!lc) { umbra_error_set("out of memory for the label cells"); return NULL; }
    int64_t cells = 1;
    for (int a = 0; a < 3; a++) {
        const int64_t last = vol->dims[a] > 1 ? vol->dims[a] - 2 : 0;
        lc->n[a] = (last >> UM_CELL_SHIFT) + 1;
        lc->vdims[a] = vol->dims[a];
        cells *= lc->n[a];
    }
    const int nw = um_pool_threads(pool);
    cells_job job = {.vol = vol, .lc = lc};
    atomic_init(&job.bad, 0);
    atomic_init(&job.bad_value, 0);
    atomic_init(&job.oom, 0);
    atomic_init(&job.maxval, 0);
    job.count = calloc((size_t)cells, sizeof *job.count);
    job.slab = calloc((size_t)lc->n[2], sizeof *job.slab);
    job.seen = calloc((size_t)nw, sizeof *job.seen);
    int ok = job.count && job.slab && job.seen;
    for (int w = 0; ok && w < nw; w++) ok = (job.seen[w] = calloc((MAX_VALUE + 1) / 64, sizeof(uint64_t))) != NULL;
    if (ok) um_pool_run(pool, lc->n[2], build_layer, &job);
    if (!ok || atomic_load(&job.oom)) {
        umbra_error_set("out of memory for the label cells");
        ok = 0;
    } else if (atomic_load(&job.bad)) {
        umbra_error_set("the label map holds the value %lld: label values must be whole numbers from 0 to 65535",
                        (long long)atomic_load(&job.bad_value));
        ok = 0;
    }
    if (ok) {
        uint64_t total = 0;
        for (int64_t c = 0; c < cells; c++) total += job.count[c];
        lc->first = malloc(((size_t)cells + 1) * sizeof *lc->first);
        lc->list = malloc((total ? (size_t)total : 1) * sizeof *lc->list);
        if (total > UINT32_MAX || !lc->first || !lc->list) {
            umbra_error_set("out of memory for the label cells");
            ok = 0;
        }
    }
    if (ok) {
        uint32_t at = 0;
        const int64_t per_layer = lc->n[0] * lc->n[1];
        for (int64_t ck = 0; ck < lc->n[2]; ck++) {
            uint32_t layer = 0;
            for (int64_t c = ck * per_layer; c < (ck + 1) * per_layer; c++) {
                lc->first[c] = at + layer;
                layer += job.count[c];
            }
            if (layer) memcpy(lc->list + at, job.slab[ck], layer * sizeof *lc->list);
            at += layer;
        }
        lc->first[cells] = at;
        lc->maxval = atomic_load(&job.maxval);
        lc->data = vol->data;
        lc->generation = vol->generation;
        lc->type = vol->type;
    }
    for (int64_t ck = 0; job.slab && ck < lc->n[2]; ck++) free(job.slab[ck]);
    for (int w = 0; job.seen && w < nw; w++) free(job.seen[w]);
    free(job.slab);
    free(job.seen);
    free(job.count);
    if (!ok) { um_label_cells_free(lc); return NULL; }
    return lc;
}

int um_label_cells_match(const um_label_cells *lc, const umbra_volume *vol)
{
    return lc && lc->data == vol->data && lc->generation == vol->generation && lc->type == vol->type &&
           lc->vdims[0] == vol->dims[0] && lc->vdims[1] == vol->dims[1] && lc->vdims[2] == vol->dims[2];
}

void um_label_cells_free(um_label_cells *lc)
{
    if (!lc) return;
    free(lc->first);
    free(lc->list);
    free(lc->touch);
    free(lc->touch_vis);
    free(lc);
}

void um_label_cells_mark(const um_label_cells *lc, const float *tab, int nvals, uint8_t *empty, int only,
                         uint8_t *media)
{
    const int64_t cells = lc->n[0] * lc->n[1] * lc->n[2];
    for (int64_t c = 0; c < cells; c++) {
        int visible = 0;
        for (uint32_t i = lc->first[c]; i < lc->first[c + 1] && !visible; i++)
            visible = lc->list[i] < nvals && tab[4 * (size_t)lc->list[i]] > 0.f;
        media[c] = (uint8_t)((!only && !empty[c] ? UM_MEDIUM_TF : 0) | (visible ? UM_MEDIUM_LABELS : 0));
        if (visible) empty[c] = 0;
        else if (only) empty[c] = 1;
    }
}

typedef struct {
    const umbra_volume *vol;
    const float *tab;
    uint32_t *bits;
} touch_job;

/* The value of voxel at of the label volume (checked: 0..65535). */
static inline int32_t label_at(const umbra_volume *vol, int64_t at)
{
    const void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: return ((const uint8_t *)d)[at];
    case UMBRA_INT8: return ((const int8_t *)d)[at];
    case UMBRA_UINT16: return ((const uint16_t *)d)[at];
    case UMBRA_INT16: return ((const int16_t *)d)[at];
    case UMBRA_UINT32: return (int32_t)((const uint32_t *)d)[at];
    default: return ((const int32_t *)d)[at];
    }
}

/* Whether voxel at or one of its +y, +z, +y+z neighbours (dy, dz: 0 on a
 * size-1 axis) has a visible value. */
static inline int touch_column(const touch_job *job, int64_t at, int64_t dy, int64_t dz)
{
    const umbra_volume *vol = job->vol;
    const float *tab = job->tab;
    return tab[4 * (size_t)label_at(vol, at)] > 0.f || tab[4 * (size_t)label_at(vol, at + dy)] > 0.f ||
           tab[4 * (size_t)label_at(vol, at + dz)] > 0.f || tab[4 * (size_t)label_at(vol, at + dy + dz)] > 0.f;
}

/* Layer z of the touch bits, row by row: each cell's two columns of
 * four, the second carried over as the next cell's first. */
static void touch_layer(void *ctx, int64_t z, int worker)
{
    (void)worker;
    const touch_job *job = ctx;
    const umbra_volume *vol = job->vol;
    const int64_t nx = vol->dims[0], ny = vol->dims[1], nz = vol->dims[2];
    const int64_t dy = ny > 1 ? nx : 0, dz = nz > 1 ? nx * ny : 0;
    const int64_t zc = z < nz - 1 ? z : (nz > 1 ? nz - 2 : 0);   /* cells clamp at the last */
    for (int64_t y = 0; y < ny; y++) {
        const int64_t yc = y < ny - 1 ? y : (ny > 1 ? ny - 2 : 0);
        const int64_t at = nx * (yc + ny * zc), out = nx * (y + ny * z);
        if (nx == 1) {
            if (touch_column(job, at, dy, dz)) __atomic_fetch_or(&job->bits[out >> 5], 1u << (out & 31), __ATOMIC_RELAXED);
            continue;
        }
        int a = touch_column(job, at, dy, dz), t = 0;
        for (int64_t x = 0; x < nx; x++) {
            if (x < nx - 1) {
                const int b = touch_column(job, at + x + 1, dy, dz);
                t = a || b;
                a = b;
            }                            /* x = nx - 1: the cell at nx - 2's */
            if (t) __atomic_fetch_or(&job->bits[(out + x) >> 5], 1u << ((out + x) & 31), __ATOMIC_RELAXED);
        }
    }
}

const uint32_t *um_label_cells_touch(um_label_cells *lc, const umbra_volume *vol, const float *tab, int nvals,
                                     um_pool *pool)
{
    const size_t nwords = (size_t)((nvals + 63) / 64);
    uint64_t *vis = calloc(nwords ? nwords : 1, sizeof *vis);
    if (!vis) { umbra_error_set("out of memory for the label cells"); return NULL; }
    for (int v = 0; v < nvals; v++)
        if (tab[4 * (size_t)v] > 0.f) vis[v >> 6] |= 1ull << (v & 63);
    if (lc->touch && lc->touch_nvals == nvals && !memcmp(vis, lc->touch_vis, nwords * sizeof *vis)) {
        free(vis);
        return lc->touch;
    }
    free(lc->touch);
    free(lc->touch_vis);
    lc->touch_vis = vis;
    lc->touch_nvals = nvals;
    const int64_t count = vol->dims[0] * vol->dims[1] * vol->dims[2];
    lc->touch = calloc((size_t)(count >> 5) + 2, sizeof *lc->touch);
    if (!lc->touch) {
        umbra_error_set("out of memory for the label cells");
        return NULL;
    }
    touch_job job = {.vol = vol, .tab = tab, .bits = lc->touch};
    um_pool_run(pool, vol->dims[2], touch_layer, &job);
    return lc->touch;
}
