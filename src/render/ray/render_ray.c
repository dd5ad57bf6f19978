/* render_ray.c -- ray casting with front-to-back compositing and early
 * ray termination (DESIGN 4), for the shadow methods none, raymarch and
 * lightvolume. Work is split into image tiles; each pixel depends only on
 * its own ray, so the image is the same for any number of threads. */
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/core/classify.h"
#include "render/core/shade.h"
#include "render/frame/frame.h"
#include "render/frame/light_grid.h"
#include "render/frame/medium.h"
#include "render/frame/transmittance.h"
#include "render/skip/macrocell.h"
#include "render/skip/range_map.h"
#include "render/ray/ray.h"
#include "render/simd/table.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

enum { TILE = 16 };

typedef struct {
    um_frame *fr;
    umbra_image *img;
    int tiles_x;
    int64_t ntiles;
    um_view ortho_view;     /* every ray's, with an orthographic camera */
    um_range_map *ranges;   /* orthographic cameras: the rays' ranges; else NULL */
    int *row_hits;             /* with ranges: per image row, its first and last pixel whose ray meets the box */
    atomic_llong done;
} ray_job;

/* Parameter (world units along the ray) at which it leaves the macrocell
 * containing index point p. */
static double cell_exit(const um_macrocells *mc, const float p[3], const float base[3],
                        const float step[3])
{
    int64_t c[3];
    um_macrocell_index(mc, p, c);
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (step[a] == 0.f) continue;
        const double face = (double)((c[a] + (step[a] > 0.f)) << UM_CELL_SHIFT), e = (face - base[a]) / step[a];
        if (e < t) t = e;             /* fmin without the library call */
    }
    return t;
}

/* Shade the sample at index point p with colour rgb and opacity alpha
 * and composite it; returns 1 when the ray may stop. */
static inline int composite(um_frame *fr, um_ray *r, const float p[3], const float rgb_in[3], float alpha,
                            const float *cap, int labels_lead)
{
    float grad[3] = {0, 0, 0}, T[3] = {1, 1, 1}, rgb[3];
    if (cap) {
        /* At a cut face: the plane's normal, as a gradient strong enough
         * for full Phong (hybrid's weight 1), not the field's. */
        for (int a = 0; a < 3; a++) grad[a] = cap[a];
    } else if (fr->sh.needs_gradient) {
        um_medium_gradient(fr, p, labels_lead, grad);
    }
    if (fr->opt->shadows == UMBRA_SHADOWS_RAYMARCH) um_shadow_ray(fr, p, T, &r->nlight);
    else if (fr->opt->shadows == UMBRA_SHADOWS_LIGHTVOLUME) { um_light_volume_at(fr, p, T); r->nlight++; }
    um_shade(&fr->sh, &r->vw, rgb_in, grad, T, rgb);

    float w = r->tr * alpha;
    r->C[0] += w * rgb[0];
    r->C[1] += w * rgb[1];
    r->C[2] += w * rgb[2];
    r->tr *= 1.f - alpha;
    return r->tr <= 1.f - fr->ert;
}

/* The sample at index point p (inside the volume) of a segment of length
 * len (cut: not the nominal one): classify, shade and composite it;
 * returns 1 when the ray may stop. */
static int add_sample(um_frame *fr, um_ray *r, const float p[3], float len, int cut, const float *cap)
{
    um_class c;
    int lead;
    r->nsamples++;
    um_medium_class(fr, p, &c, &lead);
    if (!(c.sigma > 0.f)) return 0;
    return composite(fr, r, p, c.rgb, cut ? um_alpha_for(c.sigma, len) : c.alpha, cap, lead);
}

/* p = base + step t, clamped into the box as every sample is. */
static inline void ray_point(const um_sampler *s, const um_ray *r, double t, float p[3])
{
    for (int ax = 0; ax < 3; ax++) {
        float q = r->base[ax] + r->step[ax] * (float)t;
        p[ax] = q < 0.f ? 0.f : q > s->hi[ax] ? s->hi[ax] : q;
    }
}

/* A ray's segments (render_ray.c's cast_ray): the head [t0, tl] (tl - t0
 * = the jitter's offset, 0 without), then whole segments from tl, the
 * last of them cut at t1. */
typedef struct {
    double t0, t1, tl, dt, head;
    int64_t nseg;
    float last_len, last_m;
    double off;              /* the jitter's offset: tl = t0 + off */
} ray_segs;

