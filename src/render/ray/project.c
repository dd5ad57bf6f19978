/* project.c -- the projection modes (--mode mip, minip, average): each
 * pixel is the maximum, minimum or mean of the trilinear field along its
 * ray inside the volume, mapped through the TF's colour and opacity
 * (DESIGN 2's reference opacity: the TF's opacity works as a window that
 * hides values it makes transparent). No light: shading and shadows do not
 * apply. The average takes the view step's lattice. MIP and MinIP take
 * the field where the ray crosses planes of the axis it runs most along,
 * the step apart (made a whole fraction of a voxel, at most one), among
 * them the voxels' own planes, where the field is bilinear: along an
 * axis-aligned ray through voxel centres it is linear between them, so
 * such a ray meets the voxels' exact values. The samples of a ray are a
 * line of points (project_line.h); MIP visits the blocks of 4^3 cells and
 * the cells its points fall in by their maximum, highest first, after the
 * point where the neighbouring pixel found its maximum, and stops when none
 * left can raise the maximum found, nor lift it out of the values the TF
 * makes transparent (transparent_key); MinIP likewise with minima. With
 * an orthographic camera the rays are parallel: a tile's MIP rays go in
 * bundles of 4 x 4 neighbours that share one walk (project_bundle.h), the
 * tile computed at its first pixel (MinIP's rays, mostly one sample each,
 * gain nothing from it). The
 * points' values come from the vector kernel where the frame has one. */
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/frame/frame.h"
#include "render/ray/project_bundle.h"
#include "render/ray/project_line.h"
#include "render/ray/ray.h"
#include "render/ray/tiles.h"
#include "render/simd/table.h"
#include "render/skip/macrocell.h"
#include "render/skip/range_map.h"
#include "umbra.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A bundle: BUNDLE_W x BUNDLE_H pixels of a tile (a square: on B1, 4 x 4
 * took fewer instructions than 8 x 2, 4 x 2 or 16 x 1). */
enum { BUNDLE_W = 4, BUNDLE_H = 4 };

/* The values the TF makes transparent at the end MIP (sign 1: from below)
 * or MinIP (sign -1: from above) looks away from: the key beyond which a
 * cell's extreme can change the pixel. A ray whose extreme stays at or
 * past it draws nothing whatever the extreme is, so its cells there need
 * no samples. The TF's opacity is zero up to the last zero point before
 * its first positive one (between two zero points the curve is zero,
 * whatever the midpoint and sharpness), and below its first point it is
 * the first point's: the key is sign times that point's value; -inf when
 * no values are transparent at that end. */
static float transparent_key(const umbra_tf *tf, float sign)
{
    const int n = tf->nopacity;
    float key = -INFINITY;
    for (int k = 0; k < n; k++) {
        const umbra_tf_opacity_point *q = &tf->opacity[sign > 0 ? k : n - 1 - k];
        if (q->a > 0) break;
        key = (float)(sign * q->x);
    }
    return key;
}

/* Where a worker's last pixel and the first pixel of its current tile row
 * found their extreme: the hint for the pixel right of the one and below
 * the other, in the same tile (so the samples taken do not depend on
 * which worker ran which tile). */
typedef struct {
    _Alignas(64) int x, y, xs, ys;
    int64_t m, ms;
    float range[2 * UM_TILE * UM_TILE];   /* orthographic: the current tile's rays' ranges */
    /* bundles: the current tile's pixels and where each found its extreme */
    float rgba[4 * UM_TILE * UM_TILE];
    int64_t arg[UM_TILE * UM_TILE];
} hint;

typedef struct {
    um_frame *fr;
    um_extreme_ctx ex;
    um_coarse_cells cc;
    um_line_run *runs;       /* per worker, cap each */
    int cap;
    hint *hints;             /* per worker */
    /* Orthographic cameras: where each ray meets the cells a sample of
     * which can change its pixel (MIP: max above the transparent window;
     * MinIP: min below it; average: not all zeros); else NULL. */
    um_range_map *ranges;
    int width, height;
    int bundles;             /* MIP over parallel rays: a tile at a time, in bundles */
    int *row_hits;           /* bundles: each row's first and last pixel whose ray meets the box */
    int brute;               /* sample every point (umbra_debug_options.no_empty_skip) */
    /* Orthographic cameras: every ray's step (index space), its margin in
     * the range map and its line's shape (um_line_shape), computed once. */
    float step[3], margin;
    um_line_shape_t shape;
} project_job;

