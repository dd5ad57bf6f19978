/* transmittance.h -- the light reaching a sample: the one place every renderer
 * asks for it. The shadow ray (raymarch) marches to the box; the light
 * grid (lightvolume, light_grid.h) is read by trilinear lookup; the
 * half-angle slicer carries its own light buffer (slice/). */
#ifndef UMBRA_RENDER_TRANSMITTANCE_H
#define UMBRA_RENDER_TRANSMITTANCE_H

#include "render/frame/frame.h"
#include "render/frame/light_grid.h"

/* Transmittance from index point p towards the light to the volume
 * boundary, by marching a shadow ray (transmittance.c); light per channel. */
void um_shadow_ray(const um_frame *fr, const float p[3], float T[3], int64_t *nsamples);

/* The light volume's light at index point p (inside the volume): the grid
 * read the grid's reach (two node spacings) nearer the light, attenuated
 * over that segment by marching it (transmittance.c); light per channel. */
void um_light_volume_at(const um_frame *fr, const float p[3], float T[3]);

/* That lookup's segment from index point p_in: p, the point in the whole
 * box's coordinates (a brick render's p_in plus its offset: exact,
 * brick.c); *len, the length marched towards the light, the grid's reach
 * or less where the segment leaves the box first (then it returns 1, and
 * the light beyond is 1); *sub, the length of each of its nreach pieces. */
static inline int um_light_segment(const um_frame *fr, const float p_in[3], float p[3], float *len, float *sub)
{
    const um_light_grid *g = fr->grid;
    const float *hi = fr->brick.on ? fr->brick.hi : fr->smp.hi;
    for (int a = 0; a < 3; a++) {
        p[a] = p_in[a];
        if (fr->brick.on) p[a] += fr->brick.off[a];
    }
    float tmax = INFINITY;
    for (int a = 0; a < 3; a++) {
        const float e = g->walk[a] > 0.f ? (hi[a] - p[a]) * g->exit_scale[a] : p[a] * g->exit_scale[a];
        if (g->walk[a] != 0.f && e < tmax) tmax = e;
    }
    const int cut = !(tmax > g->reach);
    *len = cut ? tmax : g->reach;
    *sub = *len / (float)g->nreach;
    return cut;
}

/* The grid's light at that segment's far end, p + len along the light
 * (clamped into the box), per channel; 1 where the segment was cut. */
static inline void um_light_far(const um_frame *fr, const float p[3], float len, int cut, float L[3])
{
    const um_light_grid *g = fr->grid;
    const float *hi = fr->brick.on ? fr->brick.hi : fr->smp.hi;
    L[0] = L[1] = L[2] = 1.f;
    if (cut) return;
    float q[3];
    for (int a = 0; a < 3; a++) {
        const float x = p[a] + g->walk[a] * len;
        q[a] = x < 0.f ? 0.f : x > hi[a] ? hi[a] : x;
    }
    um_light_grid_lookup(g, q, L);
}

#endif