/* With pre-integration: boundary m of the segments (-1: t0, the head's
 * front; nseg: t1; else tl + m dt, the point b0 + m dp), clamped. */
static inline void boundary(const um_frame *fr, const um_ray *r, const ray_segs *g, int64_t m, float p[3])
{
    if (m < 0 || m >= g->nseg) {
        ray_point(&fr->smp, r, m < 0 ? g->t0 : g->t1, p);
        return;
    }
    for (int ax = 0; ax < 3; ax++) {
        float q = r->b0[ax] + r->dp[ax] * (float)m;
        p[ax] = q < 0.f ? 0.f : q > fr->smp.hi[ax] ? fr->smp.hi[ax] : q;
    }
}

/* Pre-integrated classification (um_preint): segment m, from boundary m
 * to m + 1, is classified by the values at its two ends and shaded (its
 * gradient, its light) at its midpoint, where post-classification puts
 * its sample. A run of segments whose ends all lie in one empty cell adds
 * exactly nothing (the cell's values, widened by lut->margin, have no
 * opacity) and is leapt over; the segment leaving the cell is classified
 * from the value at its front, sampled after the leap. At a cut face the
 * head and the first ncap segments are shaded with cap (cap_normal), as
 * post-classification's samples there. Scalar code only. */
static void march_preint(um_frame *fr, um_ray *r, const ray_segs *g, float ta, float tb, const float *cap,
                         int64_t ncap)
{
    const um_sampler *s = &fr->smp;
    const um_macrocells *mc = fr->mc;
    const int64_t mlo = g->head > 0 ? -1 : 0, mhi = g->nseg - 1;
    if (mhi < mlo) return;
    /* The segments that meet [ta, tb] (one more each side for rounding);
     * those outside lie in empty cells. */
    int64_t m = ta < g->tl ? mlo : (int64_t)fmin(floor((ta - g->tl) / g->dt), (double)mhi) - 1;
    int64_t mlast = tb < g->tl ? mlo : (int64_t)fmin(floor((tb - g->tl) / g->dt), (double)mhi) + 1;
    if (m < mlo) m = mlo;
    if (mlast > mhi) mlast = mhi;
    float pf[3], pb[3];
    boundary(fr, r, g, m, pf);
    float vf = s->sample(s, pf[0], pf[1], pf[2]);
    r->nsamples++;
    int64_t cf[3], cb[3];
    int64_t cell_f = um_macrocell_index(mc, pf, cf);
    while (m <= mlast) {
        boundary(fr, r, g, m + 1, pb);
        const int64_t cell_b = um_macrocell_index(mc, pb, cb);
        if (cell_b == cell_f && mc->empty[cell_b]) {
            /* Leap to the last boundary still in this cell. */
            double te = cell_exit(mc, pb, r->base, r->step);
            double q = ceil((te - g->tl) / g->dt) - 1;      /* the last tl + j dt before te */
            q = q > (double)g->nseg ? (double)g->nseg : q;
            int64_t j = q > (double)(m + 1) ? (int64_t)q : m + 1;
            for (; j > m + 1; j--) {
                boundary(fr, r, g, j, pb);
                if (um_macrocell_index(mc, pb, cb) == cell_b) break;
            }
            if (j == m + 1) boundary(fr, r, g, j, pb);
            m = j;
            memcpy(pf, pb, sizeof pf);
            cell_f = cell_b;
            if (m > mlast) break;
            vf = s->sample(s, pf[0], pf[1], pf[2]);
            r->nsamples++;
            continue;
        }
        const float vb = s->sample(s, pb[0], pb[1], pb[2]);
        r->nsamples++;
        um_class c;
        um_preint_lookup(&fr->lut, vf, vb, &c);
        if (c.sigma > 0.f) {
            float pm[3], alpha = c.alpha;
            if (m < 0) {
                ray_point(s, r, g->t0 + 0.5 * g->head, pm);
                alpha = um_alpha_part(c.alpha, (float)g->head, fr->lut.d);
            } else if (m == g->nseg - 1) {
                ray_point(s, r, g->last_m, pm);
                alpha = um_alpha_part(c.alpha, g->last_len, fr->lut.d);
            } else {
                for (int ax = 0; ax < 3; ax++) {
                    float q = r->p0[ax] + r->dp[ax] * (float)m;
                    pm[ax] = q < 0.f ? 0.f : q > s->hi[ax] ? s->hi[ax] : q;
                }
            }
            if (fr->lut.ngrad > 0) {  /* gradient opacity: the extinction times m */
                const float gm = um_lut_gradop_at(&fr->lut, s, pm), len = m < 0 ? (float)g->head
                                 : m == g->nseg - 1 ? g->last_len : fr->lut.d;
                alpha = gm > 0.f ? um_alpha_part(c.alpha, gm * len, fr->lut.d) : 0.f;
            }
            if ((fr->lut.ngrad == 0 || alpha > 0.f) && composite(fr, r, pm, c.rgb, alpha, m < ncap ? cap : NULL, 0))
                return;
        }
        vf = vb;
        memcpy(pf, pb, sizeof pf);
        cell_f = cell_b;
        m++;
    }
}

