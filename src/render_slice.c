/* render_slice.c -- half-angle slicing (Kniss, Premoze, Hansen, Ebert),
 * DESIGN 5. Slices are planes perpendicular to the half-angle vector s,
 * taken in order from the light side. For each slice, every view ray's
 * sample on that plane is shaded with the light read (bilinearly) from a
 * 2D light buffer perpendicular to l and composited into the eye buffer;
 * then the light buffer is attenuated by the slice. Eye rays are composited
 * front to back when the light is on the viewer's side (v.l >= 0), back to
 * front otherwise. Threads split each slice; slices stay in order. */
#include "render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { ROWS_PER_TASK = 4 };

typedef struct {
    umbra_frame *fr;
    umbra_image *img;
    float s[3];              /* slice normal */
    int front;               /* eye front to back */
    double d;                /* slice spacing along s (world) */
    double c_top;            /* s.x of the first slice */
    int64_t k;               /* current slice */
    /* eye: per pixel s.org, s.dir and the ray's box range */
    float *sorg, *sdir, *t0, *t1;
    /* light buffer */
    int lw, lh, channels;
    double lu[3], lv[3], lbase[3];  /* texel (i,j) centre: lbase + i*ts*lu + j*ts*lv */
    double ts;                      /* texel size (world) */
    float *L, *tmp;                 /* light per texel (channels each), blur scratch */
    float *ls, *la, *lb;            /* per texel: s.base, light-ray box range */
    float sl;                       /* s.l */
    float *kernel;
    int kradius;
} slicer;

/* Light buffer bilinear lookup at world point x (clamped to the buffer,
 * which covers the whole projected volume). */
static void light_at(const slicer *sl, const double x[3], float T[3])
{
    double rel[3] = {x[0] - sl->lbase[0], x[1] - sl->lbase[1], x[2] - sl->lbase[2]};
    float u = (float)(v3_dot(rel, sl->lu) / sl->ts), v = (float)(v3_dot(rel, sl->lv) / sl->ts);
    if (u < 0.f) u = 0.f;
    if (v < 0.f) v = 0.f;
    if (u > (float)(sl->lw - 1)) u = (float)(sl->lw - 1);
    if (v > (float)(sl->lh - 1)) v = (float)(sl->lh - 1);
    int i = (int)u, j = (int)v;
    if (i > sl->lw - 2) i = sl->lw - 2 < 0 ? 0 : sl->lw - 2;
    if (j > sl->lh - 2) j = sl->lh - 2 < 0 ? 0 : sl->lh - 2;
    float fu = sl->lw > 1 ? u - (float)i : 0.f, fv = sl->lh > 1 ? v - (float)j : 0.f;
    int di = sl->lw > 1 ? sl->channels : 0, dj = sl->lh > 1 ? sl->lw * sl->channels : 0;
    const float *p = sl->L + ((size_t)j * sl->lw + i) * sl->channels;
    for (int c = 0; c < sl->channels; c++) {
        float a = p[c] + fu * (p[c + di] - p[c]);
        float b = p[c + dj] + fu * (p[c + dj + di] - p[c + dj]);
        T[c] = a + fv * (b - a);
    }
    if (sl->channels == 1) T[1] = T[2] = T[0];
}