static void clamp_point(const um_sampler *s, const float base[3], const float step[3], double t, float p[3])
{
    for (int a = 0; a < 3; a++) {
        float q = base[a] + step[a] * (float)t;
        p[a] = q < 0.f ? 0.f : q > s->hi[a] ? s->hi[a] : q;
    }
}

/* Pixel (px, py)'s ray in index space (base + t step) and the stretch
 * t0 .. t1 of it to sample; for the average, ra .. rb where it meets
 * cells not all zeros (the range map's; else unbounded). 0 when there is
 * nothing to sample. */
static int ray_start(const project_job *job, int px, int py, int worker, float base[3], float step[3], double *t0,
                     double *t1, double *ra, double *rb, int count)
{
    um_frame *fr = job->fr;
    const umbra_volume *vol = fr->vol;
    const umbra_mode mode = fr->opt->mode;
    const hint *hn = &job->hints[worker];
    double org[3], dir[3];
    *ra = -INFINITY;
    *rb = INFINITY;
    um_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    int hit = um_box_clip(vol, org, dir, 0.0, t0, t1), enter;
    if (hit && count) fr->count[worker].rays++;
    if (hit && fr->nplanes)         /* the kept region's interval, as the ray caster */
        hit = um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, vol, org, dir, t0, t1, &enter);
    for (int a = 0; a < 3; a++) base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
    if (fr->cam.perspective)
        for (int a = 0; a < 3; a++) step[a] = (float)(dir[a] / vol->spacing[a]);
    else
        memcpy(step, job->step, sizeof job->step);
    if (hit && job->ranges) {
        /* The cells outside the range change nothing (the range map's
         * margin of a voxel covers the points' rounding). */
        const int x0 = px - px % UM_TILE, y0 = py - py % UM_TILE;
        const int tw = job->width - x0 < UM_TILE ? job->width - x0 : UM_TILE;
        const float *r = hn->range + 2 * ((py - y0) * tw + (px - x0));
        float ta, tb;
        if (!um_range_widen_by(r, job->margin, (float)*t0, (float)*t1, &ta, &tb)) {
            if (mode != UMBRA_MODE_AVERAGE) hit = 0;
            ta = tb = (float)*t1;
        }
        if (mode == UMBRA_MODE_AVERAGE) { *ra = ta; *rb = tb; }
        else if (hit) {
            *t0 = ta > *t0 ? ta : *t0;
            *t1 = tb < *t1 ? tb : *t1;
        }
    }
    return hit;
}

/* The pixel's colour for its value (premultiplied), transparent unless shown. */
static void pixel_colour(const um_frame *fr, int shown, double value, float out[4])
{
    out[0] = out[1] = out[2] = out[3] = 0.f;
    if (!shown) return;
    double rgb[3], a;
    umbra_tf_eval(fr->tf, value, rgb, &a);
    a = a < 0 ? 0 : a > 1 ? 1 : a;
    for (int c = 0; c < 3; c++) out[c] = (float)(rgb[c] * a);
    out[3] = (float)a;
}

/* The same float, bit for bit (so the same colour: a plateau's rays). */
static int same_value(float a, float b) { return !memcmp(&a, &b, sizeof a); }

/* The tile's pixels at[0 .. n) (indices in the tile, UM_TILE a row), with
 * hints from[k], as one bundle: their colours and extremes' points into
 * the worker's tile; returns the samples taken. */