/* The ray org + t dir (inside vol's box from t0 to t1) of pixel (px, py)
 * set up in r for the march in index space, p(t) = base + t step (t in
 * world units), and its segments. Jitter: the lattice of whole segments
 * starts a per-pixel fraction of a step after the entry (um_ray_jitter),
 * and the head before it, [t0, tl], is a cut segment of its own; without
 * jitter tl = t0 and there is no head. Segment k spans [tl + k dt,
 * tl + (k+1) dt], the last one cut at t1; its sample sits at its
 * midpoint: p_k = p0 + k dp, except the last. */
static ray_segs start_ray(um_frame *fr, const umbra_volume *vol, int px, int py, const double org[3],
                          const double dir[3], double t0, double t1, const um_view *ortho_view, um_ray *r)
{
    memset(r, 0, sizeof *r);
    r->tr = 1.f;
    float v[3];
    for (int a = 0; a < 3; a++) {
        r->base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        r->step[a] = (float)(dir[a] / vol->spacing[a]);
        v[a] = (float)-dir[a];
    }
    if (ortho_view) r->vw = *ortho_view;
    else um_view_init(&fr->sh, v, &r->vw);
    const double dt = fr->dt;
    const double off = fr->opt->jitter ? um_ray_jitter(px, py) * dt : 0.0, tl = t0 + off;
    const int64_t nseg = t1 > tl ? (int64_t)ceil((t1 - tl) / dt - 1e-9) : 0;
    for (int ax = 0; ax < 3; ax++) {
        r->p0[ax] = r->base[ax] + r->step[ax] * (float)(tl + 0.5 * dt);
        r->b0[ax] = r->base[ax] + r->step[ax] * (float)tl;
        r->dp[ax] = r->step[ax] * (float)dt;
    }
    const float last_len = (float)(t1 - (tl + (double)(nseg - 1) * dt));
    const ray_segs g = {t0, t1, tl, dt, off < t1 - t0 ? off : t1 - t0, nseg, last_len,
                        (float)(t1 - 0.5 * (double)last_len), off};
    return g;
}

/* A ray that enters through clipping plane enter (-1: none): the samples
 * within one step of the cut face (the head and segment 0 when its
 * midpoint is) are shaded with the plane's normal, by the scalar code (so
 * the vector march, which starts after them, stays the scalar's twin).
 * Returns that normal in capv, as a gradient strong enough for full
 * Phong, with *ncap the whole segments it shades; NULL without. */
static const float *cap_normal(const um_frame *fr, const umbra_volume *vol, int enter, const ray_segs *g,
                               float capv[3], int64_t *ncap)
{
    *ncap = 0;
    if (enter < 0 || !fr->sh.needs_gradient) return NULL;
    um_frame_cap_gradient(fr, vol, enter, capv);
    *ncap = g->off + 0.5 * g->dt < g->dt ? 1 : 0;
    return capv;
}

/* The ray of pixel (px, py); ortho_view and range (the pixel's two
 * floats of the range map) are NULL for a perspective camera. An
 * orthographic camera's rays are counted by rows (um_camera_row_hits),
 * and those that meet no non-empty cell are not even clipped. */
