/* sampler.h -- the renderers' per-type trilinear sampler (sampler.c). */
#ifndef UMBRA_RENDER_SAMPLER_H
#define UMBRA_RENDER_SAMPLER_H

#include "umbra.h"

typedef struct um_sampler {
    const void *data;
    int64_t n[3];                 /* dims */
    int64_t stride[3];            /* 1, nx, nx*ny */
    float hi[3];                  /* n-1 per axis */
    int64_t imax[3];              /* last cell index per axis: max(n-2, 0) */
    int64_t d[3];                 /* offset to the next voxel per axis (0 if n = 1) */
    float inv_spacing[3];
    /* Trilinear value at index coords inside [0,n-1]^3 (not checked). */
    float (*sample)(const struct um_sampler *s, float x, float y, float z);
    /* Gradient where p +- 1 stays inside on every axis; returns 0 elsewhere. */
    int (*gradient_interior)(const struct um_sampler *s, float x, float y, float z, float g[3]);
} um_sampler;

void um_sampler_init(um_sampler *s, const umbra_volume *vol);
/* Gradient in data units per world unit (DESIGN 1), at index coords inside. */
void um_sampler_gradient(const um_sampler *s, float x, float y, float z, float g[3]);

static inline int um_sampler_inside(const um_sampler *s, float x, float y, float z)
{
    return x >= 0.f && y >= 0.f && z >= 0.f && x <= s->hi[0] && y <= s->hi[1] && z <= s->hi[2];
}

#endif
