/* slice_iso.c -- isosurfaces (--mode iso) under half-angle slicing. The
 * slices are render_slice.c's planes perpendicular to the half-way
 * vector s, a slice spacing d apart from the light side, and the light
 * buffer its plane perpendicular to l; what they carry is surfaces, not
 * samples:
 *
 * - each view ray's crossings are found by frame/iso_cross.c, as the ray
 *   caster's iso.c finds them (the first of each value, refined on the
 *   trilinear field), and each hit waits for its slab (the layer between
 *   two slices);
 * - each texel's light ray is sampled where it crosses the slices (and
 *   where it enters and leaves the box, or the kept region with
 *   --clip-shadows cut), and where f - v changes sign between two such
 *   samples the texel's light is multiplied by 1 - that value's opacity
 *   (the crossing rule of iso_cross.c, every crossing counting, at the
 *   light segment's length, which is the view step);
 * - a hit in slab j is shaded with the trilinear gradient there and lit
 *   by the buffer as it stood ISO_REACH texels of light path nearer the
 *   light (`lag` slabs; bilinear in the texels' light), times the
 *   crossings on its own light ray from a hundredth of a voxel off the
 *   surface up to that slice (um_iso_transmittance, as the shadow ray).
 *   Reading the buffer right at the hit's slab would let its neighbour
 *   texels, whose rays meet the same tilted surface a little higher,
 *   shadow it (the light grid reads one node nearer the light for the
 *   same reason);
 * - each pixel composites its hits front to back in ray order.
 * Scalar code only; the image is the same for any number of threads. */
#include "render/slice/slicer.h"
#include "render/frame/iso_cross.h"

enum { ISO_REACH = 16 };

/* A view ray's hit: the index point, its light-buffer coordinates, its
 * slab, which value, and once shaded its colour. */
typedef struct {
    float q[3], u, v;
    int32_t slab;
    int32_t which;
    float rgb[3];
} iso_hit;

typedef struct {
    um_frame *fr;
    umbra_image *img;
    um_iso_field field;
    float rgb[UM_ISO_MAX][3];    /* the TF's colour at each value */
    double s[3], sl, d, c0;      /* slice normal, s.l, spacing, slice 0's s.x; slice k: c0 - k d */
    int32_t nslabs;              /* slabs 1 .. nslabs between slices 0 .. nslabs */
    int lag;                     /* slabs nearer the light the hits read the buffer */
    um_light_plane lp;
    /* view rays: per pixel its hits' count, hits[pixel * n + i] */
    uint8_t *nhit;
    iso_hit *hits;
    int32_t *order, *slab_start; /* hits by slab: order[slab_start[j] .. slab_start[j + 1]) */
    int32_t shade_slab;          /* the slab being shaded */
    /* light rays, per texel: transmittance, the signs of f - v at the last
     * sample (bit k: f >= v_k), the ray's [ta, tb] (distance travelled
     * from the texel's centre), its first and last slab */
    float *T, *ta, *tb;
    uint8_t *sign;
    int32_t *kf, *kl;
    int32_t *wake;               /* the next slab that may change its light (see light_rows) */
    float *qx;                   /* its centre in index space (3 a texel) */
    double *tk0;                 /* slice k is crossed at tk0 + k d / s.l */
    int32_t *row_kf, *row_kl;    /* per buffer row: its texels' first and last slab, */
    int32_t *row_ia, *row_ib;    /* and the first and last texel that meets the box */
    double qs[3];                /* index units per unit of light travel (along -l) */
    int32_t k;                   /* the slab the light rows take */
} iso_slicer;

/* Light ray (i, j): from texel (i, j)'s centre, travelling along -l. */
static void texel_origin(const iso_slicer *is, int i, int j, double x[3])
{
    for (int a = 0; a < 3; a++) x[a] = is->lp.lbase[a] + is->lp.ts * (i * is->lp.lu[a] + (double)j * is->lp.lv[a]);
}

/* The signs of f - v for every value at index point p: from the cell's
 * [min, max] where it holds none of them (then *cell is its coordinates,
 * else c[0] = -1), else from the field. */