static void cast_ray(um_frame *fr, int px, int py, float out[4], int worker, const um_view *ortho_view,
                     const float *range)
{
    const um_sampler *s = &fr->smp;
    const umbra_volume *vol = fr->vol;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    if (range && !(range[0] <= range[1])) return;     /* meets no non-empty cell */
    um_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!um_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    if (!range) fr->count[worker].rays++;
    int enter = -1;
    /* The kept region's interval: the ray starts and ends exactly at the planes. */
    if (fr->nplanes && !um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, vol, org, dir, &t0, &t1, &enter))
        return;

    um_ray r;
    const ray_segs g = start_ray(fr, vol, px, py, org, dir, t0, t1, ortho_view, &r);
    const double dt = g.dt, tl = g.tl, head = g.head;
    const int64_t nseg = g.nseg;
    const float last_len = g.last_len, last_m = g.last_m;
    /* Only the stretch of the ray through non-empty cells is marched;
     * an orthographic camera's is in the range map, widened here by the
     * DDA's margin. */
    float ta, tb;
    if (range) {
        um_range_widen(range, r.step, (float)t0, (float)t1, &ta, &tb);   /* not empty: checked above */
    } else if (!um_macrocell_ray_range(fr->mc, r.base, r.step, (float)t0, (float)t1, &ta, &tb)) {
        return;
    }
    float capv[3];
    int64_t ncap;
    const float *cap = cap_normal(fr, vol, enter, &g, capv, &ncap);
    if (fr->lut.pre) {
        march_preint(fr, &r, &g, ta, tb, cap, ncap);
        goto done;
    }
    if (head > 0) {                       /* the head, cut, at its midpoint */
        float p[3];
        ray_point(s, &r, t0 + 0.5 * head, p);
        if (!um_macrocell_empty(fr->mc, p) && add_sample(fr, &r, p, (float)head, 1, cap)) goto done;
    }
    int64_t kfirst = (int64_t)floor((ta - tl) / dt - 0.5), klast = (int64_t)ceil((tb - tl) / dt - 0.5);
    if (kfirst < 0) kfirst = 0;
    if (klast > nseg - 1) klast = nseg - 1;
    /* The vector marcher takes every sample but the last, cut one. */
    const int64_t kvec = klast < nseg - 1 ? klast + 1 : nseg - 1;
    for (int64_t k = kfirst; k <= klast; k++) {
        if (fr->simd && k < kvec && k >= ncap) {
            k = fr->simd->march(fr, &r, k, kvec);
            if (k < 0 || k > klast) break;
        }
        float p[3];
        int last = k == nseg - 1;
        for (int ax = 0; ax < 3; ax++) {
            float q = last ? r.base[ax] + r.step[ax] * last_m : r.p0[ax] + r.dp[ax] * (float)k;
            p[ax] = q < 0.f ? 0.f : q > s->hi[ax] ? s->hi[ax] : q;
        }
        if (um_macrocell_empty(fr->mc, p)) {
            /* Leap to the last sample still in this cell; the next one is
             * checked normally, so no sample outside it is ever skipped. */
            double te = cell_exit(fr->mc, p, r.base, r.step);
            double q = (te - tl) / dt + 0.5;        /* bounded before the conversion */
            q = q > (double)nseg + 1 ? (double)nseg + 1 : q > 0 ? q : 0;
            int64_t next = (int64_t)q - 1;
            if (next > k) k = next;
            continue;
        }
        if (add_sample(fr, &r, p, last_len, last, k < ncap ? cap : NULL)) break;
    }
done:
    fr->count[worker].samples += r.nsamples;
    fr->count[worker].light_samples += r.nlight;
    out[0] = r.C[0]; out[1] = r.C[1]; out[2] = r.C[2]; out[3] = 1.f - r.tr;
}

/* The whole box's point base + step t of a brick render, clamped into the
 * whole box as cast_ray clamps into the volume. */
static inline void whole_point(const um_frame *fr, const um_ray *r, double t, float p[3])
{
    for (int ax = 0; ax < 3; ax++) {
        float q = r->base[ax] + r->step[ax] * (float)t;
        p[ax] = q < 0.f ? 0.f : q > fr->brick.hi[ax] ? fr->brick.hi[ax] : q;
    }
}

/* Whether whole-box point p is in the brick's own region; if so, p moved
 * into the brick's index coordinates (exact: see brick.c). */
static inline int own_point(const um_frame *fr, float p[3])
{
    for (int ax = 0; ax < 3; ax++) {
        const float q = p[ax];
        if (!(q >= fr->brick.lo[ax] && (q < fr->brick.own_hi[ax] || (fr->brick.closed[ax] && q <= fr->brick.own_hi[ax]))))
            return 0;
    }
    for (int ax = 0; ax < 3; ax++) p[ax] -= fr->brick.off[ax];
    return 1;
}