static void eye_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    umbra_frame *fr = sl->fr;
    const umbra_sampler *smp = &fr->smp;
    const umbra_volume *vol = fr->vol;
    umbra_image *img = sl->img;
    double ck = sl->c_top - (double)sl->k * sl->d;
    int64_t nsamples = 0;
    int y1 = (int)(task + 1) * ROWS_PER_TASK;
    if (y1 > img->height) y1 = img->height;
    for (int y = (int)task * ROWS_PER_TASK; y < y1; y++)
        for (int x = 0; x < img->width; x++) {
            size_t pix = (size_t)y * img->width + x;
            float *out = img->rgba + 4 * pix;
            if (!(sl->t1[pix] > sl->t0[pix])) continue;
            if (sl->front && out[3] >= fr->ert) continue;
            double seg = sl->d / fabs(sl->sdir[pix]);
            double tk = (ck - sl->sorg[pix]) / sl->sdir[pix];
            double a = fmax(tk - 0.5 * seg, sl->t0[pix]), b = fmin(tk + 0.5 * seg, sl->t1[pix]);
            if (!(b > a)) continue;
            double org[3], dir[3], m = 0.5 * (a + b), w[3];
            umbra_camera_ray(&fr->cam, x + 0.5, y + 0.5, org, dir);
            float p[3], v[3];
            for (int ax = 0; ax < 3; ax++) {
                w[ax] = org[ax] + m * dir[ax];
                p[ax] = (float)((w[ax] - vol->origin[ax]) / vol->spacing[ax]);
                p[ax] = fminf(fmaxf(p[ax], 0.f), smp->hi[ax]);
                v[ax] = (float)-dir[ax];
            }
            nsamples++;
            float value = smp->sample(smp, p[0], p[1], p[2]);
            umbra_class c;
            umbra_lut_lookup(&fr->lut, value, &c);
            if (c.sigma <= 0.f) continue;
            float alpha = umbra_alpha_for(c.sigma, (float)(b - a));
            /* Light at the sample: the buffer holds the light that passed
             * the slices before this one; the sample sits half a light
             * segment inside its own slice. */
            float T[3], kc[3], grad[3] = {0, 0, 0}, rgb[3];
            light_at(sl, w, T);
            umbra_lut_chroma(&fr->lut, value, kc);
            float half = 0.5f * (float)(sl->d / sl->sl);
            for (int ch = 0; ch < 3; ch++) T[ch] *= expf(-c.sigma * kc[ch] * half);
            if (fr->sh.needs_gradient) umbra_sampler_gradient(smp, p[0], p[1], p[2], grad);
            umbra_shade(&fr->sh, c.rgb, grad, T, v, umbra_shader_phase(&fr->sh, v), rgb);
            if (sl->front) {
                float wgt = (1.f - out[3]) * alpha;
                out[0] += wgt * rgb[0];
                out[1] += wgt * rgb[1];
                out[2] += wgt * rgb[2];
                out[3] += wgt;
            } else {
                out[0] = alpha * rgb[0] + (1.f - alpha) * out[0];
                out[1] = alpha * rgb[1] + (1.f - alpha) * out[1];
                out[2] = alpha * rgb[2] + (1.f - alpha) * out[2];
                out[3] = alpha + (1.f - alpha) * out[3];
            }
        }
    fr->samples[worker] += nsamples;
}

static void light_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    umbra_frame *fr = sl->fr;
    const umbra_sampler *smp = &fr->smp;
    const umbra_volume *vol = fr->vol;
    double ck = sl->c_top - (double)sl->k * sl->d;
    double seg = sl->d / sl->sl;
    int64_t nsamples = 0;
    int j1 = (int)(task + 1) * ROWS_PER_TASK;
    if (j1 > sl->lh) j1 = sl->lh;
    for (int j = (int)task * ROWS_PER_TASK; j < j1; j++)
        for (int i = 0; i < sl->lw; i++) {
            size_t t = (size_t)j * sl->lw + i;
            if (!(sl->lb[t] > sl->la[t])) continue;
            double tk = (ck - sl->ls[t]) / sl->sl;
            double a = fmax(tk - 0.5 * seg, sl->la[t]), b = fmin(tk + 0.5 * seg, sl->lb[t]);
            if (!(b > a)) continue;
            double m = 0.5 * (a + b);
            float p[3];
            for (int ax = 0; ax < 3; ax++) {
                double w = sl->lbase[ax] + sl->ts * (i * sl->lu[ax] + j * sl->lv[ax]) + m * fr->l[ax];
                p[ax] = (float)((w - vol->origin[ax]) / vol->spacing[ax]);
                p[ax] = fminf(fmaxf(p[ax], 0.f), smp->hi[ax]);
            }
            nsamples++;
            float value = smp->sample(smp, p[0], p[1], p[2]), kc[3];
            umbra_class c;
            umbra_lut_lookup(&fr->lut, value, &c);
            if (c.sigma <= 0.f) continue;
            umbra_lut_chroma(&fr->lut, value, kc);
            float *L = sl->L + t * sl->channels;
            for (int ch = 0; ch < sl->channels; ch++) L[ch] *= expf(-c.sigma * kc[ch] * (float)(b - a));
        }
    fr->light_samples[worker] += nsamples;
}

