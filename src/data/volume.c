/* volume.c -- volume storage in native types, trilinear sampling,
 * gradients and statistics (DESIGN 1 and 6). */
#include "data/volume.h"
#include "base/mem.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const struct { const char *name; size_t size; } type_info[UMBRA_TYPE_COUNT] = {
    [UMBRA_UINT8] = {"uint8", 1},   [UMBRA_INT8] = {"int8", 1},
    [UMBRA_UINT16] = {"uint16", 2}, [UMBRA_INT16] = {"int16", 2},
    [UMBRA_UINT32] = {"uint32", 4}, [UMBRA_INT32] = {"int32", 4},
    [UMBRA_FLOAT32] = {"float32", 4}, [UMBRA_FLOAT64] = {"float64", 8},
};

size_t umbra_type_size(umbra_type t)
{
    return (unsigned)t < UMBRA_TYPE_COUNT ? type_info[t].size : 0;
}

const char *umbra_type_name(umbra_type t)
{
    return (unsigned)t < UMBRA_TYPE_COUNT ? type_info[t].name : "invalid";
}

int umbra_type_parse(const char *name, umbra_type *type)
{
    static const struct { const char *alias; umbra_type t; } aliases[] = {
        {"uchar", UMBRA_UINT8}, {"u8", UMBRA_UINT8}, {"char", UMBRA_INT8},
        {"i8", UMBRA_INT8}, {"ushort", UMBRA_UINT16}, {"u16", UMBRA_UINT16},
        {"short", UMBRA_INT16}, {"i16", UMBRA_INT16}, {"uint", UMBRA_UINT32},
        {"u32", UMBRA_UINT32}, {"int", UMBRA_INT32}, {"i32", UMBRA_INT32},
        {"float", UMBRA_FLOAT32}, {"f32", UMBRA_FLOAT32},
        {"double", UMBRA_FLOAT64}, {"f64", UMBRA_FLOAT64},
    };
    for (int t = 0; t < UMBRA_TYPE_COUNT; t++)
        if (!strcasecmp(name, type_info[t].name)) { *type = (umbra_type)t; return 0; }
    for (size_t i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
        if (!strcasecmp(name, aliases[i].alias)) { *type = aliases[i].t; return 0; }
    return -1;
}

/* The caches' keys (umbra.h): one counter for the process, so no two
 * volume states, even of volumes at the same address, share a number. */
static atomic_uint_fast64_t generations = 1;

static uint64_t next_generation(void)
{
    return (uint64_t)atomic_fetch_add(&generations, 1);
}

/* The byte count of a volume, checked: -1 with a message for an invalid
 * type, a dim below 1 or a count that overflows. */
static int checked_bytes(umbra_type type, const int64_t dims[3], uint64_t *bytes)
{
    uint64_t count = 1;
    if ((unsigned)type >= UMBRA_TYPE_COUNT) return umbra_error_set("invalid voxel type %d", (int)type);
    for (int a = 0; a < 3; a++) {
        if (dims[a] < 1)
            return umbra_error_set("volume dimension %c is %lld; it must be at least 1",
                                   "xyz"[a], (long long)dims[a]);
        if (!um_mul_u64(count, (uint64_t)dims[a], &count)) count = UINT64_MAX;
    }
    if (!um_mul_u64(count, type_info[type].size, bytes) || *bytes > (uint64_t)SIZE_MAX)
        return umbra_error_set("a volume of %lld x %lld x %lld voxels is too large to address",
                               (long long)dims[0], (long long)dims[1], (long long)dims[2]);
    return 0;
}

const char *umbra_space_name(umbra_space s)
{
    return s == UMBRA_SPACE_NONE ? "none" : s == UMBRA_SPACE_LPS ? "LPS" : "invalid";
}

/* The largest deviation of D^T D from the identity. */
static double orthonormal_error(const double d[3][3])
{
    double e = 0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double dot = d[0][a] * d[0][b] + d[1][a] * d[1][b] + d[2][a] * d[2][b];
            e = fmax(e, fabs(dot - (a == b)));
        }
    return isfinite(e) ? e : INFINITY;
}

int umbra_volume_orthonormal(const umbra_volume *vol)
{
    return orthonormal_error(vol->directions) <= 1e-6;
}

