/* render_slice.c -- half-angle slicing (Kniss, Premoze, Hansen, Ebert),
 * DESIGN 5. Slices are planes perpendicular to the half-angle vector s,
 * taken in order from the light side. For each slice, every view ray's
 * sample on that plane is shaded with the light read (bilinearly) from a
 * 2D light buffer perpendicular to l and composited into the eye buffer;
 * then the light buffer is attenuated by the slice. Eye rays are composited
 * front to back when the light is on the viewer's side (v.l >= 0), back to
 * front otherwise. Threads split each slice; slices stay in order.
 *
 * Each slice visits only the rays active on it (event lists, per row).
 * Light rays are parallel, and so are the eye rays of an orthographic
 * camera: a row's samples on a slice are then affine in the ray's place
 * in the row, and light_row / eye_row (vector kernels where the CPU has
 * them) take them W at a time. The rest -- segments the box clips,
 * perspective cameras, chromatic light -- goes through per-ray records
 * and batches (slice_sample, eye_flush). */
#include "render.h"
#include "macrocell.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

enum { ROWS_PER_TASK = 4, SLICE_RUNS = 6 };

/* The slicer's work arrays, in the renderer's scratch slots (kept between
 * frames). Event lists take six slots each, from EYE_ACT and LIGHT_ACT. */
enum { S_EYE, S_EYE_HOT, S_EYE_UV, S_EYE_REC, S_LIGHT, S_LIGHT_REC, S_L, S_TMP, S_CLIPPED, S_STAGE, S_EYE_ACT,
       S_LIGHT_ACT = S_EYE_ACT + 6, S_END = S_LIGHT_ACT + 6 };
_Static_assert((int)S_END <= (int)UMBRA_SCRATCH_SLOTS, "the renderer has too few scratch slots");

/* The default light buffer's finest resolution (see light_buffer_setup). */
#define LIGHT_TEXELS_PER_VOXEL 1.5

/* One ray, eye or light, with everything the slice loop needs as linear
 * functions of its parameter t (world units): computed once per frame,
 * and kept only for the rays that may visit a slice (records).
 * The slice loop reads each active eye ray once per slice, so what it
 * needs on every slice is kept apart (slice_hot, 36 bytes): for the slices
 * whose whole segment lies inside the box the sample position is p0 + k dp.
 * Light rays need no such record: they are parallel, and their samples on
 * a slice lie evenly along each row of the light buffer. The rest
 * (slice_ray) is read only at the box's faces, where the segment is
 * clipped. The rays' runs over non-empty cells go straight into the event
 * lists. */
typedef struct {
    float p0[3], dp[3];       /* index-space sample position on slice k: p0 + k dp */
    float seg;                /* length of one slice's segment on this ray */
    int32_t kin, kout;        /* slices whose segment lies wholly inside the box */
} slice_hot;

typedef struct {
    float base[3], step[3];   /* index-space position: base + step * t */
    float t0, t1;             /* where it is inside the volume's box */
    float tk0, dtk;           /* slice k's plane is crossed at t = tk0 + k dtk */
    float ub, us, vb, vs;     /* eye rays: light-buffer texel coords at t */
} slice_ray;

/* A ray's runs of slices over non-empty cells, in slice order. */
typedef struct { int n; int32_t kf[SLICE_RUNS], kl[SLICE_RUNS]; } slice_runs;

/* Eye rays: light-buffer texel coords on slice k (interior slices). */
typedef struct { float u0, du, v0, dv; } slice_uv;

/* Per row, what a slice has to visit. Each run of a ray over non-empty
 * cells is an event [kf, kl]; events enter the row's active list at their
 * first slice and leave after their last (or when their pixel is opaque),
 * so a slice costs what it samples, not the size of the image. */
typedef struct { int32_t x, kf, kl; } slice_event;

/* A row's events and its progress through them. 16 bytes, so that the
 * rows of one task (ROWS_PER_TASK = 4) fill one cache line and two workers
 * never write the same line. */
typedef struct { int32_t count, entered, nactive, pad; } row_state;

/* The event lists. A row's set-up task places its events (start[y], as
 * the tasks finish) and sorts them; only what is placed is touched. */
typedef struct {
    int64_t *start;           /* per row: its first event */
    atomic_llong used;        /* events placed so far */
    int32_t *first;           /* per row: the first and last slice its events visit (so */
    int32_t *last;            /* that slices skip the rows they miss), first > last: none */
    slice_event *ev;          /* each row's events sorted by kf */
    row_state *row;           /* per row: how many events it has, have entered, are active */
    int32_t *x, *kl;          /* per active event: its pixel or texel in the row, its last slice */
} active_rows;

typedef struct {
    umbra_frame *fr;
    umbra_image *img;
    double s[3];             /* slice normal */
    int front;               /* eye front to back */
    double d;                /* slice spacing along s (world) */
    double c_top;            /* s.x of the first slice */
    int32_t k;               /* current slice */
    int32_t nslices;
    slice_ray *eye;          /* records: eye_rec[pixel] (-1: none) */
    slice_hot *eye_hot;
    slice_uv *eye_uv;
    int32_t *eye_rec;
    atomic_llong eye_used, light_used;  /* records placed so far */
    slice_event *stage;             /* per worker stage_cap: a row's events before they are placed */
    size_t stage_cap;
    active_rows eye_act, light_act;
    /* light buffer */
    int lw, lh, channels;
    double lu[3], lv[3], lbase[3];  /* texel (i,j) centre: lbase + ts (i lu + j lv) */
    double ts;                      /* texel size (world) */
    float sl;                       /* s.l */
    float *L, *tmp;                 /* light per texel (channels each), blur scratch */
    slice_ray *light;               /* records: light_rec[texel] (-1: none) */
    int32_t *light_rec;
    /* Light ray (i, j)'s sample on slice k, where its segment is whole:
     * light_p + i light_du + j light_dv + k light_dk (index space). */
    double light_p[3], light_du[3], light_dv[3], light_dk[3];
    float light_seg, light_half[3]; /* a light segment's length; |half of it| per axis */
    int light_vector;               /* the vector kernels take the light rows */
    /* Orthographic camera: eye ray (x, y)'s sample on slice k, where its
     * segment is whole, is eye_p + x eye_du + y eye_dv + k eye_dk, and
     * its light-buffer texel coordinates likewise (u, v in uv[2]). */
    int eye_affine;                 /* eye_row takes the image rows */
    double eye_p[3], eye_du[3], eye_dv[3], eye_dk[3];
    double uv_p[2], uv_du[2], uv_dv[2], uv_dk[2];
    float eye_half[3];
    umbra_range_map *light_ranges, *eye_ranges;  /* while the rays are set up (parallel rays, vector DDA) */
    int32_t *clipped;               /* per worker, nclipped_max: light_row's and eye_row's clipped ones */
    int32_t nclipped_max;           /* max(lw, image width) + UMBRA_MAX_LANES */
    /* Forward-scattering blur: variance gained per slice, accumulated until
     * worth a blur; rows [blur_j0, blur_j1) are blurred. */
    double blur_var_per_slice, blur_var;
    umbra_view view;                /* orthographic: the same for every ray */
    int batch;                      /* samples per batch: the vector kernels' lanes */
    int light_is_nominal;           /* light segments have the table's length */
    float *kernel;
    int kradius, blur_j0, blur_j1;
    int64_t eye_task0, light_task0; /* the current slice's first task with rows to visit */
} slicer;

/* fmin and fmax of numbers (never NaN here), without the library calls. */
#define MIN2(a, b) ((a) < (b) ? (a) : (b))
#define MAX2(a, b) ((a) > (b) ? (a) : (b))

/* A ray's runs of non-empty cells as the vector DDA found them, not yet
 * widened. */
typedef struct { const float *ta, *tb; int n; } raw_runs;

/* Fill r for a ray org + t dir crossing slices c_k = c_top - k d, and
 * its runs of slices (runs->n 0: it visits none); its runs of non-empty
 * cells from pre, or (NULL) found here. */
