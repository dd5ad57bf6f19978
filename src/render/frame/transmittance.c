/* transmittance.c -- the shadow ray (raymarch) and the light grid's
 * storage: the light that reaches a sample. */
#include "render/frame/transmittance.h"
#include "render/frame/light_grid.h"
#include "render/frame/medium.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>

void um_shadow_ray(const um_frame *fr, const float p[3], float T[3], int64_t *nsamples)
{
    const um_sampler *s = &fr->smp;
    const umbra_volume *vol = fr->vol;
    float dl = (float)fr->dt_light;
    /* Distance to the box boundary along l, in world units. */
    float tmax = INFINITY;
    float step[3];
    for (int a = 0; a < 3; a++) {
        float la = (float)fr->l[a];
        step[a] = la * s->inv_spacing[a];                /* index units per world unit */
        if (la > 0.f) tmax = fminf(tmax, (s->hi[a] - p[a]) * (float)vol->spacing[a] / la);
        else if (la < 0.f) tmax = fminf(tmax, -p[a] * (float)vol->spacing[a] / la);
    }
    if (fr->nplanes && fr->opt->clip_shadows) {
        /* --clip-shadows cut: what the planes remove is empty, so the
         * shadow ray ends where it leaves the kept region. */
        double qb[3] = {p[0], p[1], p[2]}, qs[3] = {step[0], step[1], step[2]}, t0 = 0.0, t1 = tmax;
        int enter;
        tmax = um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, qb, qs, &t0, &t1, &enter) ? (float)t1 : 0.f;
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
        if (um_macrocell_empty(fr->mc, q)) continue;
        float value, sigma = um_medium_sigma(fr, q, &value);
        um_lut_chroma(&fr->lut, value, k);
        for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * k[ch] * (b - a);
    }
    *nsamples += n;
    for (int ch = 0; ch < 3; ch++) T[ch] = expf(-tau[ch]);
}

/* A node holds the light at its own point; between a lit node in front of
 * an opaque surface and a dark one behind it the trilinear light is a
 * blend of both, wherever in the cell the surface lies. So the grid is
 * read `reach` (two node spacings along the sweep axis) nearer the light,
 * where the nodes around the point lie in front of the surface, and the
 * light is attenuated over the segment between by marching it through the
 * volume itself (midpoints of nreach pieces): the surface's sub-voxel place
 * comes from the trilinear field, not from the grid. Where the segment
 * leaves the box it is cut there, and the light beyond is 1.
 * A brick render (fr->brick.on) asks with p in the brick's coordinates:
 * the march and the lookup run in the whole box's (p + off, exact, and
 * back for sampling: brick.c), so they are the single process's, and the
 * voxels read lie within the brick's ghost (umbra_light_ghost). */
void um_light_volume_at(const um_frame *fr, const float p_in[3], float T[3])
{
    const um_light_grid *g = fr->grid;
    const float *hi = fr->brick.on ? fr->brick.hi : fr->smp.hi;
    float p[3], len, sub;
    const int cut = um_light_segment(fr, p_in, p, &len, &sub);
    float tau[3] = {0.f, 0.f, 0.f};
    for (int k = 0; k < g->nreach; k++) {
        const float t = ((float)k + 0.5f) * sub;
        float q[3];
        for (int a = 0; a < 3; a++) {
            float x = p[a] + g->walk[a] * t;
            q[a] = x < 0.f ? 0.f : x > hi[a] ? hi[a] : x;
        }
        if (fr->light_cut && um_frame_removed(fr, q)) continue;
        if (fr->brick.on)
            for (int a = 0; a < 3; a++) q[a] -= fr->brick.off[a];
        float v;
        const float sigma = um_medium_sigma(fr, q, &v);
        if (g->channels == 1) {
            tau[0] += sigma * sub;
        } else {
            float kc[3];
            um_lut_chroma(&fr->lut, v, kc);
            for (int c = 0; c < 3; c++) tau[c] += sigma * kc[c] * sub;
        }
    }
    float L[3];
    um_light_far(fr, p, len, cut, L);
    for (int c = 0; c < g->channels; c++) T[c] = L[c] * expf(-tau[c]);
    if (g->channels == 1) T[1] = T[2] = T[0];
}

void um_light_grid_free(um_light_grid *g)
{
    if (!g) return;
    free(g->T);
    free(g);
}

size_t um_light_grid_bytes(const um_light_grid *g)
{
    return (size_t)(g->bn[0] * g->bn[1] * g->bn[2]) * (size_t)g->channels * sizeof(uint16_t);
}