int um_volume_frame(const umbra_volume *vol, double d[3][3])
{
    int identity = 1;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            d[r][c] = vol->directions[r][c];
            identity &= d[r][c] == (r == c);
        }
    if (identity) return 0;
    if (orthonormal_error(d) <= 1e-12) return 1;
    /* The polar factor by Newton's iteration X <- (X + X^-T) / 2, which
     * keeps the sign of the determinant (a reflection stays one). */
    for (int it = 0; it < 100; it++) {
        double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
                     d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                     d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
        if (!(fabs(det) > 1e-9) || !isfinite(det)) break;
        double cof[3][3];       /* cofactors: X^-T = cof / det */
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
                int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
                cof[r][c] = d[r1][c1] * d[r2][c2] - d[r1][c2] * d[r2][c1];
            }
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) d[r][c] = 0.5 * (d[r][c] + cof[r][c] / det);
        if (orthonormal_error(d) <= 1e-14) return 1;
    }
    if (orthonormal_error(d) <= 1e-9) return 1;
    for (int r = 0; r < 3; r++)          /* degenerate (parallel axes): the index frame */
        for (int c = 0; c < 3; c++) d[r][c] = r == c;
    return 0;
}

static void set_geometry(umbra_volume *vol, umbra_type type, const int64_t dims[3])
{
    vol->type = type;
    for (int a = 0; a < 3; a++) {
        vol->dims[a] = dims[a];
        vol->spacing[a] = 1.0;
        vol->directions[a][a] = 1.0;
    }
    vol->generation = next_generation();
}

umbra_volume *umbra_volume_new(umbra_type type, const int64_t dims[3])
{
    uint64_t bytes;
    if (checked_bytes(type, dims, &bytes)) return NULL;
    char what[128];
    snprintf(what, sizeof what, "a %lld x %lld x %lld %s volume",
             (long long)dims[0], (long long)dims[1], (long long)dims[2], type_info[type].name);
    if (um_check_alloc(bytes, what)) return NULL;

    umbra_volume *vol = calloc(1, sizeof *vol);
    if (!vol) { umbra_error_set("out of memory"); return NULL; }
    vol->data = um_zalloc_big((size_t)bytes);
    if (!vol->data) {
        free(vol);
        umbra_error_set("out of memory allocating %s", what);
        return NULL;
    }
    set_geometry(vol, type, dims);
    return vol;
}

umbra_volume *umbra_volume_wrap(void *data, umbra_type type, const int64_t dims[3], int order,
                                const double spacing[3], const double origin[3],
                                const double directions[3][3],
                                void (*release)(void *user, void *data), void *user)
{
    uint64_t bytes;
    if (!data || !dims) { umbra_error_set("umbra_volume_wrap needs the data and its dims"); return NULL; }
    if (order != UMBRA_ORDER_X_FASTEST) {
        umbra_error_set(order == UMBRA_ORDER_Z_FASTEST
                            ? "umbra reads voxels x fastest in place: a z-fastest array (C order of (nx,ny,nz)) "
                              "must be transposed into x-fastest memory (C order of (nz,ny,nx)) first"
                            : "unknown memory order %d (umbra reads only UMBRA_ORDER_X_FASTEST)", order);
        return NULL;
    }
    if (checked_bytes(type, dims, &bytes)) return NULL;
    for (int a = 0; a < 3; a++)
        if (spacing && !(spacing[a] > 0 && isfinite(spacing[a]))) {
            umbra_error_set("the spacing along %c is %g; it must be a positive number", "xyz"[a], spacing[a]);
            return NULL;
        }
    umbra_volume *vol = calloc(1, sizeof *vol);
    if (!vol) { umbra_error_set("out of memory"); return NULL; }
    set_geometry(vol, type, dims);
    vol->data = data;
    vol->borrowed = 1;
    for (int a = 0; a < 3; a++) {
        if (spacing) vol->spacing[a] = spacing[a];
        if (origin) vol->origin[a] = origin[a];
        if (directions)
            for (int b = 0; b < 3; b++) vol->directions[a][b] = directions[a][b];
    }
    if (umbra_volume_stats(vol)) { free(vol); return NULL; }
    /* Only now: a failed wrap leaves data the caller's alone. */
    vol->release = release;
    vol->release_user = user;
    return vol;
}