static void ray_setup(const slicer *sl, const double org[3], const double dir[3], double t0, double t1,
                      int hit, int32_t nslices, slice_ray *r, slice_hot *h, const raw_runs *pre, slice_runs *runs)
{
    const umbra_volume *vol = sl->fr->vol;
    double so = v3_dot(org, sl->s), sd = v3_dot(dir, sl->s);
    runs->n = 0;
    r->tk0 = r->dtk = 0.f;
    h->kin = 1;
    h->kout = 0;
    /* A ray with no events is never read again: nothing more to set. */
    if (!hit || fabs(sd) < 1e-9 || (pre && pre->n == 0)) return;
    for (int a = 0; a < 3; a++) {
        r->base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        r->step[a] = (float)(dir[a] / vol->spacing[a]);
    }
    /* Slices are visited only where the ray passes non-empty cells; the
     * segments keep their geometry (clipped to the box, not to the cells). */
    float ta[SLICE_RUNS], tb[SLICE_RUNS];
    int n;
    if (pre) {
        memcpy(ta, pre->ta, (size_t)pre->n * sizeof *ta);
        memcpy(tb, pre->tb, (size_t)pre->n * sizeof *tb);
        n = umbra_macrocell_runs_widen(r->step, (float)t0, (float)t1, ta, tb, pre->n);
    } else {
        n = umbra_macrocell_ray_runs(sl->fr->mc, r->base, r->step, (float)t0, (float)t1, ta, tb, SLICE_RUNS);
    }
    if (n == 0) return;
    double tk0 = (sl->c_top - so) / sd, dtk = -sl->d / sd, seg = fabs(dtk);
    r->t0 = (float)t0;
    r->t1 = (float)t1;
    r->tk0 = (float)tk0;
    r->dtk = (float)dtk;
    h->seg = (float)seg;
    for (int a = 0; a < 3; a++) {
        h->p0[a] = (float)(r->base[a] + (double)r->step[a] * tk0);
        h->dp[a] = (float)((double)r->step[a] * dtk);
    }
    /* Interior slices: t0 + seg/2 <= tk0 + k dtk <= t1 - seg/2, kept a
     * hair inside so that rounding never counts a clipped segment whole. */
    double ka = (t0 + 0.5 * seg - tk0) / dtk, kb = (t1 - 0.5 * seg - tk0) / dtk;
    double klo = ceil(MIN2(ka, kb) + 1e-4), khi = floor(MAX2(ka, kb) - 1e-4);
    /* (NaN-proof: every bound is checked before a conversion) */
    h->kin = !(klo < nslices) ? nslices : klo < 0 ? 0 : (int32_t)klo;
    h->kout = !(khi > -1) ? -1 : khi > nslices - 1 ? nslices - 1 : (int32_t)khi;
    /* Slices whose segment [t_k - seg/2, t_k + seg/2] can meet each run;
     * one extra each way, the exact overlap is checked per sample. Slice
     * order runs against t when dtk < 0: store runs in slice order. */
    int32_t kf[SLICE_RUNS], kl[SLICE_RUNS];
    for (int i = 0; i < n; i++) {
        ka = (ta[i] - 0.5 * seg - tk0) / dtk;
        kb = (tb[i] + 0.5 * seg - tk0) / dtk;
        int slot = dtk > 0 ? i : n - 1 - i;
        /* Bounded on both sides before the conversions: a run past the
         * slices (kf > nslices, kl < -1) stays past them, and merges with
         * nothing, as it would unbounded. MAX2 and MIN2 take the bound
         * for NaN. */
        const double f = MAX2(floor(MIN2(ka, kb)) - 1, 0), g = MIN2(ceil(MAX2(ka, kb)) + 1, nslices - 1);
        kf[slot] = f > nslices + 1.0 ? nslices + 1 : (int32_t)f;
        kl[slot] = g < -2.0 ? -2 : (int32_t)g;
    }
    /* Neighbouring runs may overlap after the extra slices: merge them. */
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (m > 0 && kf[i] <= runs->kl[m - 1] + 1) {
            if (kl[i] > runs->kl[m - 1]) runs->kl[m - 1] = kl[i];
            continue;
        }
        runs->kf[m] = kf[i];
        runs->kl[m++] = kl[i];
    }
    runs->n = m;
}

/* Light buffer bilinear lookup at texel coordinates (u, v), clamped to the
 * buffer, which covers the whole projected volume plus a margin. */
static void light_at(const slicer *sl, float u, float v, float T[3])
{
    float umax = (float)(sl->lw - 1), vmax = (float)(sl->lh - 1);
    /* Written so that NaN clamps to 0 (never reaches the conversions). */
    u = u > 0.f ? (u < umax ? u : umax) : 0.f;
    v = v > 0.f ? (v < vmax ? v : vmax) : 0.f;
    int i = (int)u, j = (int)v;
    if (i > sl->lw - 2) i = sl->lw - 2;
    if (j > sl->lh - 2) j = sl->lh - 2;
    float fu = u - (float)i, fv = v - (float)j;
    int nc = sl->channels, dj = sl->lw * nc;
    const float *p = sl->L + ((size_t)j * sl->lw + i) * nc;
    for (int c = 0; c < nc; c++) {
        float a = (1.f - fu) * p[c] + fu * p[c + nc];
        float b = (1.f - fu) * p[c + dj] + fu * p[c + dj + nc];
        T[c] = (1.f - fv) * a + fv * b;
    }
    if (nc == 1) T[1] = T[2] = T[0];
}

/* The sample of ray r (segments seg long) on slice k where the box clips
 * the segment: its length, midpoint (ray parameter) and index position,
 * unclamped; 0 when the segment misses the box. */
static int clipped_sample(const slice_ray *r, float seg, int32_t k, float *len, float *m, float p[3])
{
    float tk = r->tk0 + (float)k * r->dtk;
    float lo = tk - 0.5f * seg, hi = tk + 0.5f * seg;
    float a = lo > r->t0 ? lo : r->t0, b = hi < r->t1 ? hi : r->t1;
    if (!(b > a)) return 0;
    *len = b - a;
    *m = 0.5f * (a + b);
    p[0] = r->base[0] + r->step[0] * *m;
    p[1] = r->base[1] + r->step[1] * *m;
    p[2] = r->base[2] + r->step[2] * *m;
    return 1;
}

/* The sample of eye ray h/r on slice k: the length of its segment (clipped
 * to the box) and its index position. Returns 0 when the segment misses
 * the volume or the sample lies in an empty cell (it would contribute
 * nothing), 1 for a whole segment, 2 for a clipped one, whose midpoint
 * (ray parameter) is then *m. */
static inline int slice_sample(const slicer *sl, const slice_hot *h, const slice_ray *r, int32_t k,
                               float *len, float *m, float p[3])
{
    const umbra_sampler *smp = &sl->fr->smp;
    const int whole = k >= h->kin && k <= h->kout;
    float x, y, z;
    /* Written out per axis: with loops over small arrays the compiler kept
     * everything in memory, and this ran at a quarter of the slicer's time. */
    if (whole) {
        const float kf = (float)k;
        *len = h->seg;
        x = h->p0[0] + kf * h->dp[0];
        y = h->p0[1] + kf * h->dp[1];
        z = h->p0[2] + kf * h->dp[2];
    } else {
        float q[3];
        if (!clipped_sample(r, h->seg, k, len, m, q)) return 0;
        x = q[0]; y = q[1]; z = q[2];
    }
    x = x < 0.f ? 0.f : x > smp->hi[0] ? smp->hi[0] : x;
    y = y < 0.f ? 0.f : y > smp->hi[1] ? smp->hi[1] : y;
    z = z < 0.f ? 0.f : z > smp->hi[2] ? smp->hi[2] : z;
    p[0] = x; p[1] = y; p[2] = z;
    if (umbra_macrocell_empty_at(sl->fr->mc, x, y, z)) return 0;
    return whole ? 1 : 2;
}

static int by_first_slice(const void *a, const void *b)
{
    int32_t ka = ((const slice_event *)a)->kf, kb = ((const slice_event *)b)->kf;
    return (ka > kb) - (ka < kb);
}

/* Place row y's n events (stage, in any order; its set-up task's): sorted
 * by their first slice, a counting sort over the row's range of slices,
 * or qsort where that range is wide. */