static unsigned signs_at(const um_iso_field *f, const float p[3], int64_t cell[3], int64_t *nsamples)
{
    unsigned m = 0;
    cell[0] = -1;
    if (f->mc) {
        int64_t c[3];
        const int64_t i = um_macrocell_index(f->mc, p, c);
        const float lo = f->mc->minmax[2 * i], hi = f->mc->minmax[2 * i + 1];
        int need = 0;
        for (int k = 0; k < f->n; k++) {
            if (f->v[k] < lo) m |= 1u << k;
            else if (!(f->v[k] > hi)) need = 1;
        }
        if (!need) {
            memcpy(cell, c, sizeof c);
            return m;
        }
        m = 0;
    }
    const double x = f->s->sample(f->s, p[0], p[1], p[2]);
    (*nsamples)++;
    for (int k = 0; k < f->n; k++)
        if (x - f->v[k] >= 0) m |= 1u << k;
    return m;
}

/* Index point of light ray origin qx (index space) after travelling t. */
static void light_point(const iso_slicer *is, const float qx[3], double t, float p[3])
{
    const float *hi = is->fr->smp.hi;
    for (int a = 0; a < 3; a++) {
        const double q = qx[a] + is->qs[a] * t;
        p[a] = (float)(q < 0 ? 0 : q > hi[a] ? hi[a] : q);
    }
}

/* The distance light ray qx travels until it leaves macrocell c (the
 * cell's faces as um_macrocell_coord draws them; the last cell along an
 * axis runs to the box's end). */
static double cell_exit(const iso_slicer *is, const float qx[3], const int64_t c[3])
{
    const um_macrocells *mc = is->field.mc;
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        const double st = is->qs[a];
        if (st == 0 || (st > 0 && c[a] == mc->n[a] - 1) || (st < 0 && c[a] == 0)) continue;
        const double face = (double)((c[a] + (st > 0)) << UM_CELL_SHIFT), e = (face - qx[a]) / st;
        t = e < t ? e : t;
    }
    return t;
}

static void light_ray_rows(void *ctx, int64_t j, int worker)
{
    iso_slicer *is = ctx;
    const um_frame *fr = is->fr;
    const double ml[3] = {-fr->l[0], -fr->l[1], -fr->l[2]};
    int32_t rkf = INT32_MAX, rkl = -1, ia = is->lp.lw, ib = -1;
    (void)worker;
    for (int i = 0; i < is->lp.lw; i++) {
        const size_t t = (size_t)j * is->lp.lw + i;
        double x[3], ta = 0, tb = 0;
        texel_origin(is, i, (int)j, x);
        is->T[t] = 1.f;
        is->kf[t] = is->wake[t] = INT32_MAX;
        is->kl[t] = -1;
        int enter, hit = um_box_clip(fr->vol, x, ml, -INFINITY, &ta, &tb);
        if (hit && fr->light_cut)
            hit = um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, fr->vol, x, ml, &ta, &tb, &enter);
        if (!hit || !(tb > ta)) continue;
        /* slice k is crossed at t_k = (x.s - c0 + k d) / s.l */
        const double t0 = (v3_dot(x, is->s) - is->c0) / is->sl, dk = is->d / is->sl;
        for (int a = 0; a < 3; a++) is->qx[3 * t + a] = (float)((x[a] - fr->vol->origin[a]) / fr->vol->spacing[a]);
        is->tk0[t] = t0;
        double kf = floor((ta - t0) / dk) + 1, kl = ceil((tb - t0) / dk);
        kf = kf < 1 ? 1 : kf;
        kl = kl > is->nslabs ? is->nslabs : kl;
        if (!(kf <= kl)) continue;
        is->ta[t] = (float)ta;
        is->tb[t] = (float)tb;
        is->kf[t] = (int32_t)kf;
        is->kl[t] = (int32_t)kl;
        is->wake[t] = is->kf[t];
        if (i < ia) ia = i;
        ib = i;
        if (is->kf[t] < rkf) rkf = is->kf[t];
        if (is->kl[t] > rkl) rkl = is->kl[t];
    }
    is->row_kf[j] = rkf;
    is->row_kl[j] = rkl;
    is->row_ia[j] = ia;
    is->row_ib[j] = ib;
}

