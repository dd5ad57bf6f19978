/* render_ray.c -- ray casting with front-to-back compositing and early
 * ray termination (DESIGN 4), for the shadow methods none, raymarch and
 * lightvolume. Work is split into image tiles; each pixel depends only on
 * its own ray, so the image is the same for any number of threads. */
#include "render.h"
#include "light_volume.h"
#include "macrocell.h"

#include <math.h>
#include <stdatomic.h>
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
    /* Midpoint rule over segments of length dl, the last one cut at the
     * boundary; optical depth adds, so T = exp(-sum sigma*len). */
    for (float a = 0.f; a < tmax && tau[0] + tau[1] + tau[2] < 36.f; a += dl) {
        float b = fminf(a + dl, tmax), m = 0.5f * (a + b);
        float x = p[0] + step[0] * m, y = p[1] + step[1] * m, z = p[2] + step[2] * m;
        float q[3] = {x < 0.f ? 0.f : x > s->hi[0] ? s->hi[0] : x,
                      y < 0.f ? 0.f : y > s->hi[1] ? s->hi[1] : y,
                      z < 0.f ? 0.f : z > s->hi[2] ? s->hi[2] : z};
        n++;
        if (umbra_macrocell_empty(fr->mc, q)) continue;
        float value = s->sample(s, q[0], q[1], q[2]), sigma = umbra_lut_sigma(&fr->lut, value);
        umbra_lut_chroma(&fr->lut, value, k);
        for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * k[ch] * (b - a);
    }
    *nsamples += n;
    for (int ch = 0; ch < 3; ch++) T[ch] = expf(-tau[ch]);
}

typedef struct {
    umbra_frame *fr;
    umbra_image *img;
    int tiles_x;
    int64_t ntiles;
    atomic_llong done;
} ray_job;

/* Parameter (world units along the ray) at which it leaves the macrocell
 * containing index point p. */
static double cell_exit(const umbra_macrocells *mc, const float p[3], const float base[3],
                        const float step[3])
{
    int64_t c[3];
    umbra_macrocell_index(mc, p, c);
    double t = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (step[a] > 0.f) t = fmin(t, ((double)((c[a] + 1) << UMBRA_CELL_SHIFT) - base[a]) / step[a]);
        else if (step[a] < 0.f) t = fmin(t, ((double)(c[a] << UMBRA_CELL_SHIFT) - base[a]) / step[a]);
    }
    return t;
}

static void cast_ray(umbra_frame *fr, int px, int py, float out[4], int worker)
{
    const umbra_sampler *s = &fr->smp;
    const umbra_volume *vol = fr->vol;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    umbra_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!umbra_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    fr->count[worker].rays++;

    /* March in index space: p(t) = base + t * step, t in world units. */
    float base[3], step[3], v[3];
    for (int a = 0; a < 3; a++) {
        base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        step[a] = (float)(dir[a] / vol->spacing[a]);
        v[a] = (float)-dir[a];
    }
    umbra_view vw;
    umbra_view_init(&fr->sh, v, &vw);
    const double dt = fr->dt;
    const int64_t nseg = (int64_t)ceil((t1 - t0) / dt - 1e-9);
    const umbra_shadows method = fr->opt->shadows;
    float C[3] = {0, 0, 0}, A = 0.f;
    int64_t nsamples = 0, nlight = 0;
    umbra_class c;

    /* Segment k spans [t0 + k dt, t0 + (k+1) dt], the last one cut at t1;
     * its sample sits at its midpoint: p_k = p0 + k dp, except the last. */
    float p0[3], dp[3];
    for (int ax = 0; ax < 3; ax++) {
        p0[ax] = base[ax] + step[ax] * (float)(t0 + 0.5 * dt);
        dp[ax] = step[ax] * (float)dt;
    }
    const float last_len = (float)(t1 - (t0 + (double)(nseg - 1) * dt));
    const float last_m = (float)(t1 - 0.5 * (double)last_len);
    /* Only the stretch of the ray through non-empty cells is marched. */
    float ta, tb;
    if (!umbra_macrocell_ray_range(fr->mc, base, step, (float)t0, (float)t1, &ta, &tb)) return;
    int64_t kfirst = (int64_t)floor((ta - t0) / dt - 0.5), klast = (int64_t)ceil((tb - t0) / dt - 0.5);
    if (kfirst < 0) kfirst = 0;
    if (klast > nseg - 1) klast = nseg - 1;
    for (int64_t k = kfirst; k <= klast; k++) {
        float p[3];
        int last = k == nseg - 1;
        for (int ax = 0; ax < 3; ax++) {
            float q = last ? base[ax] + step[ax] * last_m : p0[ax] + dp[ax] * (float)k;
            p[ax] = q < 0.f ? 0.f : q > s->hi[ax] ? s->hi[ax] : q;
        }
        if (umbra_macrocell_empty(fr->mc, p)) {
            /* Leap to the last sample still in this cell; the next one is
             * checked normally, so no sample outside it is ever skipped. */
            double te = cell_exit(fr->mc, p, base, step);
            int64_t next = (int64_t)((te - t0) / dt + 0.5) - 1;
            if (next > k) k = next;
            continue;
        }
        nsamples++;
        umbra_lut_lookup(&fr->lut, s->sample(s, p[0], p[1], p[2]), &c);
        if (c.sigma <= 0.f) continue;
        float alpha = last ? umbra_alpha_for(c.sigma, last_len) : c.alpha;

        float grad[3] = {0, 0, 0}, T[3] = {1, 1, 1}, rgb[3];
        if (fr->sh.needs_gradient) umbra_sampler_gradient(s, p[0], p[1], p[2], grad);
        if (method == UMBRA_SHADOWS_RAYMARCH) umbra_shadow_ray(fr, p, T, &nlight);
        else if (method == UMBRA_SHADOWS_LIGHTVOLUME) { umbra_light_grid_lookup(fr->grid, p, T); nlight++; }
        umbra_shade(&fr->sh, &vw, c.rgb, grad, T, rgb);

        float w = (1.f - A) * alpha;
        C[0] += w * rgb[0];
        C[1] += w * rgb[1];
        C[2] += w * rgb[2];
        A += w;
        if (A >= fr->ert) break;
    }
    fr->count[worker].samples += nsamples;
    fr->count[worker].light_samples += nlight;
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
    int64_t done = atomic_fetch_add(&job->done, 1) + 1;
    umbra_progress(job->fr, "rendering", done, job->ntiles, worker);
}

int umbra_render_rays(umbra_frame *fr, umbra_image *img)
{
    ray_job job = {.fr = fr, .img = img, .tiles_x = (img->width + TILE - 1) / TILE};
    job.ntiles = (int64_t)job.tiles_x * ((img->height + TILE - 1) / TILE);
    atomic_init(&job.done, 0);
    umbra_pool_run(fr->pool, job.ntiles, ray_tile, &job);
    return 0;
}