static void place_events(active_rows *ar, int64_t y, slice_event *stage, int32_t n)
{
    enum { SPAN_MAX = 4096 };
    int32_t lo = INT32_MAX, hi = INT32_MIN, last = -1;
    for (int32_t i = 0; i < n; i++) {
        if (stage[i].kf < lo) lo = stage[i].kf;
        if (stage[i].kf > hi) hi = stage[i].kf;
        if (stage[i].kl > last) last = stage[i].kl;
    }
    const int64_t at = atomic_fetch_add(&ar->used, n);
    ar->start[y] = at;
    ar->row[y] = (row_state){.count = n};
    ar->first[y] = n ? lo : INT32_MAX;
    ar->last[y] = last;
    if (!n) return;
    slice_event *e = ar->ev + at;
    const int64_t span = (int64_t)hi - lo + 1;
    if (span > SPAN_MAX) {
        qsort(stage, (size_t)n, sizeof *stage, by_first_slice);
        memcpy(e, stage, (size_t)n * sizeof *e);
        return;
    }
    int32_t pos[SPAN_MAX + 1];
    memset(pos, 0, (size_t)(span + 1) * sizeof *pos);
    for (int32_t i = 0; i < n; i++) pos[stage[i].kf - lo + 1]++;
    for (int64_t k = 0; k < span; k++) pos[k + 1] += pos[k];
    for (int32_t i = 0; i < n; i++) e[pos[stage[i].kf - lo]++] = stage[i];
}

/* The event lists of h rows, for at most `capacity` events (their rows'
 * set-up tasks place them). */
static int active_alloc(active_rows *ar, int h, int64_t capacity, umbra_scratch *sc, int slot)
{
    const char *what = "the slicer's event lists";
    if (umbra_check_alloc((uint64_t)capacity * (sizeof(slice_event) + 2 * sizeof(int32_t)), what)) return -1;
    ar->start = umbra_scratch_get(sc, slot, (size_t)h * sizeof(int64_t), what);
    ar->row = umbra_scratch_get(sc, slot + 1, (size_t)h * sizeof(row_state), what);
    ar->first = umbra_scratch_get(sc, slot + 2, (size_t)h * 2 * sizeof(int32_t), what);
    ar->ev = umbra_scratch_get(sc, slot + 3, (size_t)capacity * sizeof(slice_event), what);
    ar->x = umbra_scratch_get(sc, slot + 4, (size_t)capacity * sizeof(int32_t), what);
    ar->kl = umbra_scratch_get(sc, slot + 5, (size_t)capacity * sizeof(int32_t), what);
    if (!ar->start || !ar->row || !ar->first || !ar->ev || !ar->x || !ar->kl) return -1;
    ar->last = ar->first + h;
    atomic_init(&ar->used, 0);
    return 0;
}

/* Add the events of row y whose first slice is k to the row's list, which
 * starts at x + start[y] and kl + start[y]; returns its length. */
static int32_t active_update(active_rows *ar, int y, int32_t k)
{
    const slice_event *ev = ar->ev + ar->start[y];
    const int32_t count = ar->row[y].count;
    int32_t *x = ar->x + ar->start[y], *kl = ar->kl + ar->start[y];
    int32_t e = ar->row[y].entered, n = ar->row[y].nactive;
    for (; e < count && ev[e].kf <= k; e++, n++) {
        x[n] = ev[e].x;
        kl[n] = ev[e].kl;
    }
    ar->row[y].entered = e;
    ar->row[y].nactive = n;
    return n;
}

/* A slicer row's list and geometry on slice k: row y of active list ar,
 * whose sample of ray x lies at p + y dv + k dk + x du (whole segments). */
static umbra_slice_row slice_row(const slicer *sl, active_rows *ar, int y, int32_t k, const double p[3],
                                 const double du[3], const double dv[3], const double dk[3], const float half[3],
                                 int worker)
{
    umbra_slice_row r = {.n = active_update(ar, y, k), .k = k, .x = ar->x + ar->start[y], .kl = ar->kl + ar->start[y],
                         .clipped = sl->clipped + (size_t)worker * sl->nclipped_max};
    for (int a = 0; a < 3; a++) {
        r.base[a] = (float)(p[a] + (double)y * dv[a] + (double)k * dk[a]);
        r.du[a] = (float)du[a];
        r.half[a] = half[a];
        r.hi[a] = sl->fr->smp.hi[a];
    }
    return r;
}

/* One slice's samples, gathered from the active lists for the batch
 * kernels, with what compositing them needs. */
typedef struct {
    umbra_batch b;
    int got[UMBRA_BATCH];             /* slice_sample's answer: 1 whole, 2 clipped */
    float len[UMBRA_BATCH], m[UMBRA_BATCH];
    size_t at[UMBRA_BATCH];           /* pixel or texel */
} slice_batch;

static void batch_add(slice_batch *bt, const float p[3], int got, float len, float m, size_t at)
{
    int j = bt->b.n++;
    for (int ax = 0; ax < 3; ax++) bt->b.p[ax][j] = p[ax];
    bt->got[j] = got;
    bt->len[j] = len;
    bt->m[j] = m;
    bt->at[j] = at;
}

/* Value, class and gradient of a batch's samples. */
static void batch_classify(const slicer *sl, umbra_batch *b)
{
    const umbra_frame *fr = sl->fr;
    const umbra_sampler *smp = &fr->smp;
    if (fr->simd) { fr->simd->batch_classify(fr, b); return; }
    for (int j = 0; j < b->n; j++) {
        float p[3] = {b->p[0][j], b->p[1][j], b->p[2][j]}, grad[3] = {0, 0, 0};
        umbra_class c;
        b->value[j] = smp->sample(smp, p[0], p[1], p[2]);
        umbra_lut_lookup(&fr->lut, b->value[j], &c);
        b->sigma[j] = c.sigma;
        b->alpha[j] = c.alpha;
        if (fr->sh.needs_gradient && c.sigma > 0.f) umbra_sampler_gradient(smp, p[0], p[1], p[2], grad);
        for (int ch = 0; ch < 3; ch++) {
            b->rgb[ch][j] = c.rgb[ch];
            b->grad[ch][j] = grad[ch];
        }
    }
}

/* Composite a sample of colour rgb and opacity alpha into pixel out. */
static inline void composite(float out[4], const float rgb[3], float alpha, int front)
{
    if (front) {
        float w = (1.f - out[3]) * alpha;
        out[0] += w * rgb[0];
        out[1] += w * rgb[1];
        out[2] += w * rgb[2];
        out[3] += w;
    } else {
        out[0] = alpha * rgb[0] + (1.f - alpha) * out[0];
        out[1] = alpha * rgb[1] + (1.f - alpha) * out[1];
        out[2] = alpha * rgb[2] + (1.f - alpha) * out[2];
        out[3] = alpha + (1.f - alpha) * out[3];
    }
}

/* Ray x's sample on a slicer row (r->k): 1 with its point p (clamped into
 * the box) when its segment is whole and the point in a non-empty cell,
 * 0 otherwise; a clipped segment goes to the row's clipped list. The
 * vector kernels' row_points does the same. */
static int row_point(const umbra_macrocells *mc, umbra_slice_row *r, int32_t x, float p[3])
{
    const float fx = (float)x;
    int whole = 1;
    for (int a = 0; a < 3; a++) {
        p[a] = r->base[a] + fx * r->du[a];
        whole &= p[a] - r->half[a] >= 0.f && p[a] + r->half[a] <= r->hi[a];
    }
    if (!whole) {
        r->clipped[r->nclipped++] = x;
        return 0;
    }
    for (int a = 0; a < 3; a++) p[a] = p[a] < 0.f ? 0.f : p[a] > r->hi[a] ? r->hi[a] : p[a];
    if (umbra_macrocell_empty(mc, p)) return 0;
    r->samples++;
    return 1;
}

/* The active pixels of one image row on one slice take their samples
 * (umbra_eye_row; orthographic camera, one light channel, segments of the
 * table's length); those whose segment the box clips are left to the
 * caller. The vector kernels' eye_row does the same arithmetic. */
static void eye_row(const slicer *sl, umbra_eye_row *er)
{
    const umbra_frame *fr = sl->fr;
    const umbra_sampler *smp = &fr->smp;
    umbra_slice_row *r = &er->r;
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q++) {
        const int32_t x = r->x[q];
        float *out = er->rgba + 4 * (size_t)x, p[3];
        if (r->k > r->kl[q] || (er->front && out[3] >= fr->ert)) continue;   /* done: leaves the list */
        r->x[keep] = x;
        r->kl[keep++] = r->kl[q];
        if (!row_point(fr->mc, r, x, p)) continue;
        umbra_class c;
        umbra_lut_lookup(&fr->lut, smp->sample(smp, p[0], p[1], p[2]), &c);
        if (!(c.sigma > 0.f)) continue;
        float grad[3] = {0, 0, 0}, T[3], rgb[3];
        if (fr->sh.needs_gradient) umbra_sampler_gradient(smp, p[0], p[1], p[2], grad);
        /* The light that passed the slices before, dimmed by half this
         * sample's own segment. */
        light_at(sl, er->u0 + (float)x * er->dudx, er->v0 + (float)x * er->dvdx, T);
        float own = sqrtf(1.f - c.alpha);
        T[0] *= own; T[1] *= own; T[2] *= own;
        umbra_shade(&fr->sh, er->view, c.rgb, grad, T, rgb);
        composite(out, rgb, c.alpha, er->front);
    }
    r->n = keep;
}

