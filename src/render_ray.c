/* render_ray.c -- ray casting with front-to-back compositing and early
 * ray termination (DESIGN 4), for the shadow methods none, raymarch and
 * lightvolume. Work is split into image tiles; each pixel depends only on
 * its own ray, so the image is the same for any number of threads. */
#include "render.h"
#include "light_volume.h"

#include <math.h>
#include <string.h>

enum { TILE = 16 };

void umbra_shadow_ray(const umbra_frame *fr, const float p[3], float T[3], int64_t *nsamples)
{
    const umbra_sampler *s = &fr->smp;
    const umbra_volume *vol = fr->vol;
    float dl = (float)fr->dt;
    /* Distance to the box boundary along l, in world units. */
    float tmax = INFINITY;
    float step[3];
    for (int a = 0; a < 3; a++) {
        float la = (float)fr->l[a];
        step[a] = la * s->inv_spacing[a];                /* index units per world unit */
        if (la > 0.f) tmax = fminf(tmax, (s->hi[a] - p[a]) * (float)vol->spacing[a] / la);
        else if (la < 0.f) tmax = fminf(tmax, -p[a] * (float)vol->spacing[a] / la);
    }
    float tau[3] = {0, 0, 0}, k[3];
    int64_t n = 0;
    umbra_class c;
    /* Midpoint rule over segments of length dl, the last one cut at the
     * boundary; optical depth adds, so T = exp(-sum sigma*len). */
    for (float a = 0.f; a < tmax && tau[0] + tau[1] + tau[2] < 36.f; a += dl) {
        float b = fminf(a + dl, tmax), m = 0.5f * (a + b);
        float x = p[0] + step[0] * m, y = p[1] + step[1] * m, z = p[2] + step[2] * m;
        x = fminf(fmaxf(x, 0.f), s->hi[0]);
        y = fminf(fmaxf(y, 0.f), s->hi[1]);
        z = fminf(fmaxf(z, 0.f), s->hi[2]);
        float value = s->sample(s, x, y, z);
        umbra_lut_lookup(&fr->lut, value, &c);
        umbra_lut_chroma(&fr->lut, value, k);
        for (int ch = 0; ch < 3; ch++) tau[ch] += c.sigma * k[ch] * (b - a);
        n++;
    }
    *nsamples += n;
    for (int ch = 0; ch < 3; ch++) T[ch] = expf(-tau[ch]);
}

typedef struct {
    umbra_frame *fr;
    umbra_image *img;
    int tiles_x;
} ray_job;

static void cast_ray(umbra_frame *fr, int px, int py, float out[4], int worker)
{
    const umbra_sampler *s = &fr->smp;
    const umbra_volume *vol = fr->vol;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    umbra_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!umbra_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    fr->rays[worker]++;

    /* March in index space: p(t) = base + t * step. */
    float base[3], step[3], v[3];
    for (int a = 0; a < 3; a++) {
        base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        step[a] = (float)(dir[a] / vol->spacing[a]);
        v[a] = (float)-dir[a];
    }
    const float phase = umbra_shader_phase(&fr->sh, v);
    const double dt = fr->dt;
    const int64_t nseg = (int64_t)ceil((t1 - t0) / dt - 1e-9);
    const umbra_shadows method = fr->opt->shadows;
    float C[3] = {0, 0, 0}, A = 0.f;
    int64_t nsamples = 0, nlight = 0;
    umbra_class c;

    for (int64_t k = 0; k < nseg; k++) {
        double a = t0 + (double)k * dt, b = fmin(a + dt, t1);
        double m = 0.5 * (a + b);
        float p[3];
        for (int ax = 0; ax < 3; ax++) {
            p[ax] = base[ax] + step[ax] * (float)m;
            p[ax] = fminf(fmaxf(p[ax], 0.f), s->hi[ax]);
        }
        nsamples++;
        umbra_lut_lookup(&fr->lut, s->sample(s, p[0], p[1], p[2]), &c);
        if (c.sigma <= 0.f) continue;
        float alpha = (b - a) < dt * 0.999999 ? umbra_alpha_for(c.sigma, (float)(b - a)) : c.alpha;

        float grad[3] = {0, 0, 0}, T[3] = {1, 1, 1}, rgb[3];
        if (fr->sh.needs_gradient) umbra_sampler_gradient(s, p[0], p[1], p[2], grad);
        if (method == UMBRA_SHADOWS_RAYMARCH) umbra_shadow_ray(fr, p, T, &nlight);
        else if (method == UMBRA_SHADOWS_LIGHTVOLUME) { umbra_light_grid_lookup(fr->grid, p, T); nlight++; }
        umbra_shade(&fr->sh, c.rgb, grad, T, v, phase, rgb);

        float w = (1.f - A) * alpha;
        C[0] += w * rgb[0];
        C[1] += w * rgb[1];
        C[2] += w * rgb[2];
        A += w;
        if (A >= fr->ert) break;
    }
    fr->samples[worker] += nsamples;
    fr->light_samples[worker] += nlight;
    out[0] = C[0]; out[1] = C[1]; out[2] = C[2]; out[3] = A;
}

static void ray_tile(void *ctx, int64_t task, int worker)
{
    ray_job *job = ctx;
    umbra_image *img = job->img;
    int tx = (int)(task % job->tiles_x), ty = (int)(task / job->tiles_x);
    int x1 = (tx + 1) * TILE < img->width ? (tx + 1) * TILE : img->width;
    int y1 = (ty + 1) * TILE < img->height ? (ty + 1) * TILE : img->height;
    for (int y = ty * TILE; y < y1; y++)
        for (int x = tx * TILE; x < x1; x++)
            cast_ray(job->fr, x, y, img->rgba + 4 * ((size_t)y * img->width + x), worker);
}

int umbra_render_rays(umbra_frame *fr, umbra_image *img)
{
    ray_job job = {fr, img, (img->width + TILE - 1) / TILE};
    int64_t ntiles = (int64_t)job.tiles_x * ((img->height + TILE - 1) / TILE);
    umbra_pool_run(fr->pool, ntiles, ray_tile, &job);
    return 0;
}