int umbra_volume_modified(umbra_volume *vol)
{
    vol->generation = next_generation();
    if (!vol->have_stats) return 0;
    vol->have_stats = 0;
    return umbra_volume_stats(vol);
}

void umbra_volume_free(umbra_volume *vol)
{
    if (!vol) return;
    if (!vol->borrowed) free(vol->data);
    else if (vol->release) vol->release(vol->release_user, vol->data);
    free(vol);
}

int64_t umbra_volume_count(const umbra_volume *vol)
{
    return vol->dims[0] * vol->dims[1] * vol->dims[2];
}

size_t umbra_volume_bytes(const umbra_volume *vol)
{
    return (size_t)umbra_volume_count(vol) * umbra_type_size(vol->type);
}

/* One fetch function per type, so hot loops switch on the type once. */
#define FETCH(T, NAME) \
    static float NAME(const void *d, int64_t i) { return (float)((const T *)d)[i]; }
FETCH(uint8_t, fetch_u8)   FETCH(int8_t, fetch_i8)
FETCH(uint16_t, fetch_u16) FETCH(int16_t, fetch_i16)
FETCH(uint32_t, fetch_u32) FETCH(int32_t, fetch_i32)
FETCH(float, fetch_f32)    FETCH(double, fetch_f64)

um_fetch_fn um_fetch_for(umbra_type t)
{
    static const um_fetch_fn fns[UMBRA_TYPE_COUNT] = {
        fetch_u8, fetch_i8, fetch_u16, fetch_i16, fetch_u32, fetch_i32, fetch_f32, fetch_f64 };
    return fns[t];
}

static double get_flat(const umbra_volume *vol, int64_t i)
{
    const void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: return ((const uint8_t *)d)[i];
    case UMBRA_INT8: return ((const int8_t *)d)[i];
    case UMBRA_UINT16: return ((const uint16_t *)d)[i];
    case UMBRA_INT16: return ((const int16_t *)d)[i];
    case UMBRA_UINT32: return ((const uint32_t *)d)[i];
    case UMBRA_INT32: return ((const int32_t *)d)[i];
    case UMBRA_FLOAT32: return ((const float *)d)[i];
    case UMBRA_FLOAT64: return ((const double *)d)[i];
    default: return 0;
    }
}

double umbra_volume_get(const umbra_volume *vol, int64_t i, int64_t j, int64_t k)
{
    return get_flat(vol, i + vol->dims[0] * (j + vol->dims[1] * k));
}

static double clamp_round(double v, double lo, double hi)
{
    v = nearbyint(v);
    return v < lo ? lo : v > hi ? hi : v;
}

void umbra_volume_set(umbra_volume *vol, int64_t i, int64_t j, int64_t k, double v)
{
    int64_t n = i + vol->dims[0] * (j + vol->dims[1] * k);
    void *d = vol->data;
    switch (vol->type) {
    case UMBRA_UINT8: ((uint8_t *)d)[n] = (uint8_t)clamp_round(v, 0, 255); break;
    case UMBRA_INT8: ((int8_t *)d)[n] = (int8_t)clamp_round(v, -128, 127); break;
    case UMBRA_UINT16: ((uint16_t *)d)[n] = (uint16_t)clamp_round(v, 0, 65535); break;
    case UMBRA_INT16: ((int16_t *)d)[n] = (int16_t)clamp_round(v, -32768, 32767); break;
    case UMBRA_UINT32: ((uint32_t *)d)[n] = (uint32_t)clamp_round(v, 0, 4294967295.0); break;
    case UMBRA_INT32: ((int32_t *)d)[n] = (int32_t)clamp_round(v, -2147483648.0, 2147483647.0); break;
    case UMBRA_FLOAT32: ((float *)d)[n] = (float)v; break;
    case UMBRA_FLOAT64: ((double *)d)[n] = v; break;
    default: break;
    }
}

/* Split an index coordinate into cell index and fraction. A point on the
 * last node uses the last cell with fraction 1; a one-voxel axis has a
 * single node (next index = same index). */
static void cell_of(double x, int64_t n, int64_t *i0, int64_t *i1, double *f)
{
    int64_t i = (int64_t)floor(x);
    if (i > n - 2) i = n - 2;
    if (i < 0) i = 0;
    *i0 = i;
    *i1 = n > 1 ? i + 1 : i;
    *f = n > 1 ? x - (double)i : 0.0;
}