/* Shade and composite the eye samples of a batch into their pixels. */
static void eye_flush(const slicer *sl, slice_batch *bt)
{
    const umbra_frame *fr = sl->fr;
    umbra_batch *b = &bt->b;
    const int32_t k = sl->k;
    const float half_light = 0.5f * (float)(sl->d / sl->sl);
    batch_classify(sl, b);
    for (int j = 0; j < b->n; j++) {
        float sigma = b->sigma[j], T[3];
        if (!(sigma > 0.f)) { b->T[0][j] = b->T[1][j] = b->T[2][j] = 1.f; continue; }
        /* A whole segment of the nominal length has the table's opacity. */
        float len = bt->len[j], own_alpha = b->alpha[j];
        if (!(fabsf(len - fr->lut.d) < 1e-6f * fr->lut.d)) b->alpha[j] = umbra_alpha_for(sigma, len);
        /* Light at the sample: the buffer holds the light that passed
         * the slices before this one; the sample sits half a light
         * segment inside its own slice. */
        const int32_t rec = sl->eye_rec[bt->at[j]];
        const slice_ray *r = &sl->eye[rec];
        const slice_uv *uv = &sl->eye_uv[rec];
        if (bt->got[j] == 1) light_at(sl, uv->u0 + (float)k * uv->du, uv->v0 + (float)k * uv->dv, T);
        else light_at(sl, r->ub + r->us * bt->m[j], r->vb + r->vs * bt->m[j], T);
        if (fr->lut.chroma) {
            float kc[3];
            umbra_lut_chroma(&fr->lut, b->value[j], kc);
            for (int ch = 0; ch < 3; ch++) T[ch] *= expf(-sigma * kc[ch] * half_light);
        } else {
            float own = sl->light_is_nominal ? sqrtf(1.f - own_alpha) : expf(-sigma * half_light);
            T[0] *= own; T[1] *= own; T[2] *= own;
        }
        for (int ch = 0; ch < 3; ch++) b->T[ch][j] = T[ch];
    }
    if (fr->simd && !fr->cam.perspective) fr->simd->batch_shade(fr, &sl->view, b);
    else
        for (int j = 0; j < b->n; j++) {
            if (!(b->sigma[j] > 0.f)) continue;
            umbra_view pv;
            const umbra_view *vw = &sl->view;
            if (fr->cam.perspective) {
                const slice_ray *r = &sl->eye[sl->eye_rec[bt->at[j]]];
                float v[3];
                for (int ax = 0; ax < 3; ax++) v[ax] = (float)(-r->step[ax] * fr->vol->spacing[ax]);
                umbra_view_init(&fr->sh, v, &pv);
                vw = &pv;
            }
            float rgb[3], c[3] = {b->rgb[0][j], b->rgb[1][j], b->rgb[2][j]};
            float g[3] = {b->grad[0][j], b->grad[1][j], b->grad[2][j]}, T[3] = {b->T[0][j], b->T[1][j], b->T[2][j]};
            umbra_shade(&fr->sh, vw, c, g, T, rgb);
            for (int ch = 0; ch < 3; ch++) b->out[ch][j] = rgb[ch];
        }
    for (int j = 0; j < b->n; j++) {
        if (!(b->sigma[j] > 0.f)) continue;
        float rgb[3] = {b->out[0][j], b->out[1][j], b->out[2][j]};
        composite(sl->img->rgba + 4 * bt->at[j], rgb, b->alpha[j], sl->front);
    }
    b->n = 0;
}

/* Image row y on the current slice with an orthographic camera: eye_row
 * (the vector kernels' where there are), then the clipped segments the
 * general way. Returns the samples taken. */
static int64_t eye_row_affine(slicer *sl, int y, int worker, slice_batch *bt)
{
    umbra_frame *fr = sl->fr;
    umbra_image *img = sl->img;
    const int32_t k = sl->k;
    umbra_eye_row er = {.rgba = img->rgba + 4 * (size_t)y * img->width, .L = sl->L, .lw = sl->lw, .lh = sl->lh,
                        .front = sl->front, .view = &sl->view};
    er.r = slice_row(sl, &sl->eye_act, y, k, sl->eye_p, sl->eye_du, sl->eye_dv, sl->eye_dk, sl->eye_half, worker);
    er.u0 = (float)(sl->uv_p[0] + (double)y * sl->uv_dv[0] + (double)k * sl->uv_dk[0]);
    er.v0 = (float)(sl->uv_p[1] + (double)y * sl->uv_dv[1] + (double)k * sl->uv_dk[1]);
    er.dudx = (float)sl->uv_du[0];
    er.dvdx = (float)sl->uv_du[1];
    if (fr->simd) fr->simd->eye_row(fr, &er);
    else eye_row(sl, &er);
    sl->eye_act.row[y].nactive = er.r.n;
    int64_t nsamples = er.r.samples;
    for (int32_t q = 0; q < er.r.nclipped; q++) {
        size_t pix = (size_t)y * img->width + er.r.clipped[q];
        const int32_t rec = sl->eye_rec[pix];
        float len, m = 0.f, p[3];
        int got = slice_sample(sl, &sl->eye_hot[rec], &sl->eye[rec], k, &len, &m, p);
        if (!got) continue;
        nsamples++;
        batch_add(bt, p, got, len, m, pix);
        if (bt->b.n == sl->batch) eye_flush(sl, bt);
    }
    return nsamples;
}

static void eye_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    task += sl->eye_task0;
    umbra_frame *fr = sl->fr;
    umbra_image *img = sl->img;
    const int32_t k = sl->k;
    int64_t nsamples = 0;
    slice_batch bt;
    memset(&bt, 0, sizeof bt);
    int y1 = (int)(task + 1) * ROWS_PER_TASK;
    if (y1 > img->height) y1 = img->height;
    for (int y = (int)task * ROWS_PER_TASK; y < y1; y++) {
        if (k < sl->eye_act.first[y] || k > sl->eye_act.last[y]) continue;
        if (sl->eye_affine) {
            nsamples += eye_row_affine(sl, y, worker, &bt);
            continue;
        }
        int32_t n = active_update(&sl->eye_act, y, k), keep = 0;
        int32_t *xs = sl->eye_act.x + sl->eye_act.start[y], *kls = sl->eye_act.kl + sl->eye_act.start[y];
        for (int32_t q = 0; q < n; q++) {
            size_t pix = (size_t)y * img->width + xs[q];
            if (k > kls[q] || (sl->front && img->rgba[4 * pix + 3] >= fr->ert)) continue;  /* done: leaves the list */
            xs[keep] = xs[q];
            kls[keep++] = kls[q];
            const int32_t rec = sl->eye_rec[pix];
            float len, m = 0.f, p[3];
            int got = slice_sample(sl, &sl->eye_hot[rec], &sl->eye[rec], k, &len, &m, p);
            if (!got) continue;
            nsamples++;
            batch_add(&bt, p, got, len, m, pix);
            if (bt.b.n == sl->batch) eye_flush(sl, &bt);
        }
        sl->eye_act.row[y].nactive = keep;
    }
    if (bt.b.n) eye_flush(sl, &bt);
    fr->count[worker].samples += nsamples;
}

/* Dim the light L of a texel by its sample at index point p, len long. */
static void light_sample(const slicer *sl, float *L, const float p[3], float len)
{
    const umbra_frame *fr = sl->fr;
    const umbra_sampler *smp = &fr->smp;
    float value = smp->sample(smp, p[0], p[1], p[2]), kc[3];
    umbra_class c;
    umbra_lut_lookup(&fr->lut, value, &c);
    if (!(c.sigma > 0.f)) return;
    if (fr->lut.chroma) {
        umbra_lut_chroma(&fr->lut, value, kc);
        for (int ch = 0; ch < 3; ch++) L[ch] *= expf(-c.sigma * kc[ch] * len);
    } else {
        L[0] *= sl->light_is_nominal && fabsf(len - fr->lut.d) < 1e-6f * fr->lut.d ? 1.f - c.alpha
                                                                                  : expf(-c.sigma * len);
    }
}