/* Forward scattering: a separable Gaussian blur of the light buffer after
 * each slice, so light spreads as it goes deeper (Kniss et al. 2003). */
static void blur_rows(void *ctx, int64_t j, int worker)
{
    slicer *sl = ctx;
    int nc = sl->channels, r = sl->kradius;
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
    for (int j = 0; j < sl->lh; j++)
        for (int c = 0; c < nc; c++) {
            float acc = 0.f, wsum = 0.f;
            for (int q = -r; q <= r; q++) {
                int jj = j + q;
                if (jj < 0 || jj >= sl->lh) continue;
                acc += sl->kernel[q + r] * sl->tmp[((size_t)jj * sl->lw + i) * nc + c];
                wsum += sl->kernel[q + r];
            }
            sl->L[((size_t)j * sl->lw + i) * nc + c] = acc / wsum;
        }
}

/* The light buffer: a plane perpendicular to l covering the projected
 * volume, texels square, the longer side light_buffer texels. */
static int light_buffer_setup(slicer *sl)
{
    umbra_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    double *l = fr->l, helper[3] = {0, 0, 1};
    if (fabs(l[2]) > 0.9) { helper[0] = 1; helper[2] = 0; }
    v3_cross(l, helper, sl->lu);
    v3_normalize(sl->lu);
    v3_cross(l, sl->lu, sl->lv);
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double u = v3_dot(x, sl->lu), v = v3_dot(x, sl->lv);
        umin = fmin(umin, u); umax = fmax(umax, u);
        vmin = fmin(vmin, v); vmax = fmax(vmax, v);
    }
    int n = fr->opt->light_buffer > 0 ? fr->opt->light_buffer
          : (sl->img->width > sl->img->height ? sl->img->width : sl->img->height);
    double ext = fmax(umax - umin, vmax - vmin);
    if (!(ext > 0)) ext = 1;
    sl->ts = ext / (n > 1 ? n - 1 : 1);
    /* One texel of margin on each side so bilinear lookups at the edges
     * read light that has passed nothing. */
    sl->lw = (int)ceil((umax - umin) / sl->ts) + 3;
    sl->lh = (int)ceil((vmax - vmin) / sl->ts) + 3;
    for (int a = 0; a < 3; a++)
        sl->lbase[a] = (umin - sl->ts) * sl->lu[a] + (vmin - sl->ts) * sl->lv[a];
    sl->channels = fr->lut.chroma ? 3 : 1;
    size_t texels = (size_t)sl->lw * sl->lh;
    if (umbra_check_alloc((uint64_t)texels * (sl->channels * 2 + 3) * sizeof(float), "the light buffer"))
        return -1;
    sl->L = malloc(texels * sl->channels * sizeof(float));
    sl->ls = malloc(texels * sizeof(float));
    sl->la = malloc(texels * sizeof(float));
    sl->lb = malloc(texels * sizeof(float));
    if (fr->opt->light_blur > 0) sl->tmp = malloc(texels * sl->channels * sizeof(float));
    if (!sl->L || !sl->ls || !sl->la || !sl->lb || (fr->opt->light_blur > 0 && !sl->tmp))
        return umbra_error_set("out of memory for the light buffer");
    for (size_t t = 0; t < texels * sl->channels; t++) sl->L[t] = 1.f;
    for (int j = 0; j < sl->lh; j++)
        for (int i = 0; i < sl->lw; i++) {
            size_t t = (size_t)j * sl->lw + i;
            double base[3], t0, t1;
            for (int a = 0; a < 3; a++) base[a] = sl->lbase[a] + sl->ts * (i * sl->lu[a] + j * sl->lv[a]);
            sl->ls[t] = (float)(sl->s[0] * base[0] + sl->s[1] * base[1] + sl->s[2] * base[2]);
            if (umbra_box_clip(vol, base, l, -INFINITY, &t0, &t1)) { sl->la[t] = (float)t0; sl->lb[t] = (float)t1; }
            else sl->la[t] = sl->lb[t] = 0.f;
        }
    if (fr->opt->light_blur > 0) {
        double sigma = fr->opt->light_blur;
        sl->kradius = (int)ceil(3 * sigma);
        sl->kernel = malloc((size_t)(2 * sl->kradius + 1) * sizeof(float));
        if (!sl->kernel) return umbra_error_set("out of memory for the light blur");
        for (int q = -sl->kradius; q <= sl->kradius; q++)
            sl->kernel[q + sl->kradius] = (float)exp(-0.5 * q * q / (sigma * sigma));
    }
    return 0;
}