/* A ray of a brick render (umbra_render_options.have_brick): cast_ray's
 * ray, clipping, lattice, jitter and points, all in the whole box's index
 * coordinates, taking only the samples in the own region (sampled at
 * their points moved into the brick). Its loop runs over the segments
 * whose samples can lie in the own region (its box widened by a voxel,
 * for rounding) and in the brick's non-empty cells, each checked; from a
 * sample in an empty cell it leaps as cast_ray does, one sample short.
 * No pre-integration (brick.c refuses it). */
static void cast_brick_ray(um_frame *fr, int px, int py, float out[4], int worker, const um_view *ortho_view)
{
    const umbra_volume *vol = fr->brick.whole;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    um_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!um_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    fr->count[worker].rays++;
    int enter = -1;
    if (fr->nplanes && !um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, vol, org, dir, &t0, &t1, &enter))
        return;
    um_ray r;
    const ray_segs g = start_ray(fr, vol, px, py, org, dir, t0, t1, ortho_view, &r);
    const double dt = g.dt, tl = g.tl, head = g.head;
    const int64_t nseg = g.nseg;
    const float last_len = g.last_len, last_m = g.last_m;
    /* The stretch [ta, tb] of the ray within the own region widened by a
     * voxel on each side. */
    double ta = t0, tb = t1;
    for (int a = 0; a < 3; a++) {
        const double lo = fr->brick.lo[a] - 1.0, hi = fr->brick.own_hi[a] + 1.0, b = r.base[a], st = r.step[a];
        if (st == 0.0) {
            if (b < lo || b > hi) return;
            continue;
        }
        double ea = (lo - b) / st, eb = (hi - b) / st;
        if (ea > eb) { const double x = ea; ea = eb; eb = x; }
        if (ea > ta) ta = ea;
        if (eb < tb) tb = eb;
    }
    if (ta > tb) goto done;
    /* Then only the stretch through the brick's non-empty cells (its DDA
     * in the brick's coordinates, base - offset, which round differently
     * from the whole's by far less than the sample of margin below). */
    float bbase[3], fa, fb;
    for (int a = 0; a < 3; a++) bbase[a] = r.base[a] - fr->brick.off[a];
    if (!um_macrocell_ray_range(fr->mc, bbase, r.step, (float)ta, (float)tb, &fa, &fb)) goto done;
    if (fa > ta) ta = fa;
    if (fb < tb) tb = fb;
    float capv[3];
    int64_t ncap;
    const float *cap = cap_normal(fr, vol, enter, &g, capv, &ncap);
    if (head > 0) {
        float p[3];
        whole_point(fr, &r, t0 + 0.5 * head, p);
        if (own_point(fr, p) && !um_macrocell_empty(fr->mc, p) && add_sample(fr, &r, p, (float)head, 1, cap))
            goto done;
    }
    int64_t kfirst = (int64_t)floor((ta - tl) / dt - 0.5) - 1, klast = (int64_t)ceil((tb - tl) / dt - 0.5) + 1;
    if (kfirst < 0) kfirst = 0;
    if (klast > nseg - 1) klast = nseg - 1;
    /* The vector marcher takes the runs of own samples in non-empty cells
     * (its points are this loop's: round_points), all but the last, cut one. */
    const int64_t kvec = klast < nseg - 1 ? klast + 1 : nseg - 1;
    for (int64_t k = kfirst; k <= klast; k++) {
        if (fr->simd && k < kvec && k >= ncap) {
            k = fr->simd->march(fr, &r, k, kvec);
            if (k < 0 || k > klast) break;
        }
        float p[3];
        const int last = k == nseg - 1;
        for (int ax = 0; ax < 3; ax++) {
            float q = last ? r.base[ax] + r.step[ax] * last_m : r.p0[ax] + r.dp[ax] * (float)k;
            p[ax] = q < 0.f ? 0.f : q > fr->brick.hi[ax] ? fr->brick.hi[ax] : q;
        }
        if (!own_point(fr, p)) continue;
        if (um_macrocell_empty(fr->mc, p)) {
            /* cast_ray's leap to the last sample in this cell, one sample
             * short (the cell's exit is found in the brick's coordinates):
             * the samples after it are checked one by one. */
            double te = cell_exit(fr->mc, p, bbase, r.step);
            double q = (te - tl) / dt + 0.5;
            q = q > (double)nseg + 1 ? (double)nseg + 1 : q > 0 ? q : 0;
            int64_t next = (int64_t)q - 2;
            if (next > k) k = next;
            continue;
        }
        if (add_sample(fr, &r, p, last_len, last, k < ncap ? cap : NULL)) break;
    }