int umbra_volume_sample(const umbra_volume *vol, double x, double y, double z, double *value)
{
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; a++)
        if (!(p[a] >= 0.0 && p[a] <= (double)(vol->dims[a] - 1))) return 0;
    int64_t i0, i1, j0, j1, k0, k1;
    double fx, fy, fz;
    cell_of(x, vol->dims[0], &i0, &i1, &fx);
    cell_of(y, vol->dims[1], &j0, &j1, &fy);
    cell_of(z, vol->dims[2], &k0, &k1, &fz);
    /* lerp in x, then y, then z (DESIGN 1) */
    double c00 = umbra_volume_get(vol, i0, j0, k0) * (1 - fx) + umbra_volume_get(vol, i1, j0, k0) * fx;
    double c10 = umbra_volume_get(vol, i0, j1, k0) * (1 - fx) + umbra_volume_get(vol, i1, j1, k0) * fx;
    double c01 = umbra_volume_get(vol, i0, j0, k1) * (1 - fx) + umbra_volume_get(vol, i1, j0, k1) * fx;
    double c11 = umbra_volume_get(vol, i0, j1, k1) * (1 - fx) + umbra_volume_get(vol, i1, j1, k1) * fx;
    double c0 = c00 * (1 - fy) + c10 * fy, c1 = c01 * (1 - fy) + c11 * fy;
    *value = c0 * (1 - fz) + c1 * fz;
    return 1;
}

void umbra_volume_gradient(const umbra_volume *vol, double x, double y, double z, double g[3])
{
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; a++) {
        double hi = (double)(vol->dims[a] - 1);
        double q0[3] = {x, y, z}, q1[3] = {x, y, z}, v0 = 0, v1 = 0;
        q0[a] = fmax(p[a] - 1.0, 0.0);
        q1[a] = fmin(p[a] + 1.0, hi);
        if (q1[a] <= q0[a]) { g[a] = 0; continue; }
        umbra_volume_sample(vol, q0[0], q0[1], q0[2], &v0);
        umbra_volume_sample(vol, q1[0], q1[1], q1[2], &v1);
        g[a] = (v1 - v0) / ((q1[a] - q0[a]) * vol->spacing[a]);
    }
}

/* Percentiles come from a histogram: exact for 8- and 16-bit types (one
 * bin per value), to 1/65536 of the range for the others. */
enum { STATS_BINS = 65536 };

/* The histogram of an 8- or 16-bit integer volume, a bin per value
 * (value - base); every voxel is finite. One pass, no conversions; four
 * histograms (`part` apart) take every fourth voxel, so that runs of one
 * value (air) do not wait on one counter. */
#define RAW_HIST(T)                                                                    \
    static void raw_hist_##T(const T *d, int64_t n, int base, int64_t part, int64_t *h) \
    {                                                                                  \
        int64_t i = 0;                                                                 \
        for (; i + 4 <= n; i += 4) {                                                   \
            h[(int)d[i] - base]++;                                                     \
            h[part + (int)d[i + 1] - base]++;                                          \
            h[2 * part + (int)d[i + 2] - base]++;                                      \
            h[3 * part + (int)d[i + 3] - base]++;                                      \
        }                                                                              \
        for (; i < n; i++) h[(int)d[i] - base]++;                                      \
    }
RAW_HIST(uint8_t) RAW_HIST(int8_t) RAW_HIST(uint16_t) RAW_HIST(int16_t)

/* Voxels begin .. end-1 of an 8- or 16-bit volume into hist (4 parts of
 * bins), on a thread of its own: the counts are integers, so the threads'
 * sums are the same numbers in any order. */
typedef struct { const umbra_volume *vol; int64_t begin, end; int bins; int64_t *hist; } raw_hist_part;

static void *raw_hist_run(void *arg)
{
    const raw_hist_part *p = arg;
    const int64_t n = p->end - p->begin;
    const char *d = (const char *)p->vol->data + (size_t)p->begin * umbra_type_size(p->vol->type);
    switch (p->vol->type) {
    case UMBRA_UINT8: raw_hist_uint8_t((const uint8_t *)d, n, 0, p->bins, p->hist); break;
    case UMBRA_INT8: raw_hist_int8_t((const int8_t *)d, n, -128, p->bins, p->hist); break;
    case UMBRA_UINT16: raw_hist_uint16_t((const uint16_t *)d, n, 0, p->bins, p->hist); break;
    default: raw_hist_int16_t((const int16_t *)d, n, -32768, p->bins, p->hist); break;
    }
    return NULL;
}