/* Light row j through slab is->k: each texel's segment between the
 * slab's two slices (cut to its ray's [ta, tb]) dims its light by every
 * crossing, a sign change of f - v between the segment's ends. Where a
 * segment ends in a cell that holds no value, the signs stay the cell's
 * until the ray leaves it: the texel sleeps until the slab that does
 * (one early, for rounding). */
static void light_rows(void *ctx, int64_t j, int worker)
{
    iso_slicer *is = ctx;
    const um_frame *fr = is->fr;
    const int32_t k = is->k;
    if (k < is->row_kf[j] || k > is->row_kl[j]) return;
    const double dk = is->d / is->sl;
    int64_t n = 0, cell[3];
    for (int i = is->row_ia[j]; i <= is->row_ib[j]; i++) {
        const size_t t = (size_t)j * is->lp.lw + i;
        if (k < is->wake[t] || k > is->kl[t] || !(is->T[t] > 0.f)) continue;
        const float *qx = is->qx + 3 * t;
        const double t0 = is->tk0[t];
        float p[3];
        unsigned m = is->sign[t];
        if (k == is->kf[t]) {            /* the ray enters the box (the kept region) in this slab */
            light_point(is, qx, is->ta[t], p);
            m = signs_at(&is->field, p, cell, &n);
        }
        const double te = t0 + (double)k * dk, end = te < is->tb[t] ? te : is->tb[t];
        light_point(is, qx, end, p);
        const unsigned m1 = signs_at(&is->field, p, cell, &n), cross = m ^ m1;
        float T = is->T[t];
        for (int q = 0; q < is->field.n; q++)
            if (cross >> q & 1) T *= (float)(1.0 - is->field.opacity[q]);
        is->T[t] = T;
        is->sign[t] = (uint8_t)m1;
        if (cell[0] >= 0) {
            const double w = ceil((cell_exit(is, qx, cell) - t0) / dk) - 1;
            is->wake[t] = w > k + 1 ? (w < is->kl[t] ? (int32_t)w : is->kl[t]) : k + 1;
        }
    }
    fr->count[worker].light_samples += n;
}

/* The buffer's light at texel coordinates (u, v): bilinear, clamped. */
static float buffer_light(const iso_slicer *is, float u, float v)
{
    const int lw = is->lp.lw, lh = is->lp.lh;
    const float umax = (float)(lw - 1), vmax = (float)(lh - 1);
    u = u > 0.f ? (u < umax ? u : umax) : 0.f;
    v = v > 0.f ? (v < vmax ? v : vmax) : 0.f;
    int i = (int)u, j = (int)v;
    if (i > lw - 2) i = lw - 2;
    if (j > lh - 2) j = lh - 2;
    const float fu = u - (float)i, fv = v - (float)j, *p = is->T + (size_t)j * lw + i;
    return (1.f - fv) * ((1.f - fu) * p[0] + fu * p[1]) + fv * ((1.f - fu) * p[lw] + fu * p[lw + 1]);
}