done:
    fr->count[worker].samples += r.nsamples;
    out[0] = r.C[0]; out[1] = r.C[1]; out[2] = r.C[2]; out[3] = 1.f - r.tr;
}

static void ray_tile(void *ctx, int64_t task, int worker)
{
    ray_job *job = ctx;
    umbra_image *img = job->img;
    int tx = (int)(task % job->tiles_x), ty = (int)(task / job->tiles_x);
    int x1 = (tx + 1) * TILE < img->width ? (tx + 1) * TILE : img->width;
    int y1 = (ty + 1) * TILE < img->height ? (ty + 1) * TILE : img->height;
    const int ortho = job->ranges != NULL, w = x1 - tx * TILE;
    if (um_cancelled(job->fr)) return;
    float range[2 * TILE * TILE];
    if (ortho) {
        um_range_tile(job->ranges, tx * TILE, ty * TILE, w, y1 - ty * TILE, range);
        int64_t hits = 0;                /* the tile's rays that meet the box */
        for (int y = ty * TILE; y < y1; y++) {
            const int a = job->row_hits[2 * y] > tx * TILE ? job->row_hits[2 * y] : tx * TILE;
            const int b = job->row_hits[2 * y + 1] < x1 - 1 ? job->row_hits[2 * y + 1] : x1 - 1;
            if (b >= a) hits += b - a + 1;
        }
        job->fr->count[worker].rays += hits;
    }
    const um_view *brick_view = job->fr->cam.perspective ? NULL : &job->ortho_view;
    for (int y = ty * TILE; y < y1; y++)
        for (int x = tx * TILE; x < x1; x++)
            if (job->fr->brick.on)
                cast_brick_ray(job->fr, x, y, img->rgba + 4 * ((size_t)y * img->width + x), worker, brick_view);
            else
                cast_ray(job->fr, x, y, img->rgba + 4 * ((size_t)y * img->width + x), worker,
                         ortho ? &job->ortho_view : NULL, ortho ? range + 2 * ((y - ty * TILE) * w + x - tx * TILE) : NULL);
    int64_t done = atomic_fetch_add(&job->done, 1) + 1;
    um_progress(job->fr, "rendering", done, job->ntiles, worker);
}

/* Row y's rays that meet the box (a pool task). */
static void row_hits(void *ctx, int64_t y, int worker)
{
    ray_job *job = ctx;
    (void)worker;
    um_camera_row_hits(&job->fr->cam, job->fr->vol, (int)y, &job->row_hits[2 * y], &job->row_hits[2 * y + 1]);
}

int um_render_rays(um_frame *fr, umbra_image *img)
{
    ray_job job = {.fr = fr, .img = img, .tiles_x = (img->width + TILE - 1) / TILE};
    job.ntiles = (int64_t)job.tiles_x * ((img->height + TILE - 1) / TILE);
    const float v[3] = {(float)-fr->cam.forward[0], (float)-fr->cam.forward[1], (float)-fr->cam.forward[2]};
    um_view_init(&fr->sh, v, &job.ortho_view);
    if (!fr->cam.perspective && !fr->brick.on) {     /* a brick render's rays are clipped one by one */
        um_ray_grid g;
        um_ray_grid_camera(&fr->cam, &g);
        if (!(job.ranges = um_range_map_new(fr->vol, fr->mc, &g, TILE))) return -1;
        if (!(job.row_hits = malloc((size_t)img->height * 2 * sizeof(int)))) {
            um_range_map_free(job.ranges);
            return umbra_error_set("out of memory for the image rows");
        }
        um_pool_run(fr->pool, img->height, row_hits, &job);
    }
    atomic_init(&job.done, 0);
    um_pool_run(fr->pool, job.ntiles, ray_tile, &job);
    um_range_map_free(job.ranges);
    free(job.row_hits);
    return um_cancelled(fr) ? um_cancel_error() : 0;
}
