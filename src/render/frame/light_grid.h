/* light_grid.h -- the light volume's 3D grid of light transmittance, in
 * 16 bits (built by lightvol/; read by trilinear lookup, which the ray
 * caster's samples reach through um_light_volume_at, transmittance.c). */
#ifndef UMBRA_RENDER_LIGHT_GRID_H
#define UMBRA_RENDER_LIGHT_GRID_H

#include <stddef.h>
#include <stdint.h>

typedef struct um_light_grid {
    int64_t n[3];            /* grid nodes per axis (a brick's: the whole grid's) */
    /* The nodes stored: org <= i < org + bn per axis (whole grid
     * coordinates). The whole grid (org 0, bn = n) but in a brick render
     * (umbra_render_options.light_exchange: the brick's node box). The
     * boundary conditions use n. */
    int64_t org[3], bn[3];
    float to_grid[3];        /* grid coordinate per volume index coordinate */
    int channels;            /* 1, or 3 with chromatic attenuation */
    uint16_t *T;             /* n[0]*n[1]*n[2]*channels transmittances, in units of 1/65535 (um_light_q16) */
    /* Values from a node to its neighbour along each axis (in the box): x fastest, but
     * y fastest (then z, then x) when the sweep runs along x, so that its
     * rows of nodes lie side by side (see light_volume.c). */
    int64_t stride[3];
    uint64_t key;            /* what it was computed from (see light_volume.c) */
    /* The lookup (um_light_volume_at): the grid is read `reach` world
     * units nearer the light, and the light is attenuated over the segment
     * between, marched with `nreach` samples. */
    float reach;
    int nreach;              /* at most UM_LIGHT_REACH_MAX */
    float walk[3];           /* volume index units per world unit along l */
    float exit_scale[3];     /* spacing / l per axis (0 where l is 0): world units to the box per index unit */
} um_light_grid;

void um_light_grid_free(um_light_grid *g);
size_t um_light_grid_bytes(const um_light_grid *g);

/* The grid stores transmittance in 16 bits: T in [0, 1] rounded to the
 * nearest multiple of 1/65535 (an error of at most 7.6e-6, far below what
 * the grid's resolution costs; perf-log.md). Half the bytes of floats, so
 * half the memory and the sweep's and lookups' traffic. */
#define UM_LIGHT_ONE 65535
#define UM_LIGHT_REACH_MAX 128
static inline uint16_t um_light_q16(float T)
{
    const float x = T * 65535.f + 0.5f;
    return x >= 65535.f ? (uint16_t)UM_LIGHT_ONE : x > 0.f ? (uint16_t)x : (uint16_t)0;
}
static inline float um_light_unq(uint16_t v) { return (float)v * (1.f / 65535.f); }

/* Whether every value of the grid has an int32 offset (the vector
 * kernels' gathers). */
static inline int um_light_grid_fits_int32(const um_light_grid *g)
{
    return (double)g->bn[0] * (double)g->bn[1] * (double)g->bn[2] * g->channels < 2147483647.0;
}

/* Light transmittance at volume index coordinates p (trilinear). */
static inline void um_light_grid_lookup(const um_light_grid *g, const float p[3], float T[3])
{
    float q[3];
    int64_t i[3];
    float f[3];
    for (int a = 0; a < 3; a++) {
        q[a] = p[a] * g->to_grid[a];
        int64_t c = (int64_t)q[a];
        if (c > g->n[a] - 2) c = g->n[a] - 2;
        if (c < 0) c = 0;
        i[a] = c;
        f[a] = g->n[a] > 1 ? q[a] - (float)c : 0.f;
    }
    int64_t sx = g->n[0] > 1 ? g->stride[0] : 0;
    int64_t sy = g->n[1] > 1 ? g->stride[1] : 0;
    int64_t sz = g->n[2] > 1 ? g->stride[2] : 0;
    const uint16_t *b = g->T + (i[0] - g->org[0]) * g->stride[0] + (i[1] - g->org[1]) * g->stride[1] +
                        (i[2] - g->org[2]) * g->stride[2];
    for (int c = 0; c < g->channels; c++) {
        const uint16_t *p0 = b + c;
        const float v000 = um_light_unq(p0[0]), v100 = um_light_unq(p0[sx]), v010 = um_light_unq(p0[sy]),
                    v110 = um_light_unq(p0[sy + sx]), v001 = um_light_unq(p0[sz]), v101 = um_light_unq(p0[sz + sx]),
                    v011 = um_light_unq(p0[sz + sy]), v111 = um_light_unq(p0[sz + sy + sx]);
        float c00 = v000 + f[0] * (v100 - v000);
        float c10 = v010 + f[0] * (v110 - v010);
        float c01 = v001 + f[0] * (v101 - v001);
        float c11 = v011 + f[0] * (v111 - v011);
        float c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
        T[c] = c0 + f[2] * (c1 - c0);
    }
    if (g->channels == 1) T[1] = T[2] = T[0];
}

#endif
