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
 * such a ray meets the voxels' exact values. MIP visits the cells a ray crosses by their maximum,
 * highest first, and stops at the first that cannot raise the maximum
 * found, nor lift it out of the values the TF makes transparent
 * (transparent_key); MinIP likewise with minima. */
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/frame/frame.h"
#include "render/ray/ray.h"
#include "render/ray/tiles.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <math.h>
#include <string.h>

typedef struct {
    um_frame *fr;
    float floor_key;        /* transparent_key: MIP and MinIP skip cells at or past it */
} project_job;

/* A cell a ray crosses: its extreme value (the key it is visited by) and
 * the stretch [te, tx] of the ray inside it. */
typedef struct { float key; float te, tx; } crossing;

/* The cells the ray base + t step crosses for t in [t0, t1], in order, with
 * sign * their max (MIP) or -min (MinIP) as key; returns the count. An
 * incremental DDA: each axis's next face is its last one plus the cell's
 * width in t (no division per cell). The faces are where um_macrocell_coord
 * puts them, and the last cell it gives along an axis runs to the box's end. */
static int ray_cells(const um_macrocells *mc, const um_sampler *s, const float base[3], const float step[3],
                     double t0, double t1, float sign, crossing *out, int cap)
{
    float p[3];
    for (int a = 0; a < 3; a++) {
        float q = base[a] + step[a] * (float)(t0 + 1e-7 * (t1 - t0));
        p[a] = q < 0.f ? 0.f : q > s->hi[a] ? s->hi[a] : q;
    }
    int64_t c[3];
    int64_t i = um_macrocell_index(mc, p, c);
    const int64_t stride[3] = {1, mc->n[0], mc->n[0] * mc->n[1]};
    double next[3], width[3];
    int64_t last[3];                 /* the last cell um_macrocell_coord gives */
    for (int a = 0; a < 3; a++) {
        last[a] = mc->imax[a] >> UM_CELL_SHIFT;
        next[a] = INFINITY;
        width[a] = step[a] != 0.f ? (double)(1 << UM_CELL_SHIFT) / fabs((double)step[a]) : INFINITY;
        if (step[a] > 0 && c[a] < last[a]) next[a] = ((double)((c[a] + 1) << UM_CELL_SHIFT) - base[a]) / step[a];
        if (step[a] < 0 && c[a] > 0) next[a] = ((double)(c[a] << UM_CELL_SHIFT) - base[a]) / step[a];
    }
    int n = 0;
    double t = t0;
    while (n < cap) {
        const int a = next[0] <= next[1] ? (next[0] <= next[2] ? 0 : 2) : (next[1] <= next[2] ? 1 : 2);
        const double tx = next[a] < t1 ? next[a] : t1;
        out[n].key = sign > 0 ? mc->minmax[2 * i + 1] : -mc->minmax[2 * i];
        out[n].te = (float)t;
        out[n].tx = (float)tx;
        n++;
        if (!(next[a] < t1)) break;
        t = tx;
        if (step[a] > 0) {
            c[a]++;
            i += stride[a];
            next[a] = c[a] < last[a] ? next[a] + width[a] : INFINITY;
        } else {
            c[a]--;
            i -= stride[a];
            next[a] = c[a] > 0 ? next[a] + width[a] : INFINITY;
        }
    }
    return n;
}

static void clamp_point(const um_sampler *s, const float base[3], const float step[3], double t, float p[3])
{
    for (int a = 0; a < 3; a++) {
        float q = base[a] + step[a] * (float)t;
        p[a] = q < 0.f ? 0.f : q > s->hi[a] ? s->hi[a] : q;
    }
}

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