/* The active texels of one light row on one slice take their samples
 * (umbra_light_row); those whose segment the box clips are left to the
 * caller. The vector kernels' light_row does the same arithmetic. */
static void light_row(const slicer *sl, umbra_light_row *lr)
{
    umbra_slice_row *r = &lr->r;
    const int nc = sl->channels;
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q++) {
        const int32_t x = r->x[q];
        if (r->k > r->kl[q]) continue;
        /* Light that is (almost) gone stays gone: further slices could
         * only dim it more. Not with the blur, which brings light back. */
        float *L = lr->L + (size_t)x * nc, p[3];
        if (lr->fading && L[0] < UMBRA_LIGHT_GONE &&
            (nc == 1 || (L[1] < UMBRA_LIGHT_GONE && L[2] < UMBRA_LIGHT_GONE)))
            continue;
        r->x[keep] = x;
        r->kl[keep++] = r->kl[q];
        if (row_point(sl->fr->mc, r, x, p)) light_sample(sl, L, p, sl->light_seg);
    }
    r->n = keep;
}

static void light_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    task += sl->light_task0;
    umbra_frame *fr = sl->fr;
    const int32_t k = sl->k;
    const int nc = sl->channels;
    int64_t nsamples = 0;
    int j1 = (int)(task + 1) * ROWS_PER_TASK;
    if (j1 > sl->lh) j1 = sl->lh;
    for (int j = (int)task * ROWS_PER_TASK; j < j1; j++) {
        if (k < sl->light_act.first[j] || k > sl->light_act.last[j]) continue;
        umbra_light_row lr = {.L = sl->L + (size_t)j * sl->lw * nc, .fading = sl->blur_var_per_slice == 0};
        lr.r = slice_row(sl, &sl->light_act, j, k, sl->light_p, sl->light_du, sl->light_dv, sl->light_dk,
                         sl->light_half, worker);
        if (sl->light_vector) fr->simd->light_row(fr, &lr);
        else light_row(sl, &lr);
        sl->light_act.row[j].nactive = lr.r.n;
        nsamples += lr.r.samples;
        for (int32_t q = 0; q < lr.r.nclipped; q++) {
            size_t t = (size_t)j * sl->lw + lr.r.clipped[q];
            float len, m, p[3];
            if (!clipped_sample(&sl->light[sl->light_rec[t]], sl->light_seg, k, &len, &m, p)) continue;
            for (int a = 0; a < 3; a++) p[a] = p[a] < 0.f ? 0.f : p[a] > lr.r.hi[a] ? lr.r.hi[a] : p[a];
            if (umbra_macrocell_empty(fr->mc, p)) continue;
            nsamples++;
            light_sample(sl, sl->L + t * nc, p, len);
        }
    }
    fr->count[worker].light_samples += nsamples;
}

/* Forward scattering (Kniss et al. 2003): light spreads as it goes deeper.
 * The spread is a diffusion, so blurs compose by adding variances: the
 * variance owed per slice is accumulated and paid in one separable Gaussian
 * blur once it reaches two texels^2 -- the same total spread as a blur per
 * slice at a fraction of the cost. Only rows near the volume's footprint
 * are blurred; elsewhere the buffer is uniform and a blur changes nothing. */
static void blur_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    int nc = sl->channels, r = sl->kradius, j = sl->blur_j0 + (int)task;
    (void)worker;
    for (int i = 0; i < sl->lw; i++)
        for (int c = 0; c < nc; c++) {
            float acc = 0.f, wsum = 0.f;
            for (int q = -r; q <= r; q++) {
                int ii = i + q;
                if (ii < 0 || ii >= sl->lw) continue;
                acc += sl->kernel[q + r] * sl->L[((size_t)j * sl->lw + ii) * nc + c];
                wsum += sl->kernel[q + r];
            }
            sl->tmp[((size_t)j * sl->lw + i) * nc + c] = acc / wsum;
        }
}

static void blur_cols(void *ctx, int64_t i, int worker)
{
    slicer *sl = ctx;
    int nc = sl->channels, r = sl->kradius;
    (void)worker;
    for (int j = sl->blur_j0; j < sl->blur_j1; j++)
        for (int c = 0; c < nc; c++) {
            float acc = 0.f, wsum = 0.f;
            for (int q = -r; q <= r; q++) {
                int jj = j + q;
                if (jj < sl->blur_j0 || jj >= sl->blur_j1) continue;
                acc += sl->kernel[q + r] * sl->tmp[((size_t)jj * sl->lw + i) * nc + c];
                wsum += sl->kernel[q + r];
            }
            sl->L[((size_t)j * sl->lw + i) * nc + c] = acc / wsum;
        }
}

static int blur_light(slicer *sl, int last)
{
    sl->blur_var += sl->blur_var_per_slice;
    if (sl->blur_var < 2.0 && !(last && sl->blur_var > 0)) return 0;
    double sigma = sqrt(sl->blur_var);
    sl->blur_var = 0;
    sl->kradius = (int)ceil(3 * sigma);
    free(sl->kernel);
    sl->kernel = malloc((size_t)(2 * sl->kradius + 1) * sizeof(float));
    if (!sl->kernel) return umbra_error_set("out of memory for the light blur");
    for (int q = -sl->kradius; q <= sl->kradius; q++)
        sl->kernel[q + sl->kradius] = (float)exp(-0.5 * q * q / (sigma * sigma));
    /* Rows the light has met so far, plus the kernel's reach. */
    int j0 = sl->lh, j1 = 0;
    for (int j = 0; j < sl->lh; j++)
        if (sl->light_act.first[j] <= sl->k) { if (j < j0) j0 = j; j1 = j + 1; }
    sl->blur_j0 = j0 - sl->kradius < 0 ? 0 : j0 - sl->kradius;
    sl->blur_j1 = j1 + sl->kradius > sl->lh ? sl->lh : j1 + sl->kradius;
    if (sl->blur_j1 <= sl->blur_j0) return 0;
    umbra_pool_run(sl->fr->pool, sl->blur_j1 - sl->blur_j0, blur_rows, sl);
    umbra_pool_run(sl->fr->pool, sl->lw, blur_cols, sl);
    return 0;
}

/* Up to UMBRA_BATCH rays of one direction: their origins, where they meet
 * the box, and their runs. */
typedef struct {
    int n;
    double org[UMBRA_BATCH][3], t0[UMBRA_BATCH], t1[UMBRA_BATCH];
    int hit[UMBRA_BATCH];
    int have_runs;                           /* the vector DDA found them */
    float ta[UMBRA_BATCH * SLICE_RUNS], tb[UMBRA_BATCH * SLICE_RUNS];
    int nruns[UMBRA_BATCH];
    const float *range;                      /* the range map's for the batch's rays, or NULL */
    float ranges[2 * UMBRA_BATCH];           /* (where range points) */
} ray_batch;

/* The batch's runs by the vector DDA, where there is one (ray_setup's
 * scalar DDA finds them otherwise): the same runs, W rays at a time.
 * With a range map (ranges), each ray walks only the stretch between its
 * first and last non-empty cell: a B2 frame's rays walked three times
 * that, and a third of them met no such cell at all. */
static void batch_runs(const slicer *sl, const double dir[3], ray_batch *rb)
{
    const umbra_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    const umbra_macrocells *mc = fr->mc;
    rb->have_runs = fr->simd && (double)mc->n[0] * (double)mc->n[1] * (double)mc->n[2] < 2147483647.0;
    if (!rb->have_runs) return;
    float step[3], b[3][UMBRA_BATCH] = {{0}}, t0[UMBRA_BATCH] = {0}, t1[UMBRA_BATCH] = {0};
    const int crosses = !(fabs(v3_dot(dir, sl->s)) < 1e-9);   /* as ray_setup decides */
    for (int a = 0; a < 3; a++) step[a] = (float)(dir[a] / vol->spacing[a]);
    for (int q = 0; q < rb->n; q++) {
        for (int a = 0; a < 3; a++) b[a][q] = (float)((rb->org[q][a] - vol->origin[a]) / vol->spacing[a]);
        if (!rb->hit[q] || !crosses) continue;
        t0[q] = (float)rb->t0[q];
        t1[q] = (float)rb->t1[q];
        if (rb->range && !umbra_range_widen(rb->range + 2 * q, step, t0[q], t1[q], &t0[q], &t1[q]))
            t0[q] = t1[q] = 0.f;
    }
    fr->simd->walk_runs(mc, step, b[0], b[1], b[2], t0, t1, rb->n, SLICE_RUNS, rb->ta, rb->tb, rb->nruns);
}