static int64_t project_bundle(const project_job *job, int x0, int y0, int w, const int *at, const int64_t *from,
                              int n, int worker)
{
    um_frame *fr = job->fr;
    hint *hn = &job->hints[worker];
    const float sign = fr->opt->mode == UMBRA_MODE_MIP ? 1.f : -1.f;
    um_bundle_ray r[UM_BUNDLE_MAX];
    for (int k = 0; k < n; k++) {
        const int x = at[k] % UM_TILE, y = at[k] / UM_TILE;
        const float *range = hn->range + 2 * (y * w + x);
        float base[3], step[3];
        double t0, t1, ra, rb;
        r[k].hint = from[k];
        if (range[0] <= range[1] && ray_start(job, x0 + x, y0 + y, worker, base, step, &t0, &t1, &ra, &rb, 0))
            um_line_place(&job->shape, base, step, t0, t1, &r[k].l);
        else
            r[k].l.m0 = 0, r[k].l.m1 = -1;
    }
    um_bundle_extreme(&job->ex, r, n, sign, job->runs + (size_t)worker * (size_t)job->cap);
    int64_t taken = 0;
    for (int k = 0; k < n; k++) {
        hn->arg[at[k]] = r[k].arg;
        taken += r[k].taken;
        float *out = hn->rgba + 4 * at[k];
        if (k && same_value(r[k].best, r[k - 1].best)) memcpy(out, hn->rgba + 4 * at[k - 1], 4 * sizeof(float));
        else pixel_colour(fr, r[k].best > -INFINITY, sign * r[k].best, out);
    }
    return taken;
}

/* Every pixel of the tile at (x0, y0), w x h of them, in bundles after
 * its first pixel alone: a ray's hint is where the nearer of the pixels
 * done before it in its column and in its row (the bundle above's last
 * row, the bundle to the left's last column) found its extreme, in the
 * first bundle the first pixel's. The rays that meet the box are counted
 * by rows (um_camera_row_hits), and those the range map gives nothing are
 * not even clipped. */
static void project_tile(const project_job *job, int x0, int y0, int w, int h, int worker)
{
    um_frame *fr = job->fr;
    const hint *hn = &job->hints[worker];
    int at[UM_BUNDLE_MAX] = {0};
    int64_t hints[UM_BUNDLE_MAX] = {-1};
    int64_t taken = project_bundle(job, x0, y0, w, at, hints, 1, worker);
    for (int by = 0; by < h; by += BUNDLE_H)
        for (int bx = 0; bx < w; bx += BUNDLE_W) {
            int n = 0;
            for (int y = by; y < by + BUNDLE_H && y < h; y++)
                for (int x = bx; x < bx + BUNDLE_W && x < w; x++) {
                    const int i = y * UM_TILE + x;
                    if (!i) continue;           /* the first pixel, done */
                    const int up = by ? y - by + 1 : 0, left = bx ? x - bx + 1 : 0;    /* 0: none */
                    hints[n] = up && (!left || up <= left) ? hn->arg[i - up * UM_TILE]
                             : left ? hn->arg[i - left] : hn->arg[0];
                    at[n++] = i;
                }
            if (n) taken += project_bundle(job, x0, y0, w, at, hints, n, worker);
        }
    for (int y = 0; y < h; y++) {
        const int xa = job->row_hits[2 * (y0 + y)], xb = job->row_hits[2 * (y0 + y) + 1];
        const int a = xa > x0 ? xa : x0, b = xb < x0 + w - 1 ? xb : x0 + w - 1;
        if (b >= a) fr->count[worker].rays += b - a + 1;
    }
    fr->count[worker].samples += taken;
}

/* The tile at (x0, y0)'s ranges, w x h pixels of them. */
static void tile_ranges(const project_job *job, int x0, int y0, int worker, int *w, int *h)
{
    *w = job->width - x0 < UM_TILE ? job->width - x0 : UM_TILE;
    *h = job->height - y0 < UM_TILE ? job->height - y0 : UM_TILE;
    um_range_tile(job->ranges, x0, y0, *w, *h, job->hints[worker].range);
}