/* Shade the hits of slab is->shade_slab, task = a chunk of them. */
enum { HITS_PER_TASK = 64 };
static void shade_hits(void *ctx, int64_t task, int worker)
{
    iso_slicer *is = ctx;
    um_frame *fr = is->fr;
    const umbra_volume *vol = fr->vol;
    const int32_t j = is->shade_slab, a0 = is->slab_start[j] + (int32_t)task * HITS_PER_TASK;
    const int32_t a1 = a0 + HITS_PER_TASK < is->slab_start[j + 1] ? a0 + HITS_PER_TASK : is->slab_start[j + 1];
    /* the buffer holds the light above slice r */
    const int32_t r = j - 1 - is->lag > 0 ? j - 1 - is->lag : 0;
    const double cr = is->c0 - (double)r * is->d;
    int64_t nlight = 0;
    double step[3];
    for (int a = 0; a < 3; a++) step[a] = fr->l[a] / vol->spacing[a];
    const double eps = 1e-2 / sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
    for (int32_t o = a0; o < a1; o++) {
        const int32_t id = is->order[o];
        iso_hit *h = &is->hits[id];
        const int pix = id / is->field.n;
        double org[3], dir[3], q[3], x[3];
        um_camera_ray(&fr->cam, pix % is->img->width + 0.5, pix / is->img->width + 0.5, org, dir);
        for (int a = 0; a < 3; a++) {
            q[a] = h->q[a];
            x[a] = vol->origin[a] + q[a] * vol->spacing[a];
        }
        /* Its own light ray up to slice r: to the box, or the kept region with cut. */
        double t0 = eps, t1 = (cr - v3_dot(x, is->s)) / is->sl;
        for (int a = 0; a < 3; a++) {
            if (step[a] > 0) t1 = fmin(t1, (fr->smp.hi[a] - q[a]) / step[a]);
            else if (step[a] < 0) t1 = fmin(t1, -q[a] / step[a]);
        }
        int enter, kept = 1;
        if (fr->light_cut) kept = um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, q, step, &t0, &t1, &enter);
        float T = buffer_light(is, h->u, h->v);
        if (T > 0.f && kept && t1 > t0) T *= um_iso_transmittance(&is->field, q, step, t0, t1, fr->dt, &nlight);
        float grad[3] = {0, 0, 0};
        if (fr->sh.needs_gradient) {
            /* The normal (-grad) faces the viewer, as iso.c's. */
            um_sampler_gradient(&fr->smp, h->q[0], h->q[1], h->q[2], grad);
            if (grad[0] * dir[0] + grad[1] * dir[1] + grad[2] * dir[2] < 0)
                for (int a = 0; a < 3; a++) grad[a] = -grad[a];
        }
        um_view vw;
        const float v[3] = {(float)-dir[0], (float)-dir[1], (float)-dir[2]}, T3[3] = {T, T, T};
        um_view_init(&fr->sh, v, &vw);
        um_shade(&fr->sh, &vw, is->rgb[h->which], grad, T3, h->rgb);
    }
    fr->count[worker].light_samples += nlight;
}

/* The view rays of image row y: their hits (iso_cross.c), each with its
 * slab and its light-buffer coordinates. */
static void view_row(void *ctx, int64_t y, int worker)
{
    iso_slicer *is = ctx;
    um_frame *fr = is->fr;
    const umbra_volume *vol = fr->vol;
    const int w = is->img->width, n = is->field.n;
    int64_t nsamples = 0, rays = 0;
    for (int px = 0; px < w; px++) {
        const size_t pix = (size_t)y * w + px;
        is->nhit[pix] = 0;
        double org[3], dir[3], t0, t1, base[3], step[3];
        um_camera_ray(&fr->cam, px + 0.5, (double)y + 0.5, org, dir);
        if (!um_box_clip(vol, org, dir, 0.0, &t0, &t1)) continue;
        rays++;
        for (int a = 0; a < 3; a++) {
            base[a] = (org[a] - vol->origin[a]) / vol->spacing[a];
            step[a] = dir[a] / vol->spacing[a];
        }
        int enter;
        if (fr->nplanes && !um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, base, step, &t0, &t1, &enter))
            continue;
        um_iso_hit hits[UM_ISO_MAX];
        const int nh = um_iso_hits(&is->field, base, step, t0, t1, fr->dt, 1, 1.0 - fr->ert, hits, &nsamples);
        for (int i = 0; i < nh; i++) {
            iso_hit *h = &is->hits[pix * n + i];
            double x[3], rel[3];
            for (int a = 0; a < 3; a++) {
                double q = base[a] + step[a] * hits[i].t;
                q = q < 0 ? 0 : q > fr->smp.hi[a] ? fr->smp.hi[a] : q;
                h->q[a] = (float)q;
                x[a] = vol->origin[a] + q * vol->spacing[a];
                rel[a] = x[a] - is->lp.lbase[a];
            }
            h->u = (float)(v3_dot(rel, is->lp.lu) / is->lp.ts);
            h->v = (float)(v3_dot(rel, is->lp.lv) / is->lp.ts);
            const double sk = floor((is->c0 - v3_dot(x, is->s)) / is->d) + 1;
            h->slab = sk < 1 ? 1 : sk > is->nslabs ? is->nslabs : (int32_t)sk;
            h->which = hits[i].which;
        }
        is->nhit[pix] = (uint8_t)nh;
    }
    fr->count[worker].rays += rays;
    fr->count[worker].samples += nsamples;
}