/* ray_setup for ray q of the batch, ray x of its row: its runs become
 * events at stage + *nev. Returns whether it has any. */
static int batch_ray_setup(const slicer *sl, const ray_batch *rb, int q, const double dir[3], slice_ray *r,
                           slice_hot *h, int32_t x, slice_event *stage, int32_t *nev)
{
    raw_runs pre = {rb->ta + q * SLICE_RUNS, rb->tb + q * SLICE_RUNS, rb->nruns[q]};
    slice_runs runs;
    ray_setup(sl, rb->org[q], dir, rb->t0[q], rb->t1[q], rb->hit[q], sl->nslices, r, h, rb->have_runs ? &pre : NULL,
              &runs);
    for (int i = 0; i < runs.n; i++) stage[(*nev)++] = (slice_event){x, runs.kf[i], runs.kl[i]};
    return runs.n > 0;
}

/* Row y of a range map (2 floats a ray), malloc'd; NULL without a map or
 * memory (the rays then walk all of the box). */
static float *ranges_row(const umbra_range_map *map, int width, int y)
{
    float *r = map ? malloc((size_t)width * 2 * sizeof *r) : NULL;
    if (r) umbra_range_tile(map, 0, y, width, 1, r);
    return r;
}

/* Whether a ray whose range (2 floats, or NULL: none known) is this may
 * meet a non-empty cell. */
static int may_meet(const float *range)
{
    return !range || range[0] <= range[1];
}

/* Place the records of a row of w rays, ranges as ranges_row gives them:
 * rec[x] gets ray x's record, -1 for those that meet no non-empty cell.
 * Only rays with a record are set up: a frame first touches only those
 * records (B2: 68 K of 262 K eye rays, 124 K of 182 K light rays), where
 * it touched 65 MB of records for all of them. */
static void place_records(atomic_llong *used, const float *ranges, int w, int32_t *rec)
{
    int32_t n = 0;
    for (int x = 0; x < w; x++) n += may_meet(ranges ? ranges + 2 * x : NULL);
    int32_t at = (int32_t)atomic_fetch_add(used, n);
    for (int x = 0; x < w; x++) rec[x] = may_meet(ranges ? ranges + 2 * x : NULL) ? at++ : -1;
}

/* The next batch of a row's rays with records, from *x on: their x in
 * xs (rb->n of them, 0 at the row's end), their ranges in the batch (from
 * the row's ranges, or none). The rays passed over meet no non-empty
 * cell: they are not walked or set up at all (B6's half-angle frames
 * spent a fifth of their time on such rays). */
static int next_batch(const int32_t *rec, const float *ranges, int w, int *x, ray_batch *rb, int32_t *xs)
{
    rb->n = 0;
    for (; *x < w && rb->n < UMBRA_BATCH; (*x)++) {
        if (rec[*x] < 0) continue;
        if (ranges) memcpy(rb->ranges + 2 * rb->n, ranges + 2 * *x, 2 * sizeof(float));
        xs[rb->n++] = *x;
    }
    rb->range = ranges ? rb->ranges : NULL;
    return rb->n;
}

/* Set up light ray j's row of the light buffer (a pool task). */
static void light_ray_row(void *ctx, int64_t j, int worker)
{
    slicer *sl = ctx;
    const double *l = sl->fr->l;
    ray_batch rb;
    float *ranges = ranges_row(sl->light_ranges, sl->lw, (int)j);
    int32_t *rec = sl->light_rec + (size_t)j * sl->lw, nev = 0;
    slice_event *stage = sl->stage + (size_t)worker * sl->stage_cap;
    place_records(&sl->light_used, ranges, sl->lw, rec);
    int32_t xs[UMBRA_BATCH];
    for (int i = 0; i < sl->lw;) {
        if (!next_batch(rec, ranges, sl->lw, &i, &rb, xs)) break;
        for (int q = 0; q < rb.n; q++) {
            for (int a = 0; a < 3; a++)
                rb.org[q][a] = sl->lbase[a] + sl->ts * (xs[q] * sl->lu[a] + (double)j * sl->lv[a]);
            rb.t0[q] = rb.t1[q] = 0;
            rb.hit[q] = umbra_box_clip(sl->fr->vol, rb.org[q], l, -INFINITY, &rb.t0[q], &rb.t1[q]);
        }
        batch_runs(sl, l, &rb);
        for (int q = 0; q < rb.n; q++) {
            slice_hot unused;   /* light rays' samples come from light_p... */
            batch_ray_setup(sl, &rb, q, l, &sl->light[rec[xs[q]]], &unused, xs[q], stage, &nev);
        }
    }
    free(ranges);
    place_events(&sl->light_act, j, stage, nev);
}

/* Set up the eye rays of image row y (a pool task). */
static void eye_ray_row(void *ctx, int64_t y, int worker)
{
    slicer *sl = ctx;
    umbra_frame *fr = sl->fr;
    ray_batch rb;
    double dir[3];
    float *ranges = ranges_row(sl->eye_ranges, sl->img->width, (int)y);
    int32_t *rec = sl->eye_rec + (size_t)y * sl->img->width, nev = 0;
    slice_event *stage = sl->stage + (size_t)worker * sl->stage_cap;
    place_records(&sl->eye_used, ranges, sl->img->width, rec);
    /* The rays that meet the box, as the ray caster counts them: an
     * orthographic camera's by the row (its rays without a record are not
     * clipped at all), a perspective one's (all rays have records) by the
     * batches. */
    int64_t hits = 0;
    if (!fr->cam.perspective) {
        int xa, xb;
        umbra_camera_row_hits(&fr->cam, fr->vol, (int)y, &xa, &xb);
        hits = xb >= xa ? xb - xa + 1 : 0;
    }
    int32_t xs[UMBRA_BATCH];
    for (int x = 0; x < sl->img->width;) {
        if (!next_batch(rec, ranges, sl->img->width, &x, &rb, xs)) break;
        for (int q = 0; q < rb.n; q++) {
            umbra_camera_ray(&fr->cam, xs[q] + 0.5, (double)y + 0.5, rb.org[q], dir);
            rb.t0[q] = rb.t1[q] = 0;
            rb.hit[q] = umbra_box_clip(fr->vol, rb.org[q], dir, 0.0, &rb.t0[q], &rb.t1[q]);
            if (fr->cam.perspective) hits += rb.hit[q];
        }
        rb.have_runs = 0;
        if (!fr->cam.perspective) batch_runs(sl, dir, &rb);   /* one direction for all */
        for (int q = 0; q < rb.n; q++) {
            const int32_t at = rec[xs[q]];
            slice_ray *r = &sl->eye[at];
            double rel[3];
            if (fr->cam.perspective) umbra_camera_ray(&fr->cam, xs[q] + 0.5, (double)y + 0.5, rb.org[q], dir);
            if (!batch_ray_setup(sl, &rb, q, dir, r, &sl->eye_hot[at], xs[q], stage, &nev)) continue;  /* never visited */
            for (int a = 0; a < 3; a++) rel[a] = rb.org[q][a] - sl->lbase[a];
            r->ub = (float)(v3_dot(rel, sl->lu) / sl->ts);
            r->us = (float)(v3_dot(dir, sl->lu) / sl->ts);
            r->vb = (float)(v3_dot(rel, sl->lv) / sl->ts);
            r->vs = (float)(v3_dot(dir, sl->lv) / sl->ts);
            slice_uv *uv = &sl->eye_uv[at];
            uv->u0 = (float)(r->ub + (double)r->us * r->tk0);
            uv->du = (float)((double)r->us * r->dtk);
            uv->v0 = (float)(r->vb + (double)r->vs * r->tk0);
            uv->dv = (float)((double)r->vs * r->dtk);
        }
    }
    free(ranges);
    fr->count[worker].rays += hits;
    place_events(&sl->eye_act, y, stage, nev);
}