int umbra_render_slices(umbra_frame *fr, umbra_image *img, umbra_stats *st)
{
    slicer sl;
    int rc = -1;
    memset(&sl, 0, sizeof sl);
    sl.fr = fr;
    sl.img = img;
    const umbra_volume *vol = fr->vol;
    double v[3] = {-fr->cam.forward[0], -fr->cam.forward[1], -fr->cam.forward[2]}, s[3];
    double vl = v3_dot(v, fr->l);
    sl.front = vl >= 0;
    for (int a = 0; a < 3; a++) s[a] = fr->l[a] + (sl.front ? v[a] : -v[a]);
    if (v3_normalize(s) < 1e-9) for (int a = 0; a < 3; a++) s[a] = fr->l[a];  /* light exactly behind */
    for (int a = 0; a < 3; a++) sl.s[a] = (float)s[a];
    sl.sl = (float)v3_dot(s, fr->l);
    double sv = fabs(v3_dot(s, v));
    if (fr->cam.perspective && fr->opt->perspective_fov >= 90)
        return umbra_error_set("half-angle shadows need a perspective field of view below 90 degrees");
    /* Slice spacing: the view-ray spacing at the image centre is the step. */
    sl.d = fr->dt * sv;

    double cmin = INFINITY, cmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double c = v3_dot(x, s);
        cmin = fmin(cmin, c);
        cmax = fmax(cmax, c);
    }
    /* Slices at the centres of layers of thickness d, from the light side. */
    int64_t nslices = (int64_t)ceil((cmax - cmin) / sl.d) + 1;
    sl.c_top = cmax + 0.5 * ((double)(nslices) * sl.d - (cmax - cmin)) - 0.5 * sl.d;

    size_t npix = (size_t)img->width * img->height;
    sl.sorg = malloc(npix * sizeof(float));
    sl.sdir = malloc(npix * sizeof(float));
    sl.t0 = malloc(npix * sizeof(float));
    sl.t1 = malloc(npix * sizeof(float));
    if (!sl.sorg || !sl.sdir || !sl.t0 || !sl.t1) { umbra_error_set("out of memory for the eye buffer"); goto done; }
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            size_t p = (size_t)y * img->width + x;
            double org[3], dir[3], t0, t1;
            umbra_camera_ray(&fr->cam, x + 0.5, y + 0.5, org, dir);
            sl.sorg[p] = (float)v3_dot(org, s);
            sl.sdir[p] = (float)v3_dot(dir, s);
            if (umbra_box_clip(vol, org, dir, 0.0, &t0, &t1) && fabs(sl.sdir[p]) > 1e-6) {
                sl.t0[p] = (float)t0; sl.t1[p] = (float)t1;
                fr->rays[0]++;
            } else sl.t0[p] = sl.t1[p] = 0.f;
        }
    if (light_buffer_setup(&sl)) goto done;
    st->light_bytes = (size_t)sl.lw * sl.lh * ((size_t)sl.channels * (sl.tmp ? 2 : 1) + 3) * sizeof(float);

    int64_t eye_tasks = (img->height + ROWS_PER_TASK - 1) / ROWS_PER_TASK;
    int64_t light_tasks = (sl.lh + ROWS_PER_TASK - 1) / ROWS_PER_TASK;
    for (sl.k = 0; sl.k < nslices; sl.k++) {
        umbra_pool_run(fr->pool, eye_tasks, eye_rows, &sl);
        umbra_pool_run(fr->pool, light_tasks, light_rows, &sl);
        if (sl.kradius > 0) {
            umbra_pool_run(fr->pool, sl.lh, blur_rows, &sl);
            umbra_pool_run(fr->pool, sl.lw, blur_cols, &sl);
        }
    }
    rc = 0;
done:
    free(sl.sorg); free(sl.sdir); free(sl.t0); free(sl.t1);
    free(sl.L); free(sl.tmp); free(sl.ls); free(sl.la); free(sl.lb); free(sl.kernel);
    return rc;
}
