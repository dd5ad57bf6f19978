/* transmittance.c -- the shadow ray (raymarch) and the light grid's
 * storage: the light that reaches a sample. */
#include "render/frame/transmittance.h"
#include "render/frame/light_grid.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>

void um_shadow_ray(const um_frame *fr, const float p[3], float T[3], int64_t *nsamples)
{
    const um_sampler *s = &fr->smp;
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
        if (um_macrocell_empty(fr->mc, q)) continue;
        float value = s->sample(s, q[0], q[1], q[2]), sigma = um_lut_sigma(&fr->lut, value);
        um_lut_chroma(&fr->lut, value, k);
        for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * k[ch] * (b - a);
    }
    *nsamples += n;
    for (int ch = 0; ch < 3; ch++) T[ch] = expf(-tau[ch]);
}

void um_light_grid_free(um_light_grid *g)
{
    if (!g) return;
    free(g->T);
    free(g);
}

size_t um_light_grid_bytes(const um_light_grid *g)
{
    return (size_t)(g->n[0] * g->n[1] * g->n[2]) * (size_t)g->channels * sizeof(float);
}