/* Where the light rays' samples lie: light ray (i, j) starts at texel
 * (i, j)'s centre, lbase + ts (i lu + j lv), and crosses slice k at
 * tk0 + k dtk (as ray_setup has it), so its sample there is affine in
 * i, j and k. */
static void light_geometry(slicer *sl)
{
    const umbra_volume *vol = sl->fr->vol;
    const double *l = sl->fr->l;
    double sd = v3_dot(l, sl->s), dtk = -sl->d / sd;
    double lbs = v3_dot(sl->lbase, sl->s), lus = v3_dot(sl->lu, sl->s), lvs = v3_dot(sl->lv, sl->s);
    sl->light_seg = (float)fabs(dtk);
    for (int a = 0; a < 3; a++) {
        double step = l[a] / vol->spacing[a];
        sl->light_p[a] = (sl->lbase[a] - vol->origin[a]) / vol->spacing[a] + step * (sl->c_top - lbs) / sd;
        sl->light_du[a] = sl->ts * (sl->lu[a] / vol->spacing[a] - step * lus / sd);
        sl->light_dv[a] = sl->ts * (sl->lv[a] / vol->spacing[a] - step * lvs / sd);
        sl->light_dk[a] = step * dtk;
        sl->light_half[a] = (float)fabs(0.5 * sl->light_dk[a]);
    }
    /* The kernels take one channel, whole segments of the table's length. */
    sl->light_vector = sl->fr->simd && sl->channels == 1 && sl->light_is_nominal &&
                       fabsf(sl->light_seg - sl->fr->lut.d) < 1e-6f * sl->fr->lut.d;
}

/* With an orthographic camera the eye rays are parallel and start on a
 * plane, so (as for the light rays) their samples and light-buffer
 * coordinates are affine in x, y and k. The fast path takes one light
 * channel and whole segments of the table's length. */
static void eye_geometry(slicer *sl)
{
    umbra_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    double org[3], dir[3], ox[3], oy[3];
    umbra_camera_ray(&fr->cam, 0.5, 0.5, org, dir);
    umbra_camera_ray(&fr->cam, 1.5, 0.5, ox, dir);
    umbra_camera_ray(&fr->cam, 0.5, 1.5, oy, dir);
    for (int a = 0; a < 3; a++) { ox[a] -= org[a]; oy[a] -= org[a]; }
    double sd = v3_dot(dir, sl->s), dtk = -sl->d / sd, rel[3];
    if (fr->cam.perspective || fabs(sd) < 1e-9) return;
    double os = v3_dot(org, sl->s), oxs = v3_dot(ox, sl->s), oys = v3_dot(oy, sl->s);
    for (int a = 0; a < 3; a++) {
        double step = dir[a] / vol->spacing[a];
        sl->eye_p[a] = (org[a] - vol->origin[a]) / vol->spacing[a] + step * (sl->c_top - os) / sd;
        sl->eye_du[a] = ox[a] / vol->spacing[a] - step * oxs / sd;
        sl->eye_dv[a] = oy[a] / vol->spacing[a] - step * oys / sd;
        sl->eye_dk[a] = step * dtk;
        sl->eye_half[a] = (float)fabs(0.5 * sl->eye_dk[a]);
        rel[a] = org[a] - sl->lbase[a];
    }
    const double *axis[2] = {sl->lu, sl->lv};
    for (int c = 0; c < 2; c++) {
        double dl = v3_dot(dir, axis[c]) / sl->ts;
        sl->uv_p[c] = v3_dot(rel, axis[c]) / sl->ts + dl * (sl->c_top - os) / sd;
        sl->uv_du[c] = v3_dot(ox, axis[c]) / sl->ts - dl * oxs / sd;
        sl->uv_dv[c] = v3_dot(oy, axis[c]) / sl->ts - dl * oys / sd;
        sl->uv_dk[c] = dl * dtk;
    }
    float seg = (float)fabs(dtk);
    sl->eye_affine = sl->channels == 1 && sl->light_is_nominal && fabsf(seg - fr->lut.d) < 1e-6f * fr->lut.d &&
                     (uint64_t)sl->lw * sl->lh < (uint64_t)1 << 30 && (uint64_t)sl->img->width * 4 < (uint64_t)1 << 30;
}

/* The light buffer: a plane perpendicular to l covering the projected
 * volume, texels square, the longer side light_buffer texels. */
static int light_buffer_setup(slicer *sl, int32_t nslices)
{
    umbra_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    double *l = fr->l;
    /* The buffer's rows run along the image's (u along the camera's right,
     * v down the image): the light an image row reads then lies in a few
     * buffer rows, not across the buffer, and on several threads mostly
     * in rows the same thread updates (the pool's shares fall alike for
     * both). With the axes fixed to the world, B2 was 11% slower on one
     * thread and 20% on two. */
    const double rl = v3_dot(fr->cam.right, l);
    for (int a = 0; a < 3; a++) sl->lu[a] = fr->cam.right[a] - rl * l[a];
    if (v3_normalize(sl->lu) < 0.1) {            /* light (nearly) along the image's rows */
        double helper[3] = {0, 0, 1};
        if (fabs(l[2]) > 0.9) { helper[0] = 1; helper[2] = 0; }
        v3_cross(l, helper, sl->lu);
        v3_normalize(sl->lu);
    }
    v3_cross(l, sl->lu, sl->lv);
    if (v3_dot(sl->lv, fr->cam.up) > 0) for (int a = 0; a < 3; a++) sl->lv[a] = -sl->lv[a];
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double u = v3_dot(x, sl->lu), v = v3_dot(x, sl->lv);
        umin = fmin(umin, u); umax = fmax(umax, u);
        vmin = fmin(vmin, v); vmax = fmax(vmax, v);
    }
    double ext = fmax(umax - umin, vmax - vmin);
    if (!(ext > 0)) ext = 1;
    /* Default: the image's size, but no finer than LIGHT_TEXELS_PER_VOXEL
     * across the volume's projected extent: the light cannot vary faster
     * than the (trilinear) volume it passes, and a small volume in a big
     * image would otherwise pay for light samples that add nothing
     * (measured on the walnut CT at 512^2: 4x fewer light samples, error
     * to the shadow-ray reference 2.94 % -> 3.00 %). */
    int n = fr->opt->light_buffer;
    if (n <= 0) {
        n = sl->img->width > sl->img->height ? sl->img->width : sl->img->height;
        double cap = ceil(LIGHT_TEXELS_PER_VOXEL * ext / fr->min_spacing) + 1;
        if (cap < n) n = (int)cap;
        if (n < 2) n = 2;
    }
    sl->ts = ext / (n > 1 ? n - 1 : 1);
    /* One texel of margin on each side so bilinear lookups at the edges
     * read light that has passed nothing. */
    sl->lw = (int)ceil((umax - umin) / sl->ts) + 3;
    sl->lh = (int)ceil((vmax - vmin) / sl->ts) + 3;
    for (int a = 0; a < 3; a++)
        sl->lbase[a] = (umin - sl->ts) * sl->lu[a] + (vmin - sl->ts) * sl->lv[a];
    sl->channels = fr->lut.chroma ? 3 : 1;
    size_t texels = (size_t)sl->lw * sl->lh;
    if (texels > INT32_MAX) return umbra_error_set("a light buffer of %d x %d texels is too large", sl->lw, sl->lh);
    uint64_t bytes = (uint64_t)texels * (sizeof(slice_ray) + sizeof(int32_t) + 2 * sl->channels * sizeof(float));
    if (umbra_check_alloc(bytes, "the light buffer")) return -1;
    /* Everything the slicer allocates, counted together (each array is
     * also checked alone): the light buffer's records and light, the eye
     * rays' records, both event lists at their capacity (SLICE_RUNS runs
     * a ray). Only the records of rays that meet a non-empty cell and the
     * events placed are touched (docs/NOTES.md, "What a half-angle frame
     * holds"), but a dense volume touches nearly all of it. */
    const uint64_t npix = (uint64_t)sl->img->width * sl->img->height, event = sizeof(slice_event) + 2 * sizeof(int32_t);
    const uint64_t eye = sizeof(slice_ray) + sizeof(slice_hot) + sizeof(slice_uv) + sizeof(int32_t);
    const uint64_t total = bytes + (uint64_t)texels * SLICE_RUNS * event + npix * (eye + SLICE_RUNS * event);
    if (umbra_check_alloc(total, "half-angle slicing's light buffer, ray records and event lists")) return -1;
    umbra_scratch *sc = fr->scratch;
    const char *what = "the light buffer";
    sl->L = umbra_scratch_get(sc, S_L, texels * sl->channels * sizeof(float), what);
    sl->light = umbra_scratch_get(sc, S_LIGHT, texels * sizeof(slice_ray), what);
    sl->light_rec = umbra_scratch_get(sc, S_LIGHT_REC, texels * sizeof(int32_t), what);
    sl->stage_cap = (size_t)(sl->lw > sl->img->width ? sl->lw : sl->img->width) * SLICE_RUNS;
    sl->stage = umbra_scratch_get(sc, S_STAGE, (size_t)umbra_pool_threads(fr->pool) * sl->stage_cap * sizeof(slice_event),
                                  what);
    /* + UMBRA_MAX_LANES: the kernels store whole vectors at the list's end. */
    sl->nclipped_max = (sl->lw > sl->img->width ? sl->lw : sl->img->width) + UMBRA_MAX_LANES;
    sl->clipped = umbra_scratch_get(sc, S_CLIPPED, (size_t)umbra_pool_threads(fr->pool) * sl->nclipped_max * sizeof(int32_t), what);
    if (fr->opt->light_blur > 0) sl->tmp = umbra_scratch_get(sc, S_TMP, texels * sl->channels * sizeof(float), what);
    if (!sl->L || !sl->light || !sl->light_rec || !sl->stage || !sl->clipped || (fr->opt->light_blur > 0 && !sl->tmp) ||
        active_alloc(&sl->light_act, sl->lh, (int64_t)texels * SLICE_RUNS, sc, S_LIGHT_ACT))
        return -1;
    for (size_t t = 0; t < texels * sl->channels; t++) sl->L[t] = 1.f;
    light_geometry(sl);
    eye_geometry(sl);
    umbra_ray_grid g = {.width = sl->lw, .height = sl->lh};
    for (int a = 0; a < 3; a++) {
        g.o[a] = sl->lbase[a];
        g.ox[a] = sl->ts * sl->lu[a];
        g.oy[a] = sl->ts * sl->lv[a];
        g.dir[a] = l[a];
    }
    if (fr->simd && !(sl->light_ranges = umbra_range_map_new(fr, &g, 1))) return -1;
    umbra_pool_run(fr->pool, sl->lh, light_ray_row, sl);
    umbra_range_map_free(sl->light_ranges);
    sl->light_ranges = NULL;
    /* --light-blur R: R texels of spread (standard deviation) per voxel of
     * depth the light travels; one slice is d / s.l of depth. */
    double R = fr->opt->light_blur;
    sl->blur_var_per_slice = R * R * (sl->d / sl->sl) / fr->min_spacing;
    return 0;
}