static void project_ray(void *ctx, int px, int py, float out[4], int worker)
{
    const project_job *job = ctx;
    um_frame *fr = job->fr;
    const float floor_key = job->floor_key;
    const umbra_volume *vol = fr->vol;
    const um_sampler *s = &fr->smp;
    const umbra_mode mode = fr->opt->mode;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    um_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!um_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    fr->count[worker].rays++;
    int enter;                      /* the kept region's interval, as the ray caster */
    if (fr->nplanes && !um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, vol, org, dir, &t0, &t1, &enter))
        return;
    float base[3], step[3];
    for (int a = 0; a < 3; a++) {
        base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        step[a] = (float)(dir[a] / vol->spacing[a]);
    }
    const double dt = fr->dt;
    const int64_t nseg = (int64_t)ceil((t1 - t0) / dt - 1e-9);
    double value;
    int64_t taken;
    float p[3];
    if (mode == UMBRA_MODE_AVERAGE) {
        /* The mean over the ray's length: each segment's midpoint weighs its length. */
        double sum = 0, len = 0;
        for (int64_t k = 0; k < nseg; k++) {
            const double a = t0 + (double)k * dt, b = k == nseg - 1 ? t1 : a + dt;
            clamp_point(s, base, step, 0.5 * (a + b), p);
            sum += (b - a) * s->sample(s, p[0], p[1], p[2]);
            len += b - a;
        }
        value = sum / len;
        taken = nseg;
    } else {
        /* Cells by how far they could push the extreme; the samples of
         * each, until no cell left can beat the extreme found. */
        const float sign = mode == UMBRA_MODE_MIP ? 1.f : -1.f;
        crossing *cells = (crossing *)fr->projection_cells + (size_t)worker * fr->projection_cap;
        const int nc = ray_cells(fr->mc, s, base, step, t0, t1, sign, cells, fr->projection_cap);
        int ax = 0;                                  /* the ray's main axis: its voxel planes */
        for (int a = 1; a < 3; a++)
            if (fabsf(step[a]) > fabsf(step[ax])) ax = a;
        /* The planes' spacing: the step, in voxels of the main axis, made a
         * whole fraction of a voxel so that the voxels' own planes are
         * among them (at most 1). */
        const double h = 1.0 / ceil(1.0 / fmin(1.0, fr->opt->step) - 1e-9);
        float best = -INFINITY;
        taken = 0;
        for (;;) {
            /* The unvisited cell with the highest key: usually the first
             * one or two visited hold the extreme, so choosing beats sorting. */
            int ci = -1;
            const float beat = best > floor_key ? best : floor_key;
            for (int i = 0; i < nc; i++)
                if (cells[i].key > beat && (ci < 0 || cells[i].key > cells[ci].key)) ci = i;
            if (ci < 0) break;
            cells[ci].key = -INFINITY;
            const double te = cells[ci].te, tx = cells[ci].tx;
            double ia = base[ax] + step[ax] * te, ib = base[ax] + step[ax] * tx;
            if (ia > ib) { double x = ia; ia = ib; ib = x; }
            /* A plane on a cell's face is taken in both cells, harmlessly;
             * the margin keeps the box's own faces despite float rounding. */
            for (double i = ceil(ia / h - 1e-4) * h; i <= ib + 1e-4; i += h) {
                clamp_point(s, base, step, (i - base[ax]) / step[ax], p);
                p[ax] = (float)(i < 0 ? 0 : i > s->hi[ax] ? s->hi[ax] : i);
                const float v = sign * s->sample(s, p[0], p[1], p[2]);
                taken++;
                if (v > best) best = v;
            }
        }
        if (!(best > floor_key)) {          /* transparent, whatever the extreme */
            fr->count[worker].samples += taken;
            return;
        }
        value = sign * best;
    }
    fr->count[worker].samples += taken;
    double rgb[3], a;
    umbra_tf_eval(fr->tf, value, rgb, &a);
    a = a < 0 ? 0 : a > 1 ? 1 : a;
    for (int c = 0; c < 3; c++) out[c] = (float)(rgb[c] * a);
    out[3] = (float)a;
}

int um_render_projection(um_frame *fr, umbra_image *img)
{
    if (fr->opt->mode != UMBRA_MODE_AVERAGE) {
        const um_macrocells *mc = fr->mc;
        fr->projection_cap = (int)(mc->n[0] + mc->n[1] + mc->n[2] + 4);
        const size_t bytes = (size_t)um_pool_threads(fr->pool) * (size_t)fr->projection_cap * sizeof(crossing);
        if (!(fr->projection_cells = um_scratch_get(fr->scratch, UM_SCRATCH_SLOTS - 1, bytes, "the rays' cells"))) return -1;
    }
    project_job job = {.fr = fr, .floor_key = fr->opt->mode == UMBRA_MODE_AVERAGE ? -INFINITY
                                              : transparent_key(fr->tf, fr->opt->mode == UMBRA_MODE_MIP ? 1.f : -1.f)};
    return um_render_tiles(fr, img, "projecting", project_ray, &job);
}