/* The histogram of an 8- or 16-bit volume into hist[0 .. bins), on up to
 * one thread per core. The threads
 * take ranges of at least 4 M voxels (8-bit) or 32 M (16-bit, whose
 * histograms are 2 MiB a thread to clear and sum). 0, or -1 without
 * memory. */
static int raw_hist(const umbra_volume *vol, int64_t n, int bins, int threads, int64_t *hist)
{
    enum { MAX_THREADS = 8 };
    const int64_t per = umbra_type_size(vol->type) == 1 ? (int64_t)1 << 22 : (int64_t)1 << 25;
    int nt = threads > 0 ? threads : umbra_cpu_count();
    if (nt > MAX_THREADS) nt = MAX_THREADS;
    if (nt > n / per) nt = (int)(n / per);
    if (nt < 1) nt = 1;
    int64_t *parts = calloc((size_t)nt * 4 * (size_t)bins, sizeof *parts);
    if (!parts) return -1;
    raw_hist_part job[MAX_THREADS];
    pthread_t th[MAX_THREADS];
    int started[MAX_THREADS] = {0};
    for (int t = 0; t < nt; t++)
        job[t] = (raw_hist_part){vol, n * t / nt, n * (t + 1) / nt, bins, parts + (size_t)t * 4 * bins};
    for (int t = 1; t < nt; t++) started[t] = pthread_create(&th[t], NULL, raw_hist_run, &job[t]) == 0;
    raw_hist_run(&job[0]);
    for (int t = 1; t < nt; t++) {
        if (started[t]) pthread_join(th[t], NULL);
        else raw_hist_run(&job[t]);             /* no thread: here, then */
    }
    for (int b = 0; b < bins; b++) {
        int64_t c = 0;
        for (int k = 0; k < 4 * nt; k++) c += parts[(size_t)k * bins + b];
        hist[b] = c;
    }
    free(parts);
    return 0;
}

/* The other types in two passes, a loop per type (not a call per voxel
 * that switches on the type): the finite
 * voxels' range, sum and count; then their histogram over [base, base +
 * (BINS-1)/scale]. */
typedef struct { double lo, hi, sum; int64_t finite; } value_range;
#define WIDE_PASSES(T)                                                                        \
    static void range_##T(const T *d, int64_t n, value_range *r)                              \
    {                                                                                         \
        for (int64_t i = 0; i < n; i++) {                                                     \
            const double v = (double)d[i];                                                    \
            if (!isfinite(v)) continue;                                                       \
            if (v < r->lo) r->lo = v;                                                         \
            if (v > r->hi) r->hi = v;                                                         \
            r->sum += v;                                                                      \
            r->finite++;                                                                      \
        }                                                                                     \
    }                                                                                         \
    static void hist_##T(const T *d, int64_t n, double base, double scale, int64_t *hist)    \
    {                                                                                         \
        for (int64_t i = 0; i < n; i++) {                                                     \
            const double v = (double)d[i];                                                    \
            if (!isfinite(v)) continue;                                                       \
            /* Clamped before the cast: with a range of a few denormals the                   \
             * scale is infinite (and the cast of inf undefined). */                          \
            const double fb = (v - base) * scale;                                             \
            hist[fb >= STATS_BINS - 1 ? STATS_BINS - 1 : fb > 0 ? (int64_t)fb : 0]++;        \
        }                                                                                     \
    }
WIDE_PASSES(uint32_t) WIDE_PASSES(int32_t) WIDE_PASSES(float) WIDE_PASSES(double)

/* The foreground's range (NOTES, "The default transfer function"): the
 * histogram without its background, the large peak at the low end of the
 * range (air around a scan, the zeros of a sparse angiogram, an MRI's dark
 * noise). On a coarse histogram (at most COARSE bins; whole values for
 * integer types) of the voxels not yet excluded: the peak is the fullest bin
 * of the lowest quarter of their span, and it extends up to the first bin
 * where the count (a 3-bin mean) stops falling or drops below 1/1000 of the
 * peak. It is background when it holds at least 20% of those voxels and 1%
 * of all. When that peak is one bin at the minimum with an empty bin after
 * it (a CT's padding, -3024 or -2048 outside the scanner's field), the next
 * peak (the air) is tried too, at most three in all. fg_lo, fg_hi are the 1st and 99th percentiles of the
 * voxels above the excluded peaks; background is the highest value
 * excluded (below min when none was). */