/* The tasks (ROWS_PER_TASK rows each, of h) from the first to the last
 * with a row that slice k visits: how many, the first in *first. The
 * pool splits a run's tasks evenly between the threads, so the split
 * follows the rows that have work (on two threads B2 3-9% faster than
 * with all of the rows' tasks). */
static int64_t slice_tasks(const active_rows *ar, int h, int32_t k, int64_t *first)
{
    int ya = -1, yb = -1;
    for (int y = 0; y < h; y++)
        if (k >= ar->first[y] && k <= ar->last[y]) {
            if (ya < 0) ya = y;
            yb = y;
        }
    *first = ya < 0 ? 0 : ya / ROWS_PER_TASK;
    return ya < 0 ? 0 : yb / ROWS_PER_TASK - *first + 1;
}

int umbra_render_slices(umbra_frame *fr, umbra_image *img, umbra_stats *st)
{
    slicer sl;
    memset(&sl, 0, sizeof sl);
    atomic_init(&sl.eye_used, 0);
    atomic_init(&sl.light_used, 0);
    sl.fr = fr;
    sl.img = img;
    const umbra_volume *vol = fr->vol;
    double v[3] = {-fr->cam.forward[0], -fr->cam.forward[1], -fr->cam.forward[2]};
    sl.front = v3_dot(v, fr->l) >= 0;
    for (int a = 0; a < 3; a++) sl.s[a] = fr->l[a] + (sl.front ? v[a] : -v[a]);
    if (v3_normalize(sl.s) < 1e-9) for (int a = 0; a < 3; a++) sl.s[a] = fr->l[a];  /* light exactly behind */
    sl.sl = (float)v3_dot(sl.s, fr->l);
    if (fr->cam.perspective && fr->opt->perspective_fov >= 90)
        return umbra_error_set("half-angle shadows need a perspective field of view below 90 degrees");
    /* Slice spacing: the view-ray spacing at the image centre is the step.
     * Since |s.v| = s.l, light segments are then exactly dt long too. */
    sl.d = fr->dt * fabs(v3_dot(sl.s, v));
    sl.light_is_nominal = fabs(sl.d / sl.sl - fr->dt) < 1e-6 * fr->dt;
    float vf[3] = {(float)v[0], (float)v[1], (float)v[2]};
    umbra_view_init(&fr->sh, vf, &sl.view);
    sl.batch = fr->simd ? fr->simd->lanes : UMBRA_BATCH;

    double cmin = INFINITY, cmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double c = v3_dot(x, sl.s);
        cmin = fmin(cmin, c);
        cmax = fmax(cmax, c);
    }
    /* Slices at the centres of layers of thickness d, from the light side. */
    double nsl = ceil((cmax - cmin) / sl.d) + 1;
    if (nsl > 1e7) return umbra_error_set("the step is too small: %.3g slices", nsl);
    int32_t nslices = (int32_t)nsl;
    sl.c_top = cmax + 0.5 * ((double)nslices * sl.d - (cmax - cmin)) - 0.5 * sl.d;

    sl.nslices = nslices;
    if (light_buffer_setup(&sl, nslices)) return -1;
    size_t npix = (size_t)img->width * img->height;
    size_t eye_bytes = sizeof(slice_ray) + sizeof(slice_hot) + sizeof(slice_uv) + sizeof(int32_t);
    if (npix > INT32_MAX) return umbra_error_set("half-angle slicing takes at most %d pixels", INT32_MAX);
    if (umbra_check_alloc((uint64_t)npix * eye_bytes, "the slicer's eye rays")) return -1;
    umbra_scratch *sc = fr->scratch;
    sl.eye = umbra_scratch_get(sc, S_EYE, npix * sizeof(slice_ray), "the eye rays");
    sl.eye_hot = umbra_scratch_get(sc, S_EYE_HOT, npix * sizeof(slice_hot), "the eye rays");
    sl.eye_uv = umbra_scratch_get(sc, S_EYE_UV, npix * sizeof(slice_uv), "the eye rays");
    sl.eye_rec = umbra_scratch_get(sc, S_EYE_REC, npix * sizeof(int32_t), "the eye rays");
    if (!sl.eye || !sl.eye_hot || !sl.eye_uv || !sl.eye_rec ||
        active_alloc(&sl.eye_act, img->height, (int64_t)npix * SLICE_RUNS, sc, S_EYE_ACT))
        return -1;
    if (fr->simd && !fr->cam.perspective) {
        umbra_ray_grid g;
        umbra_ray_grid_camera(&fr->cam, &g);
        if (!(sl.eye_ranges = umbra_range_map_new(fr, &g, 1))) return -1;
    }
    umbra_pool_run(fr->pool, img->height, eye_ray_row, &sl);
    umbra_range_map_free(sl.eye_ranges);
    sl.eye_ranges = NULL;
    st->light_bytes = (size_t)sl.lw * sl.lh * (sizeof(slice_ray) + (size_t)sl.channels * (sl.tmp ? 2 : 1) * sizeof(float));

    int rc = 0;
    for (sl.k = 0; sl.k < nslices && !rc; sl.k++) {
        umbra_progress(fr, "slicing", sl.k, nslices, 0);
        umbra_pool_run(fr->pool, slice_tasks(&sl.eye_act, img->height, sl.k, &sl.eye_task0), eye_rows, &sl);
        umbra_pool_run(fr->pool, slice_tasks(&sl.light_act, sl.lh, sl.k, &sl.light_task0), light_rows, &sl);
        if (sl.blur_var_per_slice > 0) rc = blur_light(&sl, sl.k == nslices - 1);
    }
    free(sl.kernel);
    return rc;
}