/* Bundles: the whole tile at its first pixel, then each pixel's colour. */
static void project_ray_bundled(void *ctx, int px, int py, float out[4], int worker)
{
    const project_job *job = ctx;
    const hint *hn = &job->hints[worker];
    const unsigned x = (unsigned)px % UM_TILE, y = (unsigned)py % UM_TILE;
    if (!(x | y)) {
        int w, h;
        tile_ranges(job, px, py, worker, &w, &h);
        project_tile(job, px, py, w, h, worker);
    }
    memcpy(out, hn->rgba + 4 * (y * UM_TILE + x), 4 * sizeof(float));
}

static void project_ray(void *ctx, int px, int py, float out[4], int worker)
{
    const project_job *job = ctx;
    um_frame *fr = job->fr;
    const um_sampler *s = &fr->smp;
    const umbra_mode mode = fr->opt->mode;
    hint *hn = &job->hints[worker];
    if (job->ranges && px % UM_TILE == 0 && py % UM_TILE == 0) {
        int w, h;
        tile_ranges(job, px, py, worker, &w, &h);
    }
    int64_t from = -1, found = -1;   /* the hint taken, the point found */
    if (hn->x == px - 1 && hn->y == py && px % UM_TILE) from = hn->m;
    else if (hn->xs == px && hn->ys == py - 1 && py % UM_TILE) from = hn->ms;
    double value = 0, t0, t1, ra, rb;
    int64_t taken = 0;
    int shown = 0;
    float base[3], step[3];
    if (ray_start(job, px, py, worker, base, step, &t0, &t1, &ra, &rb, 1)) {
        um_line l;
        um_line_run *runs = job->runs + (size_t)worker * (size_t)job->cap;
        if (mode == UMBRA_MODE_AVERAGE) {
            /* The mean over the ray's length: each segment's midpoint weighs its length. */
            const double dt = fr->dt;
            int64_t nseg = (int64_t)ceil((t1 - t0) / dt - 1e-9);
            if (nseg < 1) nseg = 1;
            float q[3];
            clamp_point(s, base, step, 0.5 * (t0 + (double)(nseg - 1) * dt + t1), q);
            um_line_segments(base, step, t0, dt, nseg, &l);
            if (ra > -INFINITY) {           /* only the points whose segments meet the range */
                const double ka = floor((ra - t0) / dt) - 1, kb = ceil((rb - t0) / dt) + 1;
                if (ka > (double)l.m0) l.m0 = ka > (double)l.m1 ? l.m1 + 1 : (int64_t)ka;
                if (kb < (double)l.m1) l.m1 = kb < (double)l.m0 ? l.m0 - 1 : (int64_t)kb;
            }
            if (job->brute) {
                value = um_line_average_brute(s, &l, t0, t1, dt, nseg, q);
                taken = l.m1 - l.m0 + 2;
            } else {
                value = um_line_average(&job->ex, &l, t0, t1, dt, nseg, q, runs, &taken);
            }
            shown = 1;
        } else {
            const float sign = mode == UMBRA_MODE_MIP ? 1.f : -1.f;
            if (fr->cam.perspective) um_line_planes(base, step, t0, t1, fr->opt->step, &l);
            else um_line_place(&job->shape, base, step, t0, t1, &l);
            float best;
            if (job->brute) {
                best = um_line_extreme_brute(s, &l, sign, job->ex.floor_key);
                taken = l.m1 - l.m0 + 1;
            } else {
                best = um_line_extreme(&job->ex, &l, sign, from, runs, &found, &taken);
            }
            shown = best > -INFINITY;           /* else transparent, whatever the extreme */
            value = sign * best;
        }
    }
    if (hn->x != px - 1 || hn->y != py) { hn->xs = px; hn->ys = py; hn->ms = found; }
    hn->x = px;
    hn->y = py;
    hn->m = found;
    fr->count[worker].samples += taken;
    pixel_colour(fr, shown, value, out);
}

/* Row y's rays that meet the box (a pool task). */
static void row_hits(void *ctx, int64_t y, int worker)
{
    project_job *job = ctx;
    (void)worker;
    um_camera_row_hits(&job->fr->cam, job->fr->vol, (int)y, &job->row_hits[2 * y], &job->row_hits[2 * y + 1]);
}