enum { COARSE = 256 };

static void foreground_range(umbra_volume *vol, const int64_t *hist, int bins, double base,
                             double scale, double lo, double hi, int64_t finite, int exact)
{
    vol->background = lo - 1;
    vol->fg_lo = lo;
    vol->fg_hi = hi;
    if (finite == 0 || !(hi > lo)) return;
    /* Fine bin b holds values from base + b/scale; coarse bin c from
     * lo + c*width. */
    double width = (hi - lo) / COARSE;
    if (exact) width = ceil((hi - lo + 1) / COARSE);
    int nc = (int)ceil((hi - lo) / width + 1e-9) + 1;
    if (nc > COARSE + 1) nc = COARSE + 1;
    int64_t coarse[COARSE + 1] = {0};
    for (int b = 0; b < bins; b++) {
        if (!hist[b]) continue;
        double v = base + (scale > 0 ? b / scale : 0);
        int c = (int)((v - lo) / width);
        coarse[c < 0 ? 0 : c >= nc ? nc - 1 : c] += hist[b];
    }
    int start = 0;                          /* first coarse bin kept */
    int64_t left = finite;
    for (int round = 0; round < 3; round++) {
        while (start < nc && !coarse[start]) start++;
        int end = nc - 1;
        while (end > start && !coarse[end]) end--;
        if (end <= start) break;
        int peak = start;
        for (int c = start; c <= start + (end - start) / 4; c++)
            if (coarse[c] > coarse[peak]) peak = c;
        int v = peak;
        double prev = (double)coarse[peak];
        while (v + 1 <= end) {
            double m = 0;
            int k = 0;
            for (int d = 0; d <= 2 && v + d <= end; d++, k++) m += (double)coarse[v + d];
            m /= k;
            if (m >= prev && v > peak) break;
            if ((double)coarse[v + 1] < 1e-3 * (double)coarse[peak]) { v++; break; }
            prev = m;
            v++;
        }
        int64_t mass = 0;
        for (int c = start; c < v; c++) mass += coarse[c];
        if (v <= start || mass * 5 < left || mass * 100 < finite || mass >= left) break;
        left -= mass;
        vol->background = lo + v * width - (exact ? 1 : 0);
        /* Only padding (one value at the minimum, apart from the rest)
         * lets the next peak be tried. */
        if (v != start + 1 || coarse[v]) break;
        start = v;
    }
    /* The percentiles of the voxels above the background, on the fine bins. */
    int64_t above = 0, acc = 0;
    int first = 0;
    for (int b = 0; b < bins; b++)
        if (base + (scale > 0 ? b / scale : 0) > vol->background) { first = b; break; }
    for (int b = first; b < bins; b++) above += hist[b];
    if (above == 0) return;
    int64_t want01 = (int64_t)ceil(0.01 * (double)above), want99 = (int64_t)ceil(0.99 * (double)above);
    int got01 = 0;
    for (int b = first; b < bins; b++) {
        acc += hist[b];
        double x = base + (scale > 0 ? b / scale : 0);
        if (!got01 && acc >= want01 && acc > 0) { vol->fg_lo = x; got01 = 1; }
        if (acc >= want99 && acc > 0) { vol->fg_hi = x; break; }
    }
    vol->fg_lo = fmax(vol->fg_lo, lo);
    vol->fg_hi = fmin(vol->fg_hi, hi);
}

int umbra_volume_stats(umbra_volume *vol)
{
    return um_volume_stats_threads(vol, 0);
}