/* Each pixel's hits composited front to back, in ray order. */
static void composite_row(void *ctx, int64_t y, int worker)
{
    iso_slicer *is = ctx;
    const int w = is->img->width, n = is->field.n;
    (void)worker;
    for (int px = 0; px < w; px++) {
        const size_t pix = (size_t)y * w + px;
        float C[3] = {0, 0, 0}, tr = 1.f, *out = is->img->rgba + 4 * pix;
        for (int i = 0; i < is->nhit[pix]; i++) {
            const iso_hit *h = &is->hits[pix * n + i];
            const float wgt = tr * (float)is->field.opacity[h->which];
            for (int c = 0; c < 3; c++) C[c] += wgt * h->rgb[c];
            tr *= 1.f - (float)is->field.opacity[h->which];
        }
        out[0] = C[0]; out[1] = C[1]; out[2] = C[2]; out[3] = 1.f - tr;
    }
}

static void iso_free(iso_slicer *is)
{
    free(is->nhit); free(is->hits); free(is->order); free(is->slab_start);
    free(is->T); free(is->ta); free(is->tb); free(is->sign); free(is->kf); free(is->kl);
    free(is->row_kf); free(is->row_kl); free(is->wake); free(is->qx); free(is->tk0);
    free(is->row_ia); free(is->row_ib);
}