static size_t align64(size_t n) { return (n + 63) & ~(size_t)63; }

int um_render_projection(um_frame *fr, umbra_image *img, int brute)
{
    const um_macrocells *mc = fr->mc;
    const int threads = um_pool_threads(fr->pool);
    project_job job = {.fr = fr, .cap = um_bundle_run_cap(mc), .brute = brute};
    const size_t coarse = align64((size_t)um_coarse_count(mc, job.cc.n) * 2 * sizeof(float));
    const size_t cells = (size_t)(mc->n[0] * mc->n[1] * mc->n[2]) + 3;
    const size_t runs = align64((size_t)threads * (size_t)job.cap * sizeof(um_line_run));
    char *buf = um_scratch_get(fr->scratch, UM_SCRATCH_SLOTS - 1,
                               coarse + runs + (size_t)threads * sizeof(hint) + cells + 64, "the rays' cells");
    if (!buf) return -1;
    buf += (64 - (uintptr_t)buf % 64) % 64;
    fr->projection_cells = buf;
    fr->projection_cap = job.cap;
    job.cc.minmax = (float *)(void *)buf;
    job.runs = (um_line_run *)(void *)(buf + coarse);
    job.hints = (hint *)(void *)(buf + coarse + runs);
    for (int w = 0; w < threads; w++) job.hints[w] = (hint){.x = -2, .y = -2, .xs = -2, .ys = -2, .m = -1, .ms = -1};
    job.ex = (um_extreme_ctx){.s = &fr->smp, .mc = mc, .cc = &job.cc, .type = fr->vol->type,
                              .values = fr->simd ? fr->simd->line_values : um_line_values_scalar,
                              .extreme = fr->simd ? fr->simd->line_extreme : um_line_extreme_scalar,
                              .floor_key = fr->opt->mode == UMBRA_MODE_AVERAGE ? -INFINITY
                                           : transparent_key(fr->tf, fr->opt->mode == UMBRA_MODE_MIP ? 1.f : -1.f)};
    um_coarse_build(mc, &job.cc);
    job.width = img->width;
    job.height = img->height;
    if (!fr->cam.perspective) {     /* the rays' direction: um_camera_ray's */
        for (int a = 0; a < 3; a++) job.step[a] = (float)(fr->cam.forward[a] / fr->vol->spacing[a]);
        job.margin = um_macrocell_margin(job.step);
        um_line_shape(job.step, fr->opt->step, &job.shape);
    }
    if (!fr->cam.perspective && !fr->brick.on && !brute) {
        /* the range map of the cells that matter, marked in a copy of the cells */
        um_macrocells keep = *mc;
        keep.empty = (uint8_t *)(void *)(buf + coarse + runs + (size_t)threads * sizeof(hint));
        const int64_t count = mc->n[0] * mc->n[1] * mc->n[2];
        const float fk = job.ex.floor_key;
        for (int64_t i = 0; i < count; i++) {
            const float lo = mc->minmax[2 * i], hi = mc->minmax[2 * i + 1];
            keep.empty[i] = fr->opt->mode == UMBRA_MODE_MIP ? !(hi > fk)
                          : fr->opt->mode == UMBRA_MODE_MINIP ? !(-lo > fk) : lo == 0.f && hi == 0.f;
        }
        um_ray_grid g;
        um_ray_grid_camera(&fr->cam, &g);
        if (!(job.ranges = um_range_map_new(fr->vol, &keep, &g, UM_TILE))) return -1;
        job.bundles = fr->opt->mode == UMBRA_MODE_MIP;
        if (job.bundles) {
            if (!(job.row_hits = malloc(2 * sizeof(int) * (size_t)img->height))) {
                um_range_map_free(job.ranges);
                umbra_error_set("out of memory for the projection's rows");
                return -1;
            }
            um_pool_run(fr->pool, img->height, row_hits, &job);
        }
    }
    const int rc = um_render_tiles(fr, img, "projecting", job.bundles ? project_ray_bundled : project_ray, &job);
    um_range_map_free(job.ranges);
    free(job.row_hits);
    return rc;
}