int um_volume_stats_threads(umbra_volume *vol, int threads)
{
    int64_t n = umbra_volume_count(vol);
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    int64_t finite = 0;
    int exact = umbra_type_size(vol->type) <= 2 && vol->type != UMBRA_FLOAT32;
    double base = exact ? (vol->type == UMBRA_INT8 ? -128 : vol->type == UMBRA_INT16 ? -32768 : 0) : 0;
    /* 8- and 16-bit values exactly, a bin per value; the others binned
     * over their range. 8-bit volumes take 256 bins: 65536 of them (four
     * times, 2 MiB) cost a one-shot render more in first touches of the
     * pages than the pass itself. */
    const int BINS = umbra_type_size(vol->type) == 1 ? 256 : STATS_BINS;
    int64_t *hist = calloc((size_t)BINS, sizeof *hist);
    if (!hist || (exact && raw_hist(vol, n, BINS, threads, hist))) {
        free(hist);
        return umbra_error_set("out of memory computing volume statistics");
    }
    if (exact) {
        /* The range and sum from the histogram: the same numbers as the
         * passes below give (a double sums integers exactly below 2^53,
         * which 2^37 voxels of 16 bits do not reach). */
        int64_t isum = 0;
        for (int b = 0; b < BINS; b++) {
            if (!hist[b]) continue;
            if (!finite) lo = base + b;
            hi = base + b;
            finite += hist[b];
            isum += hist[b] * (int64_t)(b + (int)base);
        }
        sum = (double)isum;
    } else {
        value_range r = {INFINITY, -INFINITY, 0, 0};
        switch (vol->type) {
        case UMBRA_UINT32: range_uint32_t(vol->data, n, &r); break;
        case UMBRA_INT32: range_int32_t(vol->data, n, &r); break;
        case UMBRA_FLOAT32: range_float(vol->data, n, &r); break;
        default: range_double(vol->data, n, &r); break;
        }
        lo = r.lo;
        hi = r.hi;
        sum = r.sum;
        finite = r.finite;
    }
    if (finite == 0) { lo = hi = 0; }
    vol->min = lo;
    vol->max = hi;
    vol->mean = finite ? sum / (double)finite : 0;

    double scale = exact ? 1.0 : (hi > lo ? (BINS - 1) / (hi - lo) : 0.0);
    if (!exact) {
        base = lo;
        switch (vol->type) {
        case UMBRA_UINT32: hist_uint32_t(vol->data, n, base, scale, hist); break;
        case UMBRA_INT32: hist_int32_t(vol->data, n, base, scale, hist); break;
        case UMBRA_FLOAT32: hist_float(vol->data, n, base, scale, hist); break;
        default: hist_double(vol->data, n, base, scale, hist); break;
        }
    }
    int64_t want01 = (int64_t)ceil(0.01 * finite), want99 = (int64_t)ceil(0.99 * finite), acc = 0;
    double p01 = lo, p99 = hi;
    int got01 = 0;
    for (int b = 0; b < BINS; b++) {
        acc += hist[b];
        double v = base + (scale > 0 ? b / scale : 0);
        if (!got01 && acc >= want01 && acc > 0) { p01 = v; got01 = 1; }
        if (acc >= want99 && acc > 0) { p99 = v; break; }
    }
    foreground_range(vol, hist, BINS, base, scale, lo, hi, finite, exact);
    free(hist);
    vol->p01 = fmax(p01, lo);
    vol->p99 = fmin(p99, hi);
    vol->have_stats = 1;
    return 0;
}

/* ---- Statistics of a volume held in parts (volume.h, um_stats_parts) ----
 * The passes of um_volume_stats_threads over a box of each part, so that
 * the combined numbers are the whole volume's. */
int um_stats_parts_init(um_stats_parts *p, umbra_type type)
{
    memset(p, 0, sizeof *p);
    p->type = type;
    p->exact = umbra_type_size(type) <= 2 && type != UMBRA_FLOAT32;
    p->bins = umbra_type_size(type) == 1 ? 256 : STATS_BINS;
    p->base = p->exact ? (type == UMBRA_INT8 ? -128 : type == UMBRA_INT16 ? -32768 : 0) : 0;
    p->lo = INFINITY;
    p->hi = -INFINITY;
    if (!(p->hist = calloc((size_t)p->bins, sizeof *p->hist)))
        return umbra_error_set("out of memory computing volume statistics");
    return 0;
}

void um_stats_parts_free(um_stats_parts *p)
{
    free(p->hist);
    p->hist = NULL;
}