int um_render_slice_iso(um_frame *fr, umbra_image *img, int no_skip)
{
    iso_slicer is;
    memset(&is, 0, sizeof is);
    is.fr = fr;
    is.img = img;
    um_iso_field_init(&is.field, fr, no_skip);
    for (int k = 0; k < is.field.n; k++) {
        double rgb[3], a;
        umbra_tf_eval(fr->tf, is.field.v[k], rgb, &a);
        for (int c = 0; c < 3; c++) is.rgb[k][c] = (float)rgb[c];
    }
    /* The slices of render_slice.c: normal s, spacing d = dt |s.v|, so a
     * light segment between two slices is dt long. */
    const umbra_volume *vol = fr->vol;
    const double v[3] = {-fr->cam.forward[0], -fr->cam.forward[1], -fr->cam.forward[2]};
    const int front = v3_dot(v, fr->l) >= 0;
    for (int a = 0; a < 3; a++) is.s[a] = fr->l[a] + (front ? v[a] : -v[a]);
    if (v3_normalize(is.s) < 1e-9) for (int a = 0; a < 3; a++) is.s[a] = fr->l[a];
    is.sl = v3_dot(is.s, fr->l);
    is.d = fr->dt * is.sl;
    double cmin = INFINITY, cmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        cmin = fmin(cmin, v3_dot(x, is.s));
        cmax = fmax(cmax, v3_dot(x, is.s));
    }
    const double nsl = ceil((cmax - cmin) / is.d);
    if (nsl > 1e7) return umbra_error_set("the step is too small: %.3g slices", nsl);
    is.nslabs = nsl < 1 ? 1 : (int32_t)nsl;
    is.c0 = cmax;
    um_slice_light_plane(fr, img->width, img->height, &is.lp);
    /* The lag: the buffer is read at least ISO_REACH texels' worth of
     * light path above a hit, so that a surface at up to atan(ISO_REACH)
     * from the light (86 degrees) does not shadow itself through the
     * neighbour texels. On the demo cloud (perspective, a clip plane)
     * reaches of 2, 4, 8, 16 and 32 texels gave RMSE 0.073, 0.052, 0.036,
     * 0.021 and 0.016 against raymarch at about the same cost (the light
     * grid's: 0.128). */
    is.lag = (int)ceil(ISO_REACH * is.lp.ts / fr->dt);
    for (int a = 0; a < 3; a++) is.qs[a] = -fr->l[a] / vol->spacing[a];

    const size_t npix = (size_t)img->width * img->height, ntex = (size_t)is.lp.lw * is.lp.lh;
    const size_t nh = npix * (size_t)is.field.n;
    if (nh > INT32_MAX || ntex > INT32_MAX) return umbra_error_set("an iso frame of %zu hits and %zu texels is too large", nh, ntex);
    const uint64_t bytes = (uint64_t)nh * (sizeof(iso_hit) + sizeof(int32_t)) + npix +
                           (uint64_t)ntex * (6 * sizeof(float) + 1 + 3 * sizeof(int32_t) + sizeof(double));
    if (um_check_alloc(bytes, "half-angle isosurfaces' hits and light buffer")) return -1;
    is.nhit = malloc(npix);
    is.hits = malloc(nh * sizeof *is.hits);
    is.order = malloc(nh * sizeof *is.order);
    is.slab_start = calloc((size_t)is.nslabs + 2, sizeof *is.slab_start);
    is.T = malloc(ntex * sizeof *is.T);
    is.ta = malloc(ntex * sizeof *is.ta);
    is.tb = malloc(ntex * sizeof *is.tb);
    is.sign = calloc(ntex, 1);
    is.kf = malloc(ntex * sizeof *is.kf);
    is.kl = malloc(ntex * sizeof *is.kl);
    is.row_kf = malloc((size_t)is.lp.lh * sizeof *is.row_kf);
    is.row_kl = malloc((size_t)is.lp.lh * sizeof *is.row_kl);
    is.row_ia = malloc((size_t)is.lp.lh * sizeof *is.row_ia);
    is.row_ib = malloc((size_t)is.lp.lh * sizeof *is.row_ib);
    is.wake = malloc(ntex * sizeof *is.wake);
    is.qx = malloc(3 * ntex * sizeof *is.qx);
    is.tk0 = malloc(ntex * sizeof *is.tk0);
    if (!is.nhit || !is.hits || !is.order || !is.slab_start || !is.T || !is.ta || !is.tb || !is.sign || !is.kf ||
        !is.kl || !is.row_kf || !is.row_kl || !is.wake || !is.qx || !is.tk0 ||
        !is.row_ia || !is.row_ib) {
        iso_free(&is);
        return umbra_error_set("out of memory for half-angle isosurfaces");
    }
    int rc = 0;
    um_pool_run(fr->pool, img->height, view_row, &is);
    um_pool_run(fr->pool, is.lp.lh, light_ray_rows, &is);
    /* The hits by slab (a counting sort, in pixel order within a slab). */
    for (size_t p = 0; p < npix; p++)
        for (int i = 0; i < is.nhit[p]; i++) is.slab_start[is.hits[p * is.field.n + i].slab + 1]++;
    for (int32_t j = 0; j <= is.nslabs; j++) is.slab_start[j + 1] += is.slab_start[j];
    {
        int32_t *at = malloc(((size_t)is.nslabs + 1) * sizeof *at);
        if (!at) { iso_free(&is); return umbra_error_set("out of memory for half-angle isosurfaces"); }
        memcpy(at, is.slab_start, ((size_t)is.nslabs + 1) * sizeof *at);
        for (size_t p = 0; p < npix; p++)
            for (int i = 0; i < is.nhit[p]; i++) is.order[at[is.hits[p * is.field.n + i].slab]++] = (int32_t)(p * is.field.n + i);
        free(at);
    }
    /* Slab by slab from the light: the buffer after slab k lights the
     * hits of slab k + 1 + lag (after none, those of slabs 1 .. 1 + lag). */
    for (int32_t k = 0; k <= is.nslabs && !rc; k++) {
        if (um_progress(fr, "slicing", k, is.nslabs + 1, 0)) { rc = um_cancel_error(); break; }
        if (k > 0) {
            is.k = k;
            um_pool_run(fr->pool, is.lp.lh, light_rows, &is);
        }
        const int32_t ja = k == 0 ? 1 : k + 1 + is.lag, jb = k + 1 + is.lag;
        for (int32_t j = ja; j <= jb && j <= is.nslabs; j++) {
            const int32_t cnt = is.slab_start[j + 1] - is.slab_start[j];
            if (!cnt) continue;
            is.shade_slab = j;
            um_pool_run(fr->pool, (cnt + HITS_PER_TASK - 1) / HITS_PER_TASK, shade_hits, &is);
        }
    }
    if (!rc) um_pool_run(fr->pool, img->height, composite_row, &is);
    iso_free(&is);
    return rc;
}