/* Row (y, z) of box lo .. hi of vol: its first voxel and length. */
#define BOX_ROWS(vol, lo, hi, body)                                                            \
    for (int64_t z = (lo)[2]; z <= (hi)[2]; z++)                                                \
        for (int64_t y = (lo)[1]; y <= (hi)[1]; y++) {                                          \
            const int64_t n = (hi)[0] - (lo)[0] + 1;                                            \
            const char *row = (const char *)(vol)->data +                                       \
                (size_t)((z * (vol)->dims[1] + y) * (vol)->dims[0] + (lo)[0]) * umbra_type_size((vol)->type); \
            body;                                                                               \
        }

void um_stats_parts_range(um_stats_parts *p, const umbra_volume *vol, const int64_t lo[3], const int64_t hi[3])
{
    if (p->exact) return;
    value_range r = {p->lo, p->hi, p->sum, p->finite};
    BOX_ROWS(vol, lo, hi, {
        switch (vol->type) {
        case UMBRA_UINT32: range_uint32_t((const uint32_t *)row, n, &r); break;
        case UMBRA_INT32: range_int32_t((const int32_t *)row, n, &r); break;
        case UMBRA_FLOAT32: range_float((const float *)row, n, &r); break;
        default: range_double((const double *)row, n, &r); break;
        }
    })
    p->lo = r.lo;
    p->hi = r.hi;
    p->sum = r.sum;
    p->finite = r.finite;
}

void um_stats_parts_hist(um_stats_parts *p, const umbra_volume *vol, const int64_t lo[3], const int64_t hi[3])
{
    if (!p->exact) {
        if (p->finite == 0) { p->lo = p->hi = 0; }
        p->base = p->lo;
        p->scale = p->hi > p->lo ? (p->bins - 1) / (p->hi - p->lo) : 0.0;
    }
    const int base = (int)p->base;
    BOX_ROWS(vol, lo, hi, {
        switch (vol->type) {
        case UMBRA_UINT8: raw_hist_uint8_t((const uint8_t *)row, n, base, 0, p->hist); break;
        case UMBRA_INT8: raw_hist_int8_t((const int8_t *)row, n, base, 0, p->hist); break;
        case UMBRA_UINT16: raw_hist_uint16_t((const uint16_t *)row, n, base, 0, p->hist); break;
        case UMBRA_INT16: raw_hist_int16_t((const int16_t *)row, n, base, 0, p->hist); break;
        case UMBRA_UINT32: hist_uint32_t((const uint32_t *)row, n, p->base, p->scale, p->hist); break;
        case UMBRA_INT32: hist_int32_t((const int32_t *)row, n, p->base, p->scale, p->hist); break;
        case UMBRA_FLOAT32: hist_float((const float *)row, n, p->base, p->scale, p->hist); break;
        default: hist_double((const double *)row, n, p->base, p->scale, p->hist); break;
        }
    })
}

void um_stats_parts_finish(const um_stats_parts *p, umbra_volume *vol)
{
    double lo = p->lo, hi = p->hi, sum = p->sum;
    int64_t finite = p->finite;
    if (p->exact) {
        int64_t isum = 0;
        finite = 0;
        for (int b = 0; b < p->bins; b++) {
            if (!p->hist[b]) continue;
            if (!finite) lo = p->base + b;
            hi = p->base + b;
            finite += p->hist[b];
            isum += p->hist[b] * (int64_t)(b + (int)p->base);
        }
        sum = (double)isum;
    }
    if (finite == 0) { lo = hi = 0; }
    vol->min = lo;
    vol->max = hi;
    vol->mean = finite ? sum / (double)finite : 0;
    const double scale = p->exact ? 1.0 : p->scale, base = p->exact ? p->base : lo;
    int64_t want01 = (int64_t)ceil(0.01 * finite), want99 = (int64_t)ceil(0.99 * finite), acc = 0;
    double p01 = lo, p99 = hi;
    int got01 = 0;
    for (int b = 0; b < p->bins; b++) {
        acc += p->hist[b];
        double v = base + (scale > 0 ? b / scale : 0);
        if (!got01 && acc >= want01 && acc > 0) { p01 = v; got01 = 1; }
        if (acc >= want99 && acc > 0) { p99 = v; break; }
    }
    foreground_range(vol, p->hist, p->bins, base, scale, lo, hi, finite, p->exact);
    vol->p01 = fmax(p01, lo);
    vol->p99 = fmin(p99, hi);
    vol->have_stats = 1;
}
